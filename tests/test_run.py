"""Tests for ndclab.rig.run: Run validation, CSV round trip, the ECP export importer."""

from pathlib import Path

import matplotlib.pyplot as plt  # the Agg backend is set in conftest.py
import numpy as np
import pytest

from ndclab.rig import trajectory as tj
from ndclab.rig.run import Abort, Run, read_ecp_export

DATA = Path(__file__).resolve().parents[1] / "data" / "ecp_step_pd_underdamped.txt"


def make_run(n=50, seed=0, **kw):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.000884 * 2
    tr = tj.step(500, dwell_s=0.5)
    defaults = dict(
        t=t,
        reference=tr.sample(t),
        encoders=np.round(rng.normal(0, 300, (3, n))),
        control_v=rng.uniform(-10, 10, n),
        disturbance_v=rng.normal(0, 1, n),
        meta={"Ts": 0.000884, "sample_every": 2, "trajectory": tr, "unit": "virtual #1",
              "gains": np.array([0.1, 0.003]), "controller": {"kind": "PD"}},
    )
    defaults.update(kw)
    return Run(**defaults)


def test_properties_and_enc_accessor():
    run = make_run()
    assert run.n == 50
    np.testing.assert_allclose(run.fs_hz, 1 / (2 * 0.000884), rtol=1e-9)
    assert not run.aborted
    np.testing.assert_allclose(run.enc(1), run.encoders[0], rtol=0)
    np.testing.assert_allclose(run.enc(3), run.encoders[2], rtol=0)
    np.testing.assert_allclose(run.signal("control"), run.control_v, rtol=0)


def test_arrays_are_copied_and_read_only():
    t = np.arange(5) * 0.1
    ref = np.ones(5)
    run = Run(t, ref, np.zeros((3, 5)), np.zeros(5), np.zeros(5))
    ref[0] = 99.0
    np.testing.assert_allclose(run.reference[0], 1.0, rtol=0)
    with pytest.raises(ValueError, match="read-only"):
        run.reference[1] = 2.0


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"reference": np.zeros(49)}, r"reference has shape \(49,\), expected \(50,\)"),
        ({"control_v": np.zeros(51)}, r"control_v has shape \(51,\)"),
        ({"disturbance_v": np.zeros((50, 1))}, r"disturbance_v must be 1-D, got shape \(50, 1\)"),
        ({"encoders": np.zeros((2, 50))}, r"encoders has shape \(2, 50\), expected \(3, 50\)"),
        ({"encoders": np.zeros((50, 3))}, r"encoders has shape \(50, 3\)"),
        ({"t": np.zeros(50)}, "t must be strictly increasing"),
        ({"control_v": np.full(50, np.nan)}, "control_v contains NaN"),
    ],
)
def test_validation_names_field_and_shapes(kw, match):
    with pytest.raises(ValueError, match=match):
        make_run(**kw)


def test_enc_index_and_signal_errors():
    run = make_run()
    with pytest.raises(ValueError, match="i=0 must be 1, 2 or 3"):
        run.enc(0)
    with pytest.raises(ValueError, match="i=4"):
        run.enc(4)
    with pytest.raises(ValueError, match="signal='enc9' is unknown"):
        run.signal("enc9")
    with pytest.raises(ValueError, match="fs_hz needs at least 2 samples"):
        _ = make_run(n=1).fs_hz


def test_abort_str_and_flag():
    ab = Abort("encoder", 1.5, 16250.0, 16000.0, 2, "Limit Exceeded: Encoder #2")
    assert str(ab) == (
        "Abort Control: Limit Exceeded: Encoder #2 at t = 1.5 s "
        "(encoder, disk 2: value 16250, limit 16000)"
    )
    ab2 = Abort("control_effort", 0.25, -10.0, 9.5, None, "DAC saturated too long")
    assert "(control_effort: value -10, limit 9.5)" in str(ab2)
    full = Abort("encoder", 1.0, 2.0, 1.0, 1, "Abort Control: encoder 2 > 1 at t=1.0000 s")
    assert str(full) == "Abort Control: encoder 2 > 1 at t=1.0000 s"
    run = make_run(abort=ab)
    assert run.aborted
    with pytest.raises(TypeError, match="must be an Abort"):
        make_run(abort="stop")


@pytest.mark.parametrize("with_abort", [False, True])
def test_csv_round_trip(tmp_path, with_abort):
    ab = Abort("velocity", 0.0123456789, 1.2345e5, 1e5, 1, "Velocity limit") if with_abort \
        else None
    run = make_run(abort=ab, meta={"Ts": 0.000884, "trajectory": tj.sweep(100, 0.1, 10, 30,
                                                                         log=True),
                                   "gains": np.array([0.1, 0.003]), "n": np.int64(3)})
    path = run.to_csv(tmp_path / "run.csv")
    lines = path.read_text().splitlines()
    assert lines[0] == "# ndclab run v1"
    assert lines[3] == (
        "t_s,reference_counts,enc1_counts,enc2_counts,enc3_counts,control_V,disturbance_V"
    )
    back = Run.from_csv(path)
    for name in ("t", "reference", "encoders", "control_v", "disturbance_v"):
        np.testing.assert_allclose(getattr(back, name), getattr(run, name), rtol=1e-12, atol=0)
    assert back.abort == ab
    assert back.meta["trajectory"] == run.meta["trajectory"]
    np.testing.assert_allclose(back.meta["gains"], [0.1, 0.003], rtol=1e-15)
    np.testing.assert_allclose(back.meta["Ts"], 0.000884, rtol=1e-15)


def test_from_csv_rejects_malformed(tmp_path):
    path = make_run(n=5).to_csv(tmp_path / "run.csv")
    lines = path.read_text().splitlines()
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(lines[:6] + ["0.1,2,3,x,5,6,7"] + lines[7:]) + "\n")
    with pytest.raises(ValueError, match="line 7: non-numeric value in '0.1,2,3,x,5,6,7'"):
        Run.from_csv(bad)
    bad.write_text("\n".join(lines[:5] + ["0.1,2,3"]) + "\n")
    with pytest.raises(ValueError, match="line 6: expected 7 columns, got 3"):
        Run.from_csv(bad)
    bad.write_text("t,x\n1,2\n")
    with pytest.raises(ValueError, match="not an ndclab run file: line 1 is 't,x'"):
        Run.from_csv(bad)
    bad.write_text("\n".join([lines[0], "# meta: {oops", *lines[2:]]) + "\n")
    with pytest.raises(ValueError, match="line 2: bad JSON"):
        Run.from_csv(bad)


def test_plot_delegates_and_returns_axes():
    run = make_run()
    fig, ax = plt.subplots()
    assert run.plot(ax=ax, signals=("reference", "enc1", "enc2")) is ax
    assert len(ax.lines) == 3
    with pytest.raises(ValueError, match="xaxis='phase' must be"):
        run.plot(ax=ax, xaxis="phase")
    with pytest.raises(ValueError, match="needs run.meta\\['trajectory'\\] to be a sweep"):
        run.plot(ax=ax, xaxis="frequency")
    plt.close(fig)


# --- ECP export importer ----------------------------------------------------------------------


def test_example_file_imports_with_expected_content():
    run = read_ecp_export(DATA)
    assert run.n == 453
    np.testing.assert_allclose(1 / run.fs_hz, 0.00442, rtol=1e-6)  # data/README.md
    np.testing.assert_allclose(run.t[[0, -1]], [0.0, 452 * 0.00442], atol=1e-9)
    np.testing.assert_allclose(run.encoders[1:], 0.0, atol=0)  # missing encoders -> zeros
    assert run.meta["missing"] == ["enc2", "enc3", "disturbance"]
    np.testing.assert_allclose(run.reference[run.t < 1.0], 500.0, rtol=0)
    np.testing.assert_allclose(run.reference[run.t >= 1.0], 0.0, atol=0)
    # closed form of the synthetic file's 2nd-order loop: wn = 2 Hz, zeta = 0.2 + c/(2 J wn)
    wn, zeta = 2 * np.pi * 2.0, 0.2 + 0.007 / (2 * 0.0110235 * 2 * np.pi * 2.0)
    k = np.argmax(run.enc(1))
    np.testing.assert_allclose(run.t[k], np.pi / (wn * np.sqrt(1 - zeta**2)), atol=0.01)
    overshoot = (run.enc(1)[k] - 500) / 500
    np.testing.assert_allclose(overshoot, np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)),
                               atol=0.02)
    np.testing.assert_allclose(run.control_v[0], 0.10 * 500 * 32 * 10 / 32768, rtol=1e-4)


def test_importer_header_variants(tmp_path):
    rows = "0 0.000 100 1 2 3 0.5\n1 0.010 100 4 5 6 0.25\n2 0.020 100 7 8 9 -0.1\n"
    headers = [
        "Sample  Time  Commanded Position  Encoder 1 Position  Encoder 2 Position  "
        "Encoder 3 Position  Control Effort",
        "sample\ttime [s]\tcommanded position [counts]\tencoder 1 position [counts]\t"
        "encoder 2 position [counts]\tencoder 3 position [counts]\tcontrol effort [V]",
        "Sample Time Cmd Pos Enc 1 Pos Enc 2 Pos Enc 3 Pos Control Effort",
        "SAMPLE TIME COMMANDED POSITION ENCODER #1 POSITION ENCODER #2 POSITION "
        "ENCODER #3 POSITION CONTROL EFFORT (V)",
    ]
    for k, header in enumerate(headers):
        p = tmp_path / f"h{k}.txt"
        p.write_text("; exported\n\n" + header + "\n" + rows)
        run = read_ecp_export(p)
        np.testing.assert_allclose(run.t, [0, 0.01, 0.02], atol=1e-15, err_msg=header)
        np.testing.assert_allclose(run.encoders, [[1, 4, 7], [2, 5, 8], [3, 6, 9]], atol=0)
        np.testing.assert_allclose(run.control_v, [0.5, 0.25, -0.1], atol=0, err_msg=header)
        np.testing.assert_allclose(run.reference, [100, 100, 100], atol=0)
        assert run.meta["missing"] == ["disturbance"]


def test_importer_column_order_unknown_columns_and_ts(tmp_path):
    p = tmp_path / "x.txt"
    p.write_text("Sample\tEncoder 2 Position\tEncoder 1 Velocity\tControl Effort\n"
                 "1\t10\t99\t0.1\n2\t20\t98\t0.2\n")
    run = read_ecp_export(p, Ts=0.005)
    np.testing.assert_allclose(run.t, [0.005, 0.010], rtol=1e-15)
    np.testing.assert_allclose(run.enc(2), [10, 20], atol=0)
    np.testing.assert_allclose(run.enc(1), [0, 0], atol=0)
    assert run.meta["columns"] == ["sample", "enc2", "?encoder 1 velocity", "control"]
    with pytest.raises(ValueError, match="has no Time column; pass Ts="):
        read_ecp_export(p)


@pytest.mark.parametrize(
    ("body", "match"),
    [
        ("Sample Time Encoder 1 Position\n0 0.0 1\n1 0.01 abc\n",
         r"line 3: non-numeric value in '1 0.01 abc'"),
        ("; c\nSample Time Encoder 1 Position\n0 0.0 1\n1 0.01\n",
         r"line 4: expected 3 columns, got 2: '1 0.01'"),
        ("Sample Time Encoder 1 Position\n0 0.0 1\n1 0.01 2 5\n", r"line 3: expected 3 columns"),
        ("Time Encoder 1 Position\n0.0 1\n0.01 nan\n", r"line 3: NaN or inf"),
        ("0 0.0 1\n", r"line 1: data before a header line"),
        ("; only comments\n", "no header line"),
        ("Sample Time Encoder 1 Position\n", "header but no data rows"),
        ("Time Encoder 1 Position\n0.0 1\n0.0 2\n", "time is not increasing at data row 2"),
        ("Time  Time  Encoder 1 Position\n0.0 0.0 1\n", r"duplicate columns \['time'\]"),
        ("Time Encoder 1 Position\n0.0 1 2 3\n", r"line 1: header names 2 columns"),
    ],
)
def test_importer_malformed_names_line(tmp_path, body, match):
    p = tmp_path / "bad.txt"
    p.write_text(body)
    with pytest.raises(ValueError, match=match):
        read_ecp_export(p)


def test_importer_rejects_bad_ts(tmp_path):
    with pytest.raises(ValueError, match="Ts=-1.0 must be positive"):
        read_ecp_export(DATA, Ts=-1.0)


def test_importer_bracketed_rows_and_commas(tmp_path):
    p = tmp_path / "m.txt"
    p.write_text("% matlab-like\nTime, Encoder 1 Position, Control Effort\n"
                 "[0.000, 5, 0.1;\n 0.010, 6, 0.2;\n 0.020, 7, 0.3];\n")
    run = read_ecp_export(p)
    np.testing.assert_allclose(run.enc(1), [5, 6, 7], atol=0)
    np.testing.assert_allclose(run.control_v, [0.1, 0.2, 0.3], atol=0)


def test_csv_round_trip_of_awkward_metadata(tmp_path):
    # issue #15 item 15: a non-string key crashed to_csv; the rig's weights came back as lists
    from ndclab.rig import Rig, step
    from ndclab.rig.controllers import PID

    run = Rig(config=1, weights=((1, 2, 0.05),)).run(PID(kp=0.1, kd=0.016), step(100, dwell_s=0.2))
    run2 = Run(run.t, run.reference, run.encoders, run.control_v, run.disturbance_v,
               meta={**run.meta, 3: "three"})
    back = Run.from_csv(run2.to_csv(tmp_path / "r.csv"))
    assert back.meta["weights"] == ((1, 2, 0.05),)
    assert back.meta["3"] == "three"
