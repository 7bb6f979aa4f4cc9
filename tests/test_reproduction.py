"""Reproduction tables: the rules of data/reproduction/labNN.csv, and the table builder."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

from ndclab.course.build import differences, seedcheck
from ndclab.course.build.repro_report import load_tables
from ndclab.course.coursemap import LABS as COURSE_LABS
from ndclab.course.repro import COLUMNS, KINDS, STATUSES, ReproTable, classify

ROOT = Path(__file__).resolve().parents[1]
TABLES = sorted((ROOT / "data" / "reproduction").glob("lab*.csv"))
LABS = {p.name[:2] for p in (ROOT / "labs").glob("[0-9][0-9]_*.ipynb")}


def test_classify_thresholds():
    assert classify(100.0, 101.9)[1] == "reproduced"
    assert classify(0.01, 0.0084)[1] == "reproduced"  # printed precision: 0.01 +- 0.005
    assert classify(0.01, 0.0154)[1] == "differs-explained"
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
    t.claim("§6.8", "PLR peaks lower", 3.2, True, note="PLR peaks lower than GINDC",
            test="peak PLR < peak GINDC")
    t.derived("§6.2i Step 3", "spring", "N m/rad", 0.025 * 17.4, 0.44, formula="kp khw")
    path = t.write(tmp_path)
    rows = list(csv.DictReader(path.open()))
    assert tuple(rows[0]) == COLUMNS
    assert rows[0]["status"] == "reproduced" and rows[1]["source_value"] == ""
    assert [r["kind"] for r in rows] == ["printed", "claim", "derived"]
    assert rows[2]["basis"] == "kp khw"


def test_kinds_are_checked():
    t = ReproTable("lab99")
    with pytest.raises(ValueError, match="basis="):
        t.add("§6.2i", "x", "", 1.0, 1.0, kind="derived")
    with pytest.raises(ValueError, match="kind='claim'"):
        t.add("§6.2i", "x", "", 1.0, 1.0, kind="claim")


@pytest.mark.parametrize("path", TABLES, ids=[p.stem for p in TABLES])
def test_reproduction_table_follows_the_rules(path):
    rows = list(csv.DictReader(path.open(encoding="utf-8")))
    assert rows, f"{path.name} is empty"
    assert tuple(rows[0]) == COLUMNS
    assert path.stem[3:5] in LABS, f"{path.name} has no lab notebook"
    for r in rows:
        where = f"{path.name}: {r['quantity']}"
        assert r["status"] in STATUSES, where
        assert r["kind"] in KINDS, where
        if r["kind"] in ("derived", "claim"):
            assert r["basis"].strip(), f"{where}: a {r['kind']} row needs its basis"
        if r["kind"] == "claim":
            assert r["source_value"] == "", where
        if r["kind"] == "printed" and r["source_value"] != "":
            # an exact match is an input echoed back or the same formula on both sides
            assert abs(float(r["ndclab_value"]) - float(r["source_value"])) > 1e-12 * max(
                1.0, abs(float(r["source_value"]))), f"{where}: printed value echoed exactly"
        value = float(r["ndclab_value"])
        assert math.isfinite(value), where
        if r["source_value"] == "":
            assert r["status"] in ("not-determinable", "reproduced", "differs-explained"), where
            assert r["status"] == "not-determinable" or r["note"].strip(), where
            continue
        src = float(r["source_value"])
        rel, status = classify(src, value, r["quote"])
        # the CSV keeps 6 significant digits, so recomputed differences agree to ~1e-5
        assert math.isclose(float(r["rel_diff"]), rel, rel_tol=1e-3, abs_tol=1e-4), where
        assert r["status"] == status, f"{where}: status {r['status']} but rule gives {status}"
        if status == "differs-explained":
            assert r["note"].strip(), f"{where}: a difference needs its reason"


def test_every_source_lab_writes_its_table():
    written = {p.stem[3:5] for p in TABLES}
    # §6.11i (labs 15-18) suggests experiments and prints no number: a table is optional there
    optional = {f"{lab.number:02d}" for lab in COURSE_LABS if "§6.11i" in lab.source}
    missing = sorted(n for n in LABS if n != "00" and n not in written | optional)
    assert not missing, f"labs {missing} wrote no data/reproduction/labNN.csv"


def test_readme_summary_is_up_to_date():
    from ndclab.course.build.repro_report import load_tables, readme_block

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    folder = ROOT / "data" / "reproduction"
    expected = readme_block(load_tables(folder), differences.load(folder / differences.FILE))
    assert expected in readme, "README reproduction summary is stale: run `make notebooks`"


def test_tables_live_in_the_checkout_data_folder():
    # the tables are written next to the book's report, not next to the running notebook
    from pathlib import Path

    from ndclab.course.repro import reproduction_dir

    root = Path(__file__).resolve().parents[1]
    assert reproduction_dir() == root / "data" / "reproduction"


def _norm_quantity(q: str) -> str:
    import re

    q = re.sub(r"\([^)]*\)", "", q.lower())
    return " ".join(w for w in q.split() if w not in ("rig", "model", "ndclab"))


@pytest.mark.parametrize("path", TABLES, ids=[p.stem for p in TABLES])
def test_one_row_per_printed_number(path):
    """A printed number is one row: variants of the same quantity go in its note."""
    seen = {}
    for r in csv.DictReader(path.open(encoding="utf-8")):
        if r["kind"] != "printed" or r["source_value"] == "":
            continue
        part = r["section"].split()[0]
        key = (part, float(r["source_value"]), r["unit"], _norm_quantity(r["quantity"]))
        assert key not in seen, f"{path.name}: {r['quantity']!r} repeats {seen[key]!r}"
        seen[key] = r["quantity"]


def _is_ecp(name: str) -> bool:
    """Whether table ``labNN`` belongs to a lab of the ECP manual (else the paper)."""
    return any(lab.number == int(name[3:5]) and lab.ecp for lab in COURSE_LABS)


def _seed_texts():
    folder = seedcheck.seed_dir(ROOT)
    files = {k: folder / v for k, v in seedcheck.SEED_FILES.items()}
    if not all(f.is_file() for f in files.values()):
        pytest.skip(f"the sources' OCR text is not in {folder} (kept outside the repository): "
                    "the printed-number check needs it")
    return {k: f.read_text(encoding="utf-8") for k, f in files.items()}


@pytest.mark.parametrize("path", TABLES, ids=[p.stem for p in TABLES])
def test_printed_numbers_are_in_the_source_at_their_section(path):
    """Every printed source value appears in the OCR text of its section (the ECP
    supplement) or of the paper, in one of the forms a printer uses, or the row quotes the
    OCR text that stands there instead (and explains the reading in its note)."""
    seeds = _seed_texts()
    bad = []
    for r in csv.DictReader(path.open(encoding="utf-8")):
        if r["kind"] != "printed" or r["source_value"] == "":
            continue
        if _is_ecp(path.stem):
            start, end = seedcheck.section_span(seeds["ecp"], r["section"])
            text = seeds["ecp"][start:end]
        else:
            text = seeds["paper"]
        if r["quote"]:
            ok = r["quote"] in text and r["note"].strip()
        else:
            ok = seedcheck.printed_in(text, float(r["source_value"]), shortest_only=True)
            if not ok and seedcheck.printed_in(text, float(r["source_value"])):
                bad.append(f"{r['section']}: {r['quantity']} = {r['source_value']} is printed "
                           "with trailing zeros: give quote= (its digits set the precision)")
                continue
        if not ok:
            bad.append(f"{r['section']}: {r['quantity']} = {r['source_value']}")
    assert not bad, f"{path.name}: printed values not found in the source:\n" + "\n".join(bad)


def test_every_differing_printed_number_has_its_cause():
    """data/reproduction/differences.csv gives each differing printed number a cause, and
    each `source-inconsistent` entry two readings of the source that really disagree."""
    folder = ROOT / "data" / "reproduction"
    problems = differences.check(load_tables(folder), differences.load(folder / differences.FILE))
    assert not problems, "\n".join(problems)


def _differing(quantity="wn", section="§6.1i"):
    return {"section": section, "quantity": quantity, "kind": "printed",
            "status": "differs-explained"}


def _entry(quantity="wn", cause="source-inconsistent", says="12", also="10", evidence="why"):
    return {"table": "lab01", "section": "§6.1i", "quantity": quantity, "cause": cause,
            "source_says": says, "source_also_says": also, "evidence": evidence}


def test_differences_check_finds_each_kind_of_problem():
    tables = {"lab01": [_differing(), _differing("zeta"),
                        dict(_differing("k"), status="reproduced")]}
    assert differences.check(tables, [_entry(), _entry("zeta", "model", "", "")]) == []
    cases = {
        "not in differences.csv": [_entry()],
        "2 entries": [_entry(), _entry(), _entry("zeta", "model", "", "")],
        "no printed differs-explained row": [_entry(), _entry("zeta", "model", "", ""),
                                             _entry("k", "model", "", "")],
        "not in ('source": [_entry(), _entry("zeta", "typo", "", "")],
        "no evidence": [_entry(evidence=" "), _entry("zeta", "model", "", "")],
        "no contradiction": [_entry(also="12.4"), _entry("zeta", "model", "", "")],
        "only a source-inconsistent entry": [_entry(), _entry("zeta", "hardware", "1", "2")],
        "may hold only numbers": [_entry(also="k1/2"), _entry("zeta", "model", "", "")],
    }
    for expected, rows in cases.items():
        problems = differences.check(tables, rows)
        assert any(expected in p for p in problems), (expected, problems)


@pytest.mark.parametrize("expression", ["", "x + 1", "__import__('os')", "2**3", "1 +", "True"])
def test_differences_evaluate_refuses_anything_but_arithmetic(expression):
    with pytest.raises(ValueError, match="expression"):
        differences.evaluate(expression)


def test_differences_load_checks_the_header(tmp_path):
    path = tmp_path / "differences.csv"
    path.write_text("table,section\nlab01,x\n", encoding="utf-8")
    with pytest.raises(ValueError, match="columns"):
        differences.load(path)
