"""Lab-report templates (``make handouts`` writes ``handouts/NN_report.ipynb``) and the
reproduction report pages of the book (``stage_book``)."""

from __future__ import annotations

import re
from pathlib import Path

import nbformat
import pytest

from ndclab.course.build import repro_report
from ndclab.course.build.report_template import (
    TEMPLATE_TAG,
    lab_questions,
    report_template,
    write_report_templates,
)
from ndclab.course.edition import is_solution, solution_texts
from ndclab.course.exercises import exercises
from ndclab.course.myst import myst_leftovers

ROOT = Path(__file__).resolve().parents[1]
LAB_FILES = sorted((ROOT / "labs").glob("[0-9][0-9]_*.ipynb"))


@pytest.fixture(scope="module")
def notebooks():
    return {p.stem: nbformat.read(p, as_version=4) for p in LAB_FILES}


@pytest.mark.parametrize("stem", [p.stem for p in LAB_FILES])
def test_template_holds_results_figures_and_questions(notebooks, stem):
    nb, lab = notebooks[stem], int(stem[:2])
    t = report_template(nb, lab, worksheet=f"{stem}.ipynb")
    nbformat.validate(t)
    assert t.metadata["ndclab"] == {"report_template": lab}
    assert {c.cell_type for c in t.cells} == {"markdown"}, "a template runs nothing"
    assert all(TEMPLATE_TAG in c.metadata["tags"] for c in t.cells)
    text = "\n".join(c.source for c in t.cells)
    title = re.search(r"^#\s+Lab \d+:\s*(.+)$", nb.cells[0].source, re.M).group(1)
    assert t.cells[0].source.startswith(f"# Lab {stem[:2]} report: {title}")
    for heading in ("## Results", "## Figures", "## Questions", "## Conclusions"):
        assert heading in text
    for ex in exercises(nb):
        for name in ex.answers:
            assert f"| {ex.id} | `{name}` |" in text, f"{stem}: no row for {ex.id} {name}"
    for q in lab_questions(nb, lab):
        assert q in text
    assert [ln for c in t.cells for ln in myst_leftovers(c.source)] == []
    leaked = [ln for ln in solution_texts(nb) if ln in text]
    assert leaked == [], f"{stem}: solution lines in the template: {leaked[:3]}"


def test_questions_are_split_and_skip_solutions(notebooks):
    nb = notebooks["02_rigid_body_pd_pid"]
    qs = lab_questions(nb, 2)
    labels = [re.match(r"\*\*([^.]+)\.", q).group(1) for q in qs if q.startswith("**")]
    assert labels[:5] == ["A", "B", "C", "D", "E"]
    assert "Optional exercise A" in labels and "Optional exercise D" in labels
    solutions = [c.source for c in nb.cells if is_solution(c)]
    assert not any(s[:40] in q for s in solutions for q in qs)
    assert not any("{eq}" in q for q in qs)


def test_write_report_templates(tmp_path):
    src = tmp_path / "labs"
    src.mkdir()
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("# Lab 07: Fixture"),
                nbformat.v4.new_markdown_cell("## Questions and exercises\n\n**A.** Why?"),
                nbformat.v4.new_markdown_cell("Because.")]
    nb.cells[2].metadata["tags"] = ["solution"]
    nbformat.write(nb, src / "07_fixture.ipynb")
    written = write_report_templates(src, tmp_path / "out")
    assert [p.name for p in written] == ["07_report.ipynb"]
    t = nbformat.read(written[0], as_version=4)
    sources = [c.source for c in t.cells]
    assert "**A.** Why?" in sources
    assert sources[sources.index("**A.** Why?") + 1].startswith("**Your answer.**")
    assert not any("Because" in s for s in sources)
    assert "no graded exercise" in sources[1]


def _rows():
    keys = ("section", "kind", "quantity", "unit", "source_value", "ndclab_value", "rel_diff",
            "status", "basis", "quote", "note")
    base = dict.fromkeys(keys, "")
    return [
        {**base, "section": "§1 Step 3", "kind": "printed", "quantity": "kp_x | *bold*",
         "unit": "1/count", "source_value": "0.025", "ndclab_value": "0.0245", "rel_diff": "-0.02",
         "status": "reproduced", "note": "1. not a list; $5 [x] <b>"},
        {**base, "section": "§2", "kind": "claim", "quantity": "q", "ndclab_value": "3",
         "status": "differs-explained", "basis": "a test", "note": "why"},
    ]


def test_lab_report_page_has_the_six_columns_and_escapes_text():
    page = repro_report.lab_report_markdown("lab02", _rows())
    assert page.startswith("# Lab 02 reproduction")
    assert "(../../labs/02_rigid_body_pd_pid.ipynb)" in page
    assert ":class: repro-table" in page and ":header-rows: 1" in page
    header = page.split("* - kind", 1)[1].split("\n* - ", 1)[0]
    assert [ln.strip() for ln in header.splitlines() if ln.strip()] == [
        "- where", "- source", "- ndclab", "- status", "- note"]
    assert "kp\\_x \\| \\*bold\\*" in page
    assert "1\\. not a list; \\$5 \\[x\\] \\<b\\>" in page
    assert "(-2.0 %)" in page and "test: a test" in page
    assert "2 rows, 1 reproduced, 1 differs-explained" in page


def test_summary_page_uses_the_readme_counts(tmp_path):
    tables = repro_report.load_tables(ROOT / "data" / "reproduction")
    page = repro_report.summary_markdown(tables)
    counts = repro_report.summary_counts(tables)
    for line in repro_report.headline(counts):
        assert line in page and line in repro_report.readme_block(tables)
    for name in tables:
        assert f"(reproduction/{name}.md)" in page
    written = repro_report.write_report_pages(tmp_path, {"lab02": _rows()})
    assert [p.name for p in written] == ["reproduction.md", repro_report.CHART, "lab02.md"]
    assert written[1].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_summary_page_shows_why_printed_numbers_differ():
    from ndclab.course.build import differences

    tables = {"lab02": _rows()}
    entry = {"table": "lab02", "section": "§6.2i", "quantity": "slip | row", "cause":
             "source-inconsistent", "source_says": "12", "source_also_says": "1000*1.33/129",
             "evidence": "the manual's formula on its numbers"}
    page = repro_report.summary_markdown(tables, differences=[entry])
    assert "## Why printed numbers differ" in page
    assert "`12` = 12 against `1000*1.33/129` = 10.31" in page
    assert "slip \\| row" in page  # a cell's text is escaped, as in the lab pages
    assert "## Why" not in repro_report.summary_markdown(tables)
    line = differences.counts_line([entry], tables, {"lab02"})
    assert "1 contradict" in line and "0 are observations" in line
