"""Reference answers of Lab 07 (§6.7i, LQR control of Plant #2; the gain itself: check.lqr_gain)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.linear import analysis, statefb
from ndclab.rig import DISTURBANCE_NM_PER_V, Disturbance, Rig, trajectory, units

__all__: list[str] = []

_Q = np.diag([0.0, 0.0, 1.0, 0.0])  # A.4i: weight theta2 only
_STEP, _UP_S = 500, 1.0  # Step 5: a 500-count step, read over its first second
_PUSH_V = 1.5  # the static-stiffness test: 1.5 V (1.05 N m) at one disk, ramped in over 1 s


def _family(unit: int | None) -> statefb.LqrFamily:
    # The r = 1 design on the unit's true Plant #2.
    return statefb.lqr_family(Rig(config=2, unit=unit).params, _Q, [1.0])


@lru_cache(maxsize=8)
def _step(unit: int | None) -> tuple[float, float]:
    run = Rig(config=2, unit=unit).run(_family(unit).to_controller(0),
                                       trajectory.step(_STEP, dwell_s=1.0))
    up = run.t < _UP_S
    t, y = run.t[up], run.enc(2)[up]
    rise = t[np.argmax(y >= 0.9 * _STEP)] - t[np.argmax(y >= 0.1 * _STEP)]
    return 1e3 * float(rise), 100 * float(y.max() - _STEP) / _STEP


# A student's gains (identified model, K within ~1 %) change the rise time by at most one
# sample (0.9 ms of ~100 ms) and the overshoot (~12 %) by < 0.5 points; the peak is read in
# whole counts (0.2 points): 5 % and 1.5 points.
@answer("7.2", rise_ms=rel(0.05), overshoot_pct=absolute(1.5),
        hint="on YOUR step run, encoder 2 over the first second: the 10-90 % rise time (ms) "
             "and 100 (max - 500)/500.")
def _step_answers(unit: int | None) -> dict[str, float]:
    rise, overshoot = _step(unit)
    return {"rise_ms": rise, "overshoot_pct": overshoot}


# The phase margin of an LQR loop is >= 60 deg whatever the model (Kalman's identity) and
# moves by < 0.01 deg with the identified model; the gain crossover (7.4-7.9 Hz over the
# units) scales with the identified khw (-1.4 %), the lower (gain-reduction) margin (-9.5 to
# -9.8 dB) by ~0.1 dB: 1.5 deg, 4 % and 0.5 dB.
@answer("7.3", pm_deg=absolute(1.5), wc_hz=rel(0.04), lower_margin_db=absolute(0.5),
        hint="analysis.loop_margins of L = K (sI - A)^-1 B (analysis.state_feedback_open_loop)"
             ": pm_deg and the gain crossover in Hz; the lower margin is python-control's "
             "gm_db as it stands, NEGATIVE (the second, positive-going -180 deg crossing lies "
             "where |L| > 1, so only a gain reduction destabilises the loop).")
def _margins(unit: int | None) -> dict[str, float]:
    p = Rig(config=2, unit=unit).params
    m = analysis.loop_margins(analysis.state_feedback_open_loop(p, _family(unit).gains[0]))
    return {"pm_deg": m.pm_deg, "wc_hz": m.gain_crossover_hz, "lower_margin_db": m.gm_db}


def _stiffness(unit: int | None, disk: int) -> np.ndarray:
    # The lab's test on the unit's rig: T / theta_j (N m/rad) for a torque T at `disk`.
    push = Disturbance(disk=disk, trajectory=trajectory.ramp(_PUSH_V, _PUSH_V, dwell_s=2.0))
    run = Rig(config=2, unit=unit).run(_family(unit).to_controller(0), trajectory.dwell(3.0),
                                       disturbance=push)
    theta = units.counts_to_rad(run.encoders[:2, run.t > 2.0].mean(axis=1))
    return DISTURBANCE_NM_PER_V * _PUSH_V / theta


# T1/theta1 = khw (K1 + K3) = khw / sqrt(r) does not depend on the model at all (the unit's
# khw; friction: 2 %); T2/theta2 moves by ~1 % and T2/theta1 = 1/(1/(T/theta2) - 1/k1) by
# up to 3.5 % with the identified model, plus ~1 % friction and quantization: 5 %, 5 %, 8 %.
@answer("7.4", T1_theta1=rel(0.05), T2_theta1=rel(0.08), T2_theta2=rel(0.05),
        hint="T / theta with T = 0.70 N m/V x 1.5 V and theta the mean encoder reading of "
             "the last second, in radians; T2_theta1 is negative: disk 1 moves backwards.")
def _stiffness_answers(unit: int | None) -> dict[str, float]:
    s1, s2 = _stiffness(unit, 1), _stiffness(unit, 2)
    return {"T1_theta1": float(s1[0]), "T2_theta1": float(s2[0]), "T2_theta2": float(s2[1])}
