"""Reference answers of Lab 09 (§6.9i): payload inertias, the LQR resonance, steps, |S_J2|, limit.

Every reference designs the three noncollocated controllers (A.2i notch, A.3i pole placement,
A.4i LQR with r = 1) on the unit's true nominal Plant #2, as a student does on their
identified model, and evaluates them on the unit's true ½× and 2× plants or runs them on the
unit's rig, the way the lab does.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
from scipy.optimize import brentq

from ndclab.course.answers import absolute, answer, rel
from ndclab.linear import analysis, design, statefb
from ndclab.rig import Rig, trajectory
from ndclab.rig.ecp205 import PlantParams

__all__: list[str] = []

_INERTIAS = ("nominal", "half", "double")


@functools.lru_cache(maxsize=16)
def _plants(unit: int | None) -> dict[str, PlantParams]:
    return {k: Rig(config=2, inertia=k, unit=unit).params for k in _INERTIAS}


@functools.lru_cache(maxsize=16)
def _designs(unit: int | None) -> dict:
    P2 = _plants(unit)["nominal"]
    notch = design.rate_feedback_notch(P2)
    pp = statefb.pole_placement(P2)
    fam = statefb.lqr_family(P2, np.diag([0.0, 0.0, 1.0, 0.0]), [1.0])
    return {"laws": {"notch": notch.law(), "pp": pp.law(), "lqr": fam.law(0)},
            "lqr_controller": fam.to_controller(0)}


# J2 of the changed payloads is the unit's J2 plus the exact brass-weight change of Eq. (9.1).
# A student adds it to the J2 they identified (Lab 01, within ~3 %: about 0.0003 kg·m²), which
# is 6 % of the ½× value and 1.7 % of the 2× value; the shortfall from 2× moves by 1.2 points.
@answer("9.1", J2_half=rel(0.08), J2_double=rel(0.04), short_pct=absolute(1.5),
        hint="Eq. (9.1): half = J2 - Jw(2, 9.0 cm) + Jw(2, 5.7 cm), double = J2 + Jw(2, 9.0 cm), "
             "with J2 of YOUR identified model; shortfall = 100 (1 - J2_double / (2 J2)).")
def _payloads(unit: int | None) -> dict[str, float]:
    p = _plants(unit)
    return {"J2_half": p["half"].J2, "J2_double": p["double"].J2,
            "short_pct": 100.0 * (1.0 - p["double"].J2 / (2.0 * p["nominal"].J2))}


# The pair's frequency moves by < 2 % for a 3 % error of the identified J2 or khw (and by < 3 %
# when designing from the manual's model instead): 4 %. Its damping ratio (about 0.05) moves by
# 12 % (0.006) for J2 3 % off and for a Coulomb-inflated identified friction (Lab 01 accepts c
# within a factor of 4): ±0.015 keeps "about 0.05" and rejects 0.07.
@answer("9.2", f_res_hz=rel(0.04), zeta_res=absolute(0.015),
        hint="closed-loop poles of the NOMINAL LQR design (designed on the nominal plant) on the "
             "½× plant: analysis.closed_loop_poles(plants['half'], law); take the pair with the "
             "smallest damping ratio -Re(p)/|p|, frequency |p| / (2 pi).")
def _lqr_resonance(unit: int | None) -> dict[str, float]:
    p = analysis.closed_loop_poles(_plants(unit)["half"], _designs(unit)["laws"]["lqr"])
    p = p[p.imag > 1e-6]
    i = int(np.argmin(-p.real / np.abs(p)))
    return {"f_res_hz": float(np.abs(p[i]) / (2 * np.pi)),
            "zeta_res": float(-p[i].real / np.abs(p[i]))}


def _t50_ms(unit: int | None, inertia: str, amp: int) -> float:
    rig = Rig(config=2, inertia=inertia, unit=unit)
    run = rig.run(_designs(unit)["lqr_controller"], trajectory.step(amp, dwell_s=2.0),
                  sample_every=2)
    y = run.enc(2) / amp
    return float(1e3 * run.t[np.argmax(y >= 0.5)])


# Read on the student's own rig: the 1.77 ms record step is 1.8 % of a 100 ms t50, and an LQR
# designed on a model 1-3 % off (8 % off in khw: the manual's model) moves t50 by < 2 %: 5 %.
@answer("9.3", t50_half_ms=rel(0.05), t50_nominal_ms=rel(0.05), t50_double_ms=rel(0.05),
        hint="the first time encoder 2 reaches half the step, y = enc(2) / step >= 0.5, of the "
             "LQR runs (500 counts at ½×, 1000 counts otherwise), in ms.")
def _lqr_t50(unit: int | None) -> dict[str, float]:
    return {"t50_half_ms": _t50_ms(unit, "half", 500),
            "t50_nominal_ms": _t50_ms(unit, "nominal", 1000),
            "t50_double_ms": _t50_ms(unit, "double", 1000)}


# Peak |S_J2| on the lab's grid (0.1-50 Hz, 500 points): moves by < 2 % for a 3 % error of the
# identified J1, J2 or khw and by 5 % for a 4x friction (PD + notch; the others < 1.5 %): 6 %.
@answer("9.4", S_notch=rel(0.06), S_pp=rel(0.06), S_lqr=rel(0.06),
        hint="analysis.inertia_sensitivity(P2, law, 'J2', omega=2 pi f_s) of each nominal design; "
             "the largest |S| on f_s = np.logspace(-1, np.log10(50), 500).")
def _sensitivity_peaks(unit: int | None) -> dict[str, float]:
    f_s = np.logspace(-1, np.log10(50.0), 500)
    P2, laws = _plants(unit)["nominal"], _designs(unit)["laws"]
    return {f"S_{n}": float(np.abs(analysis.inertia_sensitivity(
        P2, laws[n], "J2", omega=2 * np.pi * f_s).S).max()) for n in ("notch", "pp", "lqr")}


# J2_crit scales with the identified J2 (3 % off: 3.3 %) and drops 3.5 % for a 4x friction: 5 %.
# The further reduction 1 - J2_crit / J2_half (18 %) moves by 1.8 points for J2 3 % off and by
# 2.8 points for a 4x friction: ±3.5 points (the manual's "approximately 20 %").
@answer("9.5", J2_crit=rel(0.05), further_pct=absolute(3.5),
        hint="the J2 at which the largest real part of the closed-loop poles of the nominal LQR "
             "design crosses zero (brentq between 0.3 J2 and J2_half); further = 100 (1 - "
             "J2_crit / J2_half).")
def _lqr_limit(unit: int | None) -> dict[str, float]:
    p = _plants(unit)
    law = _designs(unit)["laws"]["lqr"]

    def max_real(J2: float) -> float:
        return float(np.max(analysis.closed_loop_poles(
            dataclasses.replace(p["nominal"], J2=J2), law).real))

    J2_crit = brentq(max_real, 0.3 * p["nominal"].J2, p["half"].J2)
    return {"J2_crit": J2_crit, "further_pct": 100.0 * (1.0 - J2_crit / p["half"].J2)}
