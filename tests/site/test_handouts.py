"""The handouts (``make handouts``): one PDF per lab of the student edition, and its template.

Run by ``make site-test`` after ``make handouts`` (which it runs on the student site it has
just built), with ``NDCLAB_HANDOUTS`` naming the folder of PDFs; by hand:
``NDCLAB_HANDOUTS=handouts .venv/bin/python -m pytest tests/site/test_handouts.py``. Every
PDF is checked for its page size (fits A4 and Letter), a page count within bounds, the lab's
title, no solution text, no bookkeeping text and no clipped code: every line of the code the
student page shows, and of its printed output, must be in the PDF's text (text that a box
clips is not in it). The print stylesheet's wrapping is also checked on a fixture page, with
and without it, which needs only Chromium.
"""

from __future__ import annotations

import os
import re
import subprocess
import unicodedata
from functools import cache
from pathlib import Path

import nbformat
import pytest

pypdf = pytest.importorskip("pypdf", reason="pypdf (the [test] extra) reads the PDFs' text")

LABS = Path(os.environ.get("NDCLAB_LABS", "labs"))
HANDOUTS = os.environ.get("NDCLAB_HANDOUTS")
STEMS = [p.stem for p in sorted(LABS.glob("[0-9][0-9]_*.ipynb"))]
#: Pages of one lab's handout (the labs give 6-17 pages at 210 x 279.4 mm).
MIN_PAGES, MAX_PAGES = 3, 25
#: A4's width and Letter's height, in PDF points; 1 pt of slack for rounding.
MAX_WIDTH_PT, MAX_HEIGHT_PT = 210 / 25.4 * 72 + 1, 279.4 / 25.4 * 72 + 1
_ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")
#: Cell tags whose cells the print stylesheet leaves out (live widgets).
PRINT_HIDDEN_TAGS = {"widget"}


def _flat(text: str) -> str:
    """Text without any whitespace (PDF text extraction breaks and joins lines freely), its
    ligatures ("ﬁ") and other compatibility characters spelt out (NFKC)."""
    return re.sub(r"\s+", "", unicodedata.normalize("NFKC", text))


@pytest.fixture(scope="session")
def handouts() -> Path:
    if not HANDOUTS:
        pytest.skip("no handouts to check: NDCLAB_HANDOUTS is unset (make site-test sets it "
                    "after running make handouts)")
    folder = Path(HANDOUTS)
    assert folder.is_dir(), f"{folder} is missing: run make handouts"
    return folder


@cache
def _pdf(path: Path) -> tuple[list[str], list[tuple[float, float]]]:
    reader = pypdf.PdfReader(path)
    return ([page.extract_text() for page in reader.pages],
            [(float(p.mediabox.width), float(p.mediabox.height)) for p in reader.pages])


@cache
def _notebook(stem: str):
    return nbformat.read(LABS / f"{stem}.ipynb", as_version=4)


def _pages(handouts: Path, stem: str) -> tuple[list[str], list[tuple[float, float]]]:
    pdf = handouts / f"{stem}.pdf"
    assert pdf.is_file(), f"{pdf} is missing"
    return _pdf(pdf)


def test_one_pdf_and_one_template_per_lab(handouts):
    assert sorted(p.stem for p in handouts.glob("[0-9][0-9]_*.pdf")) == STEMS
    templates = sorted(p.name for p in handouts.glob("[0-9][0-9]_report.ipynb"))
    assert templates == [f"{s[:2]}_report.ipynb" for s in STEMS]


@pytest.mark.parametrize("stem", STEMS)
def test_page_size_and_count(handouts, stem):
    texts, sizes = _pages(handouts, stem)
    assert MIN_PAGES <= len(texts) <= MAX_PAGES, f"{stem}.pdf has {len(texts)} pages"
    too_big = [i for i, (w, h) in enumerate(sizes, 1) if w > MAX_WIDTH_PT or h > MAX_HEIGHT_PT]
    assert too_big == [], f"{stem}.pdf: pages {too_big} do not fit A4 and Letter: {sizes[0]}"


@pytest.mark.parametrize("stem", STEMS)
def test_title_on_the_first_page(handouts, stem):
    texts, _ = _pages(handouts, stem)
    title = re.search(r"^#\s+(.+)$", _notebook(stem).cells[0].source, re.M).group(1)
    assert _flat(title) in _flat(texts[0]), f"{stem}.pdf: no {title!r} on page 1"


def _shared_lines() -> set[str]:
    from ndclab.course.edition import is_solution

    return {ln.strip() for s in STEMS for c in _notebook(s).cells if not is_solution(c)
            for ln in c.source.splitlines()}


def _probe(line: str) -> str:
    return _flat(re.sub(r"[`*_$\\]", "", line))[:50]


@pytest.mark.parametrize("stem", STEMS)
def test_no_solution_text(handouts, stem):
    from ndclab.course.edition import solution_texts

    text = _flat("".join(_pages(handouts, stem)[0]))
    shared = {_probe(ln) for ln in _shared_lines()}
    probes = [p for p in map(_probe, solution_texts(_notebook(stem), shared=_shared_lines()))
              if len(p) >= 20 and p not in shared]
    leaked = [p for p in probes if p in text]
    assert leaked == [], f"{stem}.pdf shows solution text: {leaked[:5]}"


@pytest.mark.parametrize("stem", STEMS)
def test_no_bookkeeping(handouts, stem):
    """No line of the cells the student edition drops (hidden asserts, reproduction tables)."""
    from ndclab.course.edition import DROPPED_TAGS

    text = _flat("".join(_pages(handouts, stem)[0]))
    nb = _notebook(stem)
    dropped = [c for c in nb.cells if DROPPED_TAGS & set(c.metadata.get("tags", []))]
    kept = _flat(re.sub(r"[`*_$\\]", "", "\n".join(
        c.source for c in nb.cells if all(c is not d for d in dropped))))  # part of a kept line?
    probes = {_probe(ln) for c in dropped for ln in c.source.splitlines()}
    shown = [p for p in probes if len(p) >= 20 and p in text and p not in kept]
    assert shown == [], f"{stem}.pdf shows bookkeeping: {shown[:5]}"
    for marker in ("ReproTable(", "tab.add(", "tab.write("):
        assert marker not in text, f"{stem}.pdf shows {marker}"


def _printed_lines(stem: str) -> list[str]:
    """Each line of code and of text output that the student page shows, as in the book."""
    from ndclab.course.edition import student_edition

    nb = student_edition(_notebook(stem), lab=int(stem[:2]), book=True)
    lines = []
    for cell in nb.cells:
        if cell.cell_type != "code" or PRINT_HIDDEN_TAGS & set(cell.metadata.get("tags", [])):
            continue
        lines += cell.source.splitlines()
        for out in cell.get("outputs", []):
            if out.output_type == "stream":
                lines += _ANSI.sub("", out.text).replace("\r", "\n").splitlines()
            elif "text/plain" in out.get("data", {}) and len(out["data"]) == 1:
                lines += out["data"]["text/plain"].splitlines()
    return [_flat(ln) for ln in lines if _flat(ln)]


@pytest.mark.parametrize("stem", STEMS)
def test_no_clipped_code(handouts, stem):
    text = _flat("".join(_pages(handouts, stem)[0]))
    lines = _printed_lines(stem)
    assert lines, f"{stem}: no code to look for"
    missing = [ln for ln in lines if ln not in text]
    assert missing == [], (f"{stem}.pdf lacks {len(missing)} of {len(lines)} code/output lines "
                           f"(clipped?), e.g. {missing[:3]}")


# -- the print stylesheet on a fixture page (needs Chromium only) -----------------------------
_FIXTURE = """<html><head><style>
  div.highlight pre {{ overflow: auto; white-space: pre; font-family: monospace; }}
</style>{link}</head><body><h1>Fixture handout</h1>
<div class="highlight"><pre>{line}</pre></div></body></html>"""


def test_print_stylesheet_wraps_long_code(tmp_path):
    from ndclab.course.build.handouts import chromium_binary, print_pdf

    if chromium_binary() is None:
        pytest.skip("Chromium is missing: the handouts are printed with headless Chromium "
                    "(Debian package chromium; make site-test installs it)")
    css = (Path("book") / "_static" / "ndclab-print.css").resolve()
    line = "result = compute(" + ", ".join(f"arg{i}" for i in range(60)) + ")  # END_OF_LINE"
    texts = {}
    for name, link in (("with", f'<link rel="stylesheet" href="{css.as_uri()}">'),
                       ("without", "")):
        page = tmp_path / f"{name}.html"
        page.write_text(_FIXTURE.format(link=link, line=line), encoding="utf-8")
        try:
            pdf = print_pdf(page, tmp_path / f"{name}.pdf")
        except subprocess.TimeoutExpired:
            pytest.fail("Chromium did not print the fixture in time")
        texts[name] = _flat("".join(_pdf(pdf)[0]))
        sizes = _pdf(pdf)[1]
        if name == "with":
            assert all(w <= MAX_WIDTH_PT and h <= MAX_HEIGHT_PT for w, h in sizes), sizes
    assert _flat(line) in texts["with"]
    assert "END_OF_LINE" not in texts["without"], "the clip check would not see a clipped line"
