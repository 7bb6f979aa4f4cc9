"""Reference answers of Lab 11 (Nyquist-stable control), computed on the paper's surrogate.

Lab 11 runs on the surrogate of O'Brien & O'Brien (2019) (:mod:`ndclab.obrien2019`): one
plant, one compensator, no unit spread, so every reference is the library's own value for the
surrogate and ``unit`` is ignored.
"""

from __future__ import annotations

import functools
from dataclasses import replace

import control
import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.nonlinear import descfcn, limitcycle, loopshape, ndcsim
from ndclab.nonlinear.architectures import LinearLoop
from ndclab.obrien2019 import paper, voicecoil

__all__: list[str] = []

_FS = 5000.0
_DUR_S = 8.0


@functools.cache
def _loop() -> tuple[control.StateSpace, control.StateSpace]:
    P = voicecoil.surrogate_plant()
    C = paper.nyquist_stable_controller(P)
    return C, control.series(C, P)


def _largest_real_part(T: control.LTI, k: float) -> float:
    """Largest real part (1/s) of the closed-loop poles of k T / (1 + k T): > 0 is unstable."""
    return float(np.max(np.real(control.feedback(k * T, 1).poles())))


# Crossover: read on a Bode plot or interpolated on a grid, 2 % (0.8 Hz at 40 Hz). Worst
# positive feedback: the peak of 1/|1+T| is flat near 41 Hz, so a 1 %-spaced grid finds it
# within 0.1 dB; 0.5 dB is a Nichols-chart reading. Minimum feedback below 10 Hz: the same.
@answer("11.1", f_c_hz=rel(0.02), pf_max_db=absolute(0.5), fb_min_db=absolute(0.5),
        hint="evaluate T(j 2 pi f) on a fine grid: crossover where |T| = 1, feedback "
             "20 log10 |1 + T|; the positive feedback is minus its minimum (dB).")
def _loop_measurements(unit: int | None) -> dict[str, float]:
    _, T = _loop()
    return {"f_c_hz": loopshape.crossover_hz(T),
            "pf_max_db": loopshape.worst_positive_feedback_db(T),
            "fb_min_db": loopshape.min_feedback_db(T)}


# The margins are 1/|T| at the -180 deg crossings; a 0.2 dB reading error of |T| is 2.3 %,
# so 3 %. The closed-loop poles at the given gain 0.33 are computed, not read: 5 % (its
# sign is the verdict; the unstable pair sits at +6.6 1/s).
@answer("11.2", k_lower=rel(0.03), k_upper=rel(0.03), re_033=rel(0.05),
        hint="the loop gain k multiplies T: the closed loop of k T is stable only for k "
             "between the two margins; they are 1/|T| where the phase of T crosses -180 deg "
             "just above and just below 0 dB. The poles of k T / (1 + k T): "
             "control.feedback(k * T, 1).poles().")
def _gain_margins(unit: int | None) -> dict[str, float]:
    _, T = _loop()
    gm = loopshape.gain_margins(T)
    return {"k_lower": gm.lower_factor, "k_upper": gm.upper_factor,
            "re_033": _largest_real_part(T, 0.33)}


@functools.cache
def _runs() -> dict[str, ndcsim.Result]:
    """Return the lab's simulations of the linear loop on the surrogate mechanism (same seeds)."""
    C, _ = _loop()
    mech, lin = voicecoil.Mechanism(), LinearLoop(C)
    n = int(round(_DUR_S * _FS))
    kick = np.zeros(n)
    kick[: int(0.05 * _FS)] = 1.0
    runs = {"U3 pulse": ndcsim.simulate(lin, mech, d=kick, label="pulse")}
    batch = ndcsim.simulate_batch({"lin": lin}, mech,
                                  levels=voicecoil.disturbance_levels((0, 1, 4)), rng=11,
                                  duration_s=_DUR_S, fs=_FS)
    runs.update({f"Level {lev}": batch[("lin", lev)] for lev in (0, 1, 4)})
    return runs


# Frequencies: 1 Hz Welch bins with centroid interpolation, or periods counted on the plot
# of u: 3 % (0.3 Hz at 9.5 Hz, 0.5 Hz at 16 Hz). Amplitude of the clean U3 oscillation
# (concentration 0.999): its peak and the equivalent-sinusoid amplitude agree within 1 %;
# 10 % leaves room for reading the peaks on the plot.
@answer("11.3", f_u3_hz=rel(0.03), a_u3_v=rel(0.10), f_u1_hz=rel(0.03),
        hint="use the second half of the drive u of each run (the oscillation has settled): "
             "limitcycle.detect_limit_cycle(u, fs, min_concentration=0.3), or count periods "
             "and read the peaks on the plot.")
def _simulated_limit_cycles(unit: int | None) -> dict[str, float]:
    runs = _runs()
    u3 = limitcycle.detect_limit_cycle(runs["U3 pulse"].u, _FS, min_concentration=0.3)
    u1 = limitcycle.detect_limit_cycle(runs["Level 0"].u, _FS, min_concentration=0.3)
    return {"f_u3_hz": u3.frequency_hz, "a_u3_v": u3.amplitude, "f_u1_hz": u1.frequency_hz}


# The describing-function solutions of 1 + N(a) T(jw) = 0 for the saturation: frequency of
# the -180 deg crossing within 2 %; the amplitudes follow from N(a) = 1/|T| and are as exact
# as |T| there (a = 4 b / (pi N) for a >> b): 0.2 dB of |T| is 2.3 %, so 5 %.
@answer("11.4", f_df_hz=rel(0.02), a_df_v=rel(0.05), a_threshold_v=rel(0.05),
        hint="at a -180 deg crossing of T solve saturation_df(a, 0.2) = 1/|T|: the lowest "
             "crossing (|T| large) gives the stable U3 limit cycle, the crossing at the lower "
             "margin the threshold amplitude.")
def _df_prediction(unit: int | None) -> dict[str, float]:
    _, T = _loop()
    pred = descfcn.predict_limit_cycles(T, control.saturation_nonlinearity(0.2),
                                        np.geomspace(0.21, 100.0, 240))
    big, small = int(np.argmax(pred.amplitudes)), int(np.argmin(pred.amplitudes))
    return {"f_df_hz": float(pred.frequencies[big] / (2 * np.pi)),
            "a_df_v": float(pred.amplitudes[big]),
            "a_threshold_v": float(pred.amplitudes[small])}


# The resonant peak of 1/|1+T| without the lead is sharp (24 dB): a 1 %-spaced grid misses
# it by up to ~0.1 dB, a Nichols reading by more; 1 dB. The closed-loop poles are computed:
# 5 % (negative: still stable, with the slowest-decaying pair at -7.9 1/s).
@answer("11.5", pf_nolead_db=absolute(1.0), re_nolead=rel(0.05),
        hint="rebuild C with replace(NscDesign(), lead_octaves=1e-6), then take the worst "
             "positive feedback of T = C P and the closed-loop poles of T / (1 + T).")
def _no_lead(unit: int | None) -> dict[str, float]:
    P = voicecoil.surrogate_plant()
    C = paper.nyquist_stable_controller(P, replace(paper.NscDesign(), lead_octaves=1e-6))
    T = control.series(C, P)
    return {"pf_nolead_db": loopshape.worst_positive_feedback_db(T),
            "re_nolead": _largest_real_part(T, 1.0)}


# Closed form (Bode's straight-line relation over log2(40/10) = 2 octaves): the feedback at
# 10 Hz for a -12 dB/oct roll-off, 20 log10(1 + 10^(24/20)) = 24.6 dB, and the average slope
# that 38 dB needs, -19 dB/oct. 1 dB and 1 dB/oct accept |T| in place of |1 + T| and
# rounding.
@answer("11.6", fb_12_db=absolute(1.0), slope_38_db_oct=absolute(1.0),
        hint="a slope of s dB/oct kept over n octaves changes |T| by s n dB; the feedback is "
             "20 log10 |1 + T| with |T| = 1 at crossover.")
def _bode_limit(unit: int | None) -> dict[str, float]:
    octaves = float(np.log2(40.0 / 10.0))
    t10_db = 12.0 * octaves
    return {"fb_12_db": float(20 * np.log10(1 + 10 ** (t10_db / 20))),
            "slope_38_db_oct": -38.0 / octaves}
