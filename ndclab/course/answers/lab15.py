"""Reference answers of Lab 15 (§6.11i 2, direct digital design on Plant #1), for any unit."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.linear import design, digital
from ndclab.rig import Rig
from ndclab.rig.ecp205 import KC, KS

__all__: list[str] = []

#: The lab's specification: the rigid-body poles at 4 Hz, zeta = 0.7 (Lab 02's design rule).
_WN_HZ, _ZETA = 4.0, 0.7
_STEP, _DWELL_S = 500.0, 3.0  # the sweeps' step (counts) and run length (s)
_MULTIPLES = range(1, 46)  # the emulation sweep: Ts = 0.88 ... 39.8 ms
_COARSE = 40  # the coarse period of parts (b) and (c): 40 servo periods, 35.4 ms
_ALTERED_PTS = 5.0  # "visibly altered": overshoot 5 points above the shortest period's
_INDICIAL = 200.0  # the step (counts) of the implementation check


def _spec_s() -> np.ndarray:
    wn = 2 * np.pi * _WN_HZ
    return wn * np.array([-_ZETA + 1j * np.sqrt(1 - _ZETA**2), -_ZETA - 1j * np.sqrt(1 - _ZETA**2)])


def _rig(unit: int | None) -> Rig:
    return Rig(config=1, unit=unit)


def _direct(unit: int | None) -> digital.DigitalDesign:
    # The direct design on the unit's true Plant #1 at the coarse period.
    r = _rig(unit)
    return digital.discrete_pole_placement(r.params, _COARSE * r.Ts, poles_s=_spec_s())


@lru_cache(maxsize=8)
def _emulation(unit: int | None) -> tuple[float, float]:
    # The lab's sweep on the unit's rig, the return-path PD designed on the true Plant #1.
    r = _rig(unit)
    pd = design.pd_gains(_WN_HZ, zeta=_ZETA, J=r.params.J1, khw=r.params.khw)
    sw = digital.ts_sweep(r, pd.to_controller(derivative="return"), _MULTIPLES,
                          amplitude=_STEP, dwell_s=_DWELL_S)
    altered = sw.overshoot_pct > sw.overshoot_pct[0] + _ALTERED_PTS
    unstable = sw.unstable()
    if not (altered.any() and unstable.any()):
        raise RuntimeError(f"unit {unit}: the emulated PD neither alters nor fails on the grid")
    return 1e3 * float(sw.Ts[np.argmax(altered)]), 1e3 * float(sw.Ts[np.argmax(unstable)])


# The student's PD comes from the identified Plant #1 (J1/khw within 0.1 % of the truth on
# units None, 7, 42, 2026), which moves neither crossing on the grid; a threshold read
# differently by one sample shifts it by one servo increment, 0.884 ms: 0.9 ms.
@answer("15.1", ts_altered_ms=absolute(0.9), ts_unstable_ms=absolute(0.9),
        hint="the first Ts of YOUR emulation sweep whose overshoot exceeds that of the "
             "shortest period by more than 5 points, and the first where sweep.unstable() "
             "is True; in ms.")
def _emulation_answers(unit: int | None) -> dict[str, float]:
    altered, unstable = _emulation(unit)
    return {"ts_altered_ms": altered, "ts_unstable_ms": unstable}


# z = exp(s Ts) of the specification, a closed form that does not depend on the unit; the
# coarse period is exact (40 x 0.884 ms), so 0.1 % (35 ms instead of 35.36 ms is 0.6 % off
# in |z|, 1 % in the angle).
@answer("15.2", z_mag=rel(0.001), z_angle_deg=rel(0.001),
        hint="z = exp(s Ts) with s = -zeta wn + j wn sqrt(1 - zeta^2), wn = 2 pi 4 rad/s and "
             "Ts = 40 x 0.884 ms: |z| = exp(-zeta wn Ts), angle wn sqrt(1 - zeta^2) Ts (deg).")
def _z_poles(unit: int | None) -> dict[str, float]:
    z = digital.s_to_z(_spec_s()[0], _COARSE * _rig(unit).Ts)
    return {"z_mag": float(abs(z)), "z_angle_deg": float(np.degrees(np.angle(z)))}


# The coefficients scale with khw/J1 of the model; the identified Plant #1 is within 0.1 %
# of the truth (units None, 7, 42, 2026), which moves them by < 0.3 %: 1 %.
@answer("15.3", r1=rel(0.01), s0=rel(0.01), s1=rel(0.01), t0=rel(0.01),
        hint="solve sylvester_matrix(a, b, 1) [1, r1, s0, s1] = coefficients of "
             "(1 - z1 z^-1)(1 - z2 z^-1)(1 - 0 z^-1), with a, b of the ZOH plant in powers of "
             "z^-1 (b0 = 0); t0 = Am(1)/B(1), the sums of the coefficients.")
def _coefficients(unit: int | None) -> dict[str, float]:
    d = _direct(unit)
    return {"r1": d.R[1], "s0": d.S[0], "s1": d.S[1], "t0": d.T[0]}


@lru_cache(maxsize=8)
def _direct_step(unit: int | None) -> tuple[float, float]:
    r = _rig(unit)
    sw = digital.ts_sweep(r, _direct(unit).controller(), [_COARSE], amplitude=_STEP,
                          dwell_s=_DWELL_S)
    run = sw.runs[0]
    t, y = run.t, run.enc(1)
    rise = t[np.argmax(y >= 0.9 * _STEP)] - t[np.argmax(y >= 0.1 * _STEP)]
    return float(sw.overshoot_pct[0]), 1e3 * float(rise)


# The same run on the unit's rig with the student's coefficients (0.3 % off at most): the
# peak is read in whole counts (0.2 points of 500), the rise time in servo samples (0.9 ms
# of ~80 ms): 0.5 points and 2 %.
@answer("15.4", overshoot_pct=absolute(0.5), rise_ms=rel(0.02),
        hint="on the direct design's run at the coarse period: 100 (max encoder 1 - 500)/500 "
             "over the 3 s dwell, and the 10-90 % rise time (first samples >= 50 and >= 450 "
             "counts), in ms.")
def _direct_answers(unit: int | None) -> dict[str, float]:
    overshoot, rise = _direct_step(unit)
    return {"overshoot_pct": overshoot, "rise_ms": rise}


# u0 = A t0 (R[0] = 1) and u_final = A T(1)/R(1) of the 200-count step, in DAC volts
# (10/1024 per effort unit); from the coefficients of 15.3, hence its 1 %.
@answer("15.5", u0_v=rel(0.01), u_final_v=rel(0.01),
        hint="with S = 0 the effort is (T/R) r: its first sample is A t0 / r0, its final "
             "value A T(1)/R(1) (sums of the coefficients); times 10/1024 V per effort unit.")
def _indicial(unit: int | None) -> dict[str, float]:
    d = _direct(unit)
    volts = KS * KC
    return {"u0_v": _INDICIAL * d.T[0] / d.R[0] * volts,
            "u_final_v": _INDICIAL * sum(d.T) / sum(d.R) * volts}
