"""Loop analysis for the ECP labs: margins, stiffness, sensitivity, sampling (§6.2i-6.10i)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from ndclab.linear._records import check_record
from ndclab.linear.design import ControlLaw
from ndclab.rig.ecp205 import KE, PlantParams, plant_matrices

__all__ = [
    "Margins",
    "loop_margins",
    "LoopComparison",
    "compare_loops",
    "StaticStiffness",
    "static_stiffness",
    "closed_loop_response",
    "closed_loop_poles",
    "InertiaSensitivity",
    "inertia_sensitivity",
    "root_locus_data",
    "sustained_oscillation",
    "state_feedback_open_loop",
    "state_feedback_closed_loop",
    "SineFit",
    "sine_fit",
    "disturbance_closed_loop",
]


@dataclass(frozen=True)
class Margins:
    """Stability margins of a loop gain L(s).

    Attributes
    ----------
    gm_db : float
        Gain margin (dB); ``inf`` if the phase never crosses -180 deg. Negative values mean
        the loop tolerates that much gain *reduction* (conditionally stable loops).
    pm_deg : float
        Phase margin (deg); ``inf`` without a gain crossover.
    phase_crossover_hz, gain_crossover_hz : float
        Frequencies of the gain and phase margins (Hz), ``nan`` if absent.
    all_gm_db, all_phase_crossovers_hz : tuple of float
        Every -180 deg crossing python-control finds (``returnall=True``), including one at
        DC (0 Hz) when ``L(0)`` is finite and negative (a real closed-loop pole reaching 0).
    """

    gm_db: float
    pm_deg: float
    phase_crossover_hz: float
    gain_crossover_hz: float
    all_gm_db: tuple = ()
    all_phase_crossovers_hz: tuple = ()


def loop_margins(L: control.LTI) -> Margins:
    """Gain and phase margins of `L` from ``control.stability_margins``.

    Examples
    --------
    >>> m = loop_margins(control.tf([1.0], [1.0, 1.0, 0.0]))  # 1/(s(s+1))
    >>> round(m.pm_deg, 1), m.gm_db
    (51.8, inf)
    """
    if not isinstance(L, control.LTI):
        raise TypeError(f"L={L!r} must be a python-control LTI system")
    if L.ninputs != 1 or L.noutputs != 1:
        raise ValueError(f"L must be SISO, got {L.ninputs} inputs and {L.noutputs} outputs")
    gm, pm, _, wpc, wgc, _ = control.stability_margins(L)
    gm_db = math.inf if not np.isfinite(gm) else 20 * math.log10(gm)
    pm = math.inf if not np.isfinite(pm) else float(pm)
    hz = [float(w) / (2 * math.pi) if np.isfinite(w) else math.nan for w in (wpc, wgc)]
    gms, _, _, wpcs, _, _ = control.stability_margins(L, returnall=True)
    keep = [(g, w) for g, w in zip(gms, wpcs, strict=True) if g > 1e-12]  # drop |L(0)| = inf
    return Margins(gm_db=gm_db, pm_deg=pm, phase_crossover_hz=hz[0], gain_crossover_hz=hz[1],
                   all_gm_db=tuple(20 * math.log10(g) for g, _ in keep),
                   all_phase_crossovers_hz=tuple(float(w) / (2 * math.pi) for _, w in keep))


@dataclass(frozen=True)
class LoopComparison:
    """Bode data of two loops on one frequency grid (Fig. 6.6-2i, 6.6-3i).

    Attributes
    ----------
    omega : numpy.ndarray
        Frequencies (rad/s), shape ``(n,)``.
    mag_db, phase_deg : numpy.ndarray
        Shape ``(2, n)``: row 0 reduced (design), row 1 full order.
    """

    omega: np.ndarray
    mag_db: np.ndarray
    phase_deg: np.ndarray

    def plot(self, ax=None):
        """Magnitudes (dB) against frequency (Hz) on `ax`."""
        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots()
        for row, label in zip(self.mag_db, ("reduced order (design)", "full order"), strict=True):
            ax.semilogx(self.omega / (2 * np.pi), row, label=label)
        ax.set_xlabel("Frequency (Hz)")
        ax.set_ylabel("Magnitude (dB)")
        ax.grid(True, which="both")
        ax.legend()
        return ax


def compare_loops(reduced: control.LTI, full: control.LTI, omega: object) -> LoopComparison:
    """Frequency responses of a reduced- and a full-order loop at `omega` (rad/s).

    Examples
    --------
    >>> c = compare_loops(control.tf([1], [1, 1]), control.tf([1], [1, 1]), [1.0])
    >>> np.round(c.mag_db, 2).tolist()
    [[-3.01], [-3.01]]
    """
    w = np.atleast_1d(np.asarray(omega, float))
    if w.ndim != 1 or w.size == 0 or not np.all(np.isfinite(w) & (w > 0)):
        raise ValueError(f"{omega=} must be positive frequencies (rad/s)")
    h = np.array([_siso_fr(sys, w, name) for sys, name in ((reduced, "reduced"), (full, "full"))])
    return LoopComparison(omega=w, mag_db=20 * np.log10(np.abs(h)),
                          phase_deg=np.degrees(np.unwrap(np.angle(h), axis=1)))


def _siso_fr(sys: object, w: np.ndarray, name: str) -> np.ndarray:
    if not isinstance(sys, control.LTI) or sys.ninputs != 1 or sys.noutputs != 1:
        raise TypeError(f"{name}={sys!r} must be a SISO python-control system")
    return np.asarray(sys(1j * w), complex).ravel()


def _check_law(params: PlantParams, law: object) -> ControlLaw:
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    if not isinstance(law, ControlLaw):
        arr = np.atleast_1d(np.asarray(law, float))
        if arr.ndim != 1 or arr.size != 2 * params.n_disks:
            raise ValueError(f"state-feedback gains {law!r} must have length {2 * params.n_disks}")
        tfs = [control.tf([arr[2 * j + 1], arr[2 * j]], [1.0]) for j in range(params.n_disks)]
        law = ControlLaw.from_tfs(float(arr[0::2].sum()), tfs)
    if len(law.y) != params.n_disks:
        raise ValueError(f"law has {len(law.y)} feedback channels; the plant has {params.n_disks}")
    return law


def _eval(coeffs: tuple, s: np.ndarray) -> np.ndarray:
    num, den = coeffs
    return np.polyval(num, s) / np.polyval(den, s)


def _plant_fr(params: PlantParams, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``Gu (len(s), n)`` counts per effort, ``Gt (len(s), n, n)`` counts per N·m."""
    A, Bu, Bt = plant_matrices(params)
    n = params.n_disks
    B = np.column_stack([Bu, Bt])
    out = np.array([np.linalg.solve(sk * np.eye(A.shape[0]) - A, B)[0::2] for sk in s])
    return out[:, :, 0], out[:, :, 1 : 1 + n]


def closed_loop_response(params: PlantParams, law: object, omega: object,
                         output: int = 2) -> np.ndarray:
    """``theta_output(j w) / r(j w)`` of the plant under `law` (a `ControlLaw` or state gains K).

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> K = [0.717, 0.0294, 0.283, 0.0847]  # §6.7i LQR, r = 1
    >>> round(float(abs(closed_loop_response(manual_plant(2), K, [1e-3])[0])), 3)
    1.0
    """
    law = _check_law(params, law)
    if output not in range(1, params.n_disks + 1):
        raise ValueError(f"{output=} must be a disk number 1..{params.n_disks}")
    s = 1j * np.atleast_1d(np.asarray(omega, float))
    Gu, _ = _plant_fr(params, s)
    cy = np.column_stack([_eval(c, s) for c in law.y])
    return Gu[:, output - 1] * _eval(law.r, s) / (1.0 + np.sum(cy * Gu, axis=1))


def closed_loop_poles(params: PlantParams, law: object) -> np.ndarray:
    """Closed-loop poles (rad/s) of the A.1i plant under `law`, sorted by frequency.

    The characteristic polynomial is ``D prod_i d_i + sum_j n_j khw N_j prod_(i != j) d_i``
    for channels ``Cy_j = n_j/d_j`` (fine for the 2- and 4-state plants of the labs).

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> law = ControlLaw.from_tfs(1.0, [control.tf([0.09, 1.0], [1]), 0.0])
    >>> p = closed_loop_poles(manual_plant(2), law) / (2 * np.pi)  # §6.4i high gain (Hz)
    >>> np.round(p.real, 2).tolist()
    [-0.05, -0.05, -2.01, -21.09]
    """
    from ndclab.linear.design import plant_tfs

    law = _check_law(params, law)
    nums, D = plant_tfs(params)
    dens = [np.asarray(c[1], float) for c in law.y]
    char = D
    for d in dens:
        char = np.polymul(char, d)
    for j, (num, _) in enumerate(law.y):
        term = np.polymul(np.asarray(num, float), nums[j])
        for i, d in enumerate(dens):
            if i != j:
                term = np.polymul(term, d)
        char = np.polyadd(char, term)
    r = np.roots(np.trim_zeros(char, "f"))
    return r[np.lexsort((r.imag, np.abs(r)))]


@dataclass(frozen=True)
class StaticStiffness:
    """Static stiffness ``T_d / theta_j`` (N·m/rad) for a constant torque at one disk.

    Attributes
    ----------
    disk : int
        Disk (1-based) where the disturbance torque acts.
    stiffness : numpy.ndarray
        Closed form from the static equilibrium, one value per disk ``j`` (``inf`` where the
        disk does not move; negative where it moves against the torque).
    numeric : numpy.ndarray
        The same from the closed-loop frequency response at 1e-6 rad/s (a check).
    """

    disk: int
    stiffness: np.ndarray
    numeric: np.ndarray


def static_stiffness(params: PlantParams, law: object, disk: int) -> StaticStiffness:
    """Static stiffness at every disk for a torque at `disk` (Eq. 6.4-3i, 6.5-4i...6i, 6.6-7i...9i).

    Equilibrium: ``K_spring theta = T_d e_disk - khw (sum_j Cy_j(0) theta_j) e_1`` (radians).
    A channel with an integrator forces its disk to zero (at most one such channel).

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> K = [0.717, 0.0294, 0.283, 0.0847]  # §6.7i LQR, r = 1
    >>> np.round(static_stiffness(manual_plant(2), K, 1).stiffness, 1).tolist()
    [17.4, 17.4]
    >>> np.round(static_stiffness(manual_plant(2), K, 2).stiffness, 1).tolist()
    [-6.7, 1.7]

    (The manual prints 17.4, -4.9 and 1.3 N·m/rad, Eq. 6.7-4i...6i; its last two violate the
    static identity ``1/(T/theta1) = 1/(T/theta2) - 1/k1`` for a torque at disk 2.)
    """
    law = _check_law(params, law)
    n = params.n_disks
    if isinstance(disk, bool) or disk not in range(1, n + 1):
        raise ValueError(f"{disk=} must be a disk number 1..{n}")
    k = np.array([params.k1, params.k2])[: n - 1]
    Ksp = np.zeros((n, n))
    for i, ki in enumerate(k):
        Ksp[i : i + 2, i : i + 2] += ki * np.array([[1.0, -1.0], [-1.0, 1.0]])
    cy0, integ = np.zeros(n), []
    for j, (num, den) in enumerate(law.y):
        if abs(den[-1]) <= 1e-12 * max(abs(x) for x in den):
            integ.append(j)
        else:
            cy0[j] = num[-1] / den[-1]
    if len(integ) > 1:
        raise ValueError(f"{len(integ)} channels with integrators: static stiffness is undefined")
    M = Ksp + params.khw * np.outer(np.eye(n)[0], cy0)
    rhs = np.eye(n)[disk - 1]
    if integ:  # unknowns: theta (theta_I = 0) and the integrator's torque
        j = integ[0]
        M = np.vstack([np.column_stack([M, -np.eye(n)[0]]), np.append(np.eye(n)[j], 0.0)])
        rhs = np.append(rhs, 0.0)
    theta = np.linalg.solve(M, rhs)[:n]
    with np.errstate(divide="ignore"):
        closed = np.where(np.abs(theta) < 1e-12, np.inf, 1.0 / np.where(theta == 0, 1, theta))
    s = np.array([1e-6j])
    Gu, Gt = _plant_fr(params, s)
    cy = np.array([_eval(c, s)[0] for c in law.y])
    Tcl = np.linalg.solve(np.eye(n) + np.outer(Gu[0], cy), Gt[0])[:, disk - 1] / KE
    num = np.where(np.abs(Tcl.real) < 1e-9, np.inf, 1.0 / np.where(Tcl.real == 0, 1, Tcl.real))
    return StaticStiffness(disk=int(disk), stiffness=closed, numeric=num)


@dataclass(frozen=True)
class InertiaSensitivity:
    """Closed-loop sensitivity ``S_J = (dT/dJ)(J/T)`` over frequency (Eq. 6.2-4i).

    Attributes
    ----------
    omega : numpy.ndarray
        Frequencies (rad/s), shape ``(n,)``.
    which : str
        ``"J1"``, ``"J2"`` or ``"J3"``.
    S : numpy.ndarray
        Complex sensitivity, shape ``(n,)``.
    """

    omega: np.ndarray
    which: str
    S: np.ndarray

    def plot(self, ax=None):
        """``|S_J|`` in dB against frequency (Hz) on `ax` (Fig. 6.2-5i)."""
        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots()
        ax.semilogx(self.omega / (2 * np.pi), 20 * np.log10(np.abs(self.S)), label=self.which)
        ax.set_xlabel("Frequency (Hz)")
        ax.set_ylabel("Magnitude (dB)")
        ax.grid(True, which="both")
        return ax


def inertia_sensitivity(params: PlantParams, law: object, which: str = "J2",
                        omega: object = None, output: int | None = None) -> InertiaSensitivity:
    """Sensitivity of ``theta_output/r`` to one inertia, by a central difference in ln J.

    The relative step is 1e-5 (truncation error ~1e-10 relative). `output` defaults to the
    last disk; `omega` to 200 points from 0.1 to 10 Hz.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> p = manual_plant(1)
    >>> law = ControlLaw.from_tfs(control.tf([0.016, 0.1], [1]), [control.tf([0.016, 0.1], [1])])
    >>> S = inertia_sensitivity(p, law, "J1", omega=[1e3])
    >>> round(float(abs(S.S[0])), 2)  # high frequency: sensitivity 1 (§6.2i)
    1.0
    """
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    valid = ("J1", "J2", "J3")[: params.n_disks]
    if which not in valid:
        raise ValueError(f"which={which!r} must be one of {valid}")
    w = (2 * np.pi * np.logspace(-1, 1, 200) if omega is None
         else np.atleast_1d(np.asarray(omega, float)))
    if w.ndim != 1 or w.size == 0 or not np.all(np.isfinite(w) & (w > 0)):
        raise ValueError(f"{omega=} must be positive frequencies (rad/s)")
    out = params.n_disks if output is None else output
    h = 1e-5
    J = getattr(params, which)
    up = dataclasses.replace(params, **{which: J * (1 + h)})
    dn = dataclasses.replace(params, **{which: J * (1 - h)})
    T0 = closed_loop_response(params, law, w, out)
    dT = closed_loop_response(up, law, w, out) - closed_loop_response(dn, law, w, out)
    return InertiaSensitivity(omega=w, which=which, S=dT / (2 * h) / T0)


def root_locus_data(L: control.LTI, gains: object = None) -> control.PoleZeroData:
    """Closed-loop poles of ``1 + k L`` over `gains`: ``control.root_locus_map``.

    Examples
    --------
    >>> d = root_locus_data(control.tf([1], [1, 1, 0]), [0.25])
    >>> np.round(np.sort(d.loci[0].real), 3).tolist()
    [-0.5, -0.5]
    """
    if not isinstance(L, control.LTI):
        raise TypeError(f"L={L!r} must be a python-control LTI system")
    return control.root_locus_map(L, gains=None if gains is None else np.asarray(gains, float))


def sustained_oscillation(t, y, *, early_s: tuple[float, float] = (2.0, 3.0),
                          last_s: float = 1.0, keep_ratio: float = 0.5,
                          min_pp: float = 20.0) -> bool:
    """Whether an oscillation in ``y`` is sustained: it has not decayed since ``early_s``.

    True when the peak-to-peak of ``y`` over the last ``last_s`` seconds is more than
    ``keep_ratio`` times that over the window ``early_s`` and above ``min_pp`` (counts: above
    encoder quantization and friction-limited creep). The manual's test of §6.5i
    ("raise the gains until the oscillation sustains") in numbers.

    Examples
    --------
    >>> t = np.arange(0, 8, 1e-3)
    >>> sustained_oscillation(t, 100 * np.sin(2 * np.pi * 3 * t))
    True
    >>> sustained_oscillation(t, 100 * np.exp(-t) * np.sin(2 * np.pi * 3 * t))
    False
    """
    tt, yy = check_record(t, y, min_samples=2)
    first = (tt > early_s[0]) & (tt < early_s[1])
    last = tt > tt[-1] - last_s
    if not first.any() or early_s[1] > tt[-1] - last_s:
        raise ValueError(f"{early_s=} must lie before the last {last_s=} s of the record")
    early, late = np.ptp(yy[first]), np.ptp(yy[last])
    return bool(late > keep_ratio * early and late > min_pp)


def _check_gains(params: PlantParams, K: object) -> np.ndarray:
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    arr = np.atleast_1d(np.asarray(K, float))
    if arr.ndim != 1 or arr.size != 2 * params.n_disks or not np.all(np.isfinite(arr)):
        raise ValueError(f"K={K!r} must be {2 * params.n_disks} finite state-feedback gains")
    return arr


def state_feedback_open_loop(params: PlantParams, K: object) -> control.StateSpace:
    """Loop gain ``L(s) = K (sI - A)^-1 B`` broken at the plant input (Eq. 6.7-3i).

    Equal to ``khw (N1 (K1 + K2 s) + N2 (K3 + K4 s)) / D`` for Plant #2; ``1 + L`` is the
    closed-loop characteristic function of ``u = -K x``.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> L = state_feedback_open_loop(manual_plant(2), [0.717, 0.0294, 0.283, 0.0847])
    >>> m = loop_margins(L)  # §6.7i answer B: "GM 10 dB" (a gain reduction), PM 55 deg
    >>> round(m.gm_db, 1), round(m.pm_deg)
    (-9.6, 60)
    """
    K = _check_gains(params, K)
    A, Bu, _ = plant_matrices(params)
    return control.ss(A, Bu.reshape(-1, 1), K.reshape(1, -1), np.zeros((1, 1)))


def state_feedback_closed_loop(params: PlantParams, K: object,
                               kpf: float | None = None) -> control.StateSpace:
    """Ideal continuous closed loop ``u = kpf r - K x``: ``r`` to every disk position (A.4i).

    `kpf` defaults to the sum of the position gains, A.4i's step-response scaling ("must
    multiply by the sum of the proportional gains"), which gives unit DC gain at every disk.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> T = state_feedback_closed_loop(manual_plant(2), [0.717, 0.0294, 0.283, 0.0847])
    >>> np.round(control.dcgain(T).ravel(), 6).tolist()
    [1.0, 1.0]
    """
    K = _check_gains(params, K)
    g = float(K[0::2].sum()) if kpf is None else float(kpf)
    if not math.isfinite(g):
        raise ValueError(f"{kpf=} must be finite")
    A, Bu, _ = plant_matrices(params)
    n = params.n_disks
    C = np.zeros((n, 2 * n))
    C[np.arange(n), 2 * np.arange(n)] = 1.0
    return control.ss(A - np.outer(Bu, K), g * Bu.reshape(-1, 1), C, np.zeros((n, 1)),
                      inputs=["r"], outputs=[f"theta{i + 1}" for i in range(n)])


@dataclass(frozen=True)
class SineFit:
    """Least-squares fit ``y ~ offset + amplitude sin(2 pi freq_hz t + phase_rad)``.

    Attributes
    ----------
    freq_hz : float
        The (given) frequency of the fit (Hz).
    amplitude : float
        Amplitude, >= 0, in the units of ``y``.
    phase_rad : float
        Phase in (-pi, pi] (rad), sine convention.
    offset : float
        Constant term.
    rms_residual : float
        RMS of ``y`` minus the fit (noise, harmonics, transients).
    """

    freq_hz: float
    amplitude: float
    phase_rad: float
    offset: float
    rms_residual: float

    @property
    def phasor(self) -> complex:
        """``amplitude exp(j phase_rad)``; a ratio of phasors is a frequency response."""
        return complex(self.amplitude * np.exp(1j * self.phase_rad))


def sine_fit(t: object, y: object, freq_hz: float) -> SineFit:
    """Fit a sinusoid of known frequency plus a constant to a record (linear least squares).

    Used to measure a disturbance attenuation ``|theta / T_d|`` at one frequency (§6.3i):
    fit both signals over the same steady-state window and divide the phasors. Fit over a
    whole number of periods where possible; other windows work but weigh noise unevenly.

    Parameters
    ----------
    t : array_like
        Times (s), shape ``(n,)``, finite.
    y : array_like
        Samples, shape ``(n,)``, finite.
    freq_hz : float
        Frequency of the sinusoid (Hz), > 0.

    Returns
    -------
    SineFit

    Examples
    --------
    >>> t = np.arange(0.0, 2.0, 1e-3)
    >>> f = sine_fit(t, 1.5 + 0.3 * np.sin(2 * np.pi * 2.0 * t + 0.5), 2.0)
    >>> round(f.amplitude, 6), round(f.phase_rad, 6), round(f.offset, 6)
    (0.3, 0.5, 1.5)
    """
    tt, yy = check_record(t, y, min_samples=3)
    if isinstance(freq_hz, bool) or not isinstance(freq_hz, int | float | np.floating):
        raise TypeError(f"freq_hz={freq_hz!r} must be a real number")
    if not (math.isfinite(freq_hz) and freq_hz > 0):
        raise ValueError(f"{freq_hz=} must be positive")
    wt = 2 * np.pi * float(freq_hz) * tt
    A = np.column_stack([np.sin(wt), np.cos(wt), np.ones_like(tt)])
    if np.linalg.matrix_rank(A) < 3:
        raise ValueError(f"the samples of t cannot resolve a sine at {freq_hz=} Hz")
    (a, b, c), *_ = np.linalg.lstsq(A, yy, rcond=None)
    resid = yy - A @ np.array([a, b, c])
    return SineFit(freq_hz=float(freq_hz), amplitude=float(math.hypot(a, b)),
                   phase_rad=float(math.atan2(b, a)), offset=float(c),
                   rms_residual=float(np.sqrt(np.mean(resid**2))))


def disturbance_closed_loop(params: PlantParams, law: object,
                            disk: int = 2) -> control.StateSpace:
    """Continuous closed loop from a torque ``T_d`` (N·m) at `disk` to every disk (counts).

    The reference is held at 0, so ``u = -sum_j Cy_j(s) theta_j`` for a `ControlLaw`, state
    gains ``K`` or a `ndclab.rig.controllers.StateFeedback` (its rates taken as exact
    derivatives). A channel improper by one order, ``d1 s + d0 + rem/den``, uses the disk's
    rate state for ``d1 s``. Multiply by ``rig.DISTURBANCE_NM_PER_V`` for counts per
    volt of the disturbance drive (§6.10i, Fig. 6.10-1i model). The realization keeps every
    channel's states (not minimal when channels share poles, as `closed_loop_poles`).

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> T = disturbance_closed_loop(manual_plant(2), [0.717, 0.0294, 0.283, 0.0847], disk=2)
    >>> T.input_labels, T.output_labels
    (['Td'], ['theta1', 'theta2'])
    >>> np.round(KE / control.dcgain(T).ravel(), 1).tolist()  # static stiffness (N·m/rad)
    [-6.7, 1.7]
    """
    from ndclab.rig.controllers import StateFeedback

    if isinstance(law, StateFeedback):
        law = np.asarray(law.K, float)
    law = _check_law(params, law)
    n = params.n_disks
    if isinstance(disk, bool) or disk not in range(1, n + 1):
        raise ValueError(f"{disk=} must be a disk number 1..{n}")
    A, Bu, Bt = plant_matrices(params)
    nx = A.shape[0]
    Ak, Bk, Ck, Dk = [], [], [], np.zeros(nx)  # controller x -> Cy theta (u = -that)
    for j, (num, den) in enumerate(law.y):
        q, rem = np.polydiv(np.asarray(num, float), np.asarray(den, float))
        if q.size > 2:
            raise ValueError(f"feedback channel {j + 1} is improper by more than one order")
        d1, d0 = (q[0], q[1]) if q.size == 2 else (0.0, q[-1])
        Dk[2 * j] += d0
        Dk[2 * j + 1] += d1
        rem = np.trim_zeros(rem, "f")
        if rem.size and np.any(rem != 0):
            sj = control.tf2ss(rem, den)
            Ak.append(sj.A)
            Bk.append(np.outer(sj.B.ravel(), np.eye(nx)[2 * j]))
            Ck.append(sj.C.ravel())
            Dk[2 * j] += float(sj.D[0, 0])
    if Ak:
        Ak_, Bk_, Ck_ = scipy.linalg.block_diag(*Ak), np.vstack(Bk), np.concatenate(Ck)
    else:
        Ak_, Bk_, Ck_ = np.zeros((0, 0)), np.zeros((0, nx)), np.zeros(0)
    nk = Ak_.shape[0]
    Acl = np.block([[A - np.outer(Bu, Dk), -np.outer(Bu, Ck_)], [Bk_, Ak_]])
    Bcl = np.concatenate([Bt[:, disk - 1], np.zeros(nk)]).reshape(-1, 1)
    Ccl = np.zeros((n, nx + nk))
    Ccl[np.arange(n), 2 * np.arange(n)] = 1.0
    return control.ss(Acl, Bcl, Ccl, np.zeros((n, 1)), inputs=["Td"],
                      outputs=[f"theta{i + 1}" for i in range(n)])
