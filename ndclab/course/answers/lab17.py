"""Reference answers of Lab 17 (feedforward and trajectory tracking, §6.11i 5), for any unit.

Design answers are referred to the unit's true Plant #1 (``Rig(config=1, unit=unit).params``);
the student designs from the model identified in Lab 01 (J within 0.6 %, khw 1.2-1.8 % low,
c from the spin-down within 0.1 % of c1/J1). Measured answers are the lab's runs on the
unit's rig, with the ideal feedforward of the true plant where the student's gains enter.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ndclab.course.answers import answer, factor, rel
from ndclab.rig import Feedforward, Rig, cycloid
from ndclab.rig.controllers import PID
from ndclab.rig.ecp205 import KC, KS

__all__: list[str] = []

#: Lab 02's critically damped 2 Hz PD (return-path derivative) that the lab runs.
_KP, _KD = 0.10, 0.016
#: The test move: a cycloid of 4000 counts in 0.5 s, dwell 0.5 s, and back.
_D, _T = 4000.0, 0.5
#: Exercise 17.4: a half turn within 2.5 V of acceleration feedforward.
_D_FAST, _U_MAX_V = 8000.0, 2.5


def _gains(unit: int | None) -> tuple[float, float]:
    p = Rig(config=1, unit=unit).params
    return p.J1 / p.khw, _KD + p.c1 / p.khw


# The student's kaf = J/khw from the identified model is 1-2.5 % above the unit's (khw low,
# J within 0.6 %); kvf is kd + c/khw with c/khw 2.5 % of it: 5 % on both. Forgetting kd in kvf
# (the forward-path gain c/khw) is 40 times too small and fails.
@answer("17.1", kaf=rel(0.05), kvf=rel(0.05),
        hint="Eq. (17.3): kaf = J / khw and, for the return-path derivative, "
             "kvf = kd + c / khw (effort units per count/s^2 and per count/s).")
def _ff_gains(unit: int | None) -> dict[str, float]:
    kaf, kvf = _gains(unit)
    return {"kaf": kaf, "kvf": kvf}


@lru_cache(maxsize=8)
def _peaks(unit: int | None) -> tuple[float, float, float]:
    rig = Rig(config=1, unit=unit)
    kaf, kvf = _gains(unit)
    pd = PID(kp=_KP, kd=_KD, derivative="return")
    laws = [pd, Feedforward(pd, kvf=kvf), Feedforward(pd, kvf=kvf, kaf=kaf)]
    runs = rig.run_batch(laws, cycloid(_D, _T, dwell_s=0.5))
    e = [float(np.max(np.abs(r.reference - r.enc(1)))) for r in runs]
    return e[0], e[1], e[2]


# The same run on the unit's rig, read as the lab does (largest |r - theta1|); the peak lies
# inside the move, so reading it over the move only or off the plot changes < 1 %: 3 %.
@answer("17.2", e_pd=rel(0.03),
        hint="the largest |reference - encoder 1| of run_pd, in counts (not a mean, not the "
             "error at the end of the move).")
def _e_pd(unit: int | None) -> dict[str, float]:
    return {"e_pd": _peaks(unit)[0]}


# e_vff: the residual is the inertia term kaf r''/kp (hundreds of counts); the student's kvf
# differs from the ideal one by < 0.1 % (c/khw is 2.5 % of it), which moves it by ~1 %: 5 %.
# e_ff: the residual (~10 counts) grows with the kaf error (+1 % gives 1.14 x, +3 % 1.66 x
# on the manual's unit); the identified kaf is 1-2.5 % high, so the student's e_ff is
# 1.1-1.6 x the ideal gains' one: pass within [ref / 1.5, 2 ref]. Giving e_vff or e_pd
# (40-200 x) fails.
@answer("17.3", e_vff=rel(0.05), e_ff=factor(1.5, 2.0),
        hint="the largest |reference - encoder 1| of each feedforward run (counts); with the "
             "acceleration feedforward it is tens of times below the velocity-only run.")
def _e_ff(unit: int | None) -> dict[str, float]:
    _, e_vff, e_ff = _peaks(unit)
    return {"e_vff": e_vff, "e_ff": e_ff}


# Closed form with the unit's kaf; the student's kaf is 1-2.5 % high, T_min goes with its
# square root (0.5-1.3 %): 3 %.
@answer("17.4", T_min=rel(0.03),
        hint="Eq. (17.7): T = sqrt(2 pi D kaf / u_max) with u_max in effort units "
             "(2.5 V / V_PER_UNIT = 256 units) and D = 8000 counts.")
def _t_min(unit: int | None) -> dict[str, float]:
    kaf, _ = _gains(unit)
    u_max = _U_MAX_V / (KS * KC)
    return {"T_min": float(np.sqrt(2 * np.pi * _D_FAST * kaf / u_max))}
