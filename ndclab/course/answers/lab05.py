"""Reference answers of Lab 05 (§6.5i, noncollocated PD control with a notch filter)."""

from __future__ import annotations

import warnings
from functools import lru_cache

import control
import numpy as np

from ndclab.course.answers import absolute, answer, rel
from ndclab.linear import analysis, design, disturbance, freedecay, measure
from ndclab.rig import Rig, UnstableDesignWarning, trajectory
from ndclab.rig.ecp205 import PlantParams

__all__: list[str] = []

# The lab's grids (Step 1 root locus, optional exercise C gain factors and sample periods).
_KV_GRID = np.linspace(0.0005, 0.05, 100)
_GAIN_FACTORS = (5.0, 8.0, 10.0, 10.5, 11.0, 11.25, 11.5, 12.0)
_SERVO_MULTIPLES = (50, 60, 65, 70, 75)


def _plant(unit: int | None) -> PlantParams:
    return Rig(config=2, unit=unit).params


def _rate_damping(p: PlantParams) -> tuple[float, float]:
    """Return the Kv of the most damped flexible pair on the lab's grid, and its damping."""
    d = design.rate_feedback_notch(p)
    L_rate = control.tf(np.polymul([1.0, 0.0], d.N1), d.D)
    loci = analysis.root_locus_data(L_rate, _KV_GRID).loci
    zeta = [min(-q.real / abs(q) for q in row if q.imag > 1e-6) for row in loci]
    k = int(np.argmax(zeta))
    return float(_KV_GRID[k]), float(zeta[k])


def _ts_oscillating(run) -> bool:
    """Return the lab's test of a sustained oscillation in a sample-period run."""
    if run.aborted:
        return True
    early = np.ptp(run.enc(2)[(run.t > 2.0) & (run.t < 3.0)])
    late = np.ptp(run.enc(2)[run.t > run.t[-1] - 1.0])
    return bool(late > 0.5 * early and late > 20)


def _oscillation_hz(run) -> float:
    """Return the frequency (Hz) of encoder 2 after 3 s (earlier if the run aborted)."""
    w = run.t > min(3.0, run.t[-1] - 1.5)
    return float(freedecay.free_response(run.t[w], run.enc(2)[w]).omega_d / (2 * np.pi))


@answer("5.1", Kv_best=rel(0.20), zeta_best=rel(0.04),
        hint="close u = -Kv s theta1: the flexible roots of D + Kv s khw N1; for each Kv of the "
             "grid take the damping ratio -Re/|p| of the complex pair and find its maximum.")
def _rate_gain(unit: int | None) -> dict[str, float]:
    # The damping is flat near its maximum (0.198 at Kv = 0.01, 0.201 at 0.0115): a model
    # within 2-3 % (c within a factor of 2) moves the best Kv by up to 10 % (the grid step is
    # 4 %), the best damping by up to 2.3 %.
    kv, zeta = _rate_damping(_plant(unit))
    return {"Kv_best": kv, "zeta_best": zeta}


@answer("5.3", gm_db=absolute(1.0), pm_deg=absolute(4.0),
        hint="break the loop at theta2 with the rate loop closed: L = (kp + kd s) khw N2 Nn/"
             "(Dn D*), D* = D + Kv s khw N1 (d.open_loop()), then analysis.loop_margins.")
def _margins(unit: int | None) -> dict[str, float]:
    # Designed and evaluated on a model within 2-3 % (c within 0.7-2.5 times the truth) the
    # margins move by up to 0.3 dB and 2.3 deg.
    m = analysis.loop_margins(design.rate_feedback_notch(_plant(unit)).open_loop())
    return {"gm_db": m.gm_db, "pm_deg": m.pm_deg}


@answer("5.4", stiff_1=rel(0.05), stiff_22=rel(0.05),
        hint="at equilibrium the drive torque balances the disturbance torque, and the static "
             "control acts on theta2 only (Eq. 5.4).")
def _stiffness(unit: int | None) -> dict[str, float]:
    # Both are kp khw: khw within 1-3 %, hence 5 %. (T2/theta1 = k kp khw/(k - kp khw) is not
    # graded: with kp khw near k it moves 4 times as much as khw, 23-37 % for a 3 % error.)
    p = _plant(unit)
    law = design.rate_feedback_notch(p).law()
    s1 = disturbance.static_stiffness(p, law, 1).stiffness
    s2 = disturbance.static_stiffness(p, law, 2).stiffness
    return {"stiff_1": float(s1[1]), "stiff_22": float(s2[1])}


@lru_cache(maxsize=8)
def _gain_margin_rig(unit: int | None) -> float:
    r2 = Rig(config=2, unit=unit)
    d = design.rate_feedback_notch(r2.params)
    laws = [design.rate_feedback_notch(r2.params, kp=f * d.kp, kd=f * d.kd).law()
            for f in _GAIN_FACTORS]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnstableDesignWarning)
        runs = r2.run_batch(laws, trajectory.dwell(8.0), initial_counts=[200, 200],
                            sample_every=4)
    for f, run in zip(_GAIN_FACTORS, runs, strict=True):
        if run.aborted or measure.sustained_oscillation(run.t, run.enc(2)):
            return float(20 * np.log10(f))
    return float(20 * np.log10(_GAIN_FACTORS[-1]))  # not reached on the grid: its last point


@answer("5.5", gm_rig_db=absolute(0.75),
        hint="the smallest gain factor of the grid whose run aborts or still oscillates at "
             "the end (measure.sustained_oscillation), as 20 log10(factor).")
def _experimental_margin(unit: int | None) -> dict[str, float]:
    # The lab's experiment on the unit's rig, the notch designed on the unit's plant. A notch
    # designed on a model within 2-3 % oscillates from the same grid point or the next
    # (0.2-0.4 dB apart); a student who calls the decaying-but-still-ringing factor 10.5 or
    # 11 sustained is within 0.6 dB. Hence 0.75 dB.
    return {"gm_rig_db": _gain_margin_rig(unit)}


@answer("5.6", ts_limit_ms=rel(0.08), f_osc_hz=rel(0.05),
        hint="the first sample period of the grid whose run still oscillates at its end (the "
             "lab's test), and the frequency of that oscillation after t = 3 s.")
def _sample_period_limit(unit: int | None) -> dict[str, float]:
    # The lab's experiment on the unit's rig. The grid steps by 4.4 ms (7 %) near 60 ms: a
    # notch from a model within 2-3 % moves the limit by at most one step, hence 8 %; the
    # oscillation frequency from a free-response fit over its 10 cycles: 5 %.
    p = _plant(unit)
    law = design.rate_feedback_notch(p).law()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnstableDesignWarning)
        for mm in _SERVO_MULTIPLES:
            r = Rig(config=2, servo_multiple=mm, unit=unit)
            run = r.run(law, trajectory.dwell(6.0), initial_counts=[200, 200], sample_every=4)
            if _ts_oscillating(run):
                return {"ts_limit_ms": 1e3 * r.Ts_control, "f_osc_hz": _oscillation_hz(run)}
    raise ValueError(f"unit={unit}: no sample period of {_SERVO_MULTIPLES} is unstable")


@answer("5.7", gm_c_db=absolute(1.5), pm_c_deg=absolute(4.0),
        hint="break the collocated loop at theta1 with the rate loop closed: L_c = (kp + kd s) "
             "khw N1 Nn/(Dn D*), i.e. d.N1 in place of d.N2 in d.open_loop(); then "
             "analysis.loop_margins.")
def _collocated_margins(unit: int | None) -> dict[str, float]:
    # As for 5.3 (the same notch, gains and D*; N1 instead of N2), but the collocated phase
    # crossover (~45 Hz) moves more with the plant: designing on the manual's model instead
    # of the unit's moves the margins by up to 1.4 dB and 3.5 deg (units 1, 2, 3, 5, 7, 42),
    # an identified model (within 2-3 %) by less. Hence 1.5 dB and 4 deg.
    d = design.rate_feedback_notch(_plant(unit))
    L_c = control.tf(np.polymul(np.polymul([d.kd, d.kp], d.Nn), d.N1),
                     np.polymul(d.Dn, d.D_star))
    m = analysis.loop_margins(L_c)
    return {"gm_c_db": m.gm_db, "pm_c_deg": m.pm_deg}
