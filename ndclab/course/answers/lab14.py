"""Reference answers of Lab 14 (parallel loop recovery, quiescent compensation, Sector 3).

Lab 14 runs on the surrogate of O'Brien & O'Brien (2019) (:mod:`ndclab.obrien2019`): one
plant, no unit spread, so every reference is the surrogate's value and ``unit`` is ignored.
The identification seed, the designs, the disturbance seed and the bands are those of the
lab's own cells.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.nonlinear import absstab, ndcdesign, ndcsim
from ndclab.obrien2019 import identification, paper, voicecoil

__all__: list[str] = []

#: The PLR / PLRQC saturation limits of §6.7 (V) and the actuator limit (V).
_LIMS = (0.014, 0.012, 0.005, 0.003)
_ACT = 0.2


@lru_cache(maxsize=1)
def _designs() -> dict[str, Any]:
    """Return the lab's plant, mechanism, PLR and PLRQC (U1 models of seed 14, section 2)."""
    P = voicecoil.surrogate_plant()
    mech = voicecoil.Mechanism()
    C = paper.nyquist_stable_controller(P)
    CAS = paper.surrogate_cas(P)
    u3 = ndcdesign.design_u3ndc(P, C, CAS, B3=_ACT)
    dm = identification.fit_diminishing_models(mech, rng=np.random.default_rng(14),
                                               rms_v=(0.04, 0.02, 0.01, 0.005), duration_s=2.0)
    plr = ndcdesign.design_plr(P, C, dm.models, list(_LIMS), u3=u3)
    q = ndcdesign.design_plrqc(P, C, dm.models[:3], list(_LIMS), quiescent=CAS, u3=u3)
    return {"P": P, "mech": mech, "plr": plr, "q": q}


def _gain(sys: Any, f_hz: float) -> complex:
    return complex(np.asarray(sys(2j * np.pi * f_hz)).ravel()[0])


# The paths are constants (gain-shifted models): N1j = 10^(gj/20) - 10^(g(j-1)/20) from the
# printed gains gj (2 decimals of a dB: 0.06 %). 2 % in vector norm accepts any rounding of
# the gains to 0.1 dB, not a sign slip or a missing P0 = P term.
@answer("14.1", n1_dc=rel(0.02, shape=(4,)),
        hint="eq-plr: N1j = (Pj - P(j-1)) / P with P0 = P; for gain-shifted models Pj/P is "
             "the constant 10^(gain_db_j / 20).")
def _path_gains(unit: int | None) -> dict[str, Any]:
    plr = _designs()["plr"]
    return {"n1_dc": [_gain(p.N, 0.0).real for p in plr.paths]}


# lambda_min: the minimum of a smooth curve over frequency. For the PLRQC it sits at the low-
# frequency end and any grid gives it within 0.5 %: 5 %. For the PLR it is a sharp dip in the
# steep band near 10 Hz: a 100-point log grid over 0.1-1000 Hz misses it by 6 %, a 300-point
# one by 1 %: 10 %, still far from any other feature (the sign is what decides condition 3).
@answer("14.2", lam_min_plrqc=rel(0.05), lam_min_plr=rel(0.10),
        hint="absstab.circle_criterion_mimo(arch.teq(P), s3.Kmin, s3.Kmax) with "
             "s3 = paper.paper_sector(3), for q (PLRQC) and plr; .min_eig_value.")
def _sector3(unit: int | None) -> dict[str, Any]:
    d = _designs()
    s3 = paper.paper_sector(3)
    rq, rp = (absstab.circle_criterion_mimo(d[k].teq(d["P"]), s3.Kmin, s3.Kmax)
              for k in ("q", "plr"))
    return {"lam_min_plrqc": rq.min_eig_value, "lam_min_plr": rp.min_eig_value}


# Closed form: the smallest L_i / k_i over the four B1i channels and B3. 2 % accepts 0.0036
# for 0.00357, not the domain of another channel (the next tightest is 56 % larger).
@answer("14.3", domain3=rel(0.02),
        hint="each channel B1i (limit u1i) stays above slope k_i for |u| <= u1i / k_i; the "
             "domain is the smallest of these (and of 0.2 / 0.999 for B3).")
def _domain3(unit: int | None) -> dict[str, float]:
    lower = np.diag(paper.paper_sector(3).Kmin)[1:]
    return {"domain3": absstab.finite_domain(list(_LIMS) + [_ACT], lower).domain}


# The mean of eq-fb over the 1-10 Hz bins of the Level 1 runs. With spectral_feedback_db and
# the lab's bins the value is exact; including or excluding the 1 Hz and 10 Hz edge bins moves
# it by up to 0.7 dB, so +-1 dB; the PLR and PLRQC values differ by about 25 dB.
@answer("14.4", fb_plr_db=absolute(1.0), fb_plrqc_db=absolute(1.0),
        hint="f, fb = ndcsim.spectral_feedback_db(runs[(name, 1)], P); average fb over "
             "1 <= f <= 10 Hz.")
def _level1_feedback(unit: int | None) -> dict[str, float]:
    d = _designs()
    runs = ndcsim.simulate_batch({"PLR": d["plr"], "PLRQC": d["q"]}, d["mech"],
                                 levels=voicecoil.disturbance_levels((1,)),
                                 rng=np.random.default_rng(1408), duration_s=4.0)
    out = {}
    for name, key in (("PLR", "fb_plr_db"), ("PLRQC", "fb_plrqc_db")):
        f, fb = ndcsim.spectral_feedback_db(runs[(name, 1)], d["P"])
        out[key] = float(np.mean(fb[(f >= 1) & (f <= 10)]))
    return out


# |N14q(j 2 pi 5 Hz)| is an evaluation (3 %: a slip of frequency unit is a factor 6); the
# amplitude uses the large-amplitude asymptote N(A) ~ 4 u14 / (pi A) of the saturation's
# describing function, which at A / u14 ~ 60 differs from the exact inverse by well under 1 %,
# so 5 % accepts either.
@answer("14.5", nq_5=rel(0.03), a_q=rel(0.05),
        hint="evaluate the last path q.paths[-1].N at s = j 2 pi 5; the quiescent path "
             "contributes |N14q| N(A) > 1 up to A = 4 u14 |N14q| / pi.")
def _quiescent_reach(unit: int | None) -> dict[str, float]:
    nq = abs(_gain(_designs()["q"].paths[-1].N, 5.0))
    return {"nq_5": nq, "a_q": 4 * _LIMS[-1] * nq / np.pi}
