"""Reference answers of Lab 13 (gain-decreasing NDC, multivariable circle criterion).

Lab 13 runs on the surrogate of O'Brien & O'Brien (2019) (:mod:`ndclab.obrien2019`): one
plant, no unit spread, so every reference is the surrogate's value and ``unit`` is ignored.
The designs, sectors, seeds and grids are those of the lab's own cells.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import control
import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.nonlinear import absstab, descfcn, ndcsim
from ndclab.nonlinear.architectures import LinearLoop
from ndclab.obrien2019 import paper, voicecoil

__all__: list[str] = []

#: B11 limit of the GDNDC (§6.6) and the actuator limit (V).
_EPS1, _ACT = 0.0055, 0.2


@lru_cache(maxsize=1)
def _designs() -> tuple[Any, Any, Any, Any]:
    """Return the lab's surrogate plant P, controller C, GDNDC and linear loop (section 1)."""
    P, C, gd = paper.surrogate_gdndc(limit=_EPS1, B3=_ACT)
    lin = LinearLoop(C, limits_u1=(_EPS1,), B3=_ACT)
    return P, C, gd, lin


def _circle(arch: Any, sector: int) -> absstab.CircleCriterionResult:
    P = _designs()[0]
    s = paper.paper_sector(sector)
    return absstab.circle_criterion_mimo(arch.teq(P), s.Kmin, s.Kmax)


# lambda_min: the minimum of a smooth curve over frequency, so a student's own grid (100-300 log
# points over 0.1-1000 Hz, evaluated with numpy) gives it within 1.5 % (GDNDC: 0.1 %); 5 %
# leaves room for a coarse grid and for reading it off the plot. The verdicts are not graded as
# words: the grader's capture keeps numbers only (see the report on choice answers); the sign
# of lambda_min is condition 3, and M is stable for both loops (no encirclement, P0 = 0).
@answer("13.1", lam_min_1=rel(0.05), lam_min_2=rel(0.05),
        hint="run absstab.circle_criterion_mimo(gd.teq(P), Kmin, Kmax) with the paper's "
             "sector matrices (paper.paper_sector(k)); lambda_min is the smallest eigenvalue "
             "of Z + Z^H over all frequencies (.min_eig_value).")
def _gdndc_sectors(unit: int | None) -> dict[str, Any]:
    gd = _designs()[2]
    return {"lam_min_1": _circle(gd, 1).min_eig_value, "lam_min_2": _circle(gd, 2).min_eig_value}


@answer("13.2", lam_min_lin_1=rel(0.05), lam_min_lin_2=rel(0.05),
        hint="the linear loop is the same 3-channel system with N11 = TNDC3 = 0 "
             "(lin.teq(P)); lambda_min is .min_eig_value of the circle-criterion result.")
def _linear_sectors(unit: int | None) -> dict[str, Any]:
    lin = _designs()[3]
    return {"lam_min_lin_1": _circle(lin, 1).min_eig_value,
            "lam_min_lin_2": _circle(lin, 2).min_eig_value}


# Closed forms (eq-domain): the ratio sat_L(u)/u at |u| = 0.2 V. 2 % accepts the rounding of
# 0.0275 to 0.028 or of 0.055 to 0.056, nothing that confuses L/0.2 with another ratio.
@answer("13.4", kmin_b11=rel(0.02), kmin_b11_2x=rel(0.02),
        hint="sat_L(u)/u is 1 up to |u| = L and L/|u| beyond; its smallest value over "
             "|u| <= 0.2 V is taken at the actuator limit.")
def _sector2_bound(unit: int | None) -> dict[str, float]:
    return {"kmin_b11": absstab.sector_from_saturation(_EPS1, _ACT),
            "kmin_b11_2x": absstab.sector_from_saturation(2 * _EPS1, _ACT)}


# The lab reads the frequency of the sustained line of the linear loop's sensor signal
# (Welch, 1 Hz bins): the peak bin is within half a bin of the line, and a centroid or a
# detector gives it to a fraction of a bin, so +-1 Hz accepts any honest reading of the
# spectrum and rejects the neighbouring features (the 9.5 Hz and 16-17 Hz lines differ by 6 Hz).
@answer("13.5", f_lc_level1_hz=absolute(1.0), f_lc_level4_hz=absolute(1.0),
        hint="take the linear loop's runs at Levels 1 and 4 (runs[('linear', 1)], ...): "
             "r.limit_cycle() or the peak of r.spectrum('y') over the second half.")
def _limit_cycles(unit: int | None) -> dict[str, float]:
    lin = _designs()[3]
    runs = ndcsim.simulate_batch({"linear": lin}, voicecoil.Mechanism(),
                                 levels=voicecoil.disturbance_levels((0, 1, 4)),
                                 rng=np.random.default_rng(13), duration_s=8.0)
    return {f"f_lc_level{lev}_hz": runs[("linear", lev)].limit_cycle().frequency_hz
            for lev in (1, 4)}


# The intersections of C P(jw) with -1/N(A) on the negative real axis. The frequency is that
# of a phase crossover of C P (3 % covers a coarse frequency grid); the amplitude solves
# N(A) = 1/|C P| and is refined by python-control, 5 % covers an amplitude grid of about 7 %
# per step read without interpolation.
@answer("13.6", f_df_hz=rel(0.03), a_small_v=rel(0.05),
        hint="descfcn.predict_limit_cycles(C * P, control.saturation_nonlinearity(0.2), "
             "amplitudes, omega=...) returns the intersections (amplitudes of u in V, "
             "frequencies in rad/s); or solve N(A) |C P(jw)| = 1 at the phase crossovers.")
def _describing_function(unit: int | None) -> dict[str, float]:
    P, C, _, _ = _designs()
    df = descfcn.predict_limit_cycles(C * P, control.saturation_nonlinearity(_ACT),
                                      np.logspace(np.log10(0.21), np.log10(50.0), 80),
                                      omega=2 * np.pi * np.logspace(-1, 3, 2000))
    big, small = int(np.argmax(df.amplitudes)), int(np.argmin(df.amplitudes))
    return {"f_df_hz": float(df.frequencies[big] / (2 * np.pi)),
            "a_small_v": float(df.amplitudes[small])}
