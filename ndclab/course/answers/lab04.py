"""Reference answers of Lab 04 (§6.4i, collocated PD control of the two-disk Plant #2)."""

from __future__ import annotations

import control
import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.linear import analysis, design, disturbance, freedecay
from ndclab.rig import Rig, trajectory
from ndclab.rig.controllers import PID
from ndclab.rig.ecp205 import PlantParams

__all__: list[str] = []

# The lab's two designs (§6.4i Steps 3 and 5): the manual's gains, the same on every unit.
_HIGH, _LOW = (1.0, 0.09), (0.06, 0.015)


def _plant(unit: int | None) -> PlantParams:
    return Rig(config=2, unit=unit).params


def _law(kp: float, kd: float) -> design.ControlLaw:
    C = control.tf([kd, kp], [1.0])
    return design.ControlLaw.from_tfs(C, [C, 0.0])


def _poles_hz(unit: int | None, gains: tuple[float, float]) -> np.ndarray:
    return analysis.closed_loop_poles(_plant(unit), _law(*gains)) / (2 * np.pi)


def _upper(p: complex) -> list[float]:
    return [float(p.real), float(abs(p.imag))]


@answer("4.1", fast_hz=rel(0.07), slow_hz=rel(0.05), resonant_hz=rel(0.03, shape=(2,)),
        hint="the poles are the roots of D(s) + (kp + kd s) khw N1(s) (divide by 2 pi for "
             "Hz); the resonant pair sits just beside the zeros of N1.")
def _poles_high(unit: int | None) -> dict[str, object]:
    # A model within 2 % in J and k and 3 % in khw, with c within a factor of 2, moves the
    # fast pole (about -khw kd / J1) by up to 6.2 %, the slow one by 1.3 %, the resonant
    # pair (near sqrt(k1/J2)) by 2.1 % of its magnitude (worst case of those errors).
    p = _poles_hz(unit, _HIGH)
    real = np.sort(p[np.abs(p.imag) < 1e-9].real)
    res = p[p.imag > 1e-9]
    return {"fast_hz": real[0], "slow_hz": real[1], "resonant_hz": _upper(res[0])}


@answer("4.2", slow_re_hz=rel(0.12), resonant_hz_low=rel(0.05, shape=(2,)),
        hint="roots of D(s) + (kp + kd s) khw N1(s) with kp = 0.06, kd = 0.015: the slow "
             "pair is the better damped one, the resonant pair the one near 1.9 Hz.")
def _poles_low(unit: int | None) -> dict[str, object]:
    # The slow pair (-1.4 +- 0.3j Hz on the manual's unit) is near critical damping: on some
    # units it is two real poles, so the answer is the mean of their real parts, which is
    # defined either way. It moves 1.8 times as much as khw and by 5 % for a factor of 2 in
    # c: the errors above move it by up to 14 % (worst case), 9 % for Lab 01's typical
    # identification (khw 1.5 %, J 1 %, c twice too large), hence 12 %; the resonant pair
    # moves by up to 3.8 % of its magnitude, hence 5 %.
    p = _poles_hz(unit, _LOW)
    zeta = -p.real / np.abs(p)
    order = np.argsort(zeta)  # the two least damped first: the resonant pair
    res = p[order[:2]]
    slow = p[order[2:]]
    return {"slow_re_hz": float(np.mean(slow.real)),
            "resonant_hz_low": _upper(res[np.argmax(res.imag)])}


@answer("4.3", f_ring_hz=rel(0.03),
        hint="time the oscillation of encoder 2 after the first 0.3 s of the high-gain step "
             "(e.g. freedecay.free_response, or count the peaks).")
def _ringing(unit: int | None) -> dict[str, float]:
    # The lab's experiment on the unit's rig; a free-response fit over three cycles gives the
    # frequency to better than 1 %, counting peaks on the plot to 2-3 %.
    r = Rig(config=2, unit=unit).run(PID(kp=_HIGH[0], kd=_HIGH[1]),
                                     trajectory.step(500, dwell_s=2.0))
    m = (r.t > 0.3) & (r.t < 2.0)
    ring = freedecay.free_response(r.t[m], r.enc(2)[m])
    return {"f_ring_hz": float(ring.omega_d / (2 * np.pi))}


@answer("4.4", pm_low_deg=absolute(4.0), wc_high_hz=rel(0.04), wc_low_hz=rel(0.04),
        n_phase_crossings=absolute(0.5),
        hint="L(s) = (kp + kd s) khw N1(s)/D(s), continuous (no sampling): the gain crossover "
             "is where |L| = 1, the phase margin 180 deg plus the phase there; a phase "
             "crossover is a frequency where the phase is -180 deg.")
def _margins(unit: int | None) -> dict[str, float]:
    # Worst case over J, k within 2 %, khw within 3 %, c1 within 0.7-1.5 and c2 within
    # 0.7-2.5 times the truth (free-decay damping is inflated by Coulomb friction, Lab 01):
    # the crossovers move by up to 3 %, the low-gain phase margin by up to 3 deg. The
    # high-gain phase margin is not graded: its crossover lies on the N1 zero and the margin
    # moves by 10-20 deg with c2. The continuous loop never reaches -180 deg (infinite gain
    # margin): no phase crossover.
    p = _plant(unit)
    out = {"n_phase_crossings": 0.0}
    for tag, (kp, kd) in (("high", _HIGH), ("low", _LOW)):
        _, pm, _, _, wgc, _ = control.stability_margins(
            analysis.state_feedback_open_loop(p, [kp, kd, 0.0, 0.0]))
        out[f"wc_{tag}_hz"] = float(wgc) / (2 * np.pi)
        if tag == "low":
            out["pm_low_deg"] = float(pm)
    return out


@answer("4.5", stiff1_high=rel(0.05), stiff2_high=rel(0.05), stiff1_low=rel(0.05),
        stiff2_low=rel(0.05), stiff2_pid=rel(0.05),
        hint="a static torque at disk 2 is resisted by the servo spring kp khw at disk 1, in "
             "series with the shaft k1 at disk 2 (Eq. 4.3).")
def _stiffness(unit: int | None) -> dict[str, float]:
    # kp khw and k1 kp khw/(kp khw + k1) move with khw and k1, which an identification gets
    # within 1-3 %: 5 %. With integral action the servo is infinitely stiff: T/theta2 = k1.
    p = _plant(unit)
    out = {}
    for tag, gains in (("high", _HIGH), ("low", _LOW)):
        s = disturbance.static_stiffness(p, _law(*gains), 2).stiffness
        out[f"stiff1_{tag}"], out[f"stiff2_{tag}"] = float(s[0]), float(s[1])
    out["stiff2_pid"] = float(p.k1)
    return out
