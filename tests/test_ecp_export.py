"""Reading real ECP Executive exports (issue #15 item 14).

The files are written here in the layout of the Executive's exports (see the module docstring
of ``ndclab.rig._ecp_export``): a header of names separated by 2+ spaces, a blank line, rows
inside MATLAB brackets, times in seconds printed with 3 decimals. Each test below failed on
the reader before item 14 (noted per test), except where it says it guards existing behaviour.
"""

from __future__ import annotations

import math
import time
import tracemalloc
import warnings

import numpy as np
import pytest

from ndclab.rig import Rig
from ndclab.rig.run import read_ecp_export

SERVO = 0.000884
HEADER = " Sample   Time     Commanded Pos   Encoder 1 Pos   Control Effort"


def export(path, n, every, *, servo=SERVO, decimals=3, header=HEADER, t_scale=1.0,
           eol="\n", start=0):
    """Write an n-row export sampled every `every` servo cycles; return the true times."""
    k = np.arange(start, start + n)
    t = k * every * servo
    enc = np.round(500 * (1 - np.cos(2 * np.pi * t)))
    rows = [f"{s:6d}  {tt * t_scale:9.{decimals}f}  {500:8d}  {e:8.0f}  {u:10.4f}"
            for s, tt, e, u in zip(k, t, enc, np.sin(t), strict=True)]
    rows[0] = "[" + rows[0]
    rows = [r + ";" for r in rows[:-1]] + [rows[-1] + "]"]
    path.write_text(eol.join([header, "", *rows]) + eol, newline="")
    return t, enc


def test_servo_period_is_the_rigs():
    from ndclab.rig import _ecp_export as ecp

    assert ecp.SERVO_TS == Rig().Ts


# --- millisecond-rounded times ------------------------------------------------------------------


def test_every_servo_cycle_repeated_ms_times(tmp_path):
    # before: "time is not increasing at data row 6" (0.004 s printed for rows 5 and 6)
    p = tmp_path / "every1.txt"
    t, enc = export(p, 400, 1)
    run = read_ecp_export(p)
    np.testing.assert_allclose(run.t, t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(run.enc(1), enc, atol=0)
    assert run.meta["sample_every"] == 1 and run.meta["time_source"] == "servo_Ts x sample_every"
    assert run.meta["Ts"] == pytest.approx(SERVO, rel=1e-12)
    assert run.meta["time_resolution_s"] == pytest.approx(1e-3)


def test_every_10_cycles_is_113_1_hz_not_111_1(tmp_path):
    # before: 111.1 Hz (the median of the printed 9 / 8 ms steps); 1 / (10 x 0.884 ms) = 113.1 Hz
    p = tmp_path / "every10.txt"
    t, _ = export(p, 677, 10)
    run = read_ecp_export(p)
    assert run.fs_hz == pytest.approx(1 / (10 * SERVO), rel=1e-9)
    assert round(run.fs_hz, 1) == 113.1
    np.testing.assert_allclose(run.t, t, rtol=0, atol=1e-12)
    assert run.meta["sample_every"] == 10


def test_export_starting_after_sample_0(tmp_path):
    # the first time printed (0.009 s for sample 1) is rounded too: the start is a whole
    # number of periods, as the Executive's Time = Sample x Ts
    p = tmp_path / "late.txt"
    t, _ = export(p, 100, 10, start=1)
    run = read_ecp_export(p)
    np.testing.assert_allclose(run.t, t, rtol=0, atol=1e-12)
    assert run.t[0] == pytest.approx(10 * SERVO, rel=1e-12)


def test_ts_and_sample_every_set_the_period_of_rounded_times(tmp_path):
    # before: Ts= was ignored when the file had a Time column (the error above remained)
    p = tmp_path / "every1.txt"
    t, _ = export(p, 50, 1)
    for kw in ({"Ts": SERVO}, {"sample_every": 1}):
        run = read_ecp_export(p, **kw)
        np.testing.assert_allclose(run.t, t, rtol=0, atol=1e-12)
        assert run.meta["time_source"] == "Ts"
    with pytest.raises(ValueError, match=r"Ts=0\.001 does not fit the Time column: data row"):
        read_ecp_export(p, Ts=0.001)
    with pytest.raises(ValueError, match="pass Ts= or sample_every=, not both"):
        read_ecp_export(p, Ts=SERVO, sample_every=1)


def test_sample_numbers_carry_dropped_rows(tmp_path):
    # the Sample column, not the row, counts the periods: a missing row keeps the times right
    p = tmp_path / "gap.txt"
    t, _ = export(p, 300, 10)
    lines = p.read_text().splitlines()
    del lines[100]  # data row 99 (sample 98)
    p.write_text("\n".join(lines) + "\n")
    run = read_ecp_export(p)
    np.testing.assert_allclose(run.t, np.delete(t, 98), rtol=0, atol=1e-12)


def test_another_servo_period_is_estimated_with_a_warning(tmp_path):
    # a unit whose servo period is 0.8853 ms (as in a public Model 210 export) exported every
    # 10 cycles: no multiple of 0.884 ms fits, so the period is estimated and flagged
    p = tmp_path / "other.txt"
    t, _ = export(p, 677, 10, servo=0.0008853)
    with pytest.warns(UserWarning, match="no whole multiple of servo_Ts=0.000884"):
        run = read_ecp_export(p)
    assert run.meta["time_source"] == "estimated"
    assert run.meta["Ts"] == pytest.approx(0.008853, abs=2e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run = read_ecp_export(p, servo_Ts=0.0008853)
    np.testing.assert_allclose(run.t, t, rtol=0, atol=1e-12)


def test_short_rounded_file_is_ambiguous(tmp_path):
    # 3 rows printed to 10 ms fit several sample_every values: refuse rather than guess
    p = tmp_path / "short.txt"
    p.write_text(HEADER + "\n[ 0 0.00 0 0 0;\n 1 0.01 0 1 0;\n 2 0.01 0 2 0]\n")
    with pytest.raises(ValueError, match=r"time is not increasing at data row 3 .*fit "
                                         r"sample_every = 1, 2, \.\.\..*pass sample_every="):
        read_ecp_export(p)
    assert read_ecp_export(p, sample_every=1).t[2] == pytest.approx(2 * SERVO)


def test_evenly_printed_times_are_kept(tmp_path):
    # guards existing behaviour: times that are evenly spaced as printed are the sample times
    p = tmp_path / "even.txt"
    p.write_text("Time  Encoder 1 Position\n0.000 1\n0.010 2\n0.020 3\n0.030 4\n")
    run = read_ecp_export(p)
    np.testing.assert_array_equal(run.t, [0.0, 0.01, 0.02, 0.03])
    assert run.meta["time_source"] == "file"


# --- units in the header ------------------------------------------------------------------------


def test_time_in_ms(tmp_path):
    # before: "Time (ms)" was read as seconds (t = 0, 10, 20)
    p = tmp_path / "ms.txt"
    p.write_text("Sample  Time (ms)  Encoder 1 Position (counts)  Control Effort (V)\n"
                 "0  0  5  0.1\n1  10  6  0.2\n2  20  7  0.3\n")
    np.testing.assert_allclose(read_ecp_export(p).t, [0.0, 0.01, 0.02], rtol=1e-15)
    # rounded milliseconds: 10 servo cycles printed as whole ms (9, 18, 27, 35, ...)
    q = tmp_path / "ms10.txt"
    t, _ = export(q, 200, 10, decimals=0, t_scale=1e3,
                  header=HEADER.replace("Time ", "Time (ms)"))
    run = read_ecp_export(q)
    np.testing.assert_allclose(run.t, t, rtol=0, atol=1e-12)
    assert run.meta["sample_every"] == 10


def test_positions_in_degrees_and_radians(tmp_path):
    # before: degrees were read as counts (90 deg -> 90 counts instead of 4000)
    p = tmp_path / "deg.txt"
    p.write_text("Time  Commanded Position (deg)  Encoder 1 Position (deg)  "
                 "Encoder 2 Position [rad]\n"
                 f"0.00  90  0  0\n0.01  90  45  {math.pi}\n0.02  90  360  {-math.pi / 2}\n")
    run = read_ecp_export(p)
    np.testing.assert_allclose(run.reference, [4000, 4000, 4000], rtol=1e-12)
    np.testing.assert_allclose(run.enc(1), [0, 2000, 16000], rtol=1e-12)
    np.testing.assert_allclose(run.enc(2), [0, 8000, -4000], rtol=1e-12)
    assert run.meta["units"] == {"reference": "deg", "enc1": "deg", "enc2": "rad"}


def test_units_in_a_single_spaced_header(tmp_path):
    p = tmp_path / "caps.txt"
    p.write_text("SAMPLE TIME (MS) ENCODER #1 POSITION (DEG) CONTROL EFFORT (V)\n"
                 "0 0 0 0.5\n1 10 90 0.25\n")
    run = read_ecp_export(p)
    np.testing.assert_allclose(run.t, [0, 0.01], rtol=1e-15)
    np.testing.assert_allclose(run.enc(1), [0, 4000], rtol=1e-12)


@pytest.mark.parametrize(
    ("header", "match"),
    [
        ("Time  Encoder 1 Position (mm)", r"column 'Encoder 1 Position \(mm\)' is in unit 'mm'"),
        ("Time (min)  Encoder 1 Position", r"column 'Time \(min\)' is in unit 'min'"),
        ("Time  Encoder 1 Position  Control Effort (counts)",
         r"'Control Effort \(counts\)' is in unit 'counts'.*use one of \['v', 'volt', 'volts'\]"),
    ],
)
def test_unknown_units_are_refused_by_name(tmp_path, header, match):
    # before: every unit was ignored
    p = tmp_path / "u.txt"
    ncol = len(header.split("  "))
    p.write_text(header + "\n" + " ".join(["0"] * ncol) + "\n" + " ".join(["1"] * ncol) + "\n")
    with pytest.raises(ValueError, match=match):
        read_ecp_export(p)


# --- missing and misnamed columns ---------------------------------------------------------------


def test_misnamed_column_is_refused_not_zeroed(tmp_path):
    # before: "Encoder 1 Positon" became an unknown column and Encoder 1 silently zeros
    p = tmp_path / "typo.txt"
    p.write_text("Sample  Time  Encoder 1 Positon  Encoder 2 Position\n0 0.0 5 6\n1 0.01 7 8\n")
    with pytest.raises(ValueError, match=r"column 3 'Encoder 1 Positon' is not a name this "
                                         r"reader knows, but it is close to 'encoder 1 position'"
                                         r".*columns found: \['Sample', 'Time'"):
        read_ecp_export(p)


def test_required_columns(tmp_path):
    # before: no require= and no check; a file without encoders read as all zeros
    p = tmp_path / "req.txt"
    p.write_text("Sample  Time  Encoder 1 Position  Control Effort\n0 0.0 5 0.1\n1 0.01 7 0.2\n")
    with pytest.raises(ValueError, match=r"column 'Encoder 2 Position' \(enc2\) is required but "
                                         r"is not in the header; columns found: \['Sample', "
                                         r"'Time', 'Encoder 1 Position', 'Control Effort'\]"):
        read_ecp_export(p, require=("enc1", "Encoder 2"))
    assert read_ecp_export(p, require="control").n == 2
    q = tmp_path / "noenc.txt"
    q.write_text("Time  Control Effort  Foo\n0.0 0.1 1\n0.01 0.2 2\n")
    with pytest.raises(ValueError, match=r"no Encoder 1-3 Position column; columns found: "
                                         r"\['Time', 'Control Effort', 'Foo'\]"):
        read_ecp_export(q)
    run = read_ecp_export(q, require=["control"])
    assert run.meta["columns"] == ["time", "control", "?foo"]
    assert run.meta["missing"] == ["reference", "enc1", "enc2", "enc3", "disturbance"]


# --- BOM, CRLF, blank lines, preamble -----------------------------------------------------------


def test_utf8_bom(tmp_path):
    # before: "header names 4 columns ['?\ufeff', ...]" (or the comment line taken as the header)
    for k, first in enumerate(["", "; exported by the ECP Executive\n"]):
        p = tmp_path / f"bom{k}.txt"
        t, _ = export(p, 20, 10, decimals=5)  # 8.84 ms steps printed exactly
        p.write_bytes(b"\xef\xbb\xbf" + (first + p.read_text()).encode())
        np.testing.assert_allclose(read_ecp_export(p).t, t, rtol=0, atol=1e-12)


def test_crlf_and_trailing_blank_lines(tmp_path):
    # CRLF and plain trailing blank lines were read before (guarded here); a DOS end-of-file
    # mark (^Z) or NUL padding after the last row was refused as a 1-column data row
    p = tmp_path / "dos.txt"
    t, _ = export(p, 30, 10, eol="\r\n", decimals=5)
    body = p.read_bytes()
    for k, tail in enumerate([b"", b"\r\n\r\n", b"  \t\r\n", b"\x1a", b"\r\n\x00\x00\x00"]):
        q = tmp_path / f"dos{k}.txt"
        q.write_bytes(body + tail)
        run = read_ecp_export(q)
        assert run.n == 30, tail
        np.testing.assert_allclose(run.t, t, rtol=0, atol=1e-12)


def test_preamble_lines_before_the_header(tmp_path):
    p = tmp_path / "pre.txt"
    t, _ = export(p, 20, 10, decimals=5)
    p.write_text("ECP Executive data\nPlant #1, PD\n" + p.read_text())
    run = read_ecp_export(p)
    assert run.meta["preamble"] == ["ECP Executive data", "Plant #1, PD"]
    assert run.meta["header"] == ["Sample", "Time", "Commanded Pos", "Encoder 1 Pos",
                                  "Control Effort"]
    np.testing.assert_allclose(run.t, t, rtol=0, atol=1e-12)


# --- streaming ----------------------------------------------------------------------------------


def test_errors_name_the_line_across_blocks(tmp_path, monkeypatch):
    # the body is parsed in blocks; a bad row in a later block still names its own line
    from ndclab.rig import _ecp_export as ecp

    monkeypatch.setattr(ecp, "_BLOCK_LINES", 7)
    p = tmp_path / "bad.txt"
    export(p, 40, 10)
    lines = p.read_text().splitlines()
    assert read_ecp_export(p).n == 40
    for lineno, bad, match in [(25, "    22    0.194  500  3  x;", "non-numeric value"),
                               (31, "    28    0.248  500  3;", "expected 5 columns, got 4"),
                               (33, "    30    0.265  500  nan  0.1;", "NaN or inf")]:
        q = tmp_path / f"bad{lineno}.txt"
        q.write_text("\n".join(lines[:lineno - 1] + [bad] + lines[lineno:]) + "\n")
        with pytest.raises(ValueError, match=rf"line {lineno}: {match}"):
            read_ecp_export(q)


def test_large_file_is_streamed(tmp_path):
    # before: every row was parsed in Python and held as a list of floats: 1e6 rows took 9 s
    # (14 s on the 2-core test machine) and 513-840 MB; 1e5 rows here, in well under 1 s
    # and under 100 bytes a row (the Run's own arrays take 7 x 8 = 56 bytes a row)
    n = 100_000
    p = tmp_path / "big.txt"
    t, enc = export(p, n, 5)
    t0 = time.perf_counter()
    tracemalloc.start()
    try:
        run = read_ecp_export(p)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    elapsed = time.perf_counter() - t0
    assert run.n == n
    np.testing.assert_allclose(run.t, t, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(run.enc(1), enc)
    assert peak < 200 * n, f"peak {peak / n:.0f} bytes a row"
    assert elapsed < 5.0, f"{elapsed:.2f} s"


# --- bad arguments ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kw", "exc", "match"),
    [
        ({"Ts": "0.001"}, TypeError, r"Ts='0.001' must be positive"),
        ({"Ts": True}, TypeError, r"Ts=True must be positive"),
        ({"Ts": math.nan}, ValueError, r"Ts=nan must be positive"),
        ({"servo_Ts": -1.0}, ValueError, r"servo_Ts=-1.0 must be positive"),
        ({"sample_every": 0}, ValueError, r"sample_every=0 must be a whole number >= 1"),
        ({"sample_every": 2.0}, TypeError, r"sample_every=2.0 must be a whole number"),
        ({"sample_every": True}, TypeError, r"sample_every=True must be a whole number"),
        ({"require": ["enc1", "enc4"]}, ValueError,
         r"require=\['enc1', 'enc4'\]: 'enc4' is not a signal"),
        ({"require": [1]}, TypeError, r"require=\[1\]: 1 is not a signal"),
    ],
)
def test_bad_arguments_are_named(tmp_path, kw, exc, match):
    p = tmp_path / "x.txt"
    export(p, 5, 10)
    with pytest.raises(exc, match=match):
        read_ecp_export(p, **kw)


def test_sample_column_must_count_up(tmp_path):
    p = tmp_path / "s.txt"
    p.write_text("Sample  Time  Encoder 1 Position\n0 0.000 1\n2 0.001 2\n1 0.002 3\n")
    with pytest.raises(ValueError, match="the Sample column must hold increasing whole numbers; "
                                         "data row 3 has 1"):
        read_ecp_export(p)
