"""Absolute stability: multivariable and SISO circle criteria and finite stability domains."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import control as ct
import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import minimize_scalar

from ndclab import validate
from ndclab.nonlinear.charloci import (
    as_statespace,
    check_omega,
    classify_poles,
    contour_response,
    count_encirclements,
    default_omega,
    eval_ss,
    generalized_nyquist,
    minimal_realization,
    track_loci,
)
from ndclab.nonlinear.domains import (  # noqa: F401 - part of this module's API
    FiniteDomainResult,
    finite_domain,
    sector_from_saturation,
)
from ndclab.nonlinear.lti import check_model
from ndclab.rig.style import styled

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = [
    "CircleCriterionResult",
    "FiniteDomainResult",
    "GridResolutionWarning",
    "SisoCircleResult",
    "circle_criterion",
    "circle_criterion_mimo",
    "finite_domain",
    "sector_from_saturation",
]

_LTI = (ct.StateSpace, ct.TransferFunction, ct.FrequencyResponseData)

#: largest change of frequency-response data between neighbouring frequencies, relative to
#: its size there, that the data are taken to resolve (a smooth 3000-point grid over four
#: decades changes by ~1 %; a resonance narrower than the grid spacing jumps by ~100 %)
FRD_MAX_STEP = 0.25


class GridResolutionWarning(UserWarning):
    """Frequency-response data too coarse to resolve the response: a result may be optimistic.

    Raised by `circle_criterion_mimo` on `FrequencyResponseData` whose values change by more
    than `FRD_MAX_STEP` of their size between neighbouring frequencies: a lightly damped
    resonance can fall between the points, and with it the frequency at which the criterion
    fails.
    """


# ----------------------------------------------------------------------------- MIMO circle
@dataclass(frozen=True)
class CircleCriterionResult:
    """Outcome of the multivariable circle criterion (O'Brien & O'Brien 2019, §5).

    Attributes
    ----------
    passed : bool
        All three conditions hold: the loop is absolutely stable for every memoryless
        nonlinearity u = -psi(y) in the sector [Kmin, Kmax].
    sector_ok : bool
        Condition 1: K = Kmax - Kmin is symmetric positive definite (always True once the
        inputs have been validated; kept for the report).
    m_stable : bool
        Condition 2 by the generalized Nyquist theorem: the characteristic loci of Kmin G
        encircle -1 anticlockwise `n_unstable` times and never pass through it.
    m_stable_eig : bool or None
        Condition 2 from the eigenvalues of the closed-loop state matrix (None for FRD data).
    z_spr : bool
        Condition 3: Z = (I + Kmax G)(I + Kmin G)^-1 is strictly positive real.
    n_unstable : int
        Open right-half-plane Smith-McMillan poles of G (imaginary-axis poles are indented
        on the right and not counted).
    n_encirclements, n_encirclements_det : int or None
        Anticlockwise encirclements of -1 from the loci and from arg det(I + Kmin G)
        (None when a locus passes through -1).
    closed_loop_poles : ndarray
        Eigenvalues of the state matrix of M = G (I + Kmin G)^-1 = poles of Z (empty for FRD).
    s : ndarray
        Contour points (upper half, w >= 0) at which the loci are evaluated.
    loci : ndarray
        Characteristic loci of Kmin G along `s`, shape (m, len(s)).
    omega : ndarray
        Frequencies (rad/s) of `min_eig`.
    min_eig : ndarray
        lambda_min(Z(jw) + Z(jw)^H) over `omega`.
    min_eig_value, omega_min_eig : float
        Smallest value of lambda_min (after local refinement) and where it occurs.
    z_inf_min_eig : float
        lambda_min(Z(inf) + Z(inf)^T); equals 2 for strictly proper G (Z(inf) = I).
    Kmin, Kmax : ndarray
        The sector matrices.
    reasons : tuple of str
        Human-readable reason for each failed condition (empty when passed).
    """

    passed: bool
    sector_ok: bool
    m_stable: bool
    m_stable_eig: bool | None
    z_spr: bool
    n_unstable: int
    n_encirclements: int | None
    n_encirclements_det: int | None
    closed_loop_poles: np.ndarray
    s: np.ndarray
    loci: np.ndarray
    omega: np.ndarray
    min_eig: np.ndarray
    min_eig_value: float
    omega_min_eig: float
    z_inf_min_eig: float
    Kmin: np.ndarray
    Kmax: np.ndarray
    reasons: tuple[str, ...]

    @styled
    def plot(self, ax: Axes | None = None) -> Axes:
        """Plot the characteristic loci of Kmin G (see `stabplots.plot_characteristic_loci`).

        Parameters
        ----------
        ax : matplotlib.axes.Axes or None
            Axes to draw on; None draws on the current axes (``plt.gca()``).

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        from ndclab.nonlinear.stabplots import plot_characteristic_loci

        return plot_characteristic_loci(self, ax=ax)

    @styled
    def plot_min_eig(self, ax: Axes | None = None) -> Axes:
        """Plot lambda_min(Z + Z^H) versus frequency (see `stabplots.plot_min_eigenvalue`).

        Parameters
        ----------
        ax : matplotlib.axes.Axes or None
            Axes to draw on; None draws on the current axes (``plt.gca()``).

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        from ndclab.nonlinear.stabplots import plot_min_eigenvalue

        return plot_min_eigenvalue(self, ax=ax)


def _sector_matrices(Kmin, Kmax, m: int) -> tuple[np.ndarray, np.ndarray]:
    """Validate the sector [Kmin, Kmax] for an m x m system."""
    mats = []
    for name, K in (("Kmin", Kmin), ("Kmax", Kmax)):
        K = np.atleast_2d(validate.array(K, name, finite=False))
        if K.shape != (m, m):
            raise ValueError(f"{name}.shape={K.shape} must be ({m}, {m}) to match G")
        if not np.all(np.isfinite(K)):
            raise ValueError(f"{name}={K.tolist()} must be finite")
        mats.append(K)
    Kmin, Kmax = mats
    K = Kmax - Kmin
    scale = max(1.0, np.abs(K).max())
    if np.abs(K - K.T).max() > 1e-12 * scale:
        raise ValueError(f"Kmax - Kmin={K.tolist()} must be symmetric")
    eig = np.linalg.eigvalsh(0.5 * (K + K.T))
    if eig.min() <= 0:
        raise ValueError(f"Kmax - Kmin must be positive definite (Kmin not <= Kmax): "
                         f"eigenvalues {eig.tolist()}")
    return Kmin, Kmax


def _closed_loop(S: ct.StateSpace, Kmin: np.ndarray) -> ct.StateSpace:
    """State space of M = G (I + Kmin G)^-1 (input v, u = v - Kmin y, output y)."""
    m = S.ninputs
    F = np.eye(m) + S.D @ Kmin
    if abs(np.linalg.det(F)) < 1e-12:
        raise ValueError(f"I + D Kmin is singular (ill-posed loop) for D={S.D.tolist()}")
    E = np.linalg.inv(F)
    return ct.ss(S.A - S.B @ Kmin @ E @ S.C, S.B @ (np.eye(m) - Kmin @ E @ S.D), E @ S.C, E @ S.D)


def _lam_min(Zw: np.ndarray) -> np.ndarray:
    return np.linalg.eigvalsh(Zw + np.conj(np.swapaxes(Zw, -1, -2)))[..., 0]


def _refine_min(f, w: np.ndarray, lam: np.ndarray) -> tuple[float, float]:
    """Refine the grid minimum of lambda_min by a bounded scalar search between neighbours."""
    i = int(np.argmin(lam))
    lo, hi = w[max(i - 1, 0)], w[min(i + 1, w.size - 1)]
    if hi <= lo:
        return float(w[i]), float(lam[i])
    if lo > 0:
        r = minimize_scalar(lambda x: f(10.0 ** x), bounds=(np.log10(lo), np.log10(hi)),
                            method="bounded", options={"xatol": 1e-9})
        wr = float(10.0 ** r.x)
    else:
        r = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
        wr = float(r.x)
    fr = float(r.fun)
    return (wr, fr) if fr < lam[i] else (float(w[i]), float(lam[i]))


def _mimo_statespace(S, Kmin, Kmax, n_unstable, omega):
    """Circle-criterion conditions 2 and 3 for a state-space G."""
    S = minimal_realization(S)
    poles = np.linalg.eigvals(S.A) if S.nstates else np.zeros(0)
    n_rhp = classify_poles(poles)[0]
    if n_unstable is not None and int(n_unstable) != n_rhp:
        raise ValueError(f"{n_unstable=} disagrees with the {n_rhp} right-half-plane poles "
                         "of the minimal realization of G")
    L = ct.ss(S.A, S.B, Kmin @ S.C, Kmin @ S.D)
    nyq = generalized_nyquist(L, omega)
    Msys = _closed_loop(S, Kmin)
    cl = np.linalg.eigvals(Msys.A) if Msys.nstates else np.zeros(0)
    K = Kmax - Kmin
    Az, Bz, Cz, Dz = Msys.A, Msys.B, K @ Msys.C, np.eye(S.ninputs) + K @ Msys.D
    w = default_omega(np.concatenate([poles, cl])) if omega is None else omega
    w = np.concatenate([[0.0], w[w > 0]])
    w = w[np.min(np.abs(1j * w[:, None] - cl[None, :]), axis=1, initial=np.inf) > 1e-9]
    lam = _lam_min(eval_ss(Az, Bz, Cz, Dz, 1j * w))
    w_min, lam_min = _refine_min(lambda x: float(_lam_min(eval_ss(Az, Bz, Cz, Dz, 1j * x))[0]),
                                 w, lam)
    z_inf = float(np.linalg.eigvalsh(Dz + Dz.T)[0])
    return n_rhp, nyq, cl, w, lam, w_min, lam_min, z_inf


def _check_resolution(w: np.ndarray, Gw: np.ndarray) -> None:
    """Warn when the data jump between neighbouring frequencies (`FRD_MAX_STEP`)."""
    if w.size < 2:
        return
    size = np.linalg.norm(Gw, axis=(1, 2))
    step = np.linalg.norm(np.diff(Gw, axis=0), axis=(1, 2)) / np.maximum(
        np.maximum(size[:-1], size[1:]), np.finfo(float).tiny)
    k = int(np.argmax(step))
    if step[k] > FRD_MAX_STEP:
        warnings.warn(
            f"G's frequency-response data change by {100 * step[k]:.0f} % of their size "
            f"between w = {w[k]:.6g} and {w[k + 1]:.6g} rad/s: the grid does not resolve the "
            "response there (a lightly damped resonance?), so the circle criterion may pass "
            "where it fails; give the data on a finer grid there", GridResolutionWarning,
            stacklevel=4)


def _mimo_frd(G, Kmin, Kmax, n_unstable):
    """Circle-criterion conditions 2 and 3 for frequency-response data (G strictly proper)."""
    if n_unstable is None:
        raise ValueError("n_unstable is required when G is FrequencyResponseData "
                         "(its open-loop poles cannot be counted)")
    w = np.asarray(G.omega, dtype=float)
    Gw = np.moveaxis(np.asarray(G.frdata), -1, 0)
    m = Gw.shape[1]
    loci = track_loci(np.linalg.eigvals(Kmin @ Gw)).T
    dist = float(np.abs(1 + loci).min())
    n_loci = n_det = None
    if dist > 1e-12:
        n_loci = count_encirclements(np.vstack([loci, np.conj(loci[:, ::-1])]), -1.0)
        d = np.linalg.det(np.eye(m) + Kmin @ Gw)
        n_det = count_encirclements(np.vstack([d, np.conj(d[::-1])]), 0.0)
    _check_resolution(w, Gw)
    X = np.eye(m) + Kmax @ Gw
    Y = np.eye(m) + Kmin @ Gw
    Zw = np.swapaxes(np.linalg.solve(np.swapaxes(Y, -1, -2), np.swapaxes(X, -1, -2)), -1, -2)
    lam = _lam_min(Zw)
    i = int(np.argmin(lam))
    return (int(n_unstable), 1j * w, loci, n_loci, n_det, dist, w, lam, float(w[i]),
            float(lam[i]))


def _reasons(m_stable, z_hurwitz, n_loci, n_rhp, dist, lam_min, w_min, z_inf) -> list[str]:
    """Human-readable reasons for the failed circle-criterion conditions."""
    out = []
    if not m_stable:
        out.append(f"M unstable: loci encircle -1 {n_loci} times, open loop has {n_rhp} "
                   f"RHP poles (min |1 + lambda| = {dist:.3g})")
    if not z_hurwitz:
        out.append("Z has poles with Re >= 0")
    if lam_min <= 0:
        out.append(f"lambda_min(Z + Z^H) = {lam_min:.4g} <= 0 at w = {w_min:.4g} rad/s")
    if z_inf <= 0:
        out.append(f"lambda_min(Z(inf) + Z(inf)^T) = {z_inf:.3g} is not positive")
    return out


def circle_criterion_mimo(G: ct.StateSpace | ct.TransferFunction | ct.FrequencyResponseData,
                          Kmin: ArrayLike, Kmax: ArrayLike, *, n_unstable: int | None = None,
                          omega: ArrayLike | None = None) -> CircleCriterionResult:
    r"""Multivariable circle criterion for the loop y = G u, u = -psi(y), psi in [Kmin, Kmax].

    Sufficient conditions for absolute stability (Khalil, *Nonlinear Systems*, Thm 7.1; paper §5):

    1. K = Kmax - Kmin is symmetric positive definite;
    2. M = G (I + Kmin G)^-1 is stable, checked by the generalized Nyquist theorem: the
       characteristic loci of Kmin G(s) must encircle -1 anticlockwise P0 times, P0 = number
       of open right-half-plane Smith-McMillan poles of G (from a minimal realization).
       Poles on the imaginary axis (integrators) are passed on the right by small
       indentations, so they are *not* counted in P0 and the loci follow arcs of large radius
       there (see `charloci.nyquist_contour`). The result is cross-checked by the eigenvalues
       of the closed-loop state matrix of M;
    3. Z = (I + Kmax G)(I + Kmin G)^-1 = I + K M is strictly positive real, using the case
       of Khalil's Lemma 6.1 with Z(inf) + Z(inf)^T > 0: every pole of Z has Re < 0 (poles of Z
       are those of M), lambda_min(Z(jw) + Z(jw)^H) > 0 for all w >= 0 (the paper's
       Z(jw) + Z^T(-jw), equal for real-coefficient Z; log grid plus a local
       refinement of the minimum), and lambda_min(Z(inf) + Z(inf)^T) > 0. For strictly
       proper G, Z(inf) = I, so the last test is automatically met; a singular
       Z(inf) + Z(inf)^T is reported as a failure (that case needs a limit test not done here).

    Parameters
    ----------
    G : StateSpace, TransferFunction or FrequencyResponseData
        Square continuous-time system (FRD: treated as strictly proper beyond its data; the
        data must cover the loci densely from low to high frequency).
    Kmin, Kmax : array_like
        Sector matrices, shape (m, m), with Kmax - Kmin symmetric positive definite.
    n_unstable : int or None
        Number of right-half-plane poles of G; required for FRD data, checked otherwise
        (None: counted from a minimal realization of G).
    omega : array_like or None
        Frequency grid in rad/s, 1-D, >= 0 and increasing (None: log grid set by the poles
        of G and of M; ignored for FRD data, whose own frequencies are used).

    Returns
    -------
    CircleCriterionResult
        The three conditions, the loci, lambda_min(Z + Z^H) over frequency and the reasons
        of any failure.

    Examples
    --------
    >>> import control as ct
    >>> G = ct.tf([1], [1, 3, 3, 1])  # 1/(s+1)^3, min Re G(jw) = -1/4 at w = 1
    >>> circle_criterion_mimo(G, [[0.0]], [[3.9]]).passed
    True
    >>> circle_criterion_mimo(G, [[0.0]], [[4.1]]).passed
    False
    """
    if not isinstance(G, _LTI):
        raise TypeError(f"G must be a control StateSpace, TransferFunction or "
                        f"FrequencyResponseData, not {type(G)}")
    if G.ninputs != G.noutputs:
        raise ValueError(f"G must be square, got {G.noutputs} outputs x {G.ninputs} inputs")
    check_model("G", G)
    Kmin, Kmax = _sector_matrices(Kmin, Kmax, G.ninputs)
    omega = check_omega(omega)
    if n_unstable is not None:
        if isinstance(n_unstable, (bool, np.bool_)) \
                or not isinstance(n_unstable, (int, float, np.integer, np.floating)):
            raise TypeError(f"{n_unstable=} must be a non-negative integer")
        if not (np.isfinite(n_unstable) and int(n_unstable) == n_unstable and n_unstable >= 0):
            raise ValueError(f"{n_unstable=} must be a non-negative integer")
    if isinstance(G, ct.FrequencyResponseData):
        (n_rhp, s, loci, n_loci, n_det, dist, w, lam, w_min, lam_min) = \
            _mimo_frd(G, Kmin, Kmax, n_unstable)
        cl, m_eig, z_inf = np.zeros(0, dtype=complex), None, 2.0
    else:
        n_rhp, nyq, cl, w, lam, w_min, lam_min, z_inf = _mimo_statespace(
            as_statespace(G), Kmin, Kmax, n_unstable, omega)
        s, loci, n_loci, n_det, dist = (nyq.s, nyq.loci, nyq.n_ccw_loci, nyq.n_ccw_det,
                                        nyq.min_distance)
        m_eig = bool(np.all(cl.real < 0))
    m_stable = bool(n_loci is not None and n_loci == n_rhp and dist > 1e-9)
    z_hurwitz = m_stable if m_eig is None else m_eig
    z_spr = bool(z_hurwitz and lam_min > 0 and z_inf > 0)
    reasons = _reasons(m_stable, z_hurwitz, n_loci, n_rhp, dist, lam_min, w_min, z_inf)
    return CircleCriterionResult(
        passed=bool(m_stable and z_spr), sector_ok=True, m_stable=m_stable, m_stable_eig=m_eig,
        z_spr=z_spr, n_unstable=n_rhp, n_encirclements=n_loci, n_encirclements_det=n_det,
        closed_loop_poles=cl, s=s, loci=loci, omega=w, min_eig=lam, min_eig_value=lam_min,
        omega_min_eig=w_min, z_inf_min_eig=z_inf, Kmin=Kmin, Kmax=Kmax, reasons=tuple(reasons))


# ----------------------------------------------------------------------------- SISO circle
@dataclass(frozen=True)
class SisoCircleResult:
    """Outcome of the SISO circle criterion for a sector [k1, k2].

    Attributes
    ----------
    passed : bool
        The geometric disc condition holds (absolute stability in [k1, k2]).
    k1, k2 : float
        Sector bounds.
    case : str
        "k1>0", "k1=0" or "k1<0" (after the sign flip used when k2 <= 0).
    center, radius : float
        Disc D(k1, k2) with diameter [-1/k1, -1/k2] on the real axis; for k1 = 0 (or k2 = 0)
        radius is inf and the region is the half plane Re z <= -1/k2.
    s, nyquist : ndarray
        Contour points (w >= 0, indented) and G(s) there.
    n_unstable : int
        Open right-half-plane poles of G.
    n_encirclements : int
        Anticlockwise encirclements of the disc centre by the Nyquist curve (case k1k2 > 0).
    margin : float
        Smallest signed clearance from the forbidden region (> 0 when the condition holds).
    mimo : CircleCriterionResult
        The same question answered by `circle_criterion_mimo` (independent cross-check).
    """

    passed: bool
    k1: float
    k2: float
    case: str
    center: float
    radius: float
    s: np.ndarray
    nyquist: np.ndarray
    n_unstable: int
    n_encirclements: int
    margin: float
    mimo: CircleCriterionResult

    @styled
    def plot(self, ax: Axes | None = None) -> Axes:
        """Plot the Nyquist curve and the disc D(k1, k2) (see `stabplots.plot_circle`).

        Parameters
        ----------
        ax : matplotlib.axes.Axes or None
            Axes to draw on; None draws on the current axes (``plt.gca()``).

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        from ndclab.nonlinear.stabplots import plot_circle

        return plot_circle(self, ax=ax)


def circle_criterion(G: ct.StateSpace | ct.TransferFunction, k1: float, k2: float, *,
                     n_unstable: int | None = None,
                     omega: ArrayLike | None = None) -> SisoCircleResult:
    """SISO circle criterion (Khalil Thm 7.2) for u = -psi(y), k1 y^2 <= y psi(y) <= k2 y^2.

    - 0 < k1 < k2: G(jw) stays outside the disc D(k1, k2) and encircles it P times
      anticlockwise (P = open RHP poles of G);
    - 0 = k1 < k2: G Hurwitz and Re G(jw) > -1/k2 for all w;
    - k1 < 0 < k2: G Hurwitz and G(jw) stays inside D(k1, k2);
    - k1 < k2 <= 0: the same tests on -G with the sector [-k2, -k1].

    Parameters
    ----------
    G : control.StateSpace or control.TransferFunction
        SISO continuous-time linear part.
    k1, k2 : float
        Sector bounds, finite, k1 < k2.
    n_unstable : int or None
        Number of right-half-plane poles of G, checked against a minimal realization
        (None: counted from it).
    omega : array_like or None
        Frequency grid in rad/s, 1-D, >= 0 and increasing (None: log grid set by the poles).

    Returns
    -------
    SisoCircleResult
        The disc (or half plane), the Nyquist curve, the clearance `margin` and the
        multivariable cross-check.

    Examples
    --------
    >>> import control as ct
    >>> r = circle_criterion(ct.tf([1], [1, 3, 3, 1]), 0.0, 3.0)
    >>> r.passed, round(r.margin, 3)  # min Re G = -1/4, so margin = 1/3 - 1/4
    (True, 0.083)
    """
    if not isinstance(G, (ct.StateSpace, ct.TransferFunction)):
        raise TypeError(f"G must be a control StateSpace or TransferFunction, not {type(G)}")
    if G.ninputs != 1 or G.noutputs != 1:
        raise ValueError(f"G must be SISO, got {G.noutputs}x{G.ninputs}")
    check_model("G", G)
    k1, k2 = validate.real(k1, "k1"), validate.real(k2, "k2")
    if not k1 < k2:
        raise ValueError(f"need finite k1 < k2, got {k1=}, {k2=}")
    mimo = circle_criterion_mimo(G, [[k1]], [[k2]], n_unstable=n_unstable, omega=omega)
    sign = -1.0 if k2 <= 0 else 1.0
    a, b = (-k2, -k1) if sign < 0 else (k1, k2)
    S = minimal_realization(G)
    A_, B_, C_, D_ = S.A, S.B, sign * S.C, sign * S.D
    s, loci = contour_response(ct.ss(A_, B_, C_, D_), check_omega(omega))
    g = loci[0]
    P = mimo.n_unstable
    hurwitz = P == 0 and bool(np.all(s.real == 0))  # no indentation: no j-axis poles
    n_enc = 0
    if a > 0:
        center, radius = -0.5 * (1 / a + 1 / b), 0.5 * (1 / a - 1 / b)
        n_enc = count_encirclements(np.vstack([g, np.conj(g[::-1])]), center)
        case = "k1>0"
    elif a == 0:
        center, radius, case = -1 / b, np.inf, "k1=0"
    else:
        center, radius, case = -0.5 * (1 / a + 1 / b), 0.5 * (1 / b - 1 / a), "k1<0"

    def clearance(w):  # > 0 where G(jw) is outside the forbidden region
        gw = eval_ss(A_, B_, C_, D_, 1j * np.atleast_1d(w))[:, 0, 0]
        if a > 0:
            return np.abs(gw - center) - radius
        if a == 0:
            return gw.real + 1 / b
        return radius - np.abs(gw - center)

    axis = s.real == 0
    if a > 0 or hurwitz:
        w = s.imag[axis]
        _, margin = _refine_min(lambda x: float(clearance(x)[0]), w, clearance(w))
        if a > 0:
            margin = min(margin, float(np.min(clearance(1e12))))  # G(inf) = D
    else:
        margin = -np.inf
    ok = margin > 0 and (n_enc == P if a > 0 else hurwitz)
    return SisoCircleResult(passed=bool(ok), k1=k1, k2=k2, case=case, center=sign * center,
                            radius=radius, s=s, nyquist=sign * g, n_unstable=P,
                            n_encirclements=n_enc, margin=margin, mimo=mimo)
