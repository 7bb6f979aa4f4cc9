"""Classical controller design for the ECP Model 205 labs: PD/PID, lead-lag, notch (§6.2i-6.5i)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg
import scipy.signal

from ndclab.linear._common import check_params, numeric, tf
from ndclab.rig.controllers import PID, CompiledController
from ndclab.rig.ecp205 import KHW_MANUAL, PlantParams, plant_matrices, plant_tf_modal
from ndclab.validate import integer, nonnegative, positive, real, show

__all__ = [
    "PDGains",
    "pd_gains",
    "pd_natural_frequency",
    "ControlLaw",
    "lead_lag",
    "DisturbanceTFs",
    "disturbance_tfs",
    "NotchDesign",
    "rate_feedback_notch",
]


@dataclass(frozen=True)
class PDGains:
    """PD gains of the rigid body ``theta/u = khw/(J s^2)`` (§6.2i).

    Attributes
    ----------
    kp, kd : float
        Proportional (1/count) and derivative (s/count) gains.
    wn : float
        Closed-loop natural frequency (rad/s).
    zeta : float
        Closed-loop damping ratio.
    J, khw : float
        Inertia (kg·m²) and hardware gain used.
    """

    kp: float
    kd: float
    wn: float
    zeta: float
    J: float
    khw: float

    @property
    def spring(self) -> float:
        """Equivalent torsional spring ``k = kp khw`` (N·m/rad)."""
        return self.kp * self.khw

    @property
    def damper(self) -> float:
        """Equivalent viscous damper ``c = kd khw`` (N·m·s/rad)."""
        return self.kd * self.khw

    def to_controller(self, derivative: str = "forward", encoder: int = 1) -> PID:
        """Return the ECP PID controller with these gains (``ki = 0``).

        Parameters
        ----------
        derivative : str
            ``"forward"`` (derivative of the error) or ``"return"`` (derivative of the
            measured position only), passed to `PID`.
        encoder : int
            Feedback encoder (1, 2 or 3).

        Returns
        -------
        PID
            The rig controller with ``kp``, ``kd`` of this design and ``ki = 0``.
        """
        return PID(kp=self.kp, kd=self.kd, derivative=derivative, encoder=encoder)


def pd_gains(
    wn_hz: float | None = None,
    zeta: float = 1.0,
    J: float | None = None,
    khw: float = KHW_MANUAL,
    *,
    wn: float | None = None,
) -> PDGains:
    """PD gains placing the rigid-body poles at `wn`, `zeta` (§6.2i, A.3i).

    ``kp = wn^2 J / khw`` and ``kd = 2 zeta sqrt(kp J / khw)``.

    Parameters
    ----------
    wn_hz : float, optional
        Natural frequency in Hz (give this or `wn`).
    zeta : float
        Damping ratio, >= 0.
    J : float
        Inertia (kg·m²).
    khw : float
        Hardware gain.
    wn : float, optional
        Natural frequency in rad/s.

    Returns
    -------
    PDGains
        The gains with the requested ``wn`` (rad/s), ``zeta``, ``J`` and ``khw``.

    Examples
    --------
    >>> g = pd_gains(2.0, zeta=1.0, J=0.0109)  # §6.2i Step 11: kp = 0.10, kd = 0.016
    >>> round(g.kp, 3), round(g.kd, 4)
    (0.099, 0.0157)
    """
    if (wn_hz is None) == (wn is None):
        raise ValueError(f"give exactly one of {wn_hz=} and {wn=}")
    w = positive(wn, "wn") if wn is not None else 2 * np.pi * positive(wn_hz, "wn_hz")
    if J is None:
        raise ValueError("J=None: the inertia must be given")
    J, khw = positive(J, "J"), positive(khw, "khw")
    nonnegative(zeta, "zeta")
    kp = w**2 * J / khw
    kd = 2 * zeta * math.sqrt(kp * J / khw)
    return PDGains(kp=kp, kd=kd, wn=w, zeta=float(zeta), J=J, khw=khw)


def pd_natural_frequency(kp: float, kd: float, J: float,
                         khw: float = KHW_MANUAL) -> tuple[float, float]:
    """Invert `pd_gains`: ``(wn [rad/s], zeta)`` of ``J s^2 + khw (kd s + kp)``.

    Parameters
    ----------
    kp : float
        Proportional gain (1/count), > 0.
    kd : float
        Derivative gain (s/count), >= 0.
    J : float
        Inertia (kg·m²), > 0.
    khw : float
        Hardware gain, > 0.

    Returns
    -------
    wn : float
        Closed-loop natural frequency (rad/s).
    zeta : float
        Closed-loop damping ratio.

    Examples
    --------
    >>> wn, z = pd_natural_frequency(0.10, 0.016, 0.0109)
    >>> round(wn / (2 * np.pi), 2), round(z, 2)
    (2.01, 1.01)
    """
    kp, J, khw = positive(kp, "kp"), positive(J, "J"), positive(khw, "khw")
    nonnegative(kd, "kd")
    wn = math.sqrt(kp * khw / J)
    return wn, kd * khw / (2 * J * wn)


def _coeffs(sys: control.TransferFunction) -> tuple[tuple[float, ...], tuple[float, ...]]:
    num, den = control.tfdata(sys)
    n, d = np.trim_zeros(np.asarray(num[0][0], float), "f"), np.asarray(den[0][0], float)
    return (tuple(n.tolist()) or (0.0,)), tuple(d.tolist())


@dataclass(frozen=True)
class ControlLaw:
    """A linear law ``u = Cr(s) r - sum_j Cy_j(s) theta_j`` (counts in, control effort out).

    It is also a rig controller: `compile` discretizes every channel (Tustin for the proper
    part; a pure derivative ``d s`` becomes the ECP backward difference ``d (1 - z^-1)/Ts``).

    Attributes
    ----------
    r : tuple
        ``(num, den)`` of ``Cr(s)``, descending powers of s.
    y : tuple
        One ``(num, den)`` per disk (``Cy_1, Cy_2, ...``); improper by at most one order.
    """

    r: tuple
    y: tuple

    @classmethod
    def from_tfs(cls, Cr: control.TransferFunction | float,
                 Cy: Sequence[control.TransferFunction | float]) -> ControlLaw:
        """Build from python-control transfer functions (or numbers).

        Parameters
        ----------
        Cr : control.TransferFunction or float
            Reference channel ``Cr(s)``; a number is a static gain.
        Cy : sequence of control.TransferFunction or float
            Feedback channels ``Cy_1(s), Cy_2(s), ...``, one per disk.

        Returns
        -------
        ControlLaw
            The law with the coefficients of each channel (leading zeros trimmed).
        """
        _check_channel(Cr, "Cr")
        if isinstance(Cy, str) or not isinstance(Cy, Iterable):
            raise TypeError(f"Cy={show(Cy)} must be a sequence, one channel per disk")
        Cy = list(Cy)
        if not Cy:
            raise ValueError("Cy=[] must hold one feedback channel per disk")
        for j, c in enumerate(Cy):
            _check_channel(c, f"Cy[{j}]")

        def co(c: object) -> tuple:
            return _coeffs(c if isinstance(c, control.TransferFunction) else tf([float(c)]))
        return cls(r=co(Cr), y=tuple(co(c) for c in Cy))

    @property
    def Cr(self) -> control.TransferFunction:
        """Reference channel."""
        return tf(*self.r)

    @property
    def Cy(self) -> list[control.TransferFunction]:
        """Feedback channels, one per disk."""
        return [tf(*c) for c in self.y]

    def compile(self, Ts: float, n_disks: int = 3) -> CompiledController:
        """Return the discrete realization for the rig at sampling period `Ts` (s).

        Parameters
        ----------
        Ts : float
            Sampling period (s), > 0.
        n_disks : int
            Number of feedback channels the rig expects; must equal ``len(y)``.

        Returns
        -------
        CompiledController
            State-space law on the input vector ``[r, theta1, theta2, theta3]`` (counts).
        """
        Ts = positive(Ts, "Ts")
        integer(n_disks, "n_disks")
        if len(self.y) != n_disks:
            raise ValueError(f"the law has {len(self.y)} feedback channels but {n_disks=}")
        blocks = [(0, 1.0, self.r)] + [(j + 1, -1.0, c) for j, c in enumerate(self.y)]
        A_l, B_l, C_l, D, ys = [], [], [], np.zeros(4), []
        for idx, sign, (num, den) in blocks:
            q, rem = np.polydiv(np.asarray(num, float), np.asarray(den, float))
            if q.size > 2:
                raise ValueError(f"channel {idx} is improper by more than one order")
            d1, d0 = (q[0], q[1]) if q.size == 2 else (0.0, q[-1])
            if abs(d1) > 0:  # backward difference: state = previous input
                A_l.append(np.zeros((1, 1)))
                B_l.append(_unit(1, idx))
                C_l.append(np.array([-sign * d1 / Ts]))
                D[idx] += sign * d1 / Ts
                ys.append(idx)
            rem = np.trim_zeros(rem, "f")
            D[idx] += sign * d0
            if rem.size and np.any(rem != 0):
                sd = control.c2d(control.ss(tf(rem, den)), Ts, method="tustin")
                A_l.append(sd.A)
                B_l.append(sd.B @ _unit(1, idx))
                C_l.append(sign * sd.C.ravel())
                D[idx] += sign * float(sd.D[0, 0])
                ys.extend([0] * sd.nstates)
        if A_l:
            Ac, Bc, Cc = scipy.linalg.block_diag(*A_l), np.vstack(B_l), np.concatenate(C_l)
        else:
            Ac, Bc, Cc = np.zeros((0, 0)), np.zeros((0, 4)), np.zeros(0)
        return CompiledController(Ac, Bc, Cc, D, np.asarray(ys, dtype=np.int64))


def _check_channel(c: object, name: str) -> None:
    """Check a law channel: a SISO TransferFunction with finite coefficients, or a number."""
    if not isinstance(c, control.TransferFunction):
        real(c, name)
    elif c.ninputs != 1 or c.noutputs != 1:
        raise ValueError(f"{name}={c!r} must be SISO")
    elif not all(np.all(np.isfinite(np.asarray(x[0][0], float))) for x in control.tfdata(c)):
        raise ValueError(f"{name}={c!r} must have finite coefficients")


def _unit(rows: int, idx: int) -> np.ndarray:
    e = np.zeros((rows, 4))
    e[:, idx] = 1.0
    return e


def lead_lag(gain: float, zero_hz: float, pole_hz: float) -> control.TransferFunction:
    """Build a lead (zero below pole) or lag filter ``gain (s/wz + 1)/(s/wp + 1)``.

    Its DC gain is `gain` and its high-frequency gain ``gain wp / wz``.

    Parameters
    ----------
    gain : float
        DC gain (finite, any sign).
    zero_hz : float
        Zero frequency ``wz / (2 pi)`` (Hz), > 0.
    pole_hz : float
        Pole frequency ``wp / (2 pi)`` (Hz), > 0.

    Returns
    -------
    control.TransferFunction
        The first-order filter.

    Examples
    --------
    >>> F = lead_lag(1.0, 1.0, 10.0)
    >>> round(float(abs(F(0j))), 6), round(float(abs(F(1e6j))), 3)
    (1.0, 10.0)
    """
    wz, wp = 2 * np.pi * positive(zero_hz, "zero_hz"), 2 * np.pi * positive(pole_hz, "pole_hz")
    real(gain, "gain")
    return tf([gain / wz, gain], [1 / wp, 1.0])


@dataclass(frozen=True)
class DisturbanceTFs:
    """Disturbance transfer functions of the controlled rigid body (§6.3i, Eq. 6.3-1i...3i).

    Attributes
    ----------
    open_loop : control.TransferFunction
        ``L(s) = khw C(s) / (J s^2)``.
    closed_loop : control.TransferFunction
        ``theta(s)/T_d(s) = 1 / (J s^2 + khw C(s))`` in rad per N·m.
    """

    open_loop: control.TransferFunction
    closed_loop: control.TransferFunction


def disturbance_tfs(params: PlantParams, C: control.TransferFunction) -> DisturbanceTFs:
    """Open- and closed-loop disturbance TFs of the rigid body J1 under controller `C(s)`.

    Friction is neglected as in §6.3i. `C` maps counts to control effort, e.g. PD
    ``kd s + kp``, PID ``(kd s^2 + kp s + ki)/s`` or PD times a `lead_lag`.

    Parameters
    ----------
    params : PlantParams
        Plant parameters; only ``J1`` and ``khw`` are used.
    C : control.TransferFunction
        SISO controller from counts to control effort.

    Returns
    -------
    DisturbanceTFs
        The loop gain and the disturbance-to-position TF, both reduced by `control.minreal`.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> d = disturbance_tfs(manual_plant(1), control.tf([0.016, 0.10], [1]))
    >>> round(float(abs(d.closed_loop(0j))), 3)  # 1/(kp khw) rad per N·m
    0.575
    """
    params = check_params(params)
    if not isinstance(C, control.TransferFunction) or C.ninputs != 1 or C.noutputs != 1:
        raise TypeError(f"C={C!r} must be a SISO control.TransferFunction")
    _check_channel(C, "C")
    body = tf([1.0], [params.J1, 0.0, 0.0])
    L = control.minreal(params.khw * C * body, verbose=False)
    T = control.minreal(body / (1 + params.khw * C * body), verbose=False)
    return DisturbanceTFs(open_loop=L, closed_loop=T)


def plant_tfs(params: PlantParams) -> tuple[list[np.ndarray], np.ndarray]:
    """Numerators ``khw N_j`` and common denominator ``D`` of ``theta_j/u`` (A.1i)."""
    A, Bu, _ = plant_matrices(params)
    D = np.poly(A)
    # np.poly leaves round-off (~1e-13) where the rigid-body pole makes the constant term
    # exactly zero; a non-zero constant would move that pole off the origin.
    scale = np.abs(D) + np.finfo(float).eps
    D = np.where(np.abs(D) < 1e-12 * np.max(scale), 0.0, D)
    nums = []
    for j in range(params.n_disks):
        C = np.zeros((1, A.shape[0]))
        C[0, 2 * j] = 1.0
        n, _ = scipy.signal.ss2tf(A, Bu.reshape(-1, 1), C, np.zeros((1, 1)))
        n = np.trim_zeros(np.where(np.abs(n[0]) < 1e-9 * np.max(np.abs(n[0])), 0.0, n[0]), "f")
        nums.append(n)
    return nums, D


@dataclass(frozen=True)
class NotchDesign:
    """Collocated rate feedback + noncollocated PD with notch filter (§6.5i, A.2i).

    Attributes
    ----------
    Kv : float
        Rate-feedback gain on theta1 (s/count).
    kp, kd : float
        Outer PD gains on theta2.
    D_star : numpy.ndarray
        Denominator ``D + Kv s khw N1`` of the rate-feedback loop.
    lightly_damped : numpy.ndarray
        Its lightly damped root pair (rad/s).
    Nn, Dn : numpy.ndarray
        Notch numerator and denominator (unit DC gain).
    N1, N2, D : numpy.ndarray
        Plant polynomials (``theta_j/u = N_j/D``, khw included).
    """

    Kv: float
    kp: float
    kd: float
    D_star: np.ndarray
    lightly_damped: np.ndarray
    Nn: np.ndarray
    Dn: np.ndarray
    N1: np.ndarray
    N2: np.ndarray
    D: np.ndarray

    @property
    def notch(self) -> control.TransferFunction:
        """``Nn(s)/Dn(s)``."""
        return tf(self.Nn, self.Dn)

    def open_loop(self) -> control.TransferFunction:
        """Return the outer loop broken at theta2 with rate feedback closed (Eq. 6.5-1i).

        Returns
        -------
        control.TransferFunction
            ``(kd s + kp) Nn N2 / (Dn D*)``.
        """
        num = np.polymul(np.polymul([self.kd, self.kp], self.Nn), self.N2)
        return tf(num, np.polymul(self.Dn, self.D_star))

    def law(self) -> ControlLaw:
        """Return the rig law ``u = kp N/D r - Kv s theta1 - (kd s + kp) N/D theta2``.

        The derivative acts on the return path only.

        Returns
        -------
        ControlLaw
            Two feedback channels (theta1, theta2).
        """
        return ControlLaw.from_tfs(self.kp * self.notch, [tf([self.Kv, 0.0]),
                                                         tf([self.kd, self.kp]) * self.notch])


def rate_feedback_notch(
    params: PlantParams,
    Kv: float = 0.01,
    notch_hz: tuple[float, float] = (10.0, 40.0),
    kp: float = 0.06,
    kd: float = 0.001,
    model: str = "jck",
) -> NotchDesign:
    """Python version of A.2i "Notch Filter Designer" on Plant #2.

    Closes ``u = -Kv s theta1``, takes the lightly damped pair of ``D* = D + Kv s khw N1`` as
    the notch zeros, places the notch poles at ``2 pi f/sqrt(2) (-1 +- j)`` for each f in
    `notch_hz` and scales the notch to unit DC gain. `model` selects the plant polynomials:
    ``"jck"`` (A.1i J, c, k model of `params`) or ``"modal"`` (Eq. 6.1-3i, frequency-based
    identification; this is the model that reproduces the manual's notch zeros).

    Parameters
    ----------
    params : PlantParams
        Plant #2 parameters.
    Kv : float
        Collocated rate-feedback gain (s/count), chosen from the root locus of
        ``s khw N1 / D`` (A.2i: 0.01, the most damped point).
    notch_hz : tuple of float
        Natural frequencies (Hz) of the notch pole pairs (A.2i: 10 and 40 Hz).
    kp, kd : float
        Outer PD gains on theta2 (§6.5i Step 5: 0.06 and 0.001).
    model : str
        ``"jck"`` or ``"modal"``.

    Returns
    -------
    NotchDesign
        Gains, notch polynomials and the plant polynomials they were designed on.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> d = rate_feedback_notch(manual_plant(2))
    >>> np.round(d.lightly_damped[0], 2)
    np.complex128(-2.79+13.82j)
    >>> m = rate_feedback_notch(manual_plant(2), model="modal")
    >>> np.round(m.lightly_damped[0], 2)  # §6.5i answer A: Nn ~ (s + 2.91)^2 + 13.3^2
    np.complex128(-2.91+13.32j)
    """
    params = check_params(params)
    if params.n_disks != 2:
        raise ValueError(f"params.config={params.config} must be 2 (the A.2i scheme is for "
                         "Plant #2)")
    Kv = positive(Kv, "Kv")
    real(kp, "kp")
    real(kd, "kd")
    numeric(notch_hz, "notch_hz")
    fs = np.atleast_1d(np.asarray(notch_hz, float))
    if fs.ndim != 1 or fs.size == 0 or not np.all(np.isfinite(fs) & (fs > 0)):
        raise ValueError(f"{notch_hz=} must be positive frequencies (Hz)")
    if model == "jck":
        (N1, N2), D = plant_tfs(params)
    elif model == "modal":
        G = plant_tf_modal(2)
        N1, N2 = (np.asarray(G[k].num[0][0], float) for k in ("theta1", "theta2"))
        D = np.asarray(G["theta1"].den[0][0], float)
    else:
        raise ValueError(f"model={model!r} must be 'jck' or 'modal'")
    D_star = np.polyadd(D, np.polymul([Kv, 0.0], N1))
    roots = np.roots(D_star)
    cplx = roots[roots.imag > 0]
    if cplx.size == 0:
        raise ValueError(f"{Kv=} leaves no complex root pair to notch")
    pick = cplx[np.argmin(-cplx.real / np.abs(cplx))]
    light = np.array([pick, np.conj(pick)])
    Ntemp = np.real(np.poly(light))
    poles = np.concatenate([2 * np.pi * f / np.sqrt(2) * np.array([-1 - 1j, -1 + 1j]) for f in fs])
    Dn = np.real(np.poly(poles))
    Nn = Ntemp * Dn[-1] / Ntemp[-1]
    return NotchDesign(Kv=Kv, kp=float(kp), kd=float(kd), D_star=D_star, lightly_damped=light,
                       Nn=Nn, Dn=Dn, N1=N1, N2=N2, D=D)
