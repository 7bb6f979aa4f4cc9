"""Bad input to every public callable of ``ndclab.rig`` (issue #15): a table of cases.

Each case calls one public function, class or method with valid keyword arguments except for
one parameter, which gets a bad value: a wrong type (a string number, None, a list where a
scalar is wanted, a bool where an int is wanted), NaN or inf, a wrong sign or zero, a wrong
shape, an empty sequence or an out-of-range int. The call must raise the expected exception
(TypeError for a bad type, ValueError for a bad value) from ndclab's own code (not deep inside
numpy, scipy or LAPACK), with a message that names the parameter and, for a scalar, shows
the value (``Ts='1' must be a real number``).

Conventions of the table:

* A parameter that takes one of a few strings (``inertia``, ``derivative``, ``method``,
  ``scale``...) raises ValueError listing the choices for any other value, None included.
* A required sampling period given as None is a missing value: ValueError (``Ts=None: the
  sampling period must be given``), as before.
* Element-wise unit conversions (``counts_to_rad``, ``Rig.drive_torque_nm``) propagate NaN
  like numpy; only the type of their input is checked.
* `SAYS` lists the few parameters whose message names them by the signal they hold
  (``signal='speed' is unknown`` for a bad element of `signals`).

Every public callable of the room is in the table or in `EXEMPT`, with a reason
(`test_every_public_callable_is_covered`); every valid call succeeds
(`test_valid_calls_succeed`), so that no case passes because its valid call is broken.
"""

from __future__ import annotations

import importlib
import inspect
import re
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import control
import numpy as np
import pytest
from bad_input_table import check_covered, public_callables
from matplotlib.figure import Figure

import ndclab.rig as rig
from ndclab.rig import controllers as ctl
from ndclab.rig import ecp205, hardware, plots, reference_loop, signals, trajectory, units, zoh
from ndclab.rig.apparatus import Rig
from ndclab.rig.run import Run, read_ecp_export

NAN, INF = float("nan"), float("inf")

# --- cheap valid arguments, built once ---------------------------------------------------------

P1, P2 = ecp205.manual_plant(1), ecp205.manual_plant(2)
RIG1 = Rig(config=1)
IDEAL = Rig(config=1, imperfections=hardware.Imperfections.ideal())
PIDC = ctl.PID(kp=0.1, kd=0.003)
CC = PIDC.compile(0.001)
TRAJ = trajectory.step(100, dwell_s=0.01)
SWEEP = trajectory.sweep(100, 1.0, 10.0, 1.0)
_T = np.arange(5) * 0.01
RUN = Run(_T, np.ones(5), np.zeros((3, 5)), np.zeros(5), np.zeros(5), meta={"trajectory": SWEEP})
TMP = Path(tempfile.mkdtemp(prefix="ndclab-bad-input-"))
CSV = RUN.to_csv(TMP / "run.csv")
ECP_FILE = Path(__file__).resolve().parents[1] / "data" / "ecp_step_pd_underdamped.txt"
AX = Figure().add_subplot()
AXES = Figure().subplots(2)
G = control.tf([1.0], [1.0, 1.0])


def _returns_none(t, r, y):
    return None


# --- bad values ---------------------------------------------------------------------------------

#: a real scalar
REAL = [("1", TypeError), (None, TypeError), ([1.0], TypeError), (True, TypeError),
        (NAN, ValueError), (INF, ValueError), (-INF, ValueError)]
POSITIVE = [*REAL, (0.0, ValueError), (-1.0, ValueError)]
NONNEG = [*REAL, (-1.0, ValueError)]
#: a sampling period that must be given: None is a missing value (ValueError, "Ts=None")
PERIOD = [*[(v, e) for v, e in POSITIVE if v is not None], (None, ValueError)]
#: an int in 1..3 (config, encoder, disk)
ONE_TO_THREE = [(0, ValueError), (4, ValueError), (True, TypeError), ("1", TypeError),
                (1.0, TypeError), (None, TypeError)]
#: an int >= 1 (repetitions, servo_multiple, sample_every)
COUNT = [(0, ValueError), (-1, ValueError), (1.5, TypeError), (True, TypeError),
         ("2", TypeError), (None, TypeError)]
#: True or False
FLAG = [("False", TypeError), (None, TypeError), (1, TypeError)]
#: one of a few strings
CHOICE = [("bogus", ValueError), (None, ValueError)]
#: array_like of reals
ARRAY = [("abc", TypeError), (None, TypeError), (object(), TypeError)]


def no_none(bads):
    """The bad values of `bads` except None (for parameters where None means a default)."""
    return [(v, e) for v, e in bads if v is not None]


@dataclass(frozen=True)
class Case:
    """``func(**{**valid, param: bad})`` raises `exc` with a message matching `match`."""

    func: Callable
    valid: dict
    param: str
    bad: Any
    exc: type[Exception]
    match: str | None = None  # default: the parameter's name as a word
    label: str | None = None
    marks: tuple = field(default=())

    @property
    def key(self) -> str:
        mod = self.func.__module__.rsplit(".", 1)[-1]
        return f"{mod}.{self.func.__qualname__}"

    @property
    def says(self) -> str:
        return SAYS.get((self.key, self.param), self.param)

    @property
    def regex(self) -> str:
        return self.match or rf"\b{re.escape(self.says)}\b"

    @property
    def id(self) -> str:
        return f"{self.key}-{self.param}-{self.label or _label(self.bad)}"


def _label(v: Any) -> str:
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, float | int | bool) or v is None:
        return repr(v)
    if isinstance(v, np.ndarray):
        bad = "nan-" if np.isnan(v).any() else "inf-" if np.isinf(v).any() else ""
        return f"{bad}array{v.shape}"
    if isinstance(v, list | tuple):
        inner = ",".join(_label(x) for x in v)
        return ("[{}]" if isinstance(v, list) else "({})").format(inner)[:32]
    return type(v).__name__


def cases(func, valid, param, bads, match=None):
    return [Case(func, valid, param, v, e, match) for v, e in bads]


#: (callable key, parameter) -> the word the message names it by
SAYS = {
    ("signals.signal_label", "name"): "signal",
    ("run.Run.signal", "name"): "signal",
    ("plots.plot_time", "signals"): "signal",
    ("plots.plot_sweep", "signals"): "signal",
    ("run.Run.plot", "signals"): "signal",
}

# --- the table ----------------------------------------------------------------------------------

_pid = dict(kp=0.1, kd=0.003)
_gf = dict(R=[1.0, -0.5], S=[0.1], T=[0.1])
_gfc = dict(S_s=[0.1, 1.0], R_s=[0.001, 1.0], T_s=[1.0], Ts=0.001)
_plant = dict(config=2, J1=0.01, J2=0.01, k1=1.0)
_run = dict(controller=PIDC, trajectory=TRAJ)
_zoh = dict(params=P2, amp_lag_s=0.0, Ts=0.001)
_loop = dict(params=P1, cc=CC, Ts=0.001, delay=False)
_sim = dict(rig=IDEAL, controller=PIDC, trajectory=TRAJ)
_rs = dict(run=RUN, signals="enc1", ax=AX)

TABLE: list[Case] = [
    # units
    *[c for f, p in ((units.counts_to_rad, "counts"), (units.rad_to_counts, "rad"),
                     (units.counts_to_deg, "counts"), (units.deg_to_counts, "deg"))
      for c in cases(f, {p: [1.0, 2.0]}, p, [*ARRAY, ([1j], TypeError)])],
    # signals
    *cases(signals.signal_label, dict(name="enc1"), "name", [("speed", ValueError),
                                                             (None, ValueError)]),
    # ecp205
    *cases(ecp205.PlantParams, _plant, "config", [*ONE_TO_THREE, (2.0, TypeError)]),
    *cases(ecp205.PlantParams, _plant, "J1", POSITIVE),
    *cases(ecp205.PlantParams, _plant, "k1", POSITIVE),
    *cases(ecp205.PlantParams, _plant, "c1", NONNEG),
    *cases(ecp205.PlantParams, _plant, "khw", POSITIVE),
    *cases(ecp205.PlantParams, _plant, "J3", [(0.01, ValueError)]),
    *cases(P2.with_weights, dict(disk=1, n=2, radius_m=0.05), "disk", ONE_TO_THREE[1:]),
    *cases(P2.with_weights, dict(disk=1, n=2, radius_m=0.05), "n", COUNT[1:]),
    *cases(P2.with_weights, dict(disk=1, n=2, radius_m=0.05), "radius_m", NONNEG),
    *cases(ecp205.brass_weight_inertia, dict(n=2, radius_m=0.05), "n", COUNT[1:]),
    *cases(ecp205.brass_weight_inertia, dict(n=2, radius_m=0.05), "radius_m", NONNEG),
    *cases(ecp205.manual_plant, dict(config=2), "config", [*ONE_TO_THREE, (2.0, TypeError)]),
    *cases(ecp205.manual_plant, dict(config=2), "inertia", CHOICE),
    *cases(ecp205.manual_plant, dict(config=3), "inertia", [("half", ValueError)]),
    *[c for p in ("J_disk", "c_disk", "k_shaft")
      for c in cases(ecp205.UnitHardware, {}, p,
                     [*ARRAY, (("1", "2", "3"), TypeError), ((1.0, 2.0, 3.0, 4.0), ValueError),
                      ((), ValueError), ((NAN, 1.0, 1.0), ValueError),
                      ((-1.0, 1.0, 1.0), ValueError)])],
    *cases(ecp205.UnitHardware, {}, "J_disk", [((0.0, 1.0, 1.0), ValueError)]),
    *cases(ecp205.UnitHardware, {}, "khw", POSITIVE),
    *cases(ecp205.NOMINAL_UNIT.plant, dict(config=2), "config", ONE_TO_THREE),
    *cases(ecp205.NOMINAL_UNIT.plant, dict(config=2), "inertia", CHOICE),
    *cases(ecp205.normalize_weights, dict(weights=[(1, 2, 0.05)]), "weights",
           [(5, TypeError), ([(1, 2)], ValueError), ([5], TypeError), ("abc", TypeError)]),
    *cases(ecp205.mount_weights, dict(params=P2, weights=[(1, 2, 0.05)]), "params",
           [("P2", TypeError), (None, TypeError)]),
    *cases(ecp205.mount_weights, dict(params=P2, weights=[(1, 2, 0.05)]), "weights",
           [(5, TypeError), ([(1, 2)], ValueError), ([(3, 2, 0.05)], ValueError),
            ([(1, -2, 0.05)], ValueError), ([(1, 2, "x")], TypeError),
            ([(1, 2, NAN)], ValueError)]),
    *cases(ecp205.plant_matrices, dict(params=P2), "params", [("P2", TypeError), (None, TypeError),
                                                             (2, TypeError)]),
    *cases(ecp205.plant_ss, dict(params=P2), "params", [("P2", TypeError), (None, TypeError)]),
    *cases(ecp205.plant_tf_modal, dict(config=2), "config", [*ONE_TO_THREE, (2.0, TypeError)]),
    # hardware
    *[c for p in ("dac_saturation", "dac_quantization", "encoder_quantization",
                  "computation_delay")
      for c in cases(hardware.Imperfections, {}, p, FLAG)],
    *cases(hardware.Imperfections, {}, "coulomb_nm",
           [*ARRAY, ((0.001, 0.002), ValueError), ((NAN, 0.0, 0.0), ValueError),
            (-0.001, ValueError)]),
    *[c for p in ("cogging_nm", "ripple_fraction", "amp_lag_s", "cogging_cycles_per_rev")
      for c in cases(hardware.Imperfections, {}, p, NONNEG)],
    *cases(hardware.Imperfections, {}, "breakaway_ratio", [*NONNEG, (0.5, ValueError)]),
    *cases(hardware.Imperfections, {}, "drive_torque_limit_nm", no_none(POSITIVE)),
    *cases(hardware.Imperfections, {}, "drive_no_load_speed_rad_s", no_none(POSITIVE)),
    *cases(hardware.Imperfections, dict(drive_torque_limit_nm=None),
           "drive_no_load_speed_rad_s", [(10.0, ValueError)]),
    *[c for p in ("max_saturation_s", "max_speed_counts_s", "max_deflection_counts")
      for c in cases(hardware.SafetyLimits, {}, p, no_none(POSITIVE))],
    *cases(hardware.Disturbance, {}, "disk", ONE_TO_THREE),
    *[c for p in ("volts", "amplitude_v", "freq_hz", "cycles_per_rev", "phase_rad")
      for c in cases(hardware.Disturbance, {}, p, REAL)],
    *cases(hardware.Disturbance, {}, "trajectory", [("step", TypeError), (5, TypeError)]),
    *cases(hardware.draw_unit, dict(unit=3), "unit",
           [(-1, ValueError), (1.5, TypeError), (True, TypeError), ("3", TypeError)]),
    *cases(hardware.plant_coulomb, dict(config=2, coulomb_nm=(0.001, 0.002, 0.002),
                                        factor=np.ones(3)), "config", ONE_TO_THREE),
    *[c for p in ("coulomb_nm", "factor")
      for c in cases(hardware.plant_coulomb, dict(config=2, coulomb_nm=(0.001, 0.002, 0.002),
                                                  factor=np.ones(3)), p,
                     [*ARRAY, ((1.0, 1.0), ValueError), ((NAN, 1.0, 1.0), ValueError),
                      ((-1.0, 1.0, 1.0), ValueError)])],
    # trajectory
    *cases(trajectory.Trajectory, dict(kind="dwell", duration_s=1.0), "kind", CHOICE),
    *cases(trajectory.Trajectory, dict(kind="dwell", duration_s=1.0), "duration_s", POSITIVE),
    *[c for p in ("amplitude", "f0_hz", "f1_hz", "dwell_s", "width_s", "rate")
      for c in cases(trajectory.Trajectory, dict(kind="dwell", duration_s=1.0), p,
                     REAL if p == "amplitude" else NONNEG)],
    *cases(trajectory.Trajectory, dict(kind="dwell", duration_s=1.0), "log", FLAG),
    *cases(trajectory.Trajectory, dict(kind="step", duration_s=2.0, dwell_s=1.0),
           "repetitions", COUNT),
    *cases(trajectory.Trajectory, dict(kind="step", duration_s=2.0, dwell_s=1.0),
           "duration_s", [(3.0, ValueError)]),
    *cases(TRAJ.sample, dict(t=[0.0, 0.01]), "t", [*ARRAY, ([NAN], ValueError),
                                                  ([INF], ValueError)]),
    *cases(SWEEP.frequency_hz, dict(t=[0.0, 0.5]), "t", [*ARRAY, ([NAN], ValueError)]),
    *cases(trajectory.step, dict(amplitude=100), "amplitude", REAL),
    *cases(trajectory.step, dict(amplitude=100), "dwell_s", POSITIVE),
    *cases(trajectory.step, dict(amplitude=100), "repetitions", COUNT),
    *cases(trajectory.step, dict(amplitude=100), "counts", FLAG),
    *cases(trajectory.ramp, dict(amplitude=100, rate=1000), "amplitude", REAL),
    *cases(trajectory.ramp, dict(amplitude=100, rate=1000), "rate", POSITIVE),
    *cases(trajectory.ramp, dict(amplitude=100, rate=1000), "dwell_s", NONNEG),
    *cases(trajectory.ramp, dict(amplitude=100, rate=1000), "repetitions", COUNT),
    *cases(trajectory.ramp, dict(amplitude=100, rate=1000), "counts", FLAG),
    *cases(trajectory.ramp, dict(amplitude=100, rate=1000, dwell_s=0.0), "amplitude",
           [(0.0, ValueError)]),
    *cases(trajectory.sine, dict(amplitude=100, freq_hz=1.0, duration_s=1.0), "amplitude", REAL),
    *cases(trajectory.sine, dict(amplitude=100, freq_hz=1.0, duration_s=1.0), "freq_hz",
           POSITIVE),
    *cases(trajectory.sine, dict(amplitude=100, freq_hz=1.0, duration_s=1.0), "duration_s",
           POSITIVE),
    *cases(trajectory.sine, dict(amplitude=100, freq_hz=1.0, duration_s=1.0), "counts", FLAG),
    *cases(trajectory.sweep, dict(amplitude=100, f0_hz=0.1, f1_hz=10.0, duration_s=1.0),
           "amplitude", REAL),
    *cases(trajectory.sweep, dict(amplitude=100, f0_hz=0.1, f1_hz=10.0, duration_s=1.0),
           "f0_hz", NONNEG),
    *cases(trajectory.sweep, dict(amplitude=100, f0_hz=0.1, f1_hz=10.0, duration_s=1.0,
                                  log=True), "f0_hz", [(0.0, ValueError)]),
    *cases(trajectory.sweep, dict(amplitude=100, f0_hz=0.1, f1_hz=10.0, duration_s=1.0),
           "f1_hz", POSITIVE),
    *cases(trajectory.sweep, dict(amplitude=100, f0_hz=0.1, f1_hz=10.0, duration_s=1.0),
           "duration_s", POSITIVE),
    *cases(trajectory.sweep, dict(amplitude=100, f0_hz=0.1, f1_hz=10.0, duration_s=1.0),
           "log", FLAG),
    *cases(trajectory.sweep, dict(amplitude=100, f0_hz=0.1, f1_hz=10.0, duration_s=1.0),
           "counts", FLAG),
    *cases(trajectory.impulse, dict(amplitude=100, width_s=0.01), "amplitude", REAL),
    *cases(trajectory.impulse, dict(amplitude=100, width_s=0.01), "width_s", POSITIVE),
    *cases(trajectory.impulse, dict(amplitude=100, width_s=0.01), "dwell_s", NONNEG),
    *cases(trajectory.impulse, dict(amplitude=100, width_s=0.01), "counts", FLAG),
    *cases(trajectory.dwell, dict(duration_s=1.0), "duration_s", POSITIVE),
    # controllers
    *[c for p in ("kp", "ki", "kd") for c in cases(ctl.PID, _pid, p, REAL)],
    *cases(ctl.PID, _pid, "derivative", CHOICE),
    *cases(ctl.PID, _pid, "Ts", no_none(POSITIVE)),
    *cases(ctl.PID, _pid, "encoder", ONE_TO_THREE),
    *[c for f in (PIDC.compile, ctl.GeneralForm(**_gf).compile, ctl.OpenLoop().compile,
                  ctl.StateFeedback(K=[0.1, 0.01]).compile)
      for c in [*cases(f, dict(Ts=0.001, n_disks=1), "Ts", PERIOD),
                *cases(f, dict(Ts=0.001, n_disks=1), "n_disks", ONE_TO_THREE)]],
    *cases(ctl.PID(kp=0.1, Ts=0.002).compile, dict(Ts=0.002), "Ts", [(0.003, ValueError)]),
    *cases(ctl.StateFeedback(K=[0.1, 0.01]).compile, dict(Ts=0.001, n_disks=1), "n_disks",
           [(2, ValueError)]),
    *[c for p in ("R", "S", "T")
      for c in cases(ctl.GeneralForm, _gf, p,
                     [*ARRAY, ("1", TypeError), ([], ValueError), ([NAN], ValueError),
                      ([INF], ValueError), ([[1.0, 2.0]], ValueError),
                      ([1.0] * 9, ValueError)])],
    *cases(ctl.GeneralForm, _gf, "R", [([0.0, 1.0], ValueError)]),
    *cases(ctl.GeneralForm, _gf, "Ts", no_none(POSITIVE)),
    *cases(ctl.GeneralForm, _gf, "encoder", ONE_TO_THREE),
    *cases(ctl.StateFeedback, dict(K=[0.1, 0.01]), "K",
           [*ARRAY, ([], ValueError), ([0.1, 0.2, 0.3], ValueError), ([NAN, 0.1], ValueError)]),
    *cases(ctl.StateFeedback, dict(K=[0.1, 0.01]), "kpf", REAL),
    *cases(ctl.StateFeedback, dict(K=[0.1, 0.01]), "Ts", no_none(POSITIVE)),
    *cases(ctl.OpenLoop, {}, "volts", FLAG),
    *cases(ctl.OpenLoop, {}, "gain", REAL),
    *cases(ctl.Callback, dict(fn=_returns_none), "fn", [(5, TypeError), (None, TypeError)]),
    *cases(CC.to_ss, dict(Ts=0.001), "Ts", PERIOD),
    *cases(CC.initial_state, dict(y0=np.zeros(3)), "y0",
           [*ARRAY, (np.zeros(2), ValueError), ([NAN, 0.0, 0.0], ValueError)]),
    *[c for p in ("S_s", "R_s", "T_s")
      for c in cases(ctl.general_form_from_continuous, _gfc, p,
                     [*ARRAY, ([], ValueError), ([NAN], ValueError)])],
    *cases(ctl.general_form_from_continuous, _gfc, "R_s", [([0.0, 0.0], ValueError)]),
    *cases(ctl.general_form_from_continuous, _gfc, "S_s", [([1.0, 1.0, 1.0], ValueError)]),
    *cases(ctl.general_form_from_continuous, _gfc, "Ts", PERIOD),
    *cases(ctl.general_form_from_continuous, _gfc, "method", CHOICE),
    *cases(ctl.general_form_from_continuous, _gfc, "encoder", ONE_TO_THREE),
    *cases(ctl.compile_controller, dict(controller=PIDC, Ts=0.001, n_disks=1), "controller",
           [(object(), TypeError), (None, TypeError), (ctl.PID(kp=0.1, encoder=2), ValueError),
            (ctl.Callback(_returns_none), TypeError)]),
    *cases(ctl.compile_controller, dict(controller=PIDC, Ts=0.001, n_disks=1), "Ts", PERIOD),
    *cases(ctl.compile_controller, dict(controller=PIDC, Ts=0.001, n_disks=1), "n_disks",
           ONE_TO_THREE),
    # zoh
    *cases(zoh.zoh_plant, _zoh, "params", [("P2", TypeError), (None, TypeError)]),
    *cases(zoh.zoh_plant, _zoh, "amp_lag_s", NONNEG),
    *cases(zoh.zoh_plant, _zoh, "Ts", PERIOD),
    *cases(zoh.zoh_plant, _zoh, "clamp", [(1, TypeError), ((3,), ValueError), ((0,), ValueError),
                                          ((True,), TypeError), ((1.0,), TypeError),
                                          ("1", TypeError)]),
    *cases(zoh.loop_radius, _loop, "params", [("P1", TypeError), (None, TypeError)]),
    *cases(zoh.loop_radius, _loop, "cc", [(PIDC, TypeError), (None, TypeError)]),
    *cases(zoh.loop_radius, _loop, "Ts", PERIOD),
    *cases(zoh.loop_radius, _loop, "delay", FLAG),
    *cases(zoh.loop_radius, _loop, "amp_lag_s", NONNEG),
    # apparatus
    *cases(Rig, {}, "config", ONE_TO_THREE),
    *cases(Rig, {}, "inertia", CHOICE),
    *cases(Rig, dict(config=3), "inertia", [("double", ValueError)]),
    *cases(Rig, {}, "unit", [(-1, ValueError), (1.5, TypeError), (True, TypeError),
                             ("42", TypeError)]),
    *cases(Rig, {}, "weights", [(5, TypeError), ([(1, 2)], ValueError), ([(3, 1, 0.05)],
                                ValueError), ([(1, 2, "x")], TypeError), ([(1, 2, -0.1)],
                                ValueError), ([(True, 2, 0.05)], TypeError)]),
    *cases(Rig, {}, "Ts", POSITIVE),
    *cases(Rig, {}, "servo_multiple", COUNT),
    *cases(Rig, {}, "imperfections", [(None, TypeError), ("ideal", TypeError)]),
    *cases(Rig, {}, "limits", [(None, TypeError), ({}, TypeError)]),
    *cases(RIG1.drive_torque_nm, dict(control_v=[1.0]), "control_v", ARRAY),
    *cases(RIG1.drive_torque_nm, dict(control_v=[1.0], speed_counts_s=[0.0]), "speed_counts_s",
           [("abc", TypeError), (object(), TypeError)]),
    *cases(Rig(config=1, imperfections=hardware.Imperfections(drive_no_load_speed_rad_s=100.0))
           .drive_torque_nm, dict(control_v=[1.0, 2.0], speed_counts_s=[0.0, 1.0]),
           "speed_counts_s", [([0.0, 1.0, 2.0], ValueError)]),
    *cases(RIG1.check_stability, dict(controller=PIDC), "controller",
           [(object(), TypeError), (None, TypeError), (ctl.PID(kp=0.1, encoder=2), ValueError)]),
    *cases(RIG1.run, _run, "controller",
           [(object(), TypeError), (None, TypeError), (ctl.PID(kp=0.1, encoder=3), ValueError)]),
    Case(RIG1.run, _run, "controller", ctl.Callback(_returns_none), TypeError,
         r"the Callback controller returned None", label="Callback-returns-None"),
    *cases(RIG1.run, _run, "trajectory", [("step", TypeError), (None, TypeError)]),
    *cases(RIG1.run, _run, "duration_s", no_none(POSITIVE)),
    *cases(RIG1.run, _run, "disturbance", [("x", TypeError), (hardware.Disturbance(disk=3),
                                                              ValueError)]),
    *cases(RIG1.run, _run, "sample_every", no_none(COUNT)),
    *cases(RIG1.run, _run, "initial_counts", [*no_none(ARRAY), ([0.0, 0.0], ValueError),
                                              ([NAN], ValueError), ([], ValueError)]),
    *cases(RIG1.run, _run, "clamp", [(1, TypeError), ("1", TypeError), ([2], ValueError),
                                     ([0], ValueError), ([1.5], TypeError), ([True], TypeError),
                                     (None, TypeError)]),
    *cases(RIG1.run_batch, dict(items=[PIDC], trajectory=TRAJ), "items",
           [(5, TypeError), ([], ValueError), ([ctl.Callback(_returns_none)], TypeError),
            ([PIDC, P1], TypeError), ([object()], TypeError)]),
    *cases(RIG1.run_batch, dict(items=[P1], trajectory=TRAJ, controller=PIDC), "items",
           [([P2], ValueError)]),
    *cases(RIG1.run_batch, dict(items=[P1], trajectory=TRAJ, controller=PIDC), "controller",
           [(None, ValueError), (ctl.Callback(_returns_none), ValueError),
            (object(), TypeError)]),
    *cases(RIG1.run_batch, dict(items=[PIDC], trajectory=TRAJ), "controller",
           [(PIDC, ValueError)]),
    *cases(RIG1.run_batch, dict(items=[PIDC], trajectory=TRAJ), "trajectory",
           [("step", TypeError)]),
    *cases(RIG1.run_batch, dict(items=[PIDC], trajectory=TRAJ), "duration_s",
           [(NAN, ValueError), ("1", TypeError), (True, TypeError)]),
    *cases(RIG1.run_batch, dict(items=[PIDC], trajectory=TRAJ), "sample_every",
           [(0, ValueError)]),
    *cases(RIG1.run_batch, dict(items=[PIDC], trajectory=TRAJ), "clamp", [([2], ValueError)]),
    # reference_loop
    *cases(reference_loop.closed_loop, dict(rig=IDEAL, controller=PIDC), "rig",
           [("rig", TypeError), (None, TypeError), (RIG1, ValueError)]),
    *cases(reference_loop.closed_loop, dict(rig=IDEAL, controller=PIDC), "controller",
           [(object(), TypeError), (ctl.Callback(_returns_none), TypeError)]),
    *cases(reference_loop.simulate_python_control, _sim, "rig", [(RIG1, ValueError),
                                                                 ("rig", TypeError)]),
    *cases(reference_loop.simulate_python_control, _sim, "trajectory",
           [("step", TypeError), (None, TypeError)]),
    *cases(reference_loop.simulate_python_control, _sim, "duration_s", no_none(POSITIVE)),
    *cases(reference_loop.simulate_python_control, _sim, "method", CHOICE),
    # run
    *[c for p in ("t", "reference", "control_v", "disturbance_v")
      for c in cases(Run, dict(t=_T, reference=np.ones(5), encoders=np.zeros((3, 5)),
                               control_v=np.zeros(5), disturbance_v=np.zeros(5)), p,
                     [*ARRAY, (np.zeros((5, 1)), ValueError), (np.full(5, NAN), ValueError),
                      (np.zeros(4), ValueError)])],
    *cases(Run, dict(t=_T, reference=np.ones(5), encoders=np.zeros((3, 5)), control_v=np.zeros(5),
                     disturbance_v=np.zeros(5)), "t", [([], ValueError), (_T[::-1], ValueError)]),
    *cases(Run, dict(t=_T, reference=np.ones(5), encoders=np.zeros((3, 5)), control_v=np.zeros(5),
                     disturbance_v=np.zeros(5)), "encoders",
           [*ARRAY, (np.zeros((2, 5)), ValueError), (np.zeros(5), ValueError),
            (np.full((3, 5), INF), ValueError)]),
    *cases(Run, dict(t=_T, reference=np.ones(5), encoders=np.zeros((3, 5)), control_v=np.zeros(5),
                     disturbance_v=np.zeros(5)), "abort", [("x", TypeError)]),
    *cases(Run, dict(t=_T, reference=np.ones(5), encoders=np.zeros((3, 5)), control_v=np.zeros(5),
                     disturbance_v=np.zeros(5)), "meta", [(5, TypeError), (None, TypeError)]),
    *cases(RUN.enc, dict(i=1), "i", ONE_TO_THREE),
    *cases(RUN.signal, dict(name="enc1"), "name", [("speed", ValueError), (None, TypeError),
                                                   (1, TypeError)]),
    *cases(RUN.plot, dict(ax=AX), "signals", [([], ValueError), (["speed"], ValueError)]),
    *cases(RUN.plot, dict(ax=AX), "xaxis", CHOICE),
    *cases(RUN.plot, dict(ax=AX), "scale", [("db", ValueError)]),
    *cases(RUN.plot, dict(ax=AX, xaxis="frequency"), "scale", CHOICE),
    *cases(RUN.to_csv, dict(path=TMP / "out.csv"), "path", [(None, TypeError), (5, TypeError)]),
    *cases(Run.from_csv, dict(path=CSV), "path", [(None, TypeError), (5, TypeError)]),
    *cases(read_ecp_export, dict(path=ECP_FILE), "path", [(None, TypeError), (5, TypeError)]),
    *cases(read_ecp_export, dict(path=ECP_FILE), "Ts", no_none(POSITIVE)),
    *cases(read_ecp_export, dict(path=ECP_FILE), "servo_Ts", no_none(POSITIVE)),
    *cases(read_ecp_export, dict(path=ECP_FILE), "sample_every", no_none(COUNT)),
    *cases(read_ecp_export, dict(path=ECP_FILE, sample_every=5), "Ts", [(0.001, ValueError)]),
    *cases(read_ecp_export, dict(path=ECP_FILE), "require",
           [("speed", ValueError), (5, TypeError), ([None], TypeError)]),
    # plots
    *cases(plots.plot_time, _rs, "run", [("run", TypeError), (None, TypeError)]),
    *cases(plots.plot_time, _rs, "signals", [([], ValueError), (["speed"], ValueError),
                                             (None, TypeError), (5, TypeError)]),
    *cases(plots.plot_time, _rs, "remove_dc_bias", FLAG),
    *cases(plots.plot_sweep, _rs, "run", [("run", TypeError), (None, TypeError)]),
    *cases(plots.plot_sweep, _rs, "signals", [([], ValueError), (["speed"], ValueError)]),
    *cases(plots.plot_sweep, _rs, "scale", CHOICE),
    *cases(plots.plot_sweep, _rs, "freq_hz", [*no_none(ARRAY), (np.ones(3), ValueError)]),
    *cases(plots.plot_sweep, _rs, "remove_dc_bias", FLAG),
    *cases(plots.plot_trajectory, dict(traj=TRAJ, ax=AX), "traj", [("step", TypeError),
                                                                   (None, TypeError)]),
    *cases(plots.plot_trajectory, dict(traj=TRAJ, ax=AX), "n",
           [(1, ValueError), (1.5, TypeError), ("5", TypeError), (True, TypeError)]),
    *cases(plots.plot_bode, dict(sys_or_list=G, ax=AXES), "sys_or_list",
           [("G", TypeError), (None, TypeError), ([G, "G"], TypeError), ([], ValueError),
            (control.tf([[[1.0], [1.0]]], [[[1.0, 1.0], [1.0, 1.0]]]), ValueError)]),
    *cases(plots.plot_bode, dict(sys_or_list=G, ax=AXES), "freq_hz",
           [*no_none(ARRAY), ([-1.0], ValueError), ([], ValueError), ([NAN], ValueError),
            (np.ones((2, 2)), ValueError)]),
    *cases(plots.plot_bode, dict(sys_or_list=G, ax=AXES), "labels", [(["a", "b"], ValueError)]),
    *cases(plots.plot_poles_hz, dict(poles_list=[-1.0 + 2.0j], ax=AX), "poles_list",
           ARRAY),
    *cases(plots.plot_poles_hz, dict(poles_list=[-1.0 + 2.0j], ax=AX), "labels",
           [(["a", "b"], ValueError)]),
]

#: public callables without a case, and why
EXEMPT = {
    "controllers.Controller": "a typing Protocol: nothing to call",
    "controllers.Controller.compile": "the Protocol's abstract method (the real ones are tested)",
    "controllers.CompiledController": "the kernel's array record, built by Controller.compile()",
    "ecp205.khw_nominal": "no parameters",
    "hardware.Imperfections.ideal": "no parameters",
    "hardware.UnstableDesignWarning": "a warning category, not called with user input",
    "run.Abort": "a record of the rig's abort, built by the kernel and Run.from_csv",
    "trajectory.Trajectory.to_dict": "no parameters",
    "trajectory.Trajectory.plot": "plotting only: `ax` goes to matplotlib (plot_trajectory)",
    "trajectory.cycloid": "added today for Lab 17 by another helper, who tests it",
}
#: modules of the room without cases, and why
EXEMPT_MODULES = {
    "feedforward": "added today for Lab 17 by another helper, who tests it",
    "style": "added today by another helper; matplotlib style only",
}


# --- the tests ----------------------------------------------------------------------------------


def _case_params():
    return [pytest.param(c, id=c.id, marks=c.marks) for c in TABLE]


def _scalar(v: Any) -> bool:
    return v is None or isinstance(v, str | bool | int | float)


def _check(case: Case) -> None:
    kwargs = {**case.valid, case.param: case.bad}
    with pytest.raises(Exception) as info:  # noqa: PT011 - checked in detail below
        case.func(**kwargs)
    msg = str(info.value)
    assert info.type is case.exc, f"raised {info.type.__name__}: {msg}"
    assert re.search(case.regex, msg), f"message does not name {case.says!r}: {msg}"
    if _scalar(case.bad) and case.match is None:
        shown = {repr(case.bad), str(case.bad)}
        assert any(s in msg for s in shown), f"message does not show {case.bad!r}: {msg}"
    where = Path(str(info.traceback[-1].path))
    assert "ndclab" in where.parts, f"raised inside {where}, not by ndclab: {msg}"


@pytest.mark.parametrize("case", _case_params())
def test_bad_input_is_refused_with_a_helpful_message(case: Case):
    _check(case)


def _valid_calls():
    seen, out = set(), []
    for c in TABLE:
        key = (c.key, id(c.func), repr(sorted(c.valid.items(), key=lambda kv: kv[0])))
        if key not in seen:
            seen.add(key)
            out.append(pytest.param(c.func, c.valid, id=f"{c.key}-{len(out)}"))
    return out


@pytest.mark.parametrize(("func", "valid"), _valid_calls())
def test_valid_calls_succeed(func, valid):
    func(**valid)


def test_every_regex_names_its_parameter():
    for c in TABLE:
        assert c.says in c.regex, c.id
        assert c.param in inspect.signature(c.func).parameters, c.id


def test_every_public_callable_is_covered():
    mods = [(name, importlib.import_module(f"ndclab.rig.{name}"))
            for name in rig._SUBMODULES if name not in EXEMPT_MODULES]
    public = public_callables(mods, defined_here=True, methods="all")
    check_covered(public, {c.key for c in TABLE}, EXEMPT)


def test_a_callback_returning_nan_ends_in_a_safety_abort():
    run = RIG1.run(ctl.Callback(lambda t, r, y: NAN), TRAJ)
    assert run.aborted and "Callback" in str(run.abort)
    assert np.all(np.isfinite(run.control_v)) and np.all(np.isfinite(run.encoders))
