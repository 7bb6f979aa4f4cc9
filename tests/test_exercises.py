"""Every lab's exercises: at least three, solvable from the student edition, and able to fail.

For each lab the student edition is executed in the grading sandbox with the instructor's
worked solutions put back into its exercise cells (``course.selftest``): every check must
pass with the values that produced, and fail with deliberately wrong ones. Labs 01 and 02 are
also run in one work folder for two other units: Lab 02 must design from the model Lab 01
identified, and every check must pass for each unit.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import nbformat
import pytest

from ndclab.course.exercises import CONTEXT_NAMES, exercises, is_exercise
from ndclab.course.selftest import selftest

LABS = Path(__file__).resolve().parents[1] / "labs"
GRADED = sorted(p for p in LABS.glob("[0-9][0-9]_*.ipynb") if int(p.name[:2]) >= 1)
_REPRO = re.compile(r"\bReproTable\(|\btab\.(add|claim|write)\(")


@pytest.mark.parametrize("path", GRADED, ids=[p.stem for p in GRADED])
def test_three_or_more_well_formed_exercises(path):
    nb = nbformat.read(path, as_version=4)
    exs = exercises(nb)  # raises on a malformed exercise cell or a duplicate id
    assert len(exs) >= 3, f"{path.name} has {len(exs)} graded exercises (need 3)"
    lab = int(path.name[:2])
    for ex in exs:
        assert ex.id.split(".")[0] == str(lab), f"{path.name}: exercise {ex.id}"
        names = {n.id for n in ast.walk(ast.parse(ex.check)) if isinstance(n, ast.Name)}
        assert names <= set(ex.answers) | CONTEXT_NAMES
        assert len(ex.prompt.splitlines()[0]) > len(f"# Exercise {ex.id}: ") + 10, ex.id


@pytest.mark.parametrize("path", sorted(LABS.glob("[0-9][0-9]_*.ipynb")),
                         ids=[p.stem for p in sorted(LABS.glob("[0-9][0-9]_*.ipynb"))])
def test_bookkeeping_cells_are_tagged(path):
    nb = nbformat.read(path, as_version=4)
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and _REPRO.search(cell.source) and not is_exercise(cell):
            tags = set(cell.metadata.get("tags", []))
            assert tags & {"repro", "remove-cell"}, f"{path.name} cell {i} builds the " \
                "reproduction table: tag it `repro` (the student edition drops it)"


@pytest.mark.parametrize("path", GRADED, ids=[p.stem for p in GRADED])
def test_injected_answers_pass_and_wrong_answers_fail(path, sandbox_numba_cache):
    rows = selftest(path, None)
    bad = [r for r in rows if r[1] != "pass" or r[2] != "fail"]
    assert rows and not bad, f"{path.name}: {bad}"


@pytest.mark.parametrize("unit", [7, 2026])
def test_labs_01_02_carry_the_identified_model_for_two_units(unit, tmp_path,
                                                            sandbox_numba_cache):
    first, second = GRADED[0], GRADED[1]
    assert first.name.startswith("01_") and second.name.startswith("02_")
    rows = selftest(first, unit, workdir=tmp_path) + selftest(second, unit, workdir=tmp_path)
    assert (tmp_path / f"identified_unit{unit}.json").is_file()
    bad = [r for r in rows if r[1] != "pass" or r[2] != "fail"]
    assert not bad, f"unit {unit}: {bad}"
