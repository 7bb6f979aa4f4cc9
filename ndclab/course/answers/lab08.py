"""Reference answers of Lab 08 (§6.8i, drive saturation, sampling and quantization, Plant #1)."""

from __future__ import annotations

import warnings
from functools import lru_cache

import control
import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.linear import analysis, design, sampling
from ndclab.rig import Rig, UnstableDesignWarning, trajectory
from ndclab.rig.controllers import PID
from ndclab.rig.ecp205 import KC, KE

__all__: list[str] = []

_KP, _KD = 0.10, 0.016  # the lab's forward-path PD of the saturation test (§6.2i, 2 Hz)
_U_MAX_V = 32767 * KC  # largest DAC output (V)
#: The lab's sampling sweeps: first servo multiple tried, step duration (s); the reference
#: goes on past the lab's grid (the same first value wherever the lab's grid finds one).
_SWEEPS = {2.0: (60, 8.0), 10.0: (9, 4.0)}


@lru_cache(maxsize=8)
def _saturation(unit: int | None) -> tuple[float, float]:
    # The lab's steps on the unit's rig, read over the first second (the 1 s dwell).
    r1 = Rig(config=1, unit=unit)
    fwd = PID(kp=_KP, kd=_KD, derivative="forward")
    run50 = r1.run(fwd, trajectory.step(50, dwell_s=1.0))
    run16k = r1.run(fwd, trajectory.step(16000, dwell_s=1.0))
    up50, up16k = run50.t < 1.0, run16k.t < 1.0
    overshoot = 100 * (run50.enc(1)[up50].max() - 50) / 50
    sat_ms = 1e3 * np.sum(np.abs(run16k.control_v[up16k]) >= _U_MAX_V - 1e-9) * r1.Ts
    return float(overshoot), float(sat_ms)


# The gains are the manual's on every unit, so the student's runs are the reference's runs:
# the overshoot is a whole number of counts (one count = 2 % of 50), read exactly: 0.9
# points; the saturated time counts samples of 0.88 ms (~4 % of 20-26 ms), and a threshold a
# hair below 10 V may add one: 10 %.
@answer("8.1", overshoot_50_pct=absolute(0.9), sat_16000_ms=rel(0.10),
        hint="100 (max encoder 1 - 50)/50 over the first second of the 50-count run; the "
             "number of samples with |effort| at the 10 V DAC limit in the first second of "
             "the 16,000-count run, times Ts, in ms.")
def _saturation_answers(unit: int | None) -> dict[str, float]:
    overshoot, sat_ms = _saturation(unit)
    return {"overshoot_50_pct": overshoot, "sat_16000_ms": sat_ms}


def _pd_margins(unit: int | None, wn_hz: float) -> analysis.Margins:
    p = Rig(config=1, unit=unit).params
    g = design.pd_gains(wn_hz, zeta=1.0, J=p.J1, khw=p.khw)
    return analysis.loop_margins(control.tf(p.khw * np.array([g.kd, g.kp]), [p.J1, 0, 0]))


# A critically damped PD on a rigid body has PM = atan(2x), wc = x wn (x = sqrt(2 + sqrt 5))
# whatever the model, so the student's identified model gives the same numbers: 1 deg, 2 %;
# Ts_max = PM/wc: 3 % (PM in radians; a PM in degrees is 57 times too large).
@answer("8.2", pm_deg=absolute(1.0), wc_2hz_rad_s=rel(0.02), wc_10hz_rad_s=rel(0.02),
        ts_max_2hz_ms=rel(0.03), ts_max_10hz_ms=rel(0.03),
        hint="the loop gain khw (kd s + kp)/(J s^2) of each PD design: analysis.loop_margins "
             "gives PM (deg) and the gain crossover (Hz: times 2 pi); Ts_max = PM (rad)/wc.")
def _ts_max(unit: int | None) -> dict[str, float]:
    out = {}
    for wn, tag in ((2.0, "2hz"), (10.0, "10hz")):
        m = _pd_margins(unit, wn)
        wc = 2 * np.pi * m.gain_crossover_hz
        out["pm_deg"] = m.pm_deg
        out[f"wc_{tag}_rad_s"] = wc
        out[f"ts_max_{tag}_ms"] = 1e3 * sampling.ts_max(m.pm_deg, wc)
    return out


def _first_unstable_ms(unit: int | None, wn_hz: float) -> float:
    # The lab's sweep on the unit's rig, gains from the unit's true Plant #1: a 200-count step,
    # return-path PD; unstable when the run aborts or its last-second oscillation is at least
    # half that of the second after the step and above 20 counts.
    p = Rig(config=1, unit=unit).params
    pd = design.pd_gains(wn_hz, zeta=1.0, J=p.J1, khw=p.khw).to_controller(derivative="return")
    m0, T = _SWEEPS[wn_hz]
    for m in range(m0, 3 * m0):
        r = Rig(config=1, unit=unit, servo_multiple=m)
        with warnings.catch_warnings():  # the rig warns of the unstable sampled loop: expected
            warnings.simplefilter("ignore", UnstableDesignWarning)
            run = r.run(pd, trajectory.step(200, dwell_s=T), duration_s=T)
        e = run.enc(1) - 200
        early = np.ptp(e[(run.t > 1.0) & (run.t < 2.0)])
        late = np.ptp(e[run.t > run.t[-1] - 1.0])
        if run.aborted or (late > 0.5 * early and late > 20):
            return 1e3 * m * r.Ts
    raise RuntimeError(f"no unstable sample period found for the {wn_hz} Hz system")


# The student's gains (identified J, khw: ~1 % off) move the first unstable sample period by
# at most one servo increment (0.884 ms; found on units None, 3, 7, 11, 42): 0.9 ms.
@answer("8.3", ts_unstable_2hz_ms=absolute(0.9), ts_unstable_10hz_ms=absolute(0.9),
        hint="the first Ts of YOUR sweep whose run aborted or whose oscillation in the last "
             "second is at least half that of the second after the step and over 20 counts.")
def _unstable(unit: int | None) -> dict[str, float]:
    return {"ts_unstable_2hz_ms": _first_unstable_ms(unit, 2.0),
            "ts_unstable_10hz_ms": _first_unstable_ms(unit, 10.0)}


# ks kc ka kt kp = khw/ke is the unit's own drive constant (khw spreads by 15 % over the
# units); the identified khw is within 1-3 % of the truth: 5 %.
@answer("8.4", dT_016_nm=rel(0.05), dT_032_nm=rel(0.05),
        hint="dT = (kd/Ts) ks kc ka kt kp per count, and ks kc ka kt kp = khw/ke (N m per "
             "controller effort unit) with YOUR identified khw and ke = 16000/(2 pi).")
def _torque_steps(unit: int | None) -> dict[str, float]:
    r1 = Rig(config=1, unit=unit)
    per_unit = r1.params.khw / KE
    return {"dT_016_nm": 0.016 / r1.Ts * per_unit, "dT_032_nm": 0.032 / (3 * r1.Ts) * per_unit}
