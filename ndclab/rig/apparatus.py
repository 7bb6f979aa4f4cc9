"""The virtual ECP Model 205: sampled-data loop with DAC, encoders, friction and safety limits."""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ndclab.rig._engine import Setup, execute, run_callback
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
    Disturbance,
    Imperfections,
    SafetyLimits,
    UnstableDesignWarning,
    draw_unit,
    plant_coulomb,
)
from ndclab.rig.run import Run
from ndclab.rig.trajectory import Trajectory
from ndclab.rig.zoh import loop_radius
from ndclab.validate import real_array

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
        if isinstance(self.Ts, bool):
            raise TypeError(f"Ts={self.Ts!r} must be positive: a real number, not a bool")
        if not isinstance(self.Ts, int | float):
            raise TypeError(f"Ts={self.Ts!r} must be a real number")
        if not (math.isfinite(self.Ts) and self.Ts > 0):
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
        v = real_array(control_v, "control_v")
        if speed_counts_s is not None:
            speed_counts_s = real_array(speed_counts_s, "speed_counts_s")
        torque = v / (KS * KC) * self.params.khw / KE
        lim = self.imperfections.drive_torque_limit_nm
        if lim is None:
            return torque
        w0 = self.imperfections.drive_no_load_speed_rad_s
        if w0 is None or speed_counts_s is None:
            return np.clip(torque, -lim, lim)
        try:
            w = np.broadcast_to(speed_counts_s, torque.shape) / KE
        except ValueError:
            raise ValueError(f"speed_counts_s of shape {speed_counts_s.shape} does not match "
                             f"control_v of shape {torque.shape}") from None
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
        return self._check_compiled(controller, None)

    def _check_compiled(self, controller: Controller, cc: CompiledController | None) -> bool:
        """`check_stability` of `cc`, this rig's compilation of `controller` (None: compile)."""
        if cc is None:
            cc = compile_controller(controller, self.Ts_control, self.params.n_disks)
        delay = self.imperfections.computation_delay
        # keyed on the compiled law itself, so that controllers holding arrays (state
        # feedback) are cached too
        key = (cc.Ac.shape, cc.Ac.tobytes(), cc.Bc.tobytes(), cc.Cc.tobytes(), cc.Dc.tobytes(),
               cc.open_loop, self.config, self.inertia, self.Ts_control, delay, self.weights)
        rho = _RADIUS_CACHE.get(key)
        if rho is None:
            rho = 0.0 if cc.open_loop else loop_radius(
                _nominal_plant(self.config, self.inertia, self.weights), cc, self.Ts_control,
                delay)
            if len(_RADIUS_CACHE) >= _RADIUS_CACHE_SIZE:
                _RADIUS_CACHE.clear()
            _RADIUS_CACHE[key] = rho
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
        if isinstance(controller, Callback):
            setup = Setup.make(self, trajectory, duration_s, disturbance, sample_every,
                               initial_counts, clamp)
            return run_callback(self, setup, controller)
        cc = compile_controller(controller, self.Ts_control, self.params.n_disks)
        self._check_compiled(controller, cc)
        setup = Setup.make(self, trajectory, duration_s, disturbance, sample_every,
                           initial_counts, clamp)
        return execute(self, setup, [self.params], [cc], [controller])[0]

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
        if isinstance(items, str) or not hasattr(items, "__iter__"):
            raise TypeError(f"items={items!r} must be a sequence of controllers or PlantParams")
        items = list(items)
        if not items:
            raise ValueError("items=[] must not be empty")
        setup = Setup.make(self, trajectory, duration_s, disturbance, sample_every,
                            initial_counts, clamp)
        n = self.params.n_disks
        if all(isinstance(p, PlantParams) for p in items):
            if controller is None or isinstance(controller, Callback):
                raise ValueError(f"controller={controller!r}: a batch of PlantParams needs one "
                                 "compiled controller")
            for p in items:
                if p.config != self.config:
                    raise ValueError(f"items: PlantParams config={p.config} differs from "
                                     f"{self.config=}")
            cc = compile_controller(controller, self.Ts_control, n)
            self._check_compiled(controller, cc)
            return execute(self, setup, items, [cc] * len(items), [controller] * len(items))
        if controller is not None:
            raise ValueError("give either controllers as items or PlantParams with `controller`")
        for k, c in enumerate(items):
            if isinstance(c, Callback):
                raise TypeError(f"items[{k}]={c!r}: Callback controllers cannot run in a batch")
            if not callable(getattr(c, "compile", None)):  # the Controller protocol, fast
                raise TypeError(f"items[{k}]={c!r} must be a controller (a PID, GeneralForm, "
                                "StateFeedback, OpenLoop), or every item a PlantParams")
        ccs = [compile_controller(c, self.Ts_control, n) for c in items]
        for c, cc in zip(items, ccs, strict=True):
            self._check_compiled(c, cc)
        return execute(self, setup, [self.params] * len(items), ccs, items)


@functools.lru_cache(maxsize=64)
def _nominal_plant(config: int, inertia: str, weights: tuple = ()) -> PlantParams:
    return mount_weights(manual_plant(config, inertia), weights)


#: spectral radius of the nominal sampled loop per (compiled controller, config, inertia, Ts,
#: delay, weights); large enough for a lab's batches (a sweep of a few thousand controllers)
_RADIUS_CACHE: dict[tuple, float] = {}
_RADIUS_CACHE_SIZE = 8192
