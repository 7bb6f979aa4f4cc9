"""Controller design for the ECP Model 205 labs: PD/PID, notch, pole placement, LQR (§6.2i-6.7i)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg
import scipy.signal

from ndclab.rig.controllers import PID, CompiledController, StateFeedback
from ndclab.rig.ecp205 import KHW_MANUAL, PlantParams, plant_matrices, plant_tf_modal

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
    "sylvester_matrix",
    "PolePlacementDesign",
    "pole_placement",
    "LqrFamily",
    "lqr_family",
]


def _pos(value: float, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise TypeError(f"{name}={value!r} must be a real number")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name}={value!r} must be positive and finite")
    return float(value)


def _check_params(params: object) -> PlantParams:
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    return params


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
        """The ECP PID controller with these gains (``ki = 0``)."""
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

    Examples
    --------
    >>> g = pd_gains(2.0, zeta=1.0, J=0.0109)  # §6.2i Step 11: kp = 0.10, kd = 0.016
    >>> round(g.kp, 3), round(g.kd, 4)
    (0.099, 0.0157)
    """
    if (wn_hz is None) == (wn is None):
        raise ValueError(f"give exactly one of {wn_hz=} and {wn=}")
    w = _pos(wn, "wn") if wn is not None else 2 * np.pi * _pos(wn_hz, "wn_hz")
    if J is None:
        raise ValueError("J=None: the inertia must be given")
    J, khw = _pos(J, "J"), _pos(khw, "khw")
    if not (math.isfinite(zeta) and zeta >= 0):
        raise ValueError(f"{zeta=} must be non-negative and finite")
    kp = w**2 * J / khw
    kd = 2 * zeta * math.sqrt(kp * J / khw)
    return PDGains(kp=kp, kd=kd, wn=w, zeta=float(zeta), J=J, khw=khw)


def pd_natural_frequency(kp: float, kd: float, J: float,
                         khw: float = KHW_MANUAL) -> tuple[float, float]:
    """Inverse of `pd_gains`: ``(wn [rad/s], zeta)`` of ``J s^2 + khw (kd s + kp)``.

    Examples
    --------
    >>> wn, z = pd_natural_frequency(0.10, 0.016, 0.0109)
    >>> round(wn / (2 * np.pi), 2), round(z, 2)
    (2.01, 1.01)
    """
    kp, J, khw = _pos(kp, "kp"), _pos(J, "J"), _pos(khw, "khw")
    if not (math.isfinite(kd) and kd >= 0):
        raise ValueError(f"{kd=} must be non-negative and finite")
    wn = math.sqrt(kp * khw / J)
    return wn, kd * khw / (2 * J * wn)


def _tf(num: object, den: object = (1.0,)) -> control.TransferFunction:
    return control.tf(np.atleast_1d(np.asarray(num, float)), np.atleast_1d(np.asarray(den, float)))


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
    def from_tfs(cls, Cr: object, Cy: list) -> ControlLaw:
        """Build from python-control transfer functions (or numbers)."""
        def co(c: object) -> tuple:
            return _coeffs(c if isinstance(c, control.TransferFunction) else _tf([float(c)]))
        return cls(r=co(Cr), y=tuple(co(c) for c in Cy))

    @property
    def Cr(self) -> control.TransferFunction:
        """Reference channel."""
        return _tf(*self.r)

    @property
    def Cy(self) -> list[control.TransferFunction]:
        """Feedback channels, one per disk."""
        return [_tf(*c) for c in self.y]

    def compile(self, Ts: float, n_disks: int = 3) -> CompiledController:
        """Discrete realization for the rig at sampling period `Ts` (s)."""
        Ts = _pos(Ts, "Ts")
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
                sd = control.c2d(control.ss(_tf(rem, den)), Ts, method="tustin")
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


def _unit(rows: int, idx: int) -> np.ndarray:
    e = np.zeros((rows, 4))
    e[:, idx] = 1.0
    return e


def lead_lag(gain: float, zero_hz: float, pole_hz: float) -> control.TransferFunction:
    """Lead (zero below pole) or lag filter ``gain (s/wz + 1)/(s/wp + 1)``, unit DC gain x gain.

    Examples
    --------
    >>> F = lead_lag(1.0, 1.0, 10.0)
    >>> round(float(abs(F(0j))), 6), round(float(abs(F(1e6j))), 3)
    (1.0, 10.0)
    """
    wz, wp = 2 * np.pi * _pos(zero_hz, "zero_hz"), 2 * np.pi * _pos(pole_hz, "pole_hz")
    if not math.isfinite(gain):
        raise ValueError(f"{gain=} must be finite")
    return _tf([gain / wz, gain], [1 / wp, 1.0])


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

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> d = disturbance_tfs(manual_plant(1), control.tf([0.016, 0.10], [1]))
    >>> round(float(abs(d.closed_loop(0j))), 3)  # 1/(kp khw) rad per N·m
    0.575
    """
    params = _check_params(params)
    if not isinstance(C, control.TransferFunction) or C.ninputs != 1 or C.noutputs != 1:
        raise TypeError(f"C={C!r} must be a SISO control.TransferFunction")
    body = _tf([1.0], [params.J1, 0.0, 0.0])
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
        return _tf(self.Nn, self.Dn)

    def open_loop(self) -> control.TransferFunction:
        """Outer loop broken at theta2 with rate feedback closed: Eq. 6.5-1i's loop."""
        num = np.polymul(np.polymul([self.kd, self.kp], self.Nn), self.N2)
        return _tf(num, np.polymul(self.Dn, self.D_star))

    def law(self) -> ControlLaw:
        """``u = kp N/D r - Kv s theta1 - (kd s + kp) N/D theta2`` (return-path derivative)."""
        return ControlLaw.from_tfs(self.kp * self.notch, [_tf([self.Kv, 0.0]),
                                                         _tf([self.kd, self.kp]) * self.notch])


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
    params = _check_params(params)
    if params.n_disks != 2:
        raise ValueError(f"config={params.config} must be 2 (the A.2i scheme is for Plant #2)")
    Kv = _pos(Kv, "Kv")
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


def sylvester_matrix(D: np.ndarray, N: np.ndarray, n_r: int) -> np.ndarray:
    """Sylvester matrix of ``R D + S N`` for ``deg R = deg S = n_r`` (A.3i's toeplitz form).

    Columns multiply ``[R coefficients; S coefficients]`` (descending powers).

    Examples
    --------
    >>> sylvester_matrix([1.0, 0.1, 133.0], [133.0], 1).tolist()
    [[1.0, 0.0, 0.0, 0.0], [0.1, 1.0, 0.0, 0.0], [133.0, 0.1, 133.0, 0.0], [0.0, 133.0, 0.0, 133.0]]
    """
    D, N = np.asarray(D, float), np.asarray(N, float)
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
        return _tf(self.a1 * np.array([self.inner.kd, self.inner.kp]), [1.0, self.a1])

    def reduced_loop(self) -> control.TransferFunction:
        """Design closed loop ``theta2/r = kpf Nstr / (R Dstr + S Nstr)``."""
        return _tf(self.kpf * self.Nstr, np.polyadd(np.polymul(self.R, self.Dstr),
                                                    np.polymul(self.S, self.Nstr)))

    def reduced_open_loop(self) -> control.TransferFunction:
        """``S Nstr / (R Dstr)`` (Eq. 6.6-4i, reduced order)."""
        return _tf(np.polymul(self.S, self.Nstr), np.polymul(self.R, self.Dstr))

    def full_open_loop(self) -> control.TransferFunction:
        """Outer loop broken at r1 with the inner loop closed on the full plant (Eq. 6.6-4i)."""
        Fn, Fd = (np.asarray(x[0][0]) for x in control.tfdata(self._inner_tf()))
        inner_den = np.polyadd(np.polymul(self.D, Fd), np.polymul(Fn, self.N1))
        return _tf(np.polymul(np.polymul(self.S, Fn), self.N2), np.polymul(self.R, inner_den))

    def full_loop(self) -> control.TransferFunction:
        """Full-order closed loop ``theta2/r`` (Eq. 6.6-2i)."""
        Fn, Fd = (np.asarray(x[0][0]) for x in control.tfdata(self._inner_tf()))
        inner_den = np.polyadd(np.polymul(self.D, Fd), np.polymul(Fn, self.N1))
        den = np.polyadd(np.polymul(self.R, inner_den), np.polymul(np.polymul(self.S, Fn), self.N2))
        return _tf(self.kpf * np.polymul(Fn, self.N2), den)

    def law(self) -> ControlLaw:
        """Rig law ``u = F PD (kpf/R r - theta1 - S/R theta2)``."""
        P = self._inner_tf()
        return ControlLaw.from_tfs(P * _tf([self.kpf], self.R),
                                   [P, P * _tf(self.S, self.R)])


def pole_placement(
    params: PlantParams,
    inner_wn_hz: float = 10.0,
    inner_zeta: float = 1.0,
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
        Inner PD (forward path, on theta1) natural frequency (Hz) and damping ratio.
    outer_wc_hz : float
        Radius (Hz) of the three desired outer-loop poles.
    pattern : str
        ``"135/180/225"`` (A.3i default) or ``"butterworth"`` (120/180/240 deg).
    a1 : float
        Inner-loop low-pass filter pole (rad/s; §6.6i Step 3: 240).

    Returns
    -------
    PolePlacementDesign

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> d = pole_placement(manual_plant(2))
    >>> round(d.inner.kp, 2), round(d.kpf, 2)  # §6.6i: kp = 2.5 (OCR "25"), kpf = 29.70
    (2.45, 29.14)
    """
    params = _check_params(params)
    if params.n_disks != 2:
        raise ValueError(f"config={params.config} must be 2 (the A.3i scheme is for Plant #2)")
    inner = pd_gains(inner_wn_hz, zeta=inner_zeta, J=params.J1, khw=params.khw)
    wc = 2 * np.pi * _pos(outer_wc_hz, "outer_wc_hz")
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
    return PolePlacementDesign(inner=inner, a1=_pos(a1, "a1"), Nstr=Nstr, Dstr=Dstr, R=R, S=S,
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
        """ECP state-feedback controller of the i-th weight."""
        return StateFeedback(K=self.gains[i].tolist(), kpf=float(self.prefilter[i]))

    def law(self, i: int) -> ControlLaw:
        """``u = kpf r - sum_j (K_pos_j + K_vel_j s) theta_j`` as a `ControlLaw`."""
        K = self.gains[i]
        return ControlLaw.from_tfs(float(self.prefilter[i]),
                                   [_tf([K[2 * j + 1], K[2 * j]]) for j in range(K.size // 2)])

    def plot(self, ax=None):
        """Closed-loop poles in Hz, one marker series per r (Fig. 6.7-2i)."""
        from ndclab.rig.plots import plot_poles_hz

        return plot_poles_hz([2 * np.pi * p for p in self.poles_hz], ax=ax,
                             labels=[f"r = {r:g}" for r in self.r_values])


def lqr_family(params: PlantParams, Q: object, r_values: object) -> LqrFamily:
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

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> fam = lqr_family(manual_plant(2), np.diag([0, 0, 1.0, 0]), [1.0])
    >>> np.round(fam.gains[0], 4).tolist()  # §6.7i: K = [0.717 0.0294 0.283 0.0847]
    [0.7167, 0.0294, 0.2833, 0.0847]
    """
    params = _check_params(params)
    A, Bu, _ = plant_matrices(params)
    Q = np.asarray(Q, float)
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

