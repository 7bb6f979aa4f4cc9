"""Reference answers of Lab 16 (§6.11i item 6, observer-based control and LQG on Plant #2)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ndclab.course.answers import absolute, answer, factor, rel
from ndclab.linear import lqg
from ndclab.rig import Imperfections, Rig, StateFeedback, trajectory

__all__: list[str] = []

_Q = np.diag([0.0, 0.0, 1.0, 0.0])  # §6.7i / A.4i: weight theta2 only, r = 1
_SIGMA_NM = 0.01  # the lab's process noise: 0.01 N m per sample on disk 1
_STEP = 500  # the lab's step (counts), 1 s up then 1 s back
_HOLD = (0.5, 1.0)  # the window "at rest" after the step (s)
#: the lab's friction-free rig: only the quantizers, the DAC/drive limits and the lag remain
_LINEAR = Imperfections(coulomb_nm=(0.0, 0.0, 0.0), cogging_nm=0.0, ripple_fraction=0.0)


def _design(unit: int | None) -> lqg.LqgDesign:
    # The lab's design on the unit's true Plant #2 at the servo period.
    rig = Rig(config=2, unit=unit)
    return lqg.lqg_design(rig.params, rig.Ts, Q=_Q, r=1.0, torque_std_nm=_SIGMA_NM)


# The identified Plant #2 of Lab 01 moves the dlqr gain by < 0.1 % (units None, 3, 7, 42);
# the Riccati iteration, run to convergence, adds < 1e-10; 1 % still rejects Lab 07's
# continuous gain (1.9 % off at Ts = 0.884 ms).
@answer("16.1", K_dlqr=rel(0.01, shape=(4,)),
        hint="iterate P <- Q + A^T P (A - B K), K = (r + B^T P B)^-1 B^T P A on the ZOH model "
             "(A, the effort column B) until K stops changing (a few thousand steps).")
def _gain(unit: int | None) -> dict[str, np.ndarray]:
    return {"K_dlqr": _design(unit).K}


# Uniform rounding error: q^2 / 12 with q = 1 count, whatever the unit. Over the ~1200
# samples of the lab's run where disk 2 moves faster than 100 counts/s the sample variance
# scatters by ~0.002; measured 0.082-0.086 over units None, 3, 5, 7, 11, 42 (the whole run,
# with the slow creep near rest where the model does not hold, gives 0.083-0.093): +-0.008.
@answer("16.2", var_q=absolute(0.008),
        hint="np.var of run_lin.enc(2) - x_true[2] over the samples with |x_true[3]| > 100 "
             "counts/s, x_true from ndl.linear.lqg.true_states(rig_lin, run_lin); counts^2.")
def _quantization(unit: int | None) -> dict[str, float]:
    return {"var_q": lqg.QUANTIZATION_VARIANCE}


# The slowest closed-loop pole is the observer's disk-2 pair (2.17-2.20 Hz, zeta 0.383 over
# the units); the identified model moves them by < 0.1 % and < 0.001: 2 % and +-0.02.
@answer("16.3", slow_hz=rel(0.02), slow_zeta=absolute(0.02),
        hint="eigenvalues z of the 8 x 8 closed loop [[A + B Dy C, B Cc], [By C, Ac]]; "
             "s = ln(z) / Ts; the pole of smallest |s|: |s| / (2 pi) Hz and -Re(s) / |s|.")
def _slowest(unit: int | None) -> dict[str, float]:
    d = _design(unit)
    s = np.log(d.closed_loop_poles().astype(complex)) / d.Ts
    i = int(np.argmin(np.abs(s)))
    return {"slow_hz": float(abs(s[i]) / (2 * np.pi)), "slow_zeta": float(-s[i].real / abs(s[i]))}


@lru_cache(maxsize=8)
def _chatter(unit: int | None) -> float:
    d = _design(unit)
    rig = Rig(config=2, unit=unit)
    runs = rig.run_batch([StateFeedback(K=d.K.tolist(), kpf=d.kpf), d.controller()],
                         trajectory.step(_STEP, dwell_s=1.0))
    w = (runs[0].t >= _HOLD[0]) & (runs[0].t < _HOLD[1])
    lqr_rms, lqg_rms = (float(np.std(r.control_v[w])) for r in runs)
    return lqg_rms / lqr_rms


# The ratio (0.12-0.15 over units None, 3, 7, 42) moves by up to 5 % with the identified
# model: the LQR's chatter is a train of one-sample kicks, each count flip of theta2 gives
# K4/Ts = 0.9 V, and a slightly different gain shifts when the flips happen. A factor 1.25.
@answer("16.4", chatter_ratio=factor(1.25, 1.25),
        hint="np.std(run.control_v) over 0.5 <= t < 1.0 s of each step run (volts), LQG "
             "divided by LQR.")
def _chatter_answers(unit: int | None) -> dict[str, float]:
    return {"chatter_ratio": _chatter(unit)}
