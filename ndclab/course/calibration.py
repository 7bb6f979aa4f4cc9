"""Calibrating the virtual drive on the manual's hardware observations, and testing it.

The manual reports what its apparatus did at large efforts (§6.8i, §6.9i) and the rig, with
the linear A.1i gain chain up to the DAC's ±10 V (7 N·m), does not reproduce it. This module
states each observation as an experiment on the rig (:data:`OBSERVATIONS`), builds candidate
drive models from stated mechanisms, each parameter calibrated on **one** observation
(:func:`drive_models`), and evaluates every model on every observation, so that the ones
not used for calibration are predictions (:func:`study`). ``python -m
ndclab.course.calibration`` writes the result to ``data/calibration.csv``.
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from ndclab import validate
from ndclab.course import _checks
from ndclab.linear import design, statefb
from ndclab.linear.analysis import loop_margins
from ndclab.linear.measure import oscillation_onset
from ndclab.linear.sampling import sampled_loop_radius
from ndclab.rig import ecp205
from ndclab.rig.apparatus import Rig
from ndclab.rig.controllers import PID
from ndclab.rig.hardware import Imperfections, SafetyLimits
from ndclab.rig.trajectory import step, sweep

__all__ = ["DriveModel", "Observation", "OBSERVATIONS", "calibration_markdown", "drive_models",
           "lag_for_gain_margin", "parts_rows", "study", "write_csv", "BELT_GRID",
           "belt_compliance", "belt_row"]

_U_MAX_V = 32767 * ecp205.KC  # largest DAC output (V)
_PD_2HZ = PID(kp=0.10, kd=0.016, derivative="forward")  # §6.8i: the §6.2i 2 Hz critical PD


@dataclass(frozen=True)
class Observation:
    """One hardware observation of the manual, as an experiment on the rig.

    Attributes
    ----------
    key : str
        Short name.
    where : str
        Section and figure or answer of the manual.
    quantity : str
        What is observed.
    unit : str
        Its unit.
    manual : float
        The manual's value.
    measure : callable
        ``measure(imperfections) -> float``: the same experiment on the nominal rig.
    """

    key: str
    where: str
    quantity: str
    unit: str
    manual: float
    measure: Callable[[Imperfections], float]


def _step16000(imp: Imperfections):
    r = Rig(config=1, imperfections=imp)
    run = r.run(_PD_2HZ, step(16000, dwell_s=1.0))
    up = run.t < 1.0
    return r, run, up


def _dac_saturated_ms(imp: Imperfections) -> float:
    r, run, up = _step16000(imp)
    return 1e3 * np.sum(np.abs(run.control_v[up]) >= _U_MAX_V - 1e-9) * r.Ts


def _at_torque_limit_ms(imp: Imperfections) -> float:
    """Time the drive delivers its largest available torque (current or back-EMF limit)."""
    r, run, up = _step16000(imp)
    speed = np.gradient(run.enc(1), run.t)[up]
    linear = Rig(config=1, imperfections=dataclasses.replace(
        imp, drive_torque_limit_nm=None, drive_no_load_speed_rad_s=None))
    demand = np.abs(linear.drive_torque_nm(run.control_v[up]))  # the torque asked for
    if imp.drive_torque_limit_nm is None:
        return 1e3 * np.sum(demand >= 10.0 * ecp205.KAKTKP - 1e-9) * r.Ts
    applied = np.abs(r.drive_torque_nm(run.control_v[up], speed))
    return 1e3 * np.sum(applied < demand - 1e-9) * r.Ts


def _pole_placement():
    # the manual's §6.6i design (the library default): Ans. A prints kd = 0.056
    return statefb.pole_placement(ecp205.manual_plant(2)).law()


def _limit_cycle_onset(imp: Imperfections) -> float:
    """§6.8i procedure: 500-count increments until a sustained oscillation (or an abort)."""
    r2 = Rig(config=2, imperfections=imp, limits=SafetyLimits(max_deflection_counts=None))
    onset = oscillation_onset(r2, _pole_placement(), range(500, 24001, 500)).amplitude
    return float("nan") if onset is None else onset


def _largest_sweep(controller_of: Callable, imp: Imperfections) -> float:
    """§6.9i at 1/2 J2: the largest sweep amplitude (100-count grid) that does not abort."""
    rig = Rig(config=2, inertia="half", imperfections=imp)
    ctrl = controller_of()
    ok = 0.0
    for amp in (100, 200, 300, 400):
        if rig.run(ctrl, sweep(amp, 0.1, 10.0, 30.0, log=True)).aborted:
            break
        ok = float(amp)
    return ok


def _lqr():
    fam = statefb.lqr_family(ecp205.manual_plant(2), np.diag([0.0, 0.0, 1.0, 0.0]), [1.0])
    return fam.to_controller(0)


#: The observations, in the manual's words: §6.8i Ans. B "the control effort is saturated for
#: nearly 200 ms" (read two ways: the DAC command at ±10 V, or the drive at its torque
#: limit), Fig. 6.8-3i's limit cycle at a 4000-count step, and §6.9i's sweeps at 1/2 J2,
#: "reduced to 100 counts" for the pole-placement and the LQR systems.
OBSERVATIONS = (
    Observation("sat_dac", "§6.8i Ans. B", "16,000-count step: DAC at ±10 V", "ms", 200.0,
                _dac_saturated_ms),
    Observation("sat_torque", "§6.8i Ans. B", "16,000-count step: drive at its limit", "ms",
                200.0, _at_torque_limit_ms),
    Observation("onset", "§6.8i Fig. 6.8-3i", "step that starts the limit cycle", "counts",
                4000.0, _limit_cycle_onset),
    Observation("sweep_pp", "§6.9i", "1/2 J2 pole placement: largest sweep", "counts", 100.0,
                lambda imp: _largest_sweep(_pole_placement, imp)),
    Observation("sweep_lqr", "§6.9i", "1/2 J2 LQR: largest sweep", "counts", 100.0,
                lambda imp: _largest_sweep(_lqr, imp)),
)


@dataclass(frozen=True)
class DriveModel:
    """A candidate drive: its mechanism, its calibrated parameters, and where they come from.

    Attributes
    ----------
    name : str
        Short name.
    mechanism : str
        The physical mechanism.
    imperfections : Imperfections
        The rig's imperfections with this drive.
    calibrated_on : tuple of str
        Keys of the :data:`OBSERVATIONS` (or a manual statement) each parameter was fitted to.
    parameters : str
        The calibrated values, in words.
    """

    name: str
    mechanism: str
    imperfections: Imperfections
    calibrated_on: tuple[str, ...]
    parameters: str


def drive_models(base: Imperfections | None = None) -> list[DriveModel]:
    """Build the candidate drives, each parameter calibrated on one observation.

    Parameters
    ----------
    base : Imperfections, optional
        The other imperfections (default: the rig's defaults).

    Returns
    -------
    list of DriveModel
        The linear A.1i drive (the default), a current limit calibrated on Ans. B's 200 ms,
        a current limit at §6.9i's "linear DAC range of ±5 V" (5 V x 0.70 N·m/V), and that
        limit with back-EMF, the no-load speed calibrated on Ans. B's 200 ms.
    """
    if base is not None and not isinstance(base, Imperfections):
        raise TypeError(f"base must be an Imperfections or None, got {type(base).__name__}")
    base = Imperfections() if base is None else base

    def limit(t_nm, w0=None):
        return dataclasses.replace(base, drive_torque_limit_nm=float(t_nm),
                                   drive_no_load_speed_rad_s=w0)

    t_b = brentq(lambda t: _at_torque_limit_ms(limit(t)) - 200.0, 0.6, 3.5, xtol=5e-3)
    t_5v = 5.0 * ecp205.KAKTKP
    w0 = brentq(lambda w: _at_torque_limit_ms(limit(t_5v, w)) - 200.0, 8.0, 200.0, xtol=0.05)
    return [
        DriveModel("linear", "A.1i gain chain up to the DAC's ±10 V (7 N·m)",
                   dataclasses.replace(base, drive_torque_limit_nm=None,
                                       drive_no_load_speed_rad_s=None), (), "none"),
        DriveModel("current limit (Ans. B)", "amplifier current limit", limit(t_b),
                   ("sat_torque",), f"{t_b:.2f} N·m"),
        DriveModel("current limit (±5 V)", "amplifier current limit at §6.9i's 'linear "
                   "DAC range of ±5 V' (the rig's default)", limit(t_5v), ("§6.9i ±5 V",),
                   f"{t_5v:.2f} N·m"),
        DriveModel("current limit (±5 V) + back-EMF", "current limit, and the supply "
                   "voltage runs out at speed (torque falls linearly with disk-1 speed)",
                   limit(t_5v, w0), ("§6.9i ±5 V", "sat_torque"),
                   f"{t_5v:.2f} N·m, no-load speed {w0:.1f} rad/s"),
    ]


def study(models: list[DriveModel] | None = None) -> list[dict[str, str]]:
    """Evaluate every drive model on every observation.

    Parameters
    ----------
    models : list of DriveModel, optional
        Default :func:`drive_models`.

    Returns
    -------
    list of dict
        One row per (model, observation): model, mechanism, parameters, calibrated_on, role
        (``calibrated`` or ``predicted``), where, quantity, unit, manual, rig, rel_diff.
    """
    if models is not None and (not isinstance(models, list | tuple)
                               or not all(isinstance(m, DriveModel) for m in models)):
        raise TypeError(f"models must be a list of DriveModel or None, got {models!r}"[:120])
    models = drive_models() if models is None else models
    rows = []
    for m in models:
        for ob in OBSERVATIONS:
            value = ob.measure(m.imperfections)
            rel = (value - ob.manual) / ob.manual if np.isfinite(value) else float("nan")
            rows.append({
                "model": m.name, "mechanism": m.mechanism, "parameters": m.parameters,
                "calibrated_on": " + ".join(m.calibrated_on) or "-",
                "role": "calibrated" if ob.key in m.calibrated_on else "predicted",
                "where": ob.where, "quantity": ob.quantity, "unit": ob.unit,
                "manual": f"{ob.manual:g}",
                "rig": "none up to 24000" if not np.isfinite(value) else f"{value:.4g}",
                "rel_diff": "" if not np.isfinite(rel) else f"{rel:+.3f}",
            })
    return rows


def _check_rows(rows: object) -> None:
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise TypeError(f"rows must be a list of dict, got {rows!r}"[:120])
    if not rows:
        raise ValueError("rows=[] must hold at least one row")


def write_csv(rows: list[dict[str, str]], path: Path) -> Path:
    """Write the rows of :func:`study` as CSV.

    Parameters
    ----------
    rows : list of dict
        As :func:`study` returns.
    path : pathlib.Path
        The file.

    Returns
    -------
    pathlib.Path
        `path`.
    """
    _check_rows(rows)
    _checks.path(path, "path")
    with Path(path).open("w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    return Path(path)


def _gm_db(lag_s: float) -> float:
    """Gain margin (dB) of §6.5i's outer loop (kp, kd scaled; Kv and notch fixed) with a lag.

    The A.2i design on Plant #2; the lag ``1/(lag s + 1)`` acts on the drive, so on the inner
    rate loop too: ``L = (kd s + kp) Nn N2 / (Dn ((lag s + 1) D + Kv s N1))``.
    """
    import control

    d = design.rate_feedback_notch(ecp205.manual_plant(2))
    den_inner = np.polyadd(np.polymul([lag_s, 1.0], d.D), np.polymul([d.Kv, 0.0], d.N1))
    num = np.polymul(np.polymul([d.kd, d.kp], d.Nn), d.N2)
    return float(loop_margins(control.tf(num, np.polymul(d.Dn, den_inner))).gm_db)


def lag_for_gain_margin(target_db: float = 14.0) -> dict[str, float]:
    """Find the first-order lag that brings §6.5i's gain margin to `target_db`, and its cost.

    §6.5i measures 14 dB where the analysis gives about 20 dB, and blames "unmodeled phase
    lags in sensors, actuators, and data processing". This finds the lag that explains it and
    checks it against §6.8i, whose 10 Hz critically damped PD loop on Plant #1 the manual runs
    stably up to Ts of about 10 ms.

    Parameters
    ----------
    target_db : float
        The measured margin (dB).

    Returns
    -------
    dict
        ``gm_rig_db`` (the default 1 ms lag), ``lag_s`` (the lag giving `target_db`) and
        ``pd10_stable`` (1.0 if the 10 Hz PD loop at the servo period is still stable with
        that lag, else 0.0).
    """
    validate.real(target_db, "target_db", ">0")
    try:
        lag = brentq(lambda t: _gm_db(t) - target_db, 0.0, 0.1, xtol=1e-5)
    except ValueError:  # no sign change on the bracket
        raise ValueError(f"{target_db=} is no gain margin of a lag of 0-100 ms") from None
    p1 = ecp205.manual_plant(1)
    g = design.pd_gains(10.0, 1.0, p1.J1, p1.khw)
    radius = sampled_loop_radius(p1, PID(kp=g.kp, kd=g.kd, derivative="return"), 0.000884,
                                 amp_lag_s=lag)
    return {"gm_rig_db": _gm_db(Imperfections().amp_lag_s), "lag_s": float(lag),
            "pd10_stable": float(radius < 1.0)}


def _belt_plant(params: ecp205.PlantParams, ratio: float, belt_hz: float,
                belt_zeta: float, output: int):
    """``theta_output / u`` of Plant #1 or #2 with disk 1 split by a compliant belt.

    The drive turns a motor-side inertia ``ratio J1`` that a belt (mode `belt_hz` on the two
    inertias, damping ratio `belt_zeta`) couples to the rest of disk 1, ``(1 - ratio) J1``,
    so the rigid body and the §6.1i identification are unchanged. `output` 1 (encoder 1) or
    2 (encoder 2) counts the disks after the motor side.
    """
    import control

    jm, jd = ratio * params.J1, (1.0 - ratio) * params.J1
    mu = jm * jd / (jm + jd)
    kb = (2 * np.pi * belt_hz) ** 2 * mu
    # the chain motor side - belt - disk 1 (- k1 - disk 2): one more disk in the A.1i form
    split = ecp205.PlantParams(config=params.n_disks + 1, J1=jm, J2=jd, J3=params.J2,
                               c1=0.0, c2=params.c1, c3=params.c2, k1=kb, k2=params.k1,
                               khw=params.khw)
    A, B, _ = ecp205.plant_matrices(split)
    cb = 2 * belt_zeta * np.sqrt(kb * mu)  # the belt's own damping, between the two sides
    A[1, [1, 3]] += cb / jm * np.array([-1.0, 1.0])
    A[3, [1, 3]] += cb / jd * np.array([1.0, -1.0])
    Cout = np.zeros((1, A.shape[0]))
    Cout[0, 2 * output] = 1.0
    lag = control.tf([1.0], [Imperfections().amp_lag_s, 1.0])
    return control.ss2tf(control.ss(A, B.reshape(-1, 1), Cout, 0.0)) * lag


def belt_compliance(ratio: float, belt_hz: float, belt_zeta: float) -> dict[str, float]:
    """Return §6.5i's gain margin and §6.8i's 10 Hz PD loop with a compliant drive belt.

    The manual ties its damping to "pulley tension and belt dynamics"; a belt between the
    motor and disk 1 adds a mode above the control band. This evaluates one belt on the two
    observations a lag had to reconcile: the gain margin of §6.5i's outer loop (the A.2i
    design, with the rig's 1 ms amplifier lag) and the stability of §6.8i's 10 Hz critically
    damped PD on Plant #1, in continuous time (a loop unstable there is unstable sampled).

    Parameters
    ----------
    ratio : float
        Motor-side share of disk 1's inertia, in (0, 1).
    belt_hz : float
        Belt mode (Hz), > 0.
    belt_zeta : float
        Its damping ratio, >= 0.

    Returns
    -------
    dict
        ``gm_db`` of §6.5i's loop, ``pd10_stable`` (1.0 or 0.0) and ``pd10_delay_margin_s``
        (0.0 when unstable).

    Examples
    --------
    >>> ev = belt_compliance(0.001, 1000.0, 0.1)  # a stiff belt: the rig's own loops
    >>> round(ev["gm_db"], 1), ev["pd10_stable"], round(1e3 * ev["pd10_delay_margin_s"], 1)
    (21.1, 1.0, 9.4)
    """
    import control

    validate.real(ratio, "ratio", ">0")
    if ratio >= 1.0:
        raise ValueError(f"{ratio=} must be < 1 (a share of disk 1's inertia)")
    validate.real(belt_hz, "belt_hz", ">0")
    validate.real(belt_zeta, "belt_zeta", ">=0")
    p2, p1 = ecp205.manual_plant(2), ecp205.manual_plant(1)
    d = design.rate_feedback_notch(p2)
    g1, g2 = (_belt_plant(p2, ratio, belt_hz, belt_zeta, k) for k in (1, 2))
    s = control.tf("s")
    outer = (d.kd * s + d.kp) * control.tf(d.Nn, d.Dn) * g2 / (1 + d.Kv * s * g1)
    gm = loop_margins(control.minreal(outer, verbose=False)).gm_db
    g = design.pd_gains(10.0, 1.0, p1.J1, p1.khw)
    pd = control.minreal((g.kd * s + g.kp) * _belt_plant(p1, ratio, belt_hz, belt_zeta, 1),
                         verbose=False)
    stable = bool(np.all(control.poles(control.feedback(pd, 1)).real < 0))
    dm = loop_margins(pd).delay_margin_s if stable else 0.0
    return {"gm_db": float(gm), "pd10_stable": float(stable), "pd10_delay_margin_s": float(dm)}


#: The belts tried: motor-side shares, belt modes (Hz) and damping ratios (510 in all).
BELT_GRID = ((0.05, 0.1, 0.2, 0.3, 0.5), tuple(np.geomspace(3.0, 300.0, 34)),
             (0.02, 0.1, 0.3))


def belt_row(target_db: float = 14.0, rtol: float = 0.1,
             grid: tuple = BELT_GRID) -> dict[str, str]:
    """Return the belt hypothesis, tested on §6.8i's 10 Hz PD loop.

    The belts of :data:`BELT_GRID` that give §6.5i's 14 dB (within `rtol`) are the
    calibrated ones; the prediction is whether any keeps the 10 Hz PD loop stable.

    Parameters
    ----------
    target_db : float
        The measured gain margin (dB).
    rtol : float
        Relative tolerance on it.
    grid : tuple of three sequences
        Motor-side shares, belt modes (Hz) and damping ratios; every combination is tried
        (:data:`BELT_GRID`: 510, about 12 s).

    Returns
    -------
    dict
        One row like :func:`study`'s; ``rig`` is 1 if any such belt keeps the 10 Hz PD loop
        stable.
    """
    validate.real(target_db, "target_db", ">0")
    validate.real(rtol, "rtol", ">0")
    if not isinstance(grid, tuple | list) or len(grid) != 3:
        raise TypeError(f"grid={grid!r} must be three sequences (shares, modes, dampings)")
    axes = [validate.array(g, f"grid[{i}]", ndim=1, min_size=1) for i, g in enumerate(grid)]
    belts = [belt_compliance(float(r), float(hz), float(z))
             for r, hz, z in itertools.product(*axes)]
    hits = [ev for ev in belts if abs(ev["gm_db"] - target_db) <= rtol * target_db]
    n = len(belts)
    stable = float(any(ev["pd10_stable"] for ev in hits))
    return _row("belt compliance", "motor-side inertia on a compliant belt to disk 1 (the "
                "manual names 'pulley tension and belt dynamics')",
                f"grid of {n}: share 0.05-0.5, mode 3-300 Hz, zeta 0.02-0.3; {len(hits)} give "
                f"{target_db:g} dB within {rtol:.0%}", f"§6.5i gain margin {target_db:g} dB",
                "predicted", "§6.8i Step 3",
                "10 Hz PD on Plant #1 stable (continuous) with such a belt (1 = yes)", "",
                1.0, stable)


def _row(model, mechanism, parameters, calibrated_on, role, where, quantity, unit, manual,
         rig):
    rel = "" if not np.isfinite(rig) else f"{(rig - manual) / abs(manual):+.3f}"
    return {"model": model, "mechanism": mechanism, "parameters": parameters,
            "calibrated_on": calibrated_on, "role": role, "where": where, "quantity": quantity,
            "unit": unit, "manual": f"{manual:g}",
            "rig": "none up to 24000" if not np.isfinite(rig) else f"{rig:.4g}",
            "rel_diff": rel}


def parts_rows() -> list[dict[str, str]]:
    """Return the unit's parts (§6.1i) and what the §6.1i procedure identifies on the rig.

    Returns
    -------
    list of dict
        Rows like :func:`study`'s: the identified numbers against the manual's printed
        ones (the parts are the printed J_d, c_d, k_d; the rows test the assembly of the
        plants, the Coulomb friction's effect on the decrements and the procedure).
    """
    from ndclab.linear.unitid import identify_unit

    ident = identify_unit()
    hw = ecp205.NOMINAL_UNIT
    params = (f"J_disk {hw.J_disk}, c_disk {hw.c_disk}, k_shaft {hw.k_shaft}, khw {hw.khw}; "
              f"Coulomb {Imperfections().coulomb_nm} N·m (assumed)")
    model, mech = "unit parts", "disks, bearings, shafts, drive gain; brass weights exact"
    on = "§6.1i Ans. A printed J_d, c_d, k_d; khw 17.4"
    p2 = ident.plants[2]
    checks = [
        ("§6.1i", "lower disk wn", "rad/s", 34, ident.tests[1, False].omega_n),
        ("§6.1i", "lower disk + weights wn", "rad/s", 12, ident.tests[1, True].omega_n),
        ("§6.1i", "upper disk wn", "rad/s", 38, ident.tests[3, False].omega_n),
        ("§6.1i", "upper disk + weights wn", "rad/s", 12, ident.tests[3, True].omega_n),
        ("§6.1i", "zeta_d1 (with Coulomb friction)", "", 0.04, ident.tests[1, False].zeta),
        ("§6.1i", "zeta_d2 (with Coulomb friction)", "", 0.01, ident.tests[3, False].zeta),
        ("§6.1i Ans. B", "Plant #2 J1", "kg m^2", 0.0108, p2.J1),
        ("§6.1i Ans. B", "Plant #2 J2", "kg m^2", 0.0103, p2.J2),
        ("§6.1i Ans. B", "Plant #2 k1", "N m/rad", 1.37, p2.k1),
        ("§6.1i Ans. B", "Plant #2 c1", "N m s/rad", 0.007, p2.c1),
        ("§6.1i Ans. B", "Plant #2 c2", "N m s/rad", 0.001, p2.c2),
        ("§6.1i", "ka kt kp ke (acceleration test)", "N m cnt/(V rad)", 1780,
         ident.khw.gain_per_volt),
    ]
    return [_row(model, mech, params, on, "predicted", *c) for c in checks]


def lag_row() -> dict[str, str]:
    """Return the §6.5i lag hypothesis: calibrated on 14 dB, tested on §6.8i's 10 Hz PD loop.

    Returns
    -------
    dict
        One row like :func:`study`'s; ``rig`` is 1 if the 10 Hz PD loop stays stable.
    """
    ev = lag_for_gain_margin()
    return _row("first-order lag", "unmodelled sensor/actuator/processing lag (§6.5i's "
                "explanation)", f"{1e3 * ev['lag_s']:.1f} ms (rig default 1 ms: "
                f"{ev['gm_rig_db']:.1f} dB)", "§6.5i gain margin 14 dB", "predicted",
                "§6.8i Step 3", "10 Hz PD on Plant #1 stable at Ts = 0.884 ms (1 = yes)", "",
                1.0, ev["pd10_stable"])


def calibration_markdown(rows: list[dict[str, str]]) -> str:
    """Return the book page "Calibration of the virtual apparatus" from the table's rows.

    Parameters
    ----------
    rows : list of dict
        The rows of ``data/calibration.csv``.

    Returns
    -------
    str
        Markdown: what is calibrated on what, and every prediction against the manual.
    """
    _check_rows(rows)
    lines = [
        "# Calibration of the virtual apparatus", "",
        "One physical truth per unit: the virtual Model 205 is a set of parts (disks, "
        "bearings, shafts, drive) with the values §6.1i prints, from which Plants #1–#3 are "
        "assembled (`ndclab.rig.NOMINAL_UNIT`). Each hardware effect beyond them is a stated "
        "mechanism with its parameter calibrated on **one** observation of the manual; every "
        "other observation is then a prediction. Generated by `python -m "
        "ndclab.course.calibration` into `data/calibration.csv`.", "",
        "What the table shows: the identification chain of Lab 01 recovers the printed "
        "values on the nominal unit. No drive model tried reproduces all of §6.8i and §6.9i "
        "with the manual's designs (its §6.6i pole placement with ζ = 0.71 and its §6.7i "
        "LQR): a current limit at the manual's \"linear DAC range of ±5 V\" predicts the "
        "LQR sweep limit and the limit-cycle onset to one 500-count increment but not the "
        "saturated 16,000-count step; a limit fitted to that step (or back-EMF) predicts "
        "the pole-placement sweep but breaks the LQR sweep or the limit cycle. The "
        "lag that would explain §6.5i's 14 dB makes §6.8i's 10 Hz PD loop unstable, and so "
        "does every compliant drive belt tried that gives 14 dB. The "
        "rig's default drive is the ±5 V current limit, the one model calibrated on a "
        "statement about the drive itself and the one with the most predictions right "
        "(`Imperfections(drive_torque_limit_nm=None)` restores the linear A.1i drive).", "",
        ]
    models: dict[str, list[dict[str, str]]] = {}
    for r in rows:
        models.setdefault(r["model"], []).append(r)
    for name, group in models.items():
        head = group[0]
        lines += [f"## {name}", "",
                  f"*Mechanism:* {head['mechanism']}. *Parameters:* {head['parameters']}. "
                  f"*Calibrated on:* {head['calibrated_on']}.", "",
                  "| where | quantity | manual | rig | rel. diff | role |",
                  "|---|---|---|---|---|---|"]
        for r in group:
            unit = f" {r['unit']}" if r["unit"] else ""
            lines.append(f"| {r['where']} | {r['quantity']} | {r['manual']}{unit} | "
                         f"{r['rig']} | {r['rel_diff']} | {r['role']} |")
        lines.append("")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # pragma: no cover - the data file's generator
    out = Path(__file__).resolve().parents[2] / "data" / "calibration.csv"
    table = parts_rows() + study() + [lag_row(), belt_row()]
    write_csv(table, out)
    for row in table:
        print(f"{row['model']:34s} {row['role']:10s} {row['quantity']:44s} "
              f"manual {row['manual']:>6s}  rig {row['rig']:>8s} {row['rel_diff']}")
    print(f"written: {out}")
