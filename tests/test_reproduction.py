"""Reproduction tables: the rules of data/reproduction/labNN.csv, and the table builder."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from ndclab.course.repro import COLUMNS, STATUSES, ReproTable, classify

ROOT = Path(__file__).resolve().parents[1]
TABLES = sorted((ROOT / "data" / "reproduction").glob("lab*.csv"))
LABS = {p.name[:2] for p in (ROOT / "labs").glob("[0-9][0-9]_*.ipynb")}


def test_classify_thresholds():
    assert classify(100.0, 101.9)[1] == "reproduced"
    assert classify(100.0, 109.0)[1] == "approximate"
    assert classify(100.0, 89.0)[1] == "differs-explained"
    assert classify(None, 1.0) == (None, "not-determinable")
    with pytest.raises(ValueError, match="ndclab_value=nan"):
        classify(1.0, float("nan"))


def test_difference_without_reason_is_refused():
    t = ReproTable("lab99")
    with pytest.raises(ValueError, match="quantity='gm'"):
        t.add("§6.5i", "gm", "dB", 20.0, 14.0)
    assert t.add("§6.5i", "gm", "dB", 20.0, 14.0, note="amplifier lag").status == (
        "differs-explained")


def test_write_round_trip(tmp_path):
    t = ReproTable("lab99")
    t.add("§6.1i", "khw", "", 17.4, 17.41)
    t.claim("§6.8", "PLR peaks lower", 3.2, True, note="PLR peaks lower than GINDC")
    path = t.write(tmp_path)
    rows = list(csv.DictReader(path.open()))
    assert tuple(rows[0]) == COLUMNS
    assert rows[0]["status"] == "reproduced" and rows[1]["source_value"] == ""


@pytest.mark.parametrize("path", TABLES, ids=[p.stem for p in TABLES])
def test_reproduction_table_follows_the_rules(path):
    rows = list(csv.DictReader(path.open(encoding="utf-8")))
    assert rows, f"{path.name} is empty"
    assert tuple(rows[0]) == COLUMNS
    assert path.stem[3:5] in LABS, f"{path.name} has no lab notebook"
    for r in rows:
        where = f"{path.name}: {r['quantity']}"
        assert r["status"] in STATUSES, where
        value = float(r["ndclab_value"])
        assert math.isfinite(value), where
        if r["source_value"] == "":
            assert r["status"] in ("not-determinable", "reproduced", "differs-explained"), where
            assert r["status"] == "not-determinable" or r["note"].strip(), where
            continue
        src = float(r["source_value"])
        rel, status = classify(src, value)
        # the CSV keeps 6 significant digits, so recomputed differences agree to ~1e-5
        assert math.isclose(float(r["rel_diff"]), rel, rel_tol=1e-3, abs_tol=1e-4), where
        assert r["status"] == status, f"{where}: status {r['status']} but rule gives {status}"
        if status == "differs-explained":
            assert r["note"].strip(), f"{where}: a difference needs its reason"


def test_every_source_lab_writes_its_table():
    written = {p.stem[3:5] for p in TABLES}
    missing = sorted(n for n in LABS if n != "00" and n not in written)
    assert not missing, f"labs {missing} wrote no data/reproduction/labNN.csv"


def test_readme_summary_is_up_to_date():
    from ndclab.course.build.repro_report import load_tables, readme_block

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    expected = readme_block(load_tables(ROOT / "data" / "reproduction"))
    assert expected in readme, "README reproduction summary is stale: run `make notebooks`"


def test_tables_live_in_the_checkout_data_folder():
    # the tables are written next to the book's report, not next to the running notebook
    from pathlib import Path

    from ndclab.course.repro import reproduction_dir

    root = Path(__file__).resolve().parents[1]
    assert reproduction_dir() == root / "data" / "reproduction"
