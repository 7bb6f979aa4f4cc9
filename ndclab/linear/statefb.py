"""State-feedback design: pole placement (A.3i) and LQR (A.4i)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import control
import numpy as np
from numpy.typing import ArrayLike

from ndclab.linear._common import check_params, numeric, tf
from ndclab.linear.design import ControlLaw, PDGains, pd_gains, plant_tfs
from ndclab.rig.controllers import StateFeedback
from ndclab.rig.ecp205 import PlantParams, plant_matrices
from ndclab.rig.style import styled
from ndclab.validate import integer, nonnegative, positive, show

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = [
    "sylvester_matrix",
    "PolePlacementDesign",
    "pole_placement",
    "LqrFamily",
    "lqr_family",
]


def sylvester_matrix(D: ArrayLike, N: ArrayLike, n_r: int) -> np.ndarray:
    """Build the Sylvester matrix of ``R D + S N`` for ``deg R = deg S = n_r`` (A.3i).

    This is A.3i's toeplitz form. Columns multiply ``[R coefficients; S coefficients]``
    (descending powers).

    Parameters
    ----------
    D : array_like
        Plant denominator, descending powers of s, degree ``nd``.
    N : array_like
        Plant numerator, descending powers, degree at most ``nd``.
    n_r : int
        Degree of the controller polynomials ``R`` and ``S``.

    Returns
    -------
    numpy.ndarray
        Shape ``(nd + n_r + 1, 2 (n_r + 1))``: row i holds the coefficient of
        ``s^(nd + n_r - i)`` in ``R D + S N``.

    Examples
    --------
    >>> sylvester_matrix([1.0, 0.1, 133.0], [133.0], 1).tolist()
    [[1.0, 0.0, 0.0, 0.0], [0.1, 1.0, 0.0, 0.0], [133.0, 0.1, 133.0, 0.0], [0.0, 133.0, 0.0, 133.0]]
    """
    numeric(D, "D")
    numeric(N, "N")
    integer(n_r, "n_r", 0)
    D, N = np.asarray(D, float), np.asarray(N, float)
    if D.ndim != 1 or D.size == 0 or not np.all(np.isfinite(D)):
        raise ValueError(f"D={show(D)} must be finite coefficients, shape (nd + 1,)")
    if N.ndim != 1 or not 0 < N.size <= D.size or not np.all(np.isfinite(N)):
        raise ValueError(f"N={show(N)} must be finite coefficients, at most {D.size} of them")
    nd = D.size - 1
    rows = nd + n_r + 1
    Np = np.concatenate([np.zeros(D.size - N.size), N])
    M = np.zeros((rows, 2 * (n_r + 1)))
    for i in range(n_r + 1):
        M[i : i + D.size, i] = D
        M[i : i + Np.size, n_r + 1 + i] = Np
    return M


@dataclass(frozen=True)
class PolePlacementDesign:
    """Successive loop closure: inner PD at theta1, outer pole placement at theta2 (§6.6i, A.3i).

    Attributes
    ----------
    inner : PDGains
        Inner-loop PD gains (on J1).
    a1 : float
        Inner low-pass filter pole ``a1/(s + a1)`` (rad/s).
    Nstr, Dstr : numpy.ndarray
        Reduced plant ``theta2/theta1 = Nstr/Dstr`` (``k1/J2``, ``[1, c2/J2, k1/J2]``).
    R, S : numpy.ndarray
        Outer controller ``R(s) r1 = kpf r - S(s) theta2`` (descending powers, R monic).
    desired : numpy.ndarray
        Desired closed-loop polynomial.
    kpf : float
        Prefilter giving unit DC gain.
    N1, N2, D : numpy.ndarray
        Plant polynomials (khw included).
    """

    inner: PDGains
    a1: float
    Nstr: np.ndarray
    Dstr: np.ndarray
    R: np.ndarray
    S: np.ndarray
    desired: np.ndarray
    kpf: float
    N1: np.ndarray
    N2: np.ndarray
    D: np.ndarray

    def _inner_tf(self) -> control.TransferFunction:
        """``F(s)(kd s + kp)`` with ``F = a1/(s + a1)``."""
        return tf(self.a1 * np.array([self.inner.kd, self.inner.kp]), [1.0, self.a1])

    def reduced_loop(self) -> control.TransferFunction:
        """Return the design closed loop ``theta2/r = kpf Nstr / (R Dstr + S Nstr)``.

        Returns
        -------
        control.TransferFunction
            Reduced-order closed loop; its denominator is `desired`.
        """
        return tf(self.kpf * self.Nstr, np.polyadd(np.polymul(self.R, self.Dstr),
                                                    np.polymul(self.S, self.Nstr)))

    def reduced_open_loop(self) -> control.TransferFunction:
        """Return the reduced-order outer loop gain ``S Nstr / (R Dstr)`` (Eq. 6.6-4i).

        Returns
        -------
        control.TransferFunction
            Loop broken at the outer controller output, on the reduced plant.
        """
        return tf(np.polymul(self.S, self.Nstr), np.polymul(self.R, self.Dstr))

    def full_open_loop(self) -> control.TransferFunction:
        """Return the outer loop broken at r1, inner loop closed on the full plant (Eq. 6.6-4i).

        Returns
        -------
        control.TransferFunction
            ``S F PD N2 / (R (D Fd + Fn N1))`` with ``F PD = Fn/Fd`` the filtered inner PD.
        """
        Fn, Fd = (np.asarray(x[0][0]) for x in control.tfdata(self._inner_tf()))
        inner_den = np.polyadd(np.polymul(self.D, Fd), np.polymul(Fn, self.N1))
        return tf(np.polymul(np.polymul(self.S, Fn), self.N2), np.polymul(self.R, inner_den))

    def full_loop(self) -> control.TransferFunction:
        """Return the full-order closed loop ``theta2/r`` (Eq. 6.6-2i).

        Returns
        -------
        control.TransferFunction
            Closed loop on the full plant polynomials `N1`, `N2`, `D`.
        """
        Fn, Fd = (np.asarray(x[0][0]) for x in control.tfdata(self._inner_tf()))
        inner_den = np.polyadd(np.polymul(self.D, Fd), np.polymul(Fn, self.N1))
        den = np.polyadd(np.polymul(self.R, inner_den), np.polymul(np.polymul(self.S, Fn), self.N2))
        return tf(self.kpf * np.polymul(Fn, self.N2), den)

    def law(self) -> ControlLaw:
        """Return the rig law ``u = F PD (kpf/R r - theta1 - S/R theta2)``.

        Returns
        -------
        ControlLaw
            Two feedback channels (theta1, theta2), for the rig or the analysis functions.
        """
        P = self._inner_tf()
        return ControlLaw.from_tfs(P * tf([self.kpf], self.R),
                                   [P, P * tf(self.S, self.R)])


def pole_placement(
    params: PlantParams,
    inner_wn_hz: float = 10.0,
    inner_zeta: float = 1.0 / np.sqrt(2.0),
    outer_wc_hz: float = 2.5,
    pattern: str = "135/180/225",
    a1: float = 240.0,
) -> PolePlacementDesign:
    """Python version of A.3i "Successive Loop / Pole Placement Designer" (Plant #2).

    Parameters
    ----------
    params : PlantParams
        Plant #2 parameters; the reduced plant uses the mechanical form of A.3i.
    inner_wn_hz, inner_zeta : float
        Inner PD (forward path, on theta1) natural frequency (Hz) and damping ratio. The
        defaults are the manual's design: §6.6i Ans. A prints kd = 0.056 (with e1 = 240 kd
        = 13.3), which 10 Hz and zeta = 0.71 give (zeta = 1 would give kd = 0.078); the
        damping of the A.3i script is illegible in the OCR.
    outer_wc_hz : float
        Radius (Hz) of the three desired outer-loop poles.
    pattern : str
        ``"135/180/225"`` (A.3i default) or ``"butterworth"`` (120/180/240 deg).
    a1 : float
        Inner-loop low-pass filter pole (rad/s; §6.6i Step 3: 240).

    Returns
    -------
    PolePlacementDesign
        Inner PD gains, outer ``R``, ``S``, prefilter and the polynomials used.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> d = pole_placement(manual_plant(2))
    >>> round(d.inner.kp, 2), round(d.kpf, 2)  # §6.6i: kp = 2.5 (OCR "25"), kpf = 29.70
    (2.45, 29.14)
    """
    params = check_params(params)
    if params.n_disks != 2:
        raise ValueError(f"params.config={params.config} must be 2 (the A.3i scheme is for "
                         "Plant #2)")
    positive(inner_wn_hz, "inner_wn_hz")
    nonnegative(inner_zeta, "inner_zeta")
    positive(a1, "a1")
    inner = pd_gains(inner_wn_hz, zeta=inner_zeta, J=params.J1, khw=params.khw)
    wc = 2 * np.pi * positive(outer_wc_hz, "outer_wc_hz")
    if pattern == "135/180/225":
        p = wc * np.array([(-1 + 1j) / np.sqrt(2), (-1 - 1j) / np.sqrt(2), -1.0])
    elif pattern == "butterworth":
        p = wc * np.array([(-1 + np.sqrt(3) * 1j) / 2, (-1 - np.sqrt(3) * 1j) / 2, -1.0])
    else:
        raise ValueError(f"pattern={pattern!r} must be '135/180/225' or 'butterworth'")
    desired = np.real(np.poly(p))
    Nstr = np.array([params.k1 / params.J2])
    Dstr = np.array([1.0, params.c2 / params.J2, params.k1 / params.J2])
    # deg R = deg S = 1 with R monic: 4 unknowns r1, r0, s1, s0 against a cubic.
    SR = np.linalg.solve(sylvester_matrix(Dstr, Nstr, 1), desired)
    R, S = SR[:2], SR[2:]
    R, S = R / R[0], S / R[0]
    kpf = float((R[-1] * Dstr[-1] + S[-1] * Nstr[-1]) / Nstr[-1])
    (N1, N2), D = plant_tfs(params)
    return PolePlacementDesign(inner=inner, a1=positive(a1, "a1"), Nstr=Nstr, Dstr=Dstr, R=R, S=S,
                               desired=desired, kpf=kpf, N1=N1, N2=N2, D=D)


@dataclass(frozen=True)
class LqrFamily:
    """LQR gains for a set of control weights r (§6.7i, A.4i).

    Attributes
    ----------
    r_values : numpy.ndarray
        Control-effort weights, shape ``(n_r,)``.
    gains : numpy.ndarray
        ``K`` per weight, shape ``(n_r, n_states)``.
    poles_hz : numpy.ndarray
        Closed-loop poles ``eig(A - B K) / (2 pi)``, shape ``(n_r, n_states)``.
    prefilter : numpy.ndarray
        Sum of the position gains (A.4i step-response scaling), shape ``(n_r,)``.
    """

    r_values: np.ndarray
    gains: np.ndarray
    poles_hz: np.ndarray
    prefilter: np.ndarray

    def to_controller(self, i: int) -> StateFeedback:
        """Return the ECP state-feedback controller of the i-th weight.

        Parameters
        ----------
        i : int
            Index into `r_values`.

        Returns
        -------
        StateFeedback
            Gains ``gains[i]`` and prefilter ``prefilter[i]``.
        """
        integer(i, "i", -self.r_values.size, self.r_values.size - 1)
        return StateFeedback(K=self.gains[i].tolist(), kpf=float(self.prefilter[i]))

    def law(self, i: int) -> ControlLaw:
        """Return ``u = kpf r - sum_j (K_pos_j + K_vel_j s) theta_j`` as a `ControlLaw`.

        Parameters
        ----------
        i : int
            Index into `r_values`.

        Returns
        -------
        ControlLaw
            One PD-like feedback channel per disk.
        """
        integer(i, "i", -self.r_values.size, self.r_values.size - 1)
        K = self.gains[i]
        return ControlLaw.from_tfs(float(self.prefilter[i]),
                                   [tf([K[2 * j + 1], K[2 * j]]) for j in range(K.size // 2)])

    @styled
    def plot(self, ax: Axes | None = None) -> Axes:
        """Plot the closed-loop poles in Hz, one marker series per r (Fig. 6.7-2i).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None creates a new figure.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on.
        """
        from ndclab.rig.plots import plot_poles_hz

        return plot_poles_hz([2 * np.pi * p for p in self.poles_hz], ax=ax,
                             labels=[f"r = {r:g}" for r in self.r_values])


def lqr_family(params: PlantParams, Q: ArrayLike, r_values: ArrayLike) -> LqrFamily:
    """``control.lqr(A, B, Q, r)`` for each r on the A.1i model (A.4i).

    Parameters
    ----------
    params : PlantParams
        Plant parameters (states in counts and counts/s, input the control effort).
    Q : array_like
        State weight, symmetric positive semidefinite. §6.7i weights theta2 only:
        ``Q = diag([0, 0, 1, 0])``.
    r_values : array_like
        Control weights (A.4i: 100, 10, 1, 0.1, 0.01, 0.001).

    Returns
    -------
    LqrFamily
        Gains, closed-loop poles and prefilters, one row per weight.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> fam = lqr_family(manual_plant(2), np.diag([0, 0, 1.0, 0]), [1.0])
    >>> np.round(fam.gains[0], 4).tolist()  # §6.7i: K = [0.717 0.0294 0.283 0.0847]
    [0.7167, 0.0294, 0.2833, 0.0847]
    """
    params = check_params(params)
    A, Bu, _ = plant_matrices(params)
    numeric(Q, "Q")
    numeric(r_values, "r_values")
    Q = np.asarray(Q, float)
    if not np.all(np.isfinite(Q)):
        raise ValueError(f"Q={show(Q)} must be finite")
    if Q.shape != A.shape:
        raise ValueError(f"Q has shape {Q.shape}; it must be {A.shape}")
    if not np.allclose(Q, Q.T) or np.min(np.linalg.eigvalsh(Q)) < -1e-12:
        raise ValueError("Q must be symmetric positive semidefinite")
    r = np.atleast_1d(np.asarray(r_values, float))
    if r.ndim != 1 or r.size == 0 or not np.all(np.isfinite(r) & (r > 0)):
        raise ValueError(f"{r_values=} must be positive weights")
    gains, poles = [], []
    for ri in r:
        K, _, _ = control.lqr(A, Bu.reshape(-1, 1), Q, ri)
        K = np.asarray(K).ravel()
        gains.append(K)
        poles.append(np.sort_complex(np.linalg.eigvals(A - np.outer(Bu, K))) / (2 * np.pi))
    G = np.array(gains)
    return LqrFamily(r_values=r, gains=G, poles_hz=np.array(poles), prefilter=G[:, 0::2].sum(1))

