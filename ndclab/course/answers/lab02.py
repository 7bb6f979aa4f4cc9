"""Reference answers of Lab 02 (rigid-body PD and PID control, §6.2i), computed for any unit.

Exercise 2.5 (the critically damped gains) is graded by ``ndl.check.pd_gains``; the others
are registered here. Design answers are referred to the unit's true Plant #1
(``Rig(config=1, unit=unit).params``): the student designs from the model identified in
Lab 01, whose J1/khw is within 1 % of the truth on every unit, so the 5 % of
``ndl.check.pd_gains`` applies. Measured answers are referred to the closed form of the
unit's physics, or to the same run on the unit's rig.
"""

from __future__ import annotations

import control
import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.linear import design
from ndclab.linear.phase import phase_from_time_shift
from ndclab.rig import Rig, trajectory
from ndclab.rig.controllers import PID

__all__: list[str] = []

#: The manual's Step 3 / Step 8 gains and Step 11 proportional gain that the lab runs.
_KP3, _KD8, _KP11 = 0.025, 0.006, 0.10
#: Tolerance of a design from the student's identified model (as ``check.pd_gains``).
_DESIGN = 0.05


def _plant1(unit: int | None):
    return Rig(config=1, unit=unit).params


@answer("2.1", kp_1hz=rel(_DESIGN),
        hint="Eq. (2.2): wn^2 = kp khw / J, with wn = 2 pi x 1 Hz in rad/s and "
             "J, khw of your identified Plant #1.")
def _kp_1hz(unit: int | None) -> dict[str, float]:
    p = _plant1(unit)
    return {"kp_1hz": design.pd_gains(1.0, zeta=0.0, J=p.J1, khw=p.khw).kp}


# The torque-deflection slope on the rig is kp khw within +0.0 ... +2.3 % on every unit
# (friction and cogging ride on the ramp): 5 %.
@answer("2.2", stiffness=rel(0.05),
        hint="fit a straight line to torque (N m) against deflection (rad, counts / KE) "
             "while the push ramps up; its slope is the servo spring.")
def _stiffness(unit: int | None) -> dict[str, float]:
    return {"stiffness": _KP3 * _plant1(unit).khw}


# Damped frequency sqrt(kp khw / J - (c / 2J)^2) of the unit. The peak-picking fit of the
# record is 1-4.5 % below it (Coulomb friction slows the swings and stalls the disk), the
# first half swing read by hand -1 ... +2.3 %, on every unit: 6 %.
@answer("2.3", f_kp=rel(0.06), f_2kp=rel(0.06),
        hint="read the period between successive peaks of the step record (in Hz, not "
             "rad/s); doubling kp multiplies the frequency by about sqrt(2).")
def _step7(unit: int | None) -> dict[str, float]:
    p = _plant1(unit)

    def f_hz(kp: float) -> float:
        return float(np.sqrt(kp * p.khw / p.J1 - (p.c1 / (2 * p.J1)) ** 2) / (2 * np.pi))

    return {"f_kp": f_hz(_KP3), "f_2kp": f_hz(2 * _KP3)}


# kd from the identified khw (1.2-1.8 % low): 5 %. The damper measured with two torques is
# kd khw within -0.1 ... +0.3 % on every unit (the Coulomb torque cancels): 5 %.
@answer("2.4", kd_step8=rel(_DESIGN), damper=rel(0.05),
        hint="kd khw = 0.1 N m s/rad gives kd; the damper is the torque step over the speed "
             "step (rad/s) minus the plant's own c.")
def _step8(unit: int | None) -> dict[str, float]:
    khw = _plant1(unit).khw
    return {"kd_step8": 0.1 / khw, "damper": _KD8 * khw}


@answer("2.6", kd_under=rel(_DESIGN), kd_over=rel(_DESIGN),
        hint="kd = 2 zeta sqrt(kp J / khw) with the kp of 2 Hz and zeta = 0.2 and 2.")
def _kd_under_over(unit: int | None) -> dict[str, float]:
    p = _plant1(unit)
    return {"kd_under": design.pd_gains(2.0, zeta=0.2, J=p.J1, khw=p.khw).kd,
            "kd_over": design.pd_gains(2.0, zeta=2.0, J=p.J1, khw=p.khw).kd}


# The same run as the lab (its sampled controller, Ts = 5 servo periods) on the unit's rig,
# measured as the lab does. Overshoot over the 500-count command: a student reading the peak
# by hand, or dividing by the record's final value (a few counts short of 500, Coulomb
# friction), is within 2 points. Rise time 10-90 %: reading it off the plot, 10 %.
@answer("2.7", overshoot_pct=absolute(2.0), rise_time_s=rel(0.10),
        hint="overshoot = 100 (peak - 500) / 500 of the underdamped (kd = 0.003) run; rise "
             "time from 10 % to 90 % of 500 counts (control.step_info(..., yfinal=500)).")
def _underdamped_step(unit: int | None) -> dict[str, float]:
    r1 = Rig(config=1, servo_multiple=5, unit=unit)
    run = r1.run(PID(kp=_KP11, kd=0.003, derivative="return"), trajectory.step(500, dwell_s=1.5))
    up = run.t < 1.5
    info = control.step_info(run.enc(1)[up], T=run.t[up], yfinal=500)
    return {"overshoot_pct": float(info["Overshoot"]), "rise_time_s": float(info["RiseTime"])}


@answer("2.8", ki_max=rel(_DESIGN),
        hint="Routh-Hurwitz on s^3 + K (kd s^2 + kp s + ki), K = khw / J: stable while "
             "K kp kd > ki (Eq. (2.5)); ki in 1/(count s).")
def _routh(unit: int | None) -> dict[str, float]:
    p = _plant1(unit)
    return {"ki_max": p.khw / p.J1 * _KP11 * 0.016}



# The same 1.2 Hz sine (500 counts, 15 cycles, critically damped return-path PD) on the unit's
# rig, read as the lab does: between upward crossings of the mean level in the last cycle.
# Reading the flat encoder peaks instead gives up to 4.5 deg (10 ms, 7.5 %) less lag on the
# units tried (Coulomb friction holds the disk at each reversal); crossings read off a zoomed
# plot repeat to a few ms: 5 deg, 8 %.
@answer("2.9", dt_s=rel(0.08), phase_deg=absolute(5.0),
        hint="zoom into the last cycle; dt is from the command's upward crossing of its mean "
             "level to the encoder's next one (not between the flat peaks), in seconds, and "
             "the phase is -360 f dt degrees with f = 1.2 Hz.")
def _phase_1p2hz(unit: int | None) -> dict[str, float]:
    r1 = Rig(config=1, servo_multiple=5, unit=unit)
    run = r1.run(PID(kp=_KP11, kd=0.016, derivative="return"), trajectory.sine(500, 1.2, 15 / 1.2))
    shift = phase_from_time_shift(run.t, run.reference, run.enc(1), 1.2)
    return {"dt_s": shift.dt_s, "phase_deg": shift.phase_deg}
