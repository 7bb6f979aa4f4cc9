"""Reference answers of Lab 06 (§6.6i, successive loop closure and pole placement, Plant #2)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.linear import analysis, freedecay, statefb
from ndclab.rig import DISTURBANCE_NM_PER_V, Disturbance, OpenLoop, Rig, trajectory, units

__all__: list[str] = []

# The lab's experiments (§6.6i Step 9 and the static-stiffness test): a 500-count step with a
# 2 s dwell, read over the first 1.5 s; constant disturbance voltages ramped in over 1 s,
# held, and the encoders averaged over the last second of a 3 s regulation run.
_STEP, _DWELL_S, _UP_S = 500, 2.0, 1.5
_PUSH_V = {1: 4.0, 2: 1.0}


def _design(unit: int | None) -> statefb.PolePlacementDesign:
    # A.3i on the unit's true Plant #2: the manual's 10 Hz, zeta = 0.71 inner PD; outer poles
    # at 2.5 Hz.
    return statefb.pole_placement(Rig(config=2, unit=unit).params)


# kp = wn^2 J1/khw, kd = 2 zeta sqrt(kp J1/khw): both scale with J1/khw, which a student's
# identified model (Lab 01: J1 +0.2 %, khw -1.4 %) gives within 1-3 %, hence 5 %.
@answer("6.1", kp=rel(0.05), kd=rel(0.05),
        hint="kp = wn^2 J1 / khw and kd = 2 zeta sqrt(kp J1 / khw), wn = 2 pi 10 rad/s, zeta = "
             "1/sqrt(2) (the manual's design), with J1 and khw of your identified Plant #2.")
def _inner(unit: int | None) -> dict[str, float]:
    pp = _design(unit)
    return {"kp": pp.inner.kp, "kd": pp.inner.kd}


# r0 = delta2 - c2/J2 barely depends on the plant (c2/J2 ~ 0.1 of 37.9): 2 %. s1 and kpf
# scale with 1/n0 = J2/k1, which the identified model gives within ~3 % (Lab 01: +2.7 %):
# 8 %. s0 = Delta(0)/n0 - r0 is the small difference of 29 and 38, so a 3 % error in n0
# becomes ~10 % (Lab 01's model: -10 %; +-2 % on every parameter: up to 15 %): 20 %.
@answer("6.2", r0=rel(0.02), s1=rel(0.08), s0=rel(0.20), kpf=rel(0.08),
        hint="Dstr = [1, c2/J2, k1/J2], Nstr = k1/J2; solve the Sylvester system of Eq. "
             "(eq-sylvester) for [r1, r0, s1, s0] with the right-hand side Delta(s) of Eq. "
             "(eq-desired), then kpf = Delta(0) / n0.")
def _outer(unit: int | None) -> dict[str, float]:
    pp = _design(unit)
    return {"r0": pp.R[1], "s1": pp.S[0], "s0": pp.S[1], "kpf": pp.kpf}


# The margins of the full-order loop move by < 1 % between the true and the identified
# model (71.4 deg, 16.3 dB): 2 deg and 1 dB leave room for reading a Bode plot.
@answer("6.3", pm_deg=absolute(2.0), gm_db=absolute(1.0),
        hint="analysis.loop_margins(pp.full_open_loop()): the phase margin, and the gain "
             "margin at the -180 deg crossing near 10 Hz (not the one at DC).")
def _margins(unit: int | None) -> dict[str, float]:
    m = analysis.loop_margins(_design(unit).full_open_loop())
    k = int(np.argmax(m.all_phase_crossovers_hz))
    return {"pm_deg": m.pm_deg, "gm_db": m.all_gm_db[k]}


@lru_cache(maxsize=8)
def _step(unit: int | None) -> tuple[float, float]:
    r2 = Rig(config=2, unit=unit)
    run = r2.run(_design(unit).law(), trajectory.step(_STEP, dwell_s=_DWELL_S))
    up = run.t < _UP_S
    t, y1, y2 = run.t[up], run.enc(1)[up], run.enc(2)[up]
    rise = t[np.argmax(y2 >= 0.9 * _STEP)] - t[np.argmax(y2 >= 0.1 * _STEP)]
    k_pk = int(np.argmax(np.diff(y1) < 0))  # theta1's first peak: first sample it moves back
    return 1e3 * float(rise), float(y1[k_pk] - y2[k_pk])


# The rise time is read to one sample (0.9 ms of ~190 ms) and the student's gains (identified
# model) change it by ~1 %: 5 %. The lead of theta1 at its first peak changes by 2-3 % with
# the identified model's gains: 8 %.
@answer("6.4", rise_ms=rel(0.05), lead_counts=rel(0.08),
        hint="on YOUR step run: the 10-90 % rise time of encoder 2 (ms), and theta1 - theta2 "
             "(counts) at the first sample where theta1 stops rising.")
def _step_answers(unit: int | None) -> dict[str, float]:
    rise, lead = _step(unit)
    return {"rise_ms": rise, "lead_counts": lead}


def _stiffness(unit: int | None, disk: int) -> np.ndarray:
    # The lab's test on the unit's rig: torque T at `disk`, T / theta_j (N m/rad), j = 1, 2.
    volts = _PUSH_V[disk]
    push = Disturbance(disk=disk, trajectory=trajectory.ramp(volts, volts, dwell_s=2.0))
    run = Rig(config=2, unit=unit).run(_design(unit).law(), trajectory.dwell(3.0),
                                       disturbance=push)
    counts = run.encoders[:2, run.t > 2.0].mean(axis=1)
    return DISTURBANCE_NM_PER_V * volts / units.counts_to_rad(counts)


# The student's inner kp (identified J1/khw) moves the driven-disk stiffness kp khw (1 + s0/r0)
# by ~4.5 % and the upper disk's by ~3 %; friction and 1-count quantization add ~1 %: 8 % and
# 6 %.
@answer("6.5", T1_theta1=rel(0.08), T2_theta2=rel(0.06),
        hint="T / theta with T = 0.70 N m/V times the disturbance volts and theta the mean "
             "deflection of the last second, converted from counts to radians.")
def _stiffness_answers(unit: int | None) -> dict[str, float]:
    return {"T1_theta1": float(_stiffness(unit, 1)[0]),
            "T2_theta2": float(_stiffness(unit, 2)[1])}


# The §6.6i note 3 test as the lab runs it: disk 1 clamped, the drive off, disk 2 released from
# 1000 counts, 6 s recorded at every second servo sample.
# wn* from the extremum times is the same to 0.01 % whatever the fit (least squares or the
# manual's two-point count): 1 %. zeta* from the decrement: the least-squares slope and the
# manual's two-point decrement over 5 cycles differ by 4-6 % (Coulomb friction makes the decay
# not quite exponential), a hand count of peaks by more: 15 %.
@answer("6.6", wn_star=rel(0.01), zeta_star=rel(0.15),
        hint="freedecay.free_response(clamp_run.t, clamp_run.enc(2)): omega_n and zeta of disk "
             "2's free oscillation (the damped frequency from the extremum times, zeta from the "
             "logarithmic decrement).")
def _clamped(unit: int | None) -> dict[str, float]:
    run = Rig(config=2, unit=unit).run(OpenLoop(), trajectory.dwell(6.0),
                                       initial_counts=[0, 1000], clamp=(1,), sample_every=2)
    fr = freedecay.free_response(run.t, run.enc(2))
    return {"wn_star": fr.omega_n, "zeta_star": fr.zeta}
