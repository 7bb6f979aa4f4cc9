"""The virtual ECP Model 205: sampled-data loop with DAC, encoders, friction and safety limits."""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import control
import numpy as np

from ndclab.rig import _kernels
from ndclab.rig.controllers import Callback, CompiledController
from ndclab.rig.ecp205 import KC, KE, KS, PlantParams, manual_plant, plant_ss
from ndclab.rig.run import Abort, Run
from ndclab.rig.trajectory import Trajectory
from ndclab.rig.zoh import loop_radius, zoh_plant

__all__ = [
    "DISTURBANCE_NM_PER_V",
    "UNIT_TOLERANCES",
    "Imperfections",
    "SafetyLimits",
    "Disturbance",
    "UnstableDesignWarning",
    "Rig",
    "simulate_python_control",
]

#: Torque of the optional disturbance drive per volt (N·m/V). The manual gives no value; we
#: assume the same amplifier/motor constant as the main drive (``KAKTKP = 0.70``).
DISTURBANCE_NM_PER_V = 0.70

#: Spread of an individual apparatus (``Rig(unit=seed)``): half-widths of uniform draws for
#: khw (§6.1i: "may vary significantly from system-to-system"), viscous and Coulomb friction,
#: and standard deviations (relative) of normal draws for the disks' own inertias (not the
#: brass weights) and the two shafts; drawn once per unit, shared by Plants #1-#3.
UNIT_TOLERANCES = {"khw": 0.15, "c": 0.30, "coulomb": 0.30, "J": 0.02, "k": 0.03}


class UnstableDesignWarning(UserWarning):
    """The sampled closed loop with the nominal linear plant model is unstable."""


@dataclass(frozen=True)
class Imperfections:
    """Non-ideal effects of the real apparatus; every one can be switched off.

    Attributes
    ----------
    dac_saturation : bool
        Clip the DAC at ±10 V (|u| <= 1024 effort units). Default True.
    dac_quantization : bool
        16-bit DAC: effort is rounded to 1/32 (10/32768 V). Default True.
    encoder_quantization : bool
        Encoders read whole counts (rounding, error <= 0.5 count). Default True.
    coulomb_nm : tuple of float
        Coulomb (kinetic) friction torque on disks 1, 2, 3 (N·m). Default (0.005, 0.002,
        0.002): an assumption (§6.1i calls the damping "largely Coulomb" but gives no value).
    breakaway_ratio : float
        Static (breakaway) over Coulomb friction, >= 1. Default 1.2. A stuck disk stays stuck
        while the torque that would move it is below breakaway (no chatter).
    cogging_nm : float
        Position-periodic cogging torque amplitude on disk 1 (N·m). Default 0.002.
    ripple_fraction : float
        Commutation torque ripple as a fraction of the drive torque magnitude, with the
        cogging period and phase. Default 0.02.
    cogging_cycles_per_rev : float
        Cogging/ripple periods per revolution of disk 1. Default 36.
    amp_lag_s : float
        Time constant of a first-order lag between DAC and torque (amplifier, sensor and
        processing lags lumped), s. Default 1e-3, chosen with §6.8i: the critically damped
        2 Hz and 10 Hz PD loops on Plant #1 then lose stability at Ts = 56.6 ms and 10.6 ms
        (manual: "about 60 ms", "about 10 ms"; 58.3 and 11.5 ms without the lag). This is
        also the calibration hook for §6.5i (measured gain margin ~6 dB below analysis):
        for the A.2i PD + notch design (``ndclab.linear.design.rate_feedback_notch``: Kv = 0.01,
        kp = 0.06, kd = 0.001) the continuous GM is 21.5 dB lag-free and 21.1 dB with 1 ms;
        a 6 dB loss would need a ~22 ms lag, which contradicts §6.8i, so this lag alone does
        not reproduce the §6.5i gap.
    computation_delay : bool
        Apply the control effort one sample late. Default False.
    drive_torque_limit_nm : float or None
        Largest torque the drive delivers (an amplifier current limit), N·m; commands beyond
        it give this torque. Default None: the linear A.1i gain chain up to the DAC's ±10 V
        (10 V x ``KAKTKP`` = 7 N·m). The manual gives no value; Lab 08 estimates one from the
        saturated 16,000-count step of §6.8i and tests it on the limit cycle of Fig. 6.8-3i.
    """

    dac_saturation: bool = True
    dac_quantization: bool = True
    encoder_quantization: bool = True
    coulomb_nm: tuple[float, float, float] = (0.005, 0.002, 0.002)
    breakaway_ratio: float = 1.2
    cogging_nm: float = 0.002
    ripple_fraction: float = 0.02
    cogging_cycles_per_rev: float = 36.0
    amp_lag_s: float = 1e-3
    computation_delay: bool = False
    drive_torque_limit_nm: float | None = None

    def __post_init__(self) -> None:
        c = tuple(float(x) for x in np.broadcast_to(np.asarray(self.coulomb_nm, float), (3,)))
        object.__setattr__(self, "coulomb_nm", c)
        for name in ("breakaway_ratio", "cogging_nm", "ripple_fraction", "amp_lag_s",
                     "cogging_cycles_per_rev"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
                raise TypeError(f"{name}={value!r} must be a real number")
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}={value!r} must be finite and non-negative")
            object.__setattr__(self, name, float(value))
        if not all(math.isfinite(x) and x >= 0 for x in c):
            raise ValueError(f"coulomb_nm={c!r} must be finite and non-negative")
        if self.breakaway_ratio < 1.0:
            raise ValueError(f"breakaway_ratio={self.breakaway_ratio!r} must be >= 1")
        lim = self.drive_torque_limit_nm
        if lim is not None:
            if isinstance(lim, bool) or not isinstance(lim, int | float | np.floating):
                raise TypeError(f"drive_torque_limit_nm={lim!r} must be a real number or None")
            if not (math.isfinite(lim) and lim > 0):
                raise ValueError(f"drive_torque_limit_nm={lim!r} must be positive and finite")
            object.__setattr__(self, "drive_torque_limit_nm", float(lim))

    @classmethod
    def ideal(cls) -> Imperfections:
        """Everything off: the linear sampled-data loop (ZOH plant, exact arithmetic).

        Examples
        --------
        >>> Imperfections.ideal().dac_saturation
        False
        """
        return cls(dac_saturation=False, dac_quantization=False, encoder_quantization=False,
                   coulomb_nm=(0.0, 0.0, 0.0), breakaway_ratio=1.0, cogging_nm=0.0,
                   ripple_fraction=0.0, amp_lag_s=0.0, computation_delay=False)


@dataclass(frozen=True)
class SafetyLimits:
    """Software limits; exceeding one aborts the run like the Executive's "Abort Control".

    Attributes
    ----------
    max_saturation_s : float or None
        Longest continuous DAC saturation (s). Default 1.0. None disables.
    max_speed_counts_s : float or None
        Highest disk speed (counts/s). Default 320,000 (20 rev/s). None disables.
    max_deflection_counts : float or None
        Largest shaft twist between neighbouring disks (counts). Default 3000 (67.5°).
    """

    max_saturation_s: float | None = 1.0
    max_speed_counts_s: float | None = 320000.0
    max_deflection_counts: float | None = 3000.0

    def __post_init__(self) -> None:
        for f in ("max_saturation_s", "max_speed_counts_s", "max_deflection_counts"):
            v = getattr(self, f)
            if v is not None and not (isinstance(v, int | float) and v > 0):
                raise ValueError(f"{f}={v!r} must be positive or None")


@dataclass(frozen=True)
class Disturbance:
    """Disturbance drive input (volts into the disturbance amplifier) on one disk (§6.10i).

    ``v(t) = volts + amplitude_v sin(2 pi freq_hz t + phase_rad)`` for a time sinusoid, or
    with ``cycles_per_rev > 0`` the position-dependent ``amplitude_v sin(2 pi cycles_per_rev
    theta_disk / 16000 + phase_rad)``; plus an optional `trajectory` sampled in volts. The
    torque is ``DISTURBANCE_NM_PER_V * v``.

    Attributes
    ----------
    disk : int
        Disk that receives the torque (1..3).
    volts, amplitude_v, freq_hz, cycles_per_rev, phase_rad : float
        See above.
    trajectory : Trajectory or None
        Extra time profile (its sample values are volts).
    """

    disk: int = 2
    volts: float = 0.0
    amplitude_v: float = 0.0
    freq_hz: float = 0.0
    cycles_per_rev: float = 0.0
    phase_rad: float = 0.0
    trajectory: Trajectory | None = None

    def __post_init__(self) -> None:
        if self.disk not in (1, 2, 3):
            raise ValueError(f"disk={self.disk!r} must be 1, 2 or 3")
        for f in ("volts", "amplitude_v", "freq_hz", "cycles_per_rev", "phase_rad"):
            v = getattr(self, f)
            if not (isinstance(v, int | float) and math.isfinite(v)):
                raise ValueError(f"{f}={v!r} must be a finite number")
        if self.trajectory is not None and not isinstance(self.trajectory, Trajectory):
            raise TypeError(f"trajectory={self.trajectory!r} must be a Trajectory or None")


#: Physical parts of one apparatus used by each configuration (Fig. 6.1-2i): disk index 0 =
#: lower (driven) disk, 1 = middle, 2 = upper.  Plant #2 is the lower and upper disk, coupled
#: by both shafts in series (middle disk removed).
_DISK_PARTS = {1: (0,), 2: (0, 2), 3: (0, 1, 2)}


def _draw_unit(params: PlantParams, coulomb: np.ndarray, unit: int | None):
    """One individual apparatus: draw its physical parts once, map them to `params.config`.

    The spread acts on the parts, so every configuration of one unit is the same hardware:
    an inertia spread only on the disk itself (the unloaded Plant #3 disk inertias), not on
    the brass weights; Plant #2's spring is the two drawn shafts in series; the damping and
    Coulomb friction follow the disk's bearing.
    """
    if unit is None:
        return params, coulomb
    rng = np.random.default_rng(unit)
    tol = UNIT_TOLERANCES
    n = params.n_disks
    f_khw = 1.0 + tol["khw"] * rng.uniform(-1.0, 1.0)
    f_J = 1.0 + tol["J"] * np.clip(rng.standard_normal(3), -3, 3)
    f_c = 1.0 + tol["c"] * rng.uniform(-1.0, 1.0, 3)
    f_k = 1.0 + tol["k"] * np.clip(rng.standard_normal(2), -3, 3)
    f_fc = 1.0 + tol["coulomb"] * rng.uniform(-1.0, 1.0, 3)
    bare = manual_plant(3)  # unloaded disks and the two shafts
    parts = _DISK_PARTS[n]
    J = params.inertias.copy()
    c = np.array([params.c1, params.c2, params.c3])
    fc = np.array(coulomb, dtype=float)
    for i, part in enumerate(parts):
        J[i] += (f_J[part] - 1.0) * bare.inertias[part]
        c[i] *= f_c[part]
        fc[i] *= f_fc[part]
    k1, k2 = params.k1 * f_k[0], params.k2 * f_k[1]
    if n == 2:  # the lower and upper shafts in series
        def series(a, b):
            return a * b / (a + b)

        k1 = params.k1 * series(bare.k1 * f_k[0], bare.k2 * f_k[1]) / series(bare.k1, bare.k2)
    new = replace(params, khw=params.khw * f_khw, J1=J[0], J2=J[1], J3=J[2],
                  c1=c[0], c2=c[1], c3=c[2], k1=k1, k2=k2)
    fc[n:] = 0.0
    return new, fc


@dataclass(frozen=True)
class Rig:
    """A virtual Model 205 (one apparatus), configured as one of the manual's plants.

    Attributes
    ----------
    config : int
        Plant number (1, 2, 3) of Fig. 6.1-2i.
    inertia : str
        ``"nominal"``, ``"half"`` or ``"double"`` payload (§6.9i).
    unit : int or None
        None: the manual's apparatus; an int seeds an individual apparatus.
    weights : tuple of (disk, n, radius_m)
        Extra brass weights mounted on single disks, e.g. ``((1, 4, 0.09),)`` for the
        §6.1i free-oscillation test of the loaded lower disk (their inertia is exact; it is
        added after the unit draw).
    Ts : float
        Servo period (s); default 0.884 ms.
    servo_multiple : int
        Controller sampling period in servo periods (the Executive's sample-period setting).
    imperfections : Imperfections
        Non-ideal effects.
    limits : SafetyLimits
        Abort limits.
    params : PlantParams
        The (drawn) physical parameters of this apparatus (set automatically).
    coulomb_nm : tuple of float
        The (drawn) Coulomb friction per disk, N·m (set automatically).

    Examples
    --------
    >>> from ndclab.rig.controllers import PID
    >>> from ndclab.rig.trajectory import step
    >>> run = Rig(config=1).run(PID(kp=0.1, kd=0.016), step(500, dwell_s=1.0))
    >>> run.aborted, bool(abs(run.encoders[0, run.t < 1.0][-1] - 500) < 20)
    (False, True)
    """

    config: int = 2
    inertia: str = "nominal"
    unit: int | None = None
    weights: tuple[tuple[int, int, float], ...] = ()
    Ts: float = 0.000884
    servo_multiple: int = 1
    imperfections: Imperfections = field(default_factory=Imperfections)
    limits: SafetyLimits = field(default_factory=SafetyLimits)
    params: PlantParams = field(init=False, repr=False)
    coulomb_nm: tuple[float, float, float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not (isinstance(self.Ts, int | float) and math.isfinite(self.Ts) and self.Ts > 0):
            raise ValueError(f"Ts={self.Ts!r} must be positive")
        if isinstance(self.servo_multiple, bool) or not isinstance(self.servo_multiple, int):
            raise TypeError(f"servo_multiple={self.servo_multiple!r} must be an int")
        if self.servo_multiple < 1:
            raise ValueError(f"servo_multiple={self.servo_multiple!r} must be >= 1")
        unit = self.unit
        if unit is not None and (isinstance(unit, bool) or not isinstance(unit, int)):
            raise TypeError(f"unit={self.unit!r} must be an int or None")
        if not isinstance(self.imperfections, Imperfections):
            raise TypeError(f"imperfections={self.imperfections!r} must be Imperfections")
        if not isinstance(self.limits, SafetyLimits):
            raise TypeError(f"limits={self.limits!r} must be SafetyLimits")
        object.__setattr__(self, "weights", _check_weights(self.weights))
        nominal = manual_plant(self.config, self.inertia)
        params, fc = _draw_unit(nominal, np.array(self.imperfections.coulomb_nm), self.unit)
        params = _mount(params, self.weights)
        fc[params.n_disks:] = 0.0
        object.__setattr__(self, "params", params)
        object.__setattr__(self, "coulomb_nm", tuple(float(f) for f in fc))

    @property
    def Ts_control(self) -> float:
        """Controller sampling period ``Ts * servo_multiple`` (s)."""
        return self.Ts * self.servo_multiple

    def drive_torque_nm(self, control_v) -> np.ndarray:
        """Torque (N·m) the drive applies on disk 1 for logged efforts `control_v` (V).

        The A.1i gain chain, ``khw / (ke ks kc)`` N·m per volt of this apparatus, clipped at
        ``imperfections.drive_torque_limit_nm`` as the kernel does (before the amplifier lag,
        which is not applied here).

        Examples
        --------
        >>> r = Rig(config=1, imperfections=Imperfections(drive_torque_limit_nm=1.0))
        >>> r.drive_torque_nm([0.1, 5.0, -5.0]).round(4).tolist()
        [0.07, 1.0, -1.0]
        """
        v = np.asarray(control_v, dtype=float)
        torque = v / (KS * KC) * self.params.khw / KE
        lim = self.imperfections.drive_torque_limit_nm
        return torque if lim is None else np.clip(torque, -lim, lim)

    def check_stability(self, controller: object) -> bool:
        """True if the sampled loop with the nominal linear model is stable; warns otherwise.

        The plant is the manual's model at this rig's inertia (no unit spread, no friction,
        no amplifier lag), ZOH-sampled at `Ts_control`, plus the computation delay if on.
        """
        if isinstance(controller, Callback):
            return True
        args = (controller, self.config, self.inertia, self.Ts_control,
                self.imperfections.computation_delay, self.weights)
        try:
            rho = _nominal_radius(*args)
        except TypeError:  # unhashable controller: no cache
            rho = _nominal_radius.__wrapped__(*args)
        if rho > 1.0 + 1e-9:
            warnings.warn(
                f"the sampled closed loop of this {type(controller).__name__} controller is "
                "unstable with the nominal model "
                f"(spectral radius {rho:.6g} > 1)",
                UnstableDesignWarning,
                stacklevel=2,
            )
            return False
        return True

    def run(
        self,
        controller: object,
        trajectory: Trajectory,
        *,
        duration_s: float | None = None,
        disturbance: Disturbance | None = None,
        sample_every: int = 1,
        initial_counts: Sequence[float] | None = None,
        clamp: Sequence[int] = (),
        rng: np.random.Generator | None = None,
    ) -> Run:
        """Run one experiment and return its data (truncated at an abort).

        `controller` is a PID, GeneralForm, StateFeedback, OpenLoop or Callback;
        `initial_counts` sets initial disk positions; `clamp` holds disks fixed (e.g. for
        the §6.1i free-response identification). `rng` is accepted for future noise models
        and is unused: the rig is deterministic.
        """
        self.check_stability(controller)
        setup = _Setup.make(self, trajectory, duration_s, disturbance, sample_every,
                            initial_counts, clamp)
        if isinstance(controller, Callback):
            return _run_callback(self, setup, controller)
        cc = _compile(controller, self.Ts_control, self.params.n_disks)
        return _execute(self, setup, [self.params], [cc], [controller])[0]

    def run_batch(
        self,
        items: Sequence[object],
        trajectory: Trajectory,
        *,
        controller: object | None = None,
        duration_s: float | None = None,
        disturbance: Disturbance | None = None,
        sample_every: int = 1,
        initial_counts: Sequence[float] | None = None,
        clamp: Sequence[int] = (),
    ) -> list[Run]:
        """Many experiments in one numba call: `items` are controllers, or PlantParams run
        with the one `controller`. Returns one Run per item, in order."""
        items = list(items)
        if not items:
            raise ValueError("items must not be empty")
        setup = _Setup.make(self, trajectory, duration_s, disturbance, sample_every,
                            initial_counts, clamp)
        n = self.params.n_disks
        if all(isinstance(p, PlantParams) for p in items):
            if controller is None or isinstance(controller, Callback):
                raise ValueError("a batch of PlantParams needs one compiled `controller`")
            for p in items:
                if p.config != self.config:
                    raise ValueError(f"PlantParams config={p.config} differs from {self.config=}")
            self.check_stability(controller)
            cc = _compile(controller, self.Ts_control, n)
            return _execute(self, setup, items, [cc] * len(items), [controller] * len(items))
        if controller is not None:
            raise ValueError("give either controllers as items or PlantParams with `controller`")
        for c in items:
            if isinstance(c, Callback):
                raise TypeError("Callback controllers cannot run in a batch")
        for c in items:
            self.check_stability(c)
        ccs = [_compile(c, self.Ts_control, n) for c in items]
        return _execute(self, setup, [self.params] * len(items), ccs, items)


def _compile(controller: object, Ts: float, n_disks: int) -> CompiledController:
    compile_ = getattr(controller, "compile", None)
    if compile_ is None:
        raise TypeError(
            f"controller={controller!r} must be a PID, GeneralForm, StateFeedback, OpenLoop "
            "or Callback"
        )
    return compile_(Ts, n_disks)


@functools.lru_cache(maxsize=256)
def _nominal_radius(controller: object, config: int, inertia: str, Ts: float,
                    delay: bool, weights: tuple = ()) -> float:
    cc = _compile(controller, Ts, config)
    if cc.open_loop:
        return 0.0
    return loop_radius(_mount(manual_plant(config, inertia), weights), cc, Ts, delay)


def _check_weights(weights) -> tuple[tuple[int, int, float], ...]:
    """Validate ``Rig.weights`` as a tuple of (disk, n, radius_m) triples."""
    try:
        items = tuple(tuple(w) for w in weights)
    except TypeError:
        raise TypeError(f"weights={weights!r} must be a sequence of (disk, n, radius_m)") from None
    for w in items:
        if len(w) != 3:
            raise ValueError(f"weights entry {w!r} must be (disk, n, radius_m)")
    return items


def _mount(params: PlantParams, weights: tuple) -> PlantParams:
    for disk, n, radius in weights:
        params = params.with_weights(disk, n, radius)
    return params


def simulate_python_control(rig: Rig, controller: object, trajectory: Trajectory,
                            duration_s: float | None = None) -> np.ndarray:
    """Reference: the same ideal sampled loop through python-control.

    The plant is ``control.c2d(plant_ss(rig.params), Ts, 'zoh')``, the controller its
    discrete `StateSpace`, joined by ``control.interconnect`` and simulated with
    ``control.input_output_response``. Returns ``(n_disks + 1, n)``: positions and effort.
    """
    imp = rig.imperfections
    if imp != Imperfections.ideal() or rig.servo_multiple != 1:
        raise ValueError("simulate_python_control needs Imperfections.ideal() and servo_multiple=1")
    n = rig.params.n_disks
    Ts = rig.Ts
    cc = _compile(controller, Ts, n)
    P = control.c2d(plant_ss(rig.params), Ts, method="zoh")
    P = control.ss(P.A, P.B, P.C, P.D, Ts, inputs=["u"], outputs=[f"y{i + 1}" for i in range(n)])
    nc = cc.Ac.shape[0]
    cols = list(range(n + 1))
    names = ["r"] + [f"y{i + 1}" for i in range(n)]
    if nc:
        C = control.ss(cc.Ac, cc.Bc[:, cols], cc.Cc.reshape(1, nc), cc.Dc[cols].reshape(1, -1),
                       Ts, inputs=names, outputs=["u"])
    else:
        C = control.ss([], [], [], cc.Dc[cols].reshape(1, -1), Ts, inputs=names, outputs=["u"])
    loop = control.interconnect([P, C], inplist=["r"], outlist=P.output_labels + ["u"])
    T = trajectory.duration_s if duration_s is None else duration_s
    t = np.arange(int(round(T / Ts))) * Ts
    r = trajectory.sample(t)
    resp = control.input_output_response(loop, t, r)
    return np.asarray(resp.outputs)



@dataclass(frozen=True)
class _Setup:
    """Validated, sampled inputs of a run (internal)."""

    trajectory: Trajectory
    r: np.ndarray
    dist: Disturbance | None
    dist_series: np.ndarray
    sample_every: int
    x_init: np.ndarray
    clamp: tuple[int, ...]

    @classmethod
    def make(cls, rig, trajectory, duration_s, disturbance, sample_every, initial_counts, clamp):
        if not isinstance(trajectory, Trajectory):
            raise TypeError(f"trajectory={trajectory!r} must be an ndclab.rig.Trajectory")
        T = trajectory.duration_s if duration_s is None else duration_s
        if not (isinstance(T, int | float) and math.isfinite(T) and T > 0):
            raise ValueError(f"duration_s={duration_s!r} must be positive")
        if isinstance(sample_every, bool) or not isinstance(sample_every, int):
            raise TypeError(f"sample_every={sample_every!r} must be an int")
        if sample_every < 1:
            raise ValueError(f"{sample_every=} must be >= 1")
        if disturbance is not None and not isinstance(disturbance, Disturbance):
            raise TypeError(f"disturbance={disturbance!r} must be a Disturbance or None")
        n_disks = rig.params.n_disks
        if disturbance is not None and disturbance.disk > n_disks:
            raise ValueError(f"disturbance disk={disturbance.disk} but config={rig.config}")
        clamp = tuple(int(d) for d in clamp)
        for d in clamp:
            if d not in range(1, n_disks + 1):
                raise ValueError(f"clamp={clamp!r}: disks must be in 1..{n_disks}")
        n = max(1, int(round(T / rig.Ts)))
        t = np.arange(n) * rig.Ts
        r = np.asarray(trajectory.sample(t), dtype=float)
        d = np.zeros(n)
        if disturbance is not None:
            d += disturbance.volts
            if disturbance.cycles_per_rev == 0.0:
                d += disturbance.amplitude_v * np.sin(
                    2 * np.pi * disturbance.freq_hz * t + disturbance.phase_rad)
            if disturbance.trajectory is not None:
                d += disturbance.trajectory.sample(t)
        x = np.zeros(3)
        if initial_counts is not None:
            arr = np.asarray(initial_counts, dtype=float).ravel()
            if arr.shape[0] != n_disks or not np.all(np.isfinite(arr)):
                raise ValueError(f"initial_counts={initial_counts!r} needs {n_disks} finite values")
            x[:n_disks] = arr
        return cls(trajectory, r, disturbance, d, sample_every, x, clamp)


def _pack(rig: Rig, setup: _Setup, plants, ccs, u_ext):
    """Arrays for `_kernels.simulate_batch` (one row per run)."""
    imp, lim = rig.imperfections, rig.limits
    B, nd = len(plants), plants[0].n_disks
    disc = [zoh_plant(p, imp.amp_lag_s, rig.Ts, setup.clamp) for p in plants]
    Ad = np.stack([d[0] for d in disc])
    Bu = np.stack([d[1] for d in disc])
    Bt = np.stack([d[2] for d in disc])
    pos, vel = disc[0][3], disc[0][4]
    x0 = np.zeros((B, Ad.shape[1]))
    x0[:, pos[:nd]] = setup.x_init[:nd]
    y0 = np.floor(setup.x_init + 0.5) if imp.encoder_quantization else setup.x_init
    nc = max(c.Ac.shape[0] for c in ccs)
    Ac, Bc, Cc = np.zeros((B, nc, nc)), np.zeros((B, nc, 4)), np.zeros((B, nc))
    Dc, xc0 = np.zeros((B, 4)), np.zeros((B, nc))
    for b, c in enumerate(ccs):
        k = c.Ac.shape[0]
        Ac[b, :k, :k], Bc[b, :k], Cc[b, :k], Dc[b] = c.Ac, c.Bc, c.Cc, c.Dc
        xc0[b, :k] = c.initial_state(y0)
    fc = np.tile(np.array(rig.coulomb_nm), (B, 1))
    for d in setup.clamp:
        fc[:, d - 1] = 0.0
    dd = setup.dist
    pos_dist = np.zeros((B, 3))
    if dd is not None and dd.cycles_per_rev != 0.0:
        pos_dist[:] = (dd.amplitude_v, dd.cycles_per_rev, dd.phase_rad)
    cog = np.tile([imp.cogging_nm, imp.ripple_fraction, imp.cogging_cycles_per_rev], (B, 1))
    flags = np.array([imp.dac_saturation, imp.dac_quantization, imp.encoder_quantization,
                      imp.computation_delay], dtype=np.bool_)
    sat_s = lim.max_saturation_s
    sat_ticks = 0 if sat_s is None else max(1, math.ceil(sat_s / rig.Ts))
    limits = np.array([sat_ticks,
                       np.inf if lim.max_speed_counts_s is None else lim.max_speed_counts_s,
                       np.inf if lim.max_deflection_counts is None else lim.max_deflection_counts,
                       np.inf if imp.drive_torque_limit_nm is None else imp.drive_torque_limit_nm])
    return (Ad, Bu, Bt, pos, vel, nd, x0, Ac, Bc, Cc, Dc, xc0, rig.servo_multiple,
            setup.r, u_ext, setup.dist_series.reshape(1, -1),
            np.full(B, 0 if dd is None else dd.disk - 1, dtype=np.int64), pos_dist,
            fc, fc * imp.breakaway_ratio, cog, np.array([p.khw / KE for p in plants]),
            np.full(B, DISTURBANCE_NM_PER_V), flags, limits)


def _outputs(B: int, n: int, every: int):
    m = -(-n // every)
    z = np.zeros
    return z((B, 3, m)), z((B, m)), z((B, m)), z((B, 5)), z((B, 6))


def _execute(rig: Rig, setup: _Setup, plants, ccs, controllers) -> list[Run]:
    n = setup.r.shape[0]
    args = _pack(rig, setup, plants, ccs, np.zeros((1, n)))  # u_ext: one shared zero row
    outs = _outputs(len(plants), n, setup.sample_every)
    # a batch spreads its runs over the cores; a single run stays on one core
    kernel = _kernels.simulate_batch_parallel if len(plants) > 1 else _kernels.simulate_batch
    with np.errstate(all="ignore"):
        kernel(*args, setup.sample_every, *outs)
    return [_make_run(rig, setup, outs, b, plants[b], controllers[b]) for b in range(len(plants))]


def _run_callback(rig: Rig, setup: _Setup, controller: Callback) -> Run:
    n, m = setup.r.shape[0], rig.servo_multiple
    cc = CompiledController(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros(0), np.zeros(4),
                            np.zeros(0, dtype=np.int64), True)
    args = list(_pack(rig, setup, [rig.params], [cc], np.zeros((1, n))))
    full = _outputs(1, n, 1)
    x0, pos, quant = args[6], args[3], rig.imperfections.encoder_quantization
    nd = rig.params.n_disks
    k = 0
    while k < n:
        seg = slice(k, min(k + m, n))
        th = np.zeros(3)
        th[:nd] = x0[0, pos[:nd]]
        y = np.floor(th + 0.5) if quant else th
        u = float(controller.fn(k * rig.Ts, float(setup.r[k]), y))
        if not math.isfinite(u):
            u = 1e300  # the kernel turns it into a divergence abort
        args[13], args[14], args[15] = setup.r[seg], np.full((1, seg.stop - k), u), \
            setup.dist_series[seg].reshape(1, -1)
        outs = _outputs(1, seg.stop - k, 1)
        outs = (*outs[:4], full[4])
        with np.errstate(all="ignore"):
            _kernels.simulate_batch(*args, 1, *outs)
        cnt = int(outs[3][0, 4])
        full[0][:, :, k:k + cnt], full[1][:, k:k + cnt], full[2][:, k:k + cnt] = (
            outs[0][:, :, :cnt], outs[1][:, :cnt], outs[2][:, :cnt])
        if outs[3][0, 0] != 0:
            full[3][0] = outs[3][0]
            full[3][0, 1] += k
            full[3][0, 4] = k + cnt
            break
        k = seg.stop
    else:
        full[3][0, 4] = n
    e = setup.sample_every
    dec = (full[0][:, :, ::e], full[1][:, ::e], full[2][:, ::e], full[3], full[4])
    dec[3][0, 4] = -(-int(full[3][0, 4]) // e)
    return _make_run(rig, setup, dec, 0, rig.params, controller)


_ABORT_MESSAGES = {
    1: "Control effort saturated too long",
    2: "Disk speed limit",
    3: "Shaft deflection limit",
    4: "Numerical divergence (unstable loop)",
}


def _make_run(rig: Rig, setup: _Setup, outs, b: int, params: PlantParams, controller) -> Run:
    enc, u_v, d_v, ab, _ = outs
    e = setup.sample_every
    cnt = max(1, int(ab[b, 4]))
    abort = None
    code = int(ab[b, 0])
    if code:
        name = _kernels.ABORT_NAMES[code]
        lim = rig.limits
        threshold = {1: lim.max_saturation_s, 2: lim.max_speed_counts_s,
                     3: lim.max_deflection_counts, 4: 1e15}[code]
        value = float(ab[b, 2]) * (rig.Ts if code == 1 else 1.0)
        disk = None if ab[b, 3] < 1 else int(ab[b, 3])
        time_s = float(ab[b, 1]) * rig.Ts
        abort = Abort(limit=name, time_s=time_s, value=value, threshold=float(threshold),
                      disk=disk, message=_ABORT_MESSAGES[code])
    meta = {"Ts": rig.Ts * e, "servo_Ts": rig.Ts, "sample_every": e, "config": rig.config,
            "unit": rig.unit, "weights": rig.weights, "controller": repr(controller),
            "trajectory": setup.trajectory, "imperfections": repr(rig.imperfections),
            "params": repr(params),
            "servo_multiple": rig.servo_multiple}
    # The kernel never leaves NaN/inf (it aborts first) and the output rows belong to this
    # run alone, so they are handed over without a copy; the reference is shared, so copied.
    return Run._trusted(t=np.arange(cnt) * (rig.Ts * e), reference=setup.r[::e][:cnt].copy(),
                        encoders=enc[b, :, :cnt], control_v=u_v[b, :cnt],
                        disturbance_v=d_v[b, :cnt], abort=abort, meta=meta)
