"""Hygiene of the committed lab notebooks: nbval silently passes cells that never ran."""

from __future__ import annotations

import ast
import re
from datetime import datetime
from pathlib import Path

import nbformat
import pytest
import yaml

from ndclab.course.coursemap import LABS

ROOT = Path(__file__).resolve().parents[1]
LAB_FILES = sorted((ROOT / "labs").glob("[0-9][0-9]_*.ipynb"))
BUDGET_S = {n: (60.0 if 11 <= n <= 14 else 30.0) for n in range(100)}  # STYLE.md / issue budgets

ABS_PATH = re.compile(r"""['"](/(home|Users|tmp|root|mnt|work|opt|usr|etc|var)/|[A-Za-z]:\\)""")
URL_FETCH = re.compile(
    r"https?://|urlopen|urlretrieve|requests\.(get|post)|\bwget\b|\bcurl\b|pip install"
)


def _code_cells(nb):
    return [c for c in nb.cells if c.cell_type == "code"]


def _lab_number(path: Path) -> int:
    return int(path.name[:2])


@pytest.fixture(params=LAB_FILES, ids=[p.stem for p in LAB_FILES])
def notebook(request):
    return request.param, nbformat.read(request.param, as_version=4)


def test_there_are_labs():
    assert LAB_FILES, "labs/ holds no NN_topic.ipynb notebook"


def test_every_code_cell_was_executed_in_order(notebook):
    path, nb = notebook
    counts = [c.execution_count for c in _code_cells(nb)]
    missing = [i for i, c in enumerate(counts) if c is None]
    assert not missing, f"{path.name}: code cells {missing} were never executed"
    assert counts == list(range(1, len(counts) + 1)), (
        f"{path.name}: execution counts {counts} are not 1..n; run `make notebooks`"
    )


def test_no_stored_errors(notebook):
    path, nb = notebook
    for i, cell in enumerate(_code_cells(nb)):
        for out in cell.get("outputs", []):
            assert out.output_type != "error", f"{path.name}: code cell {i} stored an error"
            if out.output_type == "stream" and out.get("name") == "stderr":
                assert "Traceback" not in out.text, f"{path.name}: cell {i} has a traceback"


def test_no_absolute_paths_or_url_fetches(notebook):
    path, nb = notebook
    for i, cell in enumerate(_code_cells(nb)):
        assert not ABS_PATH.search(cell.source), f"{path.name}: cell {i} has an absolute path"
        assert not URL_FETCH.search(cell.source), f"{path.name}: cell {i} fetches from the web"


def _is_use_style(node: ast.stmt) -> bool:
    return ast.unparse(node) == "ndl.use_style()"


def test_first_code_cell_holds_imports_only(notebook):
    """Imports, then the course style (``ndl.use_style()``), and nothing else."""
    path, nb = notebook
    tree = ast.parse(_code_cells(nb)[0].source)
    body = tree.body[:-1] if tree.body and _is_use_style(tree.body[-1]) else tree.body
    assert body and all(isinstance(n, (ast.Import, ast.ImportFrom)) for n in body), (
        f"{path.name}: the first code cell must hold imports only (and ndl.use_style())"
    )


def test_within_time_budget(notebook):
    path, nb = notebook
    total = 0.0
    for i, cell in enumerate(_code_cells(nb)):
        timing = cell.metadata.get("execution", {})
        start, end = timing.get("iopub.execute_input"), timing.get("shell.execute_reply")
        assert start and end, f"{path.name}: cell {i} has no timing; run `make notebooks`"
        total += (datetime.fromisoformat(end.replace("Z", "+00:00"))
                  - datetime.fromisoformat(start.replace("Z", "+00:00"))).total_seconds()
    budget = BUDGET_S[_lab_number(path)]
    assert total <= budget, f"{path.name}: executed in {total:.1f} s > budget {budget:.0f} s"


def test_every_lab_is_in_the_course_map_and_the_book():
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    files = {ch["file"] for part in toc["parts"] for ch in part["chapters"]}
    known = {lab.slug for lab in LABS}
    for path in LAB_FILES:
        assert path.stem in known, f"{path.name} is missing from ndclab.course.coursemap.LABS"
        assert f"labs/{path.stem}" in files, f"{path.name} is missing from book/_toc.yml"


def test_only_widget_cells_are_skipped_by_nbval(notebook):
    path, nb = notebook
    for i, cell in enumerate(_code_cells(nb)):
        marks = [m for m in ("NBVAL_SKIP", "NBVAL_IGNORE_OUTPUT", "NBVAL_RAISES_EXCEPTION")
                 if m in cell.source]
        tags = cell.metadata.get("tags", [])
        if "NBVAL_SKIP" in marks or "nbval-skip" in tags:
            assert "widget" in tags and "widgets." in cell.source, (
                f"{path.name}: cell {i} is skipped by nbval but is not a live-widget cell")
        assert "NBVAL_RAISES_EXCEPTION" not in marks, f"{path.name}: cell {i} expects an error"


#: the width a lab page and its handout show without a horizontal scroll (issue #17; ruff
#: holds the code of every cell to it through labs/ruff.toml)
COLUMNS = 88


WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


def _rendered_text(cell) -> str:
    """The text a reader sees of a code cell's outputs (streams and plain results, no images)."""
    parts = []
    for out in cell.get("outputs", []):
        if out.get("output_type") == "stream":
            parts.append(out.get("text", ""))
        elif "text/plain" in out.get("data", {}) and not (
            {"image/png", "text/html", WIDGET_VIEW} & set(out["data"])
        ):  # a figure, a table or a live widget is shown instead of the plain text
            parts.append(out["data"]["text/plain"])
    return "".join(parts)


def test_rendered_code_and_output_fit_88_columns(notebook):
    from ndclab.course.edition import DROPPED_TAGS

    path, nb = notebook
    wide = []
    for i, cell in enumerate(_code_cells(nb)):
        if DROPPED_TAGS & set(cell.metadata.get("tags", [])):
            continue  # not on the page
        for kind, text in (("code", cell.source), ("output", _rendered_text(cell))):
            wide += [f"code cell {i} {kind}: {len(line)} columns: {line[:60]}..."
                     for line in text.splitlines() if len(line) > COLUMNS]
    assert not wide, f"{path.name}: lines wider than {COLUMNS} columns:\n" + "\n".join(wide[:20])


#: an explicit font size below the course style's 11 pt (9 pt as the labs' 80-dpi figures are
#: shown) or a relative size that shrinks it; matplotlib's default sizes come from the style
SMALL_FONT = re.compile(
    r"(?:\b(?:font|label|title_font)size\s*=|['\"](?:font)?size['\"]\s*:)\s*"
    r"(?:(?:[0-9]|10)(?:\.\d*)?\b|['\"](?:xx?-)?small['\"])"
)


def test_no_lab_shrinks_the_course_fonts(notebook):
    path, nb = notebook
    small = [f"code cell {i}: {m.group(0)}" for i, cell in enumerate(_code_cells(nb))
             for m in SMALL_FONT.finditer(cell.source)]
    assert not small, f"{path.name} sets fonts below the course style's 11 pt: {small[:10]}"


def test_nbval_kernel_start_is_retried_after_a_port_race():
    from kernel_start import KERNEL_START_ATTEMPTS, start_kernel_with_retry

    calls = []

    def flaky(fail_times):
        def start(**kwargs):
            calls.append(kwargs)
            if len(calls) <= fail_times:
                raise RuntimeError("Kernel died before replying to kernel_info")
            return "km", "kc"
        return start

    assert start_kernel_with_retry(flaky(KERNEL_START_ATTEMPTS - 1))(cwd="labs") == ("km", "kc")
    assert len(calls) == KERNEL_START_ATTEMPTS and calls[-1] == {"cwd": "labs"}
    calls.clear()
    with pytest.raises(RuntimeError, match="kernel_info"):
        start_kernel_with_retry(flaky(KERNEL_START_ATTEMPTS))()
    assert len(calls) == KERNEL_START_ATTEMPTS
