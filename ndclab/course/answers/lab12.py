"""Reference answers of Lab 12 (imperfect actuators and input domains), on the paper's surrogate.

Lab 12 runs on the surrogate voice coil of O'Brien & O'Brien (2019)
(:mod:`ndclab.obrien2019`): one mechanism, no unit spread, so every reference is the
library's own value for the surrogate, from the lab's seeded records, and ``unit`` is ignored.
"""

from __future__ import annotations

import functools
from dataclasses import replace

import control
import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.nonlinear import loopshape, ndcsim
from ndclab.nonlinear.architectures import LinearLoop
from ndclab.obrien2019 import identification, paper, voicecoil

__all__: list[str] = []

_FS = 5000.0
_EPS1_V = voicecoil.DEFAULT_EPS1_V
_ACT_V = 0.2


@functools.cache
def _plant_and_controller() -> tuple[control.StateSpace, control.StateSpace]:
    P = voicecoil.surrogate_plant()
    return P, paper.nyquist_stable_controller(P)


# The lab identifies 0.01 Vrms first and 0.05 Vrms second from default_rng(2019). Another
# record moves the slopes by ~0.2 dB/oct and the deficits by ~0.4 dB (seeds 1, 2); a slope fit
# over other bins of 10-50 Hz, or a deficit over a slightly different band, by as much again:
# 1 dB/oct and 1 dB (norms of the pairs).
@answer("12.1", slopes_db_oct=absolute(1.0, shape=(2,)), deficits_db=absolute(1.0, shape=(2,)),
        hint="fit 20 log10|H| against log2(f) over 10-50 Hz (np.polyfit, degree 1) for the "
             "slope; average 20 log10(|P| / |H|) over the bins of 16-24 Hz for the deficit.")
def _fig7_shapes(unit: int | None) -> dict[str, np.ndarray]:
    P, _ = _plant_and_controller()
    mech, rng = voicecoil.Mechanism(), np.random.default_rng(2019)
    shapes = [identification.modulus_shape(identification.identify_at_rms(mech, r, rng=rng), P)
              for r in (0.01, 0.05)]
    return {"slopes_db_oct": np.array([s.slope_db_per_oct for s in shapes]),
            "deficits_db": np.array([s.deficit_db for s in shapes])}


# The reference is choose_eps1 on its own records (seed 0: 0.041 V; seeds 0-2 give
# 0.040-0.041 V). A student interpolates the lab's 10-level grid (another seed) between 0.03
# and 0.04 Vrms, linearly in dB against rms or log rms: 0.0387-0.0388 V, 6 % low. 10 %.
@answer("12.2", eps1_v=rel(0.10),
        hint="find the two neighbouring drive levels whose 5-50 Hz deficit lies above and "
             "below 6 dB and interpolate between them the rms at which it equals 6 dB.")
def _eps1(unit: int | None) -> dict[str, float]:
    return {"eps1_v": identification.choose_eps1(voicecoil.Mechanism(), rng=0)}


@functools.cache
def _linear_runs() -> dict[int, ndcsim.Result]:
    """Return the lab's linear-loop runs (no friction, limit removed), seeds 100 + level."""
    P, C = _plant_and_controller()
    return {lev: ndcsim.simulate(LinearLoop(C, B3=1e3), P, d_rms=voicecoil.disturbance_rms(lev),
                                 rng=100 + lev) for lev in range(5)}


def _fractions(u: np.ndarray, eps1: float = _EPS1_V) -> np.ndarray:
    return np.array(voicecoil.InputDomains(eps1=eps1, act=_ACT_V).fractions(u))


# Shares of the samples of u in U1, U2, U3 (norm of the three). On the lab's records they are
# exact; another 8 s record (seeds 7-9, 102-103) moves them by up to 0.04 (norm): 0.05.
@answer("12.3", frac_level2=absolute(0.05, shape=(3,)), frac_level3=absolute(0.05, shape=(3,)),
        hint="classify every sample of lin[level].u: U1 |u| <= eps1, U2 eps1 < |u| <= 0.2 V, "
             "U3 |u| > 0.2 V, and divide the counts by the number of samples.")
def _domain_fractions(unit: int | None) -> dict[str, np.ndarray]:
    runs = _linear_runs()
    return {"frac_level2": _fractions(runs[2].u), "frac_level3": _fractions(runs[3].u)}


# U1 shares for eps1 = 0.005, 0.04, 0.15 V (norm of the three); the same record spread: 0.05.
@answer("12.4", u1_level1=absolute(0.05, shape=(3,)), u1_level3=absolute(0.05, shape=(3,)),
        hint="the U1 share is the fraction of samples with |u| <= eps1; repeat for each eps1.")
def _eps1_extremes(unit: int | None) -> dict[str, np.ndarray]:
    runs = _linear_runs()
    e1 = (0.005, 0.04, 0.15)
    return {"u1_level1": np.array([_fractions(runs[1].u, e)[0] for e in e1]),
            "u1_level3": np.array([_fractions(runs[3].u, e)[0] for e in e1])}


# The lower margin in dB (negative, a loss of gain): 1/|T| at the -180 deg crossing just above
# 0 dB; 0.3 dB is a careful Bode/Nichols reading. The closed-loop poles with the loop gain
# lowered by the deficits of Exercise 12.1: near the lower margin the real part moves by
# ~1.5 1/s per dB of deficit, so the 0.05 Vrms one (-4.9 1/s) needs 15 % for a deficit off by
# 0.2 dB (rounding, another band); the 0.01 Vrms one (+17.4 1/s) barely moves.
@answer("12.5", lower_db=absolute(0.3), re_001=rel(0.15), re_005=rel(0.15),
        hint="a gain shift of D dB multiplies T by k = 10^(-D/20); the closed loop is unstable "
             "when the largest real part of the poles of control.feedback(k * T, 1) is > 0, "
             "i.e. when D exceeds the size of the lower margin in dB.")
def _gain_shift_poles(unit: int | None) -> dict[str, float]:
    P, C = _plant_and_controller()
    T = control.series(C, P)
    d = _fig7_shapes(unit)["deficits_db"]

    def largest_real_part(deficit_db: float) -> float:
        k = 10 ** (-deficit_db / 20)
        return float(np.max(np.real(control.feedback(k * T, 1).poles())))

    return {"lower_db": loopshape.gain_margins(T).lower_db,
            "re_001": largest_real_part(d[0]), "re_005": largest_real_part(d[1])}


def _superposition_pct(mech: voicecoil.Mechanism, w: np.ndarray, rms: float) -> float:
    y1 = voicecoil.simulate_open_loop(mech, rms * w, _FS)
    y2 = voicecoil.simulate_open_loop(mech, 2 * rms * w, _FS)
    return float(100 * np.linalg.norm(y2 - 2 * y1) / np.linalg.norm(2 * y1))


# The prompt fixes the record (default_rng(3), 10000 samples), so the errors are exact up to
# the definition (e.g. the norm taken after a short start-up): 5 % of each (vector norm for the
# three), 15 % for the small error without the limit. The U1 share of a 0.05 Vrms Gaussian
# drive is 0.576 in theory, 0.572 on this record: 0.03.
@answer("12.6", err_pct=rel(0.05, shape=(3,)), err_mid_pct=rel(0.15),
        u1_share_005=absolute(0.03),
        hint="simulate_open_loop(mech, r * w, 5000.0) and with 2 r w; the error is "
             "||y(2u) - 2 y(u)|| / ||2 y(u)|| in %. Without the limit: "
             "replace(mech, u_limit_v=np.inf).")
def _superposition(unit: int | None) -> dict[str, np.ndarray | float]:
    mech = voicecoil.Mechanism()
    w = np.random.default_rng(3).standard_normal(10000)
    err = np.array([_superposition_pct(mech, w, r) for r in (0.005, 0.05, 0.3)])
    mid = _superposition_pct(replace(mech, u_limit_v=np.inf), w, 0.3)
    share = float(np.mean(np.abs(0.05 * w) <= _EPS1_V))
    return {"err_pct": err, "err_mid_pct": mid, "u1_share_005": share}
