"""The drive models of the calibration study: back-EMF, current limit, and what they predict."""

import csv
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from ndclab.course import calibration
from ndclab.course.calibration import BELT_GRID
from ndclab.rig import Imperfections, OpenLoop, Rig
from ndclab.rig.ecp205 import KE
from ndclab.rig.trajectory import step

ROOT = Path(__file__).resolve().parents[1]
IDEAL = Imperfections.ideal()


def test_back_emf_sets_the_terminal_speed():
    """Open loop, 10 V: the motoring torque T (1 - w/w0) meets the viscous c w at
    w = T / (c + T/w0), closed form (1 N m, w0 = 10 rad/s, c = 0.007: 9.35 rad/s)."""
    imp = replace(IDEAL, drive_torque_limit_nm=1.0, drive_no_load_speed_rad_s=10.0)
    rig = Rig(config=1, imperfections=imp)
    run = rig.run(OpenLoop(), step(10.0, dwell_s=3.0), duration_s=3.0)
    w_end = np.gradient(run.enc(1), run.t)[-100:].mean() / KE
    c = rig.params.c1
    np.testing.assert_allclose(w_end, 1.0 / (c + 1.0 / 10.0), rtol=1e-3)
    # braking is not limited by the back-EMF: the full 1 N m against the motion
    tq = rig.drive_torque_nm([-10.0, 10.0], speed_counts_s=[9.0 * KE, 9.0 * KE])
    np.testing.assert_allclose(tq, [-1.0, 0.1], rtol=1e-12)


def test_back_emf_needs_a_current_limit_and_a_positive_speed():
    with pytest.raises(ValueError, match="needs drive_torque_limit_nm"):
        Imperfections(drive_torque_limit_nm=None, drive_no_load_speed_rad_s=10.0)
    with pytest.raises(ValueError, match="drive_no_load_speed_rad_s=-1"):
        Imperfections(drive_torque_limit_nm=1.0, drive_no_load_speed_rad_s=-1.0)
    with pytest.raises(TypeError, match="drive_no_load_speed_rad_s=True"):
        Imperfections(drive_torque_limit_nm=1.0, drive_no_load_speed_rad_s=True)
    assert Imperfections.ideal().drive_no_load_speed_rad_s is None


@pytest.fixture(scope="module")
def rows():
    return calibration.study()


def _pick(rows, model, quantity):
    (row,) = [r for r in rows if r["model"] == model and r["quantity"].startswith(quantity)]
    return row


def test_each_model_hits_what_it_was_calibrated_on(rows):
    for r in rows:
        if r["role"] == "calibrated":
            assert abs(float(r["rig"]) - float(r["manual"])) <= 2.0, r  # 200 ms to 2 ms


def test_the_5v_current_limit_predicts_the_lqr_sweep_and_the_limit_cycle(rows):
    """§6.9i's 'linear DAC range of ±5 V' as a 3.5 N m current limit, with the manual's
    designs: the LQR sweep at 1/2 J2 is limited to 100 counts (manual 100) and the
    limit cycle starts within one 500-count increment of the manual's 4000 counts."""
    m = "current limit (±5 V)"
    assert float(_pick(rows, m, "1/2 J2 LQR")["rig"]) == 100.0
    assert abs(float(_pick(rows, m, "step that starts")["rig"]) - 4000.0) <= 500.0
    # what it does not reproduce, as the book page says: the saturated 16,000-count step
    assert float(_pick(rows, m, "16,000-count step: drive")["rig"]) < 100.0


def test_no_drive_model_reproduces_both_sweeps(rows):
    """The evidence the page states: every model misses one §6.9i sweep or the onset."""
    for model in {r["model"] for r in rows}:
        pp = float(_pick(rows, model, "1/2 J2 pole")["rig"])
        lqr = float(_pick(rows, model, "1/2 J2 LQR")["rig"])
        onset = _pick(rows, model, "step that starts")["rig"]
        onset = float("inf") if onset.startswith("none") else float(onset)
        assert not (pp == 100.0 and lqr == 100.0 and abs(onset - 4000.0) <= 500.0), model


def test_the_lag_that_explains_14_db_breaks_the_10_hz_pd_loop():
    ev = calibration.lag_for_gain_margin()
    assert 20.0 < ev["gm_rig_db"] < 22.0  # the rig with its 1 ms lag: about 21 dB
    assert ev["lag_s"] > 0.02 and ev["pd10_stable"] == 0.0


def test_the_data_table_has_the_studys_rows(rows):
    path = ROOT / "data" / "calibration.csv"
    stored = list(csv.DictReader(path.open(encoding="utf-8")))
    keys = {(r["model"], r["quantity"], r["role"]) for r in stored}
    assert {(r["model"], r["quantity"], r["role"]) for r in rows} <= keys
    page = calibration.calibration_markdown(stored)
    n_models = len({r["model"] for r in stored})  # one table (header, rule) per model
    assert page.startswith("# Calibration") and page.count("\n|") == len(stored) + 2 * n_models


def test_a_stiff_belt_gives_the_rigs_own_loops():
    """Oracle: with a negligible, stiff belt the state-space chain gives the polynomial
    model's §6.5i margin (calibration._gm_db, built from design.rate_feedback_notch) and the
    plain Plant #1 PD loop's delay margin."""
    import control

    from ndclab.linear import design
    from ndclab.linear.analysis import loop_margins
    from ndclab.rig import ecp205
    from ndclab.rig.hardware import Imperfections

    lag = Imperfections().amp_lag_s
    ev = calibration.belt_compliance(1e-4, 3000.0, 0.1)
    assert ev["gm_db"] == pytest.approx(calibration._gm_db(lag), abs=0.02)
    p1 = ecp205.manual_plant(1)
    g = design.pd_gains(10.0, 1.0, p1.J1, p1.khw)
    plain = control.tf([g.kd * p1.khw, g.kp * p1.khw], np.polymul([p1.J1, p1.c1, 0.0],
                                                                  [lag, 1.0]))
    assert ev["pd10_stable"] == 1.0
    assert ev["pd10_delay_margin_s"] == pytest.approx(loop_margins(plain).delay_margin_s,
                                                      rel=2e-3)


def test_every_belt_that_explains_14_db_breaks_the_10_hz_pd_loop():
    # the full BELT_GRID (12 s) runs in `make notebooks` into data/calibration.csv; here its
    # row is read back, and a small grid holding three of its 14 dB belts is run again
    stored = [r for r in csv.DictReader((ROOT / "data" / "calibration.csv").open(
        encoding="utf-8")) if r["model"] == "belt compliance"]
    assert len(stored) == 1 and stored[0]["rig"] == "0" and " 0 give" not in \
        stored[0]["parameters"]
    modes = [BELT_GRID[1][i] for i in (4, 8, 21)]  # 5.2, 9.2 and 56 Hz
    row = calibration.belt_row(grid=((0.1, 0.5), modes, BELT_GRID[2]))
    assert row["rig"] == "0" and row["manual"] == "1"
    assert "grid of 18" in row["parameters"] and "; 3 give 14 dB" in row["parameters"]
    soft = calibration.belt_compliance(0.1, 5.24, 0.3)  # one of them
    assert abs(soft["gm_db"] - 14.0) < 1.4 and soft["pd10_stable"] == 0.0
