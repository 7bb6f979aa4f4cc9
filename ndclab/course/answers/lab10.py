"""Reference answers of Lab 10 (§6.10i): a disturbance torque at disk 2, at rest and in tracking.

The references design the three noncollocated controllers (A.2i notch, A.3i pole placement,
A.4i LQR with r = 1) on the unit's true Plant #2, as a student does on their identified model,
and run them on the unit's rig with the lab's disturbance experiments and sine fits.
"""

from __future__ import annotations

import functools

import numpy as np

from ndclab.course.answers import answer, rel
from ndclab.linear import design, measure, statefb
from ndclab.rig import DISTURBANCE_NM_PER_V, Disturbance, Rig, trajectory
from ndclab.rig.ecp205 import KE

__all__: list[str] = []

_NAMES = ("notch", "pp", "lqr")
# The tracking command of Fig. 6.10-2i: an 8000-count ramp at 8000 counts/s (the OCR prints
# "$000 counts/second"; the lab says why it reads 8000).
_RAMP_COUNTS, _RAMP_RATE = 8000, 8000


@functools.lru_cache(maxsize=16)
def _controllers(unit: int | None) -> tuple:
    P2 = Rig(config=2, unit=unit).params
    fam = statefb.lqr_family(P2, np.diag([0.0, 0.0, 1.0, 0.0]), [1.0])
    return (design.rate_feedback_notch(P2).law(), statefb.pole_placement(P2).law(),
            fam.to_controller(0))


def _theta2_per_volt(unit: int | None, freq_hz: float, volts: float, dwell_s: float,
                     t_from: float, every: int, prefix: str) -> dict[str, float]:
    runs = Rig(config=2, unit=unit).run_batch(
        list(_controllers(unit)), trajectory.dwell(dwell_s),
        disturbance=Disturbance(disk=2, amplitude_v=volts, freq_hz=freq_hz), sample_every=every)
    out = {}
    for name, run in zip(_NAMES, runs, strict=True):
        keep = run.t >= t_from
        out[f"{prefix}_{name}"] = measure.sine_fit(run.t[keep], run.enc(2)[keep],
                                                   freq_hz).amplitude / volts
    return out


# ke T_d / k1 with k1 of the student's identified model: Lab 01 accepts k1 within 5 %.
@answer("10.1", theta1_per_v=rel(0.05),
        hint="Eq. (10.3): theta1 - theta2 = -T_d / k1 when theta2 is held; in counts "
             "per volt of the drive, ke * 0.70 N·m / k1 with ke = 16000 / (2 pi) counts/rad.")
def _shaft_twist(unit: int | None) -> dict[str, float]:
    return {"theta1_per_v": KE * DISTURBANCE_NM_PER_V / Rig(config=2, unit=unit).params.k1}


# Measured on the student's own rig: at 0.1 Hz the amplitude is the static compliance. PD +
# notch's is its fixed kp through the unit's khw (the notch has unit DC gain: the design model
# does not enter); pole placement's outer loop is placed on k1/J2 of the model and moves about
# 1 % per 1 % error of k1/J2 (up to 3.0 % with the model Lab 01 identifies: J2 +1 %, k1 -1.5 %),
# LQR < 1 %; the 20 s sine fit on 1-count encoder steps repeats to < 0.5 %: 5 %.
@answer("10.2", lo_notch=rel(0.05), lo_pp=rel(0.05), lo_lqr=rel(0.05),
        hint="sine fit (measure.sine_fit, 0.1 Hz) of encoder 2 over t >= 5 s of the 0.1 Hz, 1 V "
             "runs, amplitude in counts per volt.")
def _low_frequency(unit: int | None) -> dict[str, float]:
    return _theta2_per_volt(unit, 0.1, 1.0, 25.0, 5.0, 4, "lo")


# At 2 Hz the loops act: Lab 01's identified model moves the amplitudes by up to 2.1 %, the
# manual's model instead of the unit's (khw 7-12 % off) by up to 4.7 % (LQR); the fit < 0.5 %: 6 %.
@answer("10.3", hi_notch=rel(0.06), hi_pp=rel(0.06), hi_lqr=rel(0.06),
        hint="sine fit (2 Hz) of encoder 2 over t >= 2 s of the 0.5 V runs, divided by 0.5 V: "
             "counts per volt.")
def _high_frequency(unit: int | None) -> dict[str, float]:
    return _theta2_per_volt(unit, 2.0, 0.5, 4.0, 2.0, 2, "hi")


# Peak |theta2 with - without the disturbance| on the student's rig: Lab 01's identified model
# moves it by up to 3.3 % (pole placement, placed on k1/J2), the others by < 1.2 %: 5 %.
@answer("10.4", effect_notch=rel(0.05), effect_pp=rel(0.05), effect_lqr=rel(0.05),
        hint="max |enc(2) with disturbance - enc(2) without| over the whole ramp run, in counts, "
             "for each design.")
def _tracking_effect(unit: int | None) -> dict[str, float]:
    rig = Rig(config=2, unit=unit)
    ramp = trajectory.ramp(_RAMP_COUNTS, _RAMP_RATE, dwell_s=0.5)
    ctrls = list(_controllers(unit))
    with_d = rig.run_batch(ctrls, ramp, disturbance=Disturbance(disk=2, amplitude_v=1.0,
                                                                cycles_per_rev=4))
    without = rig.run_batch(ctrls, ramp)
    return {f"effect_{n}": float(np.max(np.abs(a.enc(2) - b.enc(2))))
            for n, a, b in zip(_NAMES, with_d, without, strict=True)}
