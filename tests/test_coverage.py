"""The coverage table (data/coverage.csv): valid, every anchor in its lab, no section missing."""

from __future__ import annotations

from pathlib import Path

import pytest

from ndclab.course.build.coverage import (
    COLUMNS,
    CoverageRow,
    coverage_markdown,
    load_coverage,
    stale_anchors,
)

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data" / "coverage.csv"

# ECP manual §6.11i "Suggestions For Other Experiments": 1 a)-h), 2 a)-c), 3 a)-c), 4, 5 a)-b),
# 6 -- 18 items.
SUGGESTIONS = {f"1({c})" for c in "abcdefgh"} | {f"2({c})" for c in "abc"} | {
    f"3({c})" for c in "abc"} | {"4"} | {"5(a)", "5(b)"} | {"6"}


@pytest.fixture(scope="module")
def rows() -> list[CoverageRow]:
    return load_coverage(DATA)


def test_every_anchor_is_in_its_lab(rows):
    assert stale_anchors(rows, ROOT / "labs") == []


def test_every_section_of_chapter_6i_is_listed(rows):
    sections = {r.section for r in rows if r.source == "ECP"}
    assert {f"6.{n}i" for n in range(1, 12)} <= sections


def test_611i_lists_each_suggestion_once(rows):
    items = [r.item for r in rows if r.section == "6.11i"]
    assert sorted(items) == sorted(SUGGESTIONS)


def test_611i_labs_a_to_d_cover_their_suggestions(rows):
    """Issue #18: §6.11i has labs for (a) digital design, (b) observers/LQG, (c) feedforward,
    (d) mode shapes and robustness."""
    by_item = {r.item: r for r in rows if r.section == "6.11i"}
    for item, lab in (("2(a)", 15), ("2(b)", 15), ("5(a)", 17), ("1(a)", 18),
                      ("1(e)", 18), ("3(a)", 18), ("3(c)", 18)):
        assert (by_item[item].lab, by_item[item].status) == (lab, "covered"), item
    # item 6 names observer-based, LQG/LTR, H-inf and QFT: Lab 16 does the first two only
    assert (by_item["6"].lab, by_item["6"].status) == (16, "partial")


def test_no_item_is_listed_twice(rows):
    keys = [(r.source, r.section, r.item) for r in rows]
    assert len(keys) == len(set(keys))


def test_page_counts_every_row(rows):
    page = coverage_markdown(rows)
    summary = [line for line in page.splitlines() if line.startswith("| ECP |")
               or line.startswith("| paper |")]
    assert sum(int(line.split("|")[3]) for line in summary) == len(rows)
    assert "## ECP manual §6.11i" in page


def _write(tmp_path: Path, *lines: str) -> Path:
    path = tmp_path / "c.csv"
    path.write_text("\n".join([",".join(COLUMNS), *lines]) + "\n", encoding="utf-8")
    return path


@pytest.mark.parametrize(("line", "match"), [
    ("ECP,6.2i,stepp,Step 1,x,2,a,covered,", "kind='stepp'"),
    ("ECP,6.2i,step,Step 1,x,2,,covered,", "needs a lab and an anchor"),
    ("ECP,6.2i,step,Step 1,x,,,not covered,", "needs a reason"),
    ("ECP,6.2i,step,Step 1,x,99,a,covered,", "lab=99"),
    ("ECP,6.2i,step,Step 1,x,2,a,done,", "status='done'"),
    ("manual,6.2i,step,Step 1,x,2,a,covered,", "source='manual'"),
])
def test_bad_rows_are_refused_with_their_item(tmp_path, line, match):
    with pytest.raises(ValueError, match=match):
        load_coverage(_write(tmp_path, line))


def test_bad_header_is_refused(tmp_path):
    path = tmp_path / "c.csv"
    path.write_text("section,item\n6.2i,Step 1\n", encoding="utf-8")
    with pytest.raises(ValueError, match="header"):
        load_coverage(path)


def test_a_stale_anchor_is_reported(tmp_path):
    rows = load_coverage(_write(tmp_path, "ECP,6.2i,step,Step 1,x,2,no such text here,covered,"))
    (bad,) = stale_anchors(rows, ROOT / "labs")
    assert "no such text here" in bad and "02_rigid_body_pd_pid" in bad
