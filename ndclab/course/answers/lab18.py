"""Reference answers of Lab 18 (§6.11i 1 and 3: mode shapes, zeros, robustness to the spread)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.linear import modes, robustness, statefb
from ndclab.rig import OpenLoop, Rig, trajectory

__all__: list[str] = []

# The lab's sine dwell: 0.1 V open loop at a modal frequency for 16 s, every 2nd sample,
# fitted over the last whole periods within 4 s (transients decay with 1/(zeta w) < 2.5 s).
_DWELL_V, _DWELL_S, _WINDOW_S = 0.1, 16.0, 4.0
_Q_LAB07 = np.diag([0.0, 0.0, 1.0, 0.0])  # §6.7i: weight theta2 only, r = 1
_Q_ROBUST = np.diag([0.0, 0.0, 1.0, 0.002])  # the lab's rate-weighted design, r = 1
_UNITS = range(30)  # the lab's spread: units 0..29
_STEP = 500  # counts, read over the first second


def _plant3(unit: int | None):
    return Rig(config=3, unit=unit).params


# Lab 01 identifies the disks' J and k within 1 % (its hidden asserts), so the modal and the
# zero frequencies (sqrt(k/J)) of the identified Plant #3 are within ~1 % of the unit's
# (units 7 and 42: within 0.5 %): 2 %.
@answer("18.1", f1_hz=rel(0.02), f2_hz=rel(0.02),
        hint="the two nonzero roots of det(K - w^2 J) = 0: the eigenvalues of J^-1 K are "
             "w^2 (rad/s)^2; convert w to Hz. The zero eigenvalue is the rigid-body mode.")
def _modal_frequencies(unit: int | None) -> dict[str, float]:
    f = modes.mode_shapes(_plant3(unit)).freq_hz
    return {"f1_hz": float(f[1]), "f2_hz": float(f[2])}


# As 18.1 (sqrt(k/J) of the clamped chain): 2 %.
@answer("18.2", fz1_hz=rel(0.02), fz2_hz=rel(0.02),
        hint="hold disk 1 still: the natural frequencies of disks 2 and 3 alone, from the "
             "lower-right 2 x 2 blocks of K and J (eigenvalues of J_23^-1 K_23), in Hz.")
def _zero_frequencies(unit: int | None) -> dict[str, float]:
    f = modes.antiresonances(_plant3(unit)).freq_hz
    return {"fz1_hz": float(f[0]), "fz2_hz": float(f[1])}


@lru_cache(maxsize=8)
def _dwell_shape(unit: int | None, mode: int, reference: int) -> np.ndarray:
    rig = Rig(config=3, unit=unit)
    f = float(modes.mode_shapes(rig.params).freq_hz[mode])
    run = rig.run(OpenLoop(), trajectory.sine(_DWELL_V, f, _DWELL_S), sample_every=2)
    return modes.operating_shape(run.t, run.encoders, f, window_s=_WINDOW_S,
                                 reference=reference).shape


# The student drives at the frequencies of the identified model, within 0.5 % of the unit's
# (Lab 01 models of units 7 and 42). Detuning by 0.5 % moves theta3/theta1 of mode 1 by
# 1.3 % and theta3/theta2 of mode 2 by 1.6 % (rig, units 7, 42 and None; the ratios to
# disk 1 in mode 2, where disk 1 moves least, move by 9 %): 4 %.
@answer("18.3", r31_mode1=rel(0.04), r32_mode2=rel(0.04),
        hint="operating_shape(run.t, run.encoders, f, window_s=4.0, reference=...).shape of "
             "YOUR runs: mode 1 with reference=1, entry [2] (theta3/theta1); mode 2 with "
             "reference=2, entry [2] (theta3/theta2); signed (negative: counter-phase).")
def _measured_ratios(unit: int | None) -> dict[str, float]:
    return {"r31_mode1": float(_dwell_shape(unit, 1, 1)[2]),
            "r32_mode2": float(_dwell_shape(unit, 2, 2)[2])}


def _gains(unit: int | None, Q: np.ndarray) -> statefb.LqrFamily:
    return statefb.lqr_family(Rig(config=2, unit=unit).params, Q, [1.0])


# The identified model changes the robust gains by ~1 %: the worst overshoot (~3 %) of the
# Lab 01 models of units 7 and 42 is within 0.2 points (one count of the 500-count step) of
# the true one; 0.75 points.
@answer("18.4", os_worst_pct=absolute(0.75),
        hint="the largest 100 (max theta2 - 500)/500 over the 30 runs of the rate-weighted "
             "design (one per unit 0..29, run_batch on YOUR rig), each over its first second.")
def _worst_overshoot(unit: int | None) -> dict[str, float]:
    rig = Rig(config=2, unit=unit)
    params = [Rig(config=2, unit=u).params for u in _UNITS]
    runs = rig.run_batch(params, trajectory.step(_STEP, dwell_s=1.0),
                         controller=_gains(unit, _Q_ROBUST).to_controller(0), duration_s=1.0)
    return {"os_worst_pct": max(100 * (r.enc(2).max() - _STEP) / _STEP for r in runs)}


# The student designs and sweeps on the identified Plant #2 (J, k within 1 %, khw within
# 0.5 %): the limits of the Lab 01 models of units 7 and 42 are within 0.25 % of the true
# ones; 3 %.
@answer("18.5", gain_factor=rel(0.03), J1_factor=rel(0.03),
        hint="robustness.parameter_sweep(P2, K, name, factors).limits with YOUR Lab 07 gain "
             "K: name 'khw' (the forward-path gain: a reduction destabilizes) and 'J1' (an "
             "increase does); factors e.g. np.geomspace(0.1, 10, 25).")
def _limits(unit: int | None) -> dict[str, float]:
    p = Rig(config=2, unit=unit).params
    K = _gains(unit, _Q_LAB07).gains[0]
    grid = np.geomspace(0.1, 10.0, 25)
    return {"gain_factor": robustness.parameter_sweep(p, K, "khw", grid).limits[0],
            "J1_factor": robustness.parameter_sweep(p, K, "J1", grid).limits[0]}
