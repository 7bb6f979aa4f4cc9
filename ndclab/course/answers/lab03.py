"""Reference answers of Lab 03 (§6.3i, disturbance rejection of PD, PID and PD + lead/lag)."""

from __future__ import annotations

from functools import lru_cache

import control
import numpy as np

from ndclab.course.answers import answer, rel
from ndclab.linear import design, measure
from ndclab.rig import Disturbance, Rig, trajectory
from ndclab.rig.controllers import PID

__all__: list[str] = []

# The lab's controllers (§6.3i Steps 1-2): the manual's gains, the same on every unit.
_KP, _KD, _KI = 0.10, 0.016, 1.6
_SETTLE_S = 8.0  # the lab's settling time before the steady-state sine fits
_PERIODS = {0.1: 2, 2.0: 8}  # the lab's measured periods per test frequency


def _controllers() -> dict[str, control.TransferFunction]:
    c_pd = control.tf([_KD, _KP], [1])
    return {"pd": c_pd, "pid": control.tf([_KD, _KP, _KI], [1, 0]),
            "ll": c_pd * design.lead_lag(1.0, 0.2, 1.0)}


@answer("3.1", inv_J=rel(0.05), den_coeffs=rel(0.05, shape=(3,)),
        hint="theta/Td = 1/(J s^2 + khw C(s)); multiply out with C = (kd s + kp)(5 s + 6.28)/"
             "(s + 6.28) and divide by J so that the s^3 coefficient is 1.")
def _closed_loop_c(unit: int | None) -> dict[str, object]:
    # The coefficients scale with khw/J and the gain with 1/J of the unit; a student's
    # identified J and khw are within 1-3 % of the truth (Lab 01), hence 5 %.
    p = Rig(config=1, unit=unit).params
    T = design.disturbance_tfs(p, _controllers()["ll"]).closed_loop
    num, den = (np.asarray(x[0][0], float) for x in control.tfdata(T))
    return {"inv_J": num[0] / den[0], "den_coeffs": den[1:] / den[0]}


@lru_cache(maxsize=8)
def _amplitudes(unit: int | None, f_hz: float) -> tuple[float, float, float]:
    # The lab's experiment on the unit's rig: 1 V sinusoidal disturbance on disk 1, the
    # three controllers, settle 8 s, then a sine fit of encoder 1 at the test frequency.
    c = _controllers()
    laws = [PID(kp=_KP, kd=_KD, derivative="return"),
            PID(kp=_KP, ki=_KI, kd=_KD, derivative="return"),
            design.ControlLaw.from_tfs(c["ll"], [c["ll"]])]
    runs = Rig(config=1, unit=unit).run_batch(
        laws, trajectory.dwell(_SETTLE_S + _PERIODS[f_hz] / f_hz),
        disturbance=Disturbance(disk=1, amplitude_v=1.0, freq_hz=f_hz))
    amps = []
    for run in runs:
        w = run.t >= _SETTLE_S
        amps.append(measure.sine_fit(run.t[w], run.enc(1)[w], f_hz).amplitude)
    return tuple(float(a) for a in amps)


# Amplitudes: a sine fit gives them to a count; reading the peaks of the plotted record
# (1-count quantization, a few counts of chatter, 41 counts for the PID at 0.1 Hz) to a few
# per cent. 10 % passes either, and fails a value read off the wrong trace.
_AMP_HINT = ("the steady-state amplitude (counts) of encoder 1 after the start-up transient, "
             "from a sine fit at the test frequency or half the peak-to-peak.")


@answer("3.2", pd_01hz=rel(0.10), pid_01hz=rel(0.10), ll_01hz=rel(0.10), hint=_AMP_HINT)
def _amplitudes_low(unit: int | None) -> dict[str, float]:
    a = _amplitudes(unit, 0.1)
    return {"pd_01hz": a[0], "pid_01hz": a[1], "ll_01hz": a[2]}


@answer("3.3", pd_2hz=rel(0.10), pid_2hz=rel(0.10), ll_2hz=rel(0.10), hint=_AMP_HINT)
def _amplitudes_high(unit: int | None) -> dict[str, float]:
    a = _amplitudes(unit, 2.0)
    return {"pd_2hz": a[0], "pid_2hz": a[1], "ll_2hz": a[2]}


@answer("3.4", f_lo_hz=rel(0.04), f_hi_hz=rel(0.04),
        hint="evaluate |1/(1 + L(jw))| of the PID loop on a fine logarithmic grid and find "
             "where it exceeds 1.")
def _pid_band(unit: int | None) -> dict[str, float]:
    # The band edges move with khw/J by less than it does (d ln f / d ln(khw/J) < 0.8): a
    # model within 1-3 % moves them by up to 2.5 %; 4 % adds the resolution of a frequency
    # grid. (The peak of |S| is not asked: on this lightly damped loop it moves 2.4 times as
    # much as khw/J, 2.01 -> 1.64 for unit 42's +8 %, more than a model error allows.)
    p = Rig(config=1, unit=unit).params
    L = design.disturbance_tfs(p, _controllers()["pid"]).open_loop
    w = 2 * np.pi * np.logspace(-2, 3, 20001)
    S = np.abs(1 / (1 + L(1j * w))).ravel()
    band = w[S > 1] / (2 * np.pi)
    return {"f_lo_hz": float(band.min()), "f_hi_hz": float(band.max())}
