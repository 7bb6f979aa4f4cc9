"""The virtual ECP Model 205: sampled-data loop with DAC, encoders, friction and safety limits."""

from __future__ import annotations

import functools
import math
import threading
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field, fields, replace

import numpy as np
from numpy.typing import ArrayLike

from ndclab.rig import _kernels
from ndclab.rig.controllers import Callback, CompiledController, Controller, compile_controller
from ndclab.rig.ecp205 import (
    KC,
    KE,
    KS,
    PlantParams,
    UnitHardware,
    manual_plant,
    mount_weights,
    normalize_weights,
)
from ndclab.rig.hardware import (
    DISTURBANCE_NM_PER_V,
    Disturbance,
    Imperfections,
    SafetyLimits,
    UnstableDesignWarning,
    draw_unit,
    plant_coulomb,
)
from ndclab.rig.run import Abort, Run
from ndclab.rig.trajectory import Trajectory
from ndclab.rig.units import rad_to_counts
from ndclab.rig.zoh import loop_radius, zoh_plant

__all__ = [
    "Rig",
]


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
    hardware : UnitHardware
        The (drawn) physical parts of this apparatus, shared by its Plants #1-#3 (set
        automatically; ``ndclab.rig.NOMINAL_UNIT`` for ``unit=None``).
    params : PlantParams
        Plant #`config` assembled from `hardware`, with `weights` mounted (set
        automatically).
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
    hardware: UnitHardware = field(init=False, repr=False)
    params: PlantParams = field(init=False, repr=False)
    coulomb_nm: tuple[float, float, float] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if isinstance(self.Ts, bool) or not (isinstance(self.Ts, int | float)
                                             and math.isfinite(self.Ts) and self.Ts > 0):
            raise ValueError(f"Ts={self.Ts!r} must be positive")
        if isinstance(self.servo_multiple, bool) or not isinstance(self.servo_multiple, int):
            raise TypeError(f"servo_multiple={self.servo_multiple!r} must be an int")
        if self.servo_multiple < 1:
            raise ValueError(f"servo_multiple={self.servo_multiple!r} must be >= 1")
        unit = self.unit
        if unit is not None and (isinstance(unit, bool) or not isinstance(unit, int)):
            raise TypeError(f"unit={self.unit!r} must be an int or None")
        if unit is not None and unit < 0:
            raise ValueError(f"unit={unit!r} must be a non-negative int (or None)")
        if not isinstance(self.imperfections, Imperfections):
            raise TypeError(f"imperfections={self.imperfections!r} must be Imperfections")
        if not isinstance(self.limits, SafetyLimits):
            raise TypeError(f"limits={self.limits!r} must be SafetyLimits")
        object.__setattr__(self, "weights", normalize_weights(self.weights))
        hardware, f_coulomb = draw_unit(self.unit)
        params = mount_weights(hardware.plant(self.config, self.inertia), self.weights)
        fc = plant_coulomb(self.config, self.imperfections.coulomb_nm, f_coulomb)
        object.__setattr__(self, "hardware", hardware)
        object.__setattr__(self, "params", params)
        object.__setattr__(self, "coulomb_nm", tuple(float(f) for f in fc))

    @property
    def Ts_control(self) -> float:
        """Controller sampling period ``Ts * servo_multiple`` (s)."""
        return self.Ts * self.servo_multiple

    def drive_torque_nm(self, control_v: ArrayLike,
                        speed_counts_s: ArrayLike | None = None) -> np.ndarray:
        """Return the torque (N·m) the drive applies on disk 1 for logged efforts `control_v` (V).

        The A.1i gain chain, ``khw / (ke ks kc)`` N·m per volt of this apparatus, clipped at
        ``imperfections.drive_torque_limit_nm`` as the kernel does (before the amplifier lag,
        which is not applied here), and, with `speed_counts_s`, at the back-EMF limit of
        ``imperfections.drive_no_load_speed_rad_s``.

        Parameters
        ----------
        control_v : ArrayLike
            Control efforts (DAC volts) as logged in ``Run.control_v``, any shape.
        speed_counts_s : ArrayLike, optional
            Disk 1's speed (counts/s) at the same samples, for the back-EMF limit.

        Returns
        -------
        numpy.ndarray
            Drive torques (N·m), float array of the shape of `control_v`.

        Examples
        --------
        >>> r = Rig(config=1, imperfections=Imperfections(drive_torque_limit_nm=1.0))
        >>> r.drive_torque_nm([0.1, 5.0, -5.0]).round(4).tolist()
        [0.07, 1.0, -1.0]
        """
        v = np.asarray(control_v, dtype=float)
        torque = v / (KS * KC) * self.params.khw / KE
        lim = self.imperfections.drive_torque_limit_nm
        if lim is None:
            return torque
        w0 = self.imperfections.drive_no_load_speed_rad_s
        if w0 is None or speed_counts_s is None:
            return np.clip(torque, -lim, lim)
        w = np.broadcast_to(np.asarray(speed_counts_s, dtype=float), torque.shape) / KE
        motoring = torque * w > 0
        cap = np.where(motoring, lim * np.clip(1.0 - np.abs(w) / w0, 0.0, 1.0), lim)
        return np.clip(torque, -cap, cap)

    def check_stability(self, controller: Controller | Callback) -> bool:
        """Check that the sampled loop with the nominal linear model is stable; warn otherwise.

        The plant is the manual's model at this rig's inertia (no unit spread, no friction,
        no amplifier lag), ZOH-sampled at `Ts_control`, plus the computation delay if on.

        Parameters
        ----------
        controller : Controller or Callback
            The controller to check; a `Callback` is not checked (its law is unknown).

        Returns
        -------
        bool
            True if the spectral radius of the sampled loop is <= 1 (or the controller is
            open-loop or a `Callback`); False, after an `UnstableDesignWarning`, otherwise.

        Raises
        ------
        TypeError
            If `controller` is neither a `Controller` nor a `Callback`.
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
        controller: Controller | Callback,
        trajectory: Trajectory,
        *,
        duration_s: float | None = None,
        disturbance: Disturbance | None = None,
        sample_every: int = 1,
        initial_counts: Sequence[float] | None = None,
        clamp: Sequence[int] = (),
    ) -> Run:
        """Run one experiment and return its data (truncated at an abort).

        `controller` is a PID, GeneralForm, StateFeedback, OpenLoop or Callback;
        `initial_counts` sets initial disk positions; `clamp` holds disks fixed (e.g. for
        the §6.1i free-response identification). The rig is deterministic.
        An unstable design warns (`check_stability`) but still runs.

        Parameters
        ----------
        controller : Controller or Callback
            The control law, compiled at `Ts_control` (a `Callback` runs in a Python loop).
        trajectory : Trajectory
            The reference (counts), sampled every servo period `Ts`.
        duration_s : float or None
            Length of the experiment (s); None uses ``trajectory.duration_s``.
        disturbance : Disturbance or None
            Disturbance drive input (volts into the disturbance amplifier) on one disk; None
            for none.
        sample_every : int
            Keep every `sample_every`-th servo sample in the returned `Run` (>= 1).
        initial_counts : sequence of float or None
            Initial position (counts) of each of the `n_disks` disks; None starts at rest at 0.
        clamp : sequence of int
            Disks (1-based) held fixed for the whole run; their friction is switched off.

        Returns
        -------
        Run
            The logged signals; if a safety limit tripped, truncated at the abort, whose
            details are in ``Run.abort``.
        """
        self.check_stability(controller)
        setup = _Setup.make(self, trajectory, duration_s, disturbance, sample_every,
                            initial_counts, clamp)
        if isinstance(controller, Callback):
            return _run_callback(self, setup, controller)
        cc = compile_controller(controller, self.Ts_control, self.params.n_disks)
        return _execute(self, setup, [self.params], [cc], [controller])[0]

    def run_batch(
        self,
        items: Sequence[Controller] | Sequence[PlantParams],
        trajectory: Trajectory,
        *,
        controller: Controller | None = None,
        duration_s: float | None = None,
        disturbance: Disturbance | None = None,
        sample_every: int = 1,
        initial_counts: Sequence[float] | None = None,
        clamp: Sequence[int] = (),
    ) -> list[Run]:
        """Run many experiments in one numba call, spread over the CPU cores.

        `items` are controllers, or PlantParams run with the one `controller`. Returns one
        Run per item, in order. The other arguments are shared by every run, as in `run`.

        Parameters
        ----------
        items : sequence of Controller, or sequence of PlantParams
            Either the controllers to run on this rig (no `Callback`), or the parameter sets
            of apparatus of this rig's `config` (e.g. from `draw_unit`) to run with
            `controller`; must not be empty.
        trajectory : Trajectory
            The reference (counts), sampled every servo period `Ts`.
        controller : Controller or None
            The one controller of a batch of PlantParams; None (the default) when `items`
            are controllers.
        duration_s : float or None
            Length of each experiment (s); None uses ``trajectory.duration_s``.
        disturbance : Disturbance or None
            Disturbance drive input (volts into the disturbance amplifier) on one disk; None
            for none.
        sample_every : int
            Keep every `sample_every`-th servo sample in the returned runs (>= 1).
        initial_counts : sequence of float or None
            Initial position (counts) of each of the `n_disks` disks; None starts at rest at 0.
        clamp : sequence of int
            Disks (1-based) held fixed for the whole run; their friction is switched off.

        Returns
        -------
        list of Run
            One `Run` per item, in the order of `items`, each truncated at its own abort.

        Raises
        ------
        ValueError
            If `items` is empty, mixes controllers and PlantParams, has PlantParams of another
            config or without `controller`, or has controllers with `controller` given.
        TypeError
            If an item is a `Callback` (it cannot run in a batch).
        """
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
            cc = compile_controller(controller, self.Ts_control, n)
            return _execute(self, setup, items, [cc] * len(items), [controller] * len(items))
        if controller is not None:
            raise ValueError("give either controllers as items or PlantParams with `controller`")
        for c in items:
            if isinstance(c, Callback):
                raise TypeError("Callback controllers cannot run in a batch")
        for c in items:
            self.check_stability(c)
        ccs = [compile_controller(c, self.Ts_control, n) for c in items]
        return _execute(self, setup, [self.params] * len(items), ccs, items)


@functools.lru_cache(maxsize=256)
def _nominal_radius(controller: Controller, config: int, inertia: str, Ts: float,
                    delay: bool, weights: tuple = ()) -> float:
    cc = compile_controller(controller, Ts, config)
    if cc.open_loop:
        return 0.0
    return loop_radius(mount_weights(manual_plant(config, inertia), weights), cc, Ts, delay)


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


@dataclass(frozen=True, eq=False)
class _KernelArgs:
    """The arrays of ``_kernels.simulate_batch``, named, in the kernel's argument order.

    Leading dimension B (one row per run) unless noted; see the kernel for the layout.
    """

    Ad: np.ndarray  # (B, n, n) ZOH plant (with the amplifier lag state)
    Bu: np.ndarray  # (B, n) effort input
    Bt: np.ndarray  # (B, n, 3) torque inputs per disk
    pos: np.ndarray  # (3,) state index of each disk position
    vel: np.ndarray  # (3,) state index of each disk velocity
    n_disks: int
    x0: np.ndarray  # (B, n) initial plant state
    Ac: np.ndarray  # (B, nc, nc) controller
    Bc: np.ndarray  # (B, nc, 4)
    Cc: np.ndarray  # (B, nc)
    Dc: np.ndarray  # (B, 4)
    xc0: np.ndarray  # (B, nc)
    servo_multiple: int
    r: np.ndarray  # (n_steps,) reference (counts)
    u_ext: np.ndarray  # (1, n_steps) effort added to the controller output
    dist_series: np.ndarray  # (1, n_steps) disturbance drive (V)
    dist_disk: np.ndarray  # (B,) disk index of the disturbance drive
    pos_dist: np.ndarray  # (B, 3) position-dependent disturbance: amplitude, cycles/rev, phase
    coulomb: np.ndarray  # (B, 3) Coulomb friction (N·m)
    breakaway: np.ndarray  # (B, 3) static friction (N·m)
    cogging: np.ndarray  # (B, 3) cogging torque, ripple fraction, cycles/rev
    drive_nm: np.ndarray  # (B,) drive torque per effort unit through the gain chain
    dist_nm: np.ndarray  # (B,) disturbance-drive torque per volt
    flags: np.ndarray  # (4,) bool: DAC saturation, DAC quantization, encoders, delay
    limits: np.ndarray  # (4,) saturation ticks, speed, deflection, drive torque limit

    def astuple(self) -> tuple:
        """Return the fields in the kernel's positional order (no copies)."""
        return tuple(getattr(self, f.name) for f in fields(self))


def _pack(rig: Rig, setup: _Setup, plants, ccs, u_ext) -> _KernelArgs:
    """Arrays for `_kernels.simulate_batch` (one row per run)."""
    imp, lim = rig.imperfections, rig.limits
    B, nd = len(plants), plants[0].n_disks
    disc = [zoh_plant(p, imp.amp_lag_s, rig.Ts, setup.clamp) for p in plants]
    pos, vel = disc[0][3], disc[0][4]
    x0 = np.zeros((B, disc[0][0].shape[0]))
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
    sat_s = lim.max_saturation_s
    sat_ticks = 0 if sat_s is None else max(1, math.ceil(sat_s / rig.Ts))
    limits = np.array([sat_ticks,
                       np.inf if lim.max_speed_counts_s is None else lim.max_speed_counts_s,
                       np.inf if lim.max_deflection_counts is None else lim.max_deflection_counts,
                       np.inf if imp.drive_torque_limit_nm is None else imp.drive_torque_limit_nm,
                       np.inf if imp.drive_no_load_speed_rad_s is None
                       else rad_to_counts(imp.drive_no_load_speed_rad_s)])
    return _KernelArgs(
        Ad=np.stack([d[0] for d in disc]), Bu=np.stack([d[1] for d in disc]),
        Bt=np.stack([d[2] for d in disc]), pos=pos, vel=vel, n_disks=nd, x0=x0,
        Ac=Ac, Bc=Bc, Cc=Cc, Dc=Dc, xc0=xc0, servo_multiple=rig.servo_multiple,
        r=setup.r, u_ext=u_ext, dist_series=setup.dist_series.reshape(1, -1),
        dist_disk=np.full(B, 0 if dd is None else dd.disk - 1, dtype=np.int64),
        pos_dist=pos_dist, coulomb=fc, breakaway=fc * imp.breakaway_ratio,
        cogging=np.tile([imp.cogging_nm, imp.ripple_fraction, imp.cogging_cycles_per_rev],
                        (B, 1)),
        drive_nm=np.array([p.khw / KE for p in plants]),
        dist_nm=np.full(B, DISTURBANCE_NM_PER_V),
        flags=np.array([imp.dac_saturation, imp.dac_quantization, imp.encoder_quantization,
                        imp.computation_delay], dtype=np.bool_),
        limits=limits)


def _outputs(B: int, n: int, every: int):
    m = -(-n // every)
    z = np.zeros
    return z((B, 3, m)), z((B, m)), z((B, m)), z((B, 5)), z((B, 6))


_PARALLEL_LOCK = threading.Lock()


def _execute(rig: Rig, setup: _Setup, plants, ccs, controllers) -> list[Run]:
    n = setup.r.shape[0]
    args = _pack(rig, setup, plants, ccs, np.zeros((1, n)))  # u_ext: one shared zero row
    outs = _outputs(len(plants), n, setup.sample_every)
    # a batch spreads its runs over the cores; a single run stays on one core
    with np.errstate(all="ignore"):
        if len(plants) > 1:
            # numba's parallel region is not re-entrant under every threading layer (the
            # 'workqueue' layer aborts the process on concurrent launches): one at a time
            with _PARALLEL_LOCK:
                _kernels.simulate_batch_parallel(*args.astuple(), setup.sample_every, *outs)
        else:
            _kernels.simulate_batch(*args.astuple(), setup.sample_every, *outs)
    return [_make_run(rig, setup, outs, b, plants[b], controllers[b]) for b in range(len(plants))]


def _run_callback(rig: Rig, setup: _Setup, controller: Callback) -> Run:
    n, m = setup.r.shape[0], rig.servo_multiple
    cc = CompiledController(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros(0), np.zeros(4),
                            np.zeros(0, dtype=np.int64), True)
    args = _pack(rig, setup, [rig.params], [cc], np.zeros((1, n)))
    full = _outputs(1, n, 1)
    x0, pos, quant = args.x0, args.pos, rig.imperfections.encoder_quantization
    nd = rig.params.n_disks
    k = 0
    bad = None  # the callback's non-finite return value, if any
    while k < n:
        seg = slice(k, min(k + m, n))
        th = np.zeros(3)
        th[:nd] = x0[0, pos[:nd]]
        y = np.floor(th + 0.5) if quant else th
        u = _effort(controller.fn(k * rig.Ts, float(setup.r[k]), y), k * rig.Ts)
        if not math.isfinite(u):
            bad, u = u, 1e300  # the kernel turns it into a divergence abort
        # x0, xc0 and the carry row are updated in place by the kernel: the next segment
        # continues from where this one stopped
        seg_args = replace(args, r=setup.r[seg], u_ext=np.full((1, seg.stop - k), u),
                           dist_series=setup.dist_series[seg].reshape(1, -1))
        outs = _outputs(1, seg.stop - k, 1)
        outs = (*outs[:4], full[4])
        with np.errstate(all="ignore"):
            _kernels.simulate_batch(*seg_args.astuple(), 1, *outs)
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
    run = _make_run(rig, setup, dec, 0, rig.params, controller)
    if bad is not None and run.abort is not None:
        msg = (f"Abort Control: the Callback controller returned {bad} (not a finite effort) at "
               f"t = {run.abort.time_s:.6g} s")
        run = replace(run, abort=replace(run.abort, value=bad, disk=None, message=msg))
    return run


def _effort(out, t: float) -> float:
    try:
        return float(out)
    except (TypeError, ValueError):
        raise TypeError(f"the Callback controller returned {out!r} at t = {t:.6g} s; it must "
                        "return the control effort as a real number") from None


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
