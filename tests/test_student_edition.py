"""Student editions are plain-Jupyter worksheets; the edition commands keep files safe."""

from __future__ import annotations

import json
from pathlib import Path

import nbformat
import pytest

from ndclab.course import edition
from ndclab.course.cli import main as cli
from ndclab.course.exercises import BEGIN, exercises, is_exercise
from ndclab.course.myst import myst_leftovers

LABS = Path(__file__).resolve().parents[1] / "labs"
NOTEBOOKS = sorted(LABS.glob("[0-9][0-9]_*.ipynb"))


@pytest.fixture(scope="module", params=NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def lab(request):
    nb = nbformat.read(request.param, as_version=4)
    return request.param, nb, edition.student_edition(nb, unit=42, lab=int(request.param.name[:2]))


def test_no_outputs_no_hidden_cells_no_myst(lab):
    path, _, st = lab
    for i, cell in enumerate(st.cells):
        where = f"{path.name} cell {i}"
        assert not set(cell.metadata.get("tags", [])) & edition.DROPPED_TAGS, where
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, where
            assert BEGIN not in cell.source, where
        else:
            assert myst_leftovers(cell.source) == [], f"{where}: {myst_leftovers(cell.source)}"
    assert st.metadata["ndclab"] == {"edition": "student", "unit": 42}


def test_unit_line_is_written(lab):
    path, nb, st = lab
    src = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    if "UNIT = " in src:
        assert "UNIT = 42  # your unit" in "\n".join(c.source for c in st.cells), path.name


def test_exercise_cells_keep_prompt_and_check(lab):
    _, nb, st = lab
    ins = [c for c in nb.cells if is_exercise(c)]
    stu = [c for c in st.cells if is_exercise(c)]
    assert len(ins) == len(stu)
    for ex, cell in zip(exercises(nb), stu, strict=True):
        assert cell.source.splitlines()[0] == ex.prompt.splitlines()[0]
        assert cell.source.rstrip().endswith(ex.check)
        for name in ex.answers:
            assert f"{name} = None  # your answer" in cell.source


def test_output_folder_may_not_overlap_the_labs(tmp_path):
    src = tmp_path / "labs"
    src.mkdir()
    nbformat.write(nbformat.read(NOTEBOOKS[0], as_version=4), src / NOTEBOOKS[0].name)
    for out in (src, src / "student", tmp_path):
        with pytest.raises(edition.EditionError, match="is, contains or lies inside"):
            edition.write_edition(src, out, "student")
    (tmp_path / "link").symlink_to(src)
    with pytest.raises(edition.EditionError, match="is, contains or lies inside"):
        edition.write_edition(src, tmp_path / "link" / "x", "student")
    assert cli(["student-edition", str(src), str(src)]) == 2  # refused, nothing deleted
    assert nbformat.read(src / NOTEBOOKS[0].name, as_version=4).cells


def test_existing_output_needs_force_and_keep_existing_keeps_work(tmp_path):
    src = tmp_path / "labs"
    src.mkdir()
    nbformat.write(nbformat.read(NOTEBOOKS[1], as_version=4), src / NOTEBOOKS[1].name)
    out = tmp_path / "out"
    assert len(edition.write_edition(src, out, "student", unit=3)) == 1
    with pytest.raises(edition.EditionError, match="--force"):
        edition.write_edition(src, out, "student")
    mine = out / NOTEBOOKS[1].name
    nb = nbformat.read(mine, as_version=4)
    nb.cells[0].source = "my work"
    nbformat.write(nb, mine)
    assert edition.write_edition(src, out, "student", keep_existing=True) == []
    assert nbformat.read(mine, as_version=4).cells[0].source == "my work"
    assert len(edition.write_edition(src, out, "student", force=True)) == 1


def test_corrupt_notebook_is_named_and_nothing_is_written(tmp_path):
    src = tmp_path / "labs"
    src.mkdir()
    nbformat.write(nbformat.read(NOTEBOOKS[0], as_version=4), src / NOTEBOOKS[0].name)
    (src / "99_broken.ipynb").write_text("{ not json")
    with pytest.raises(edition.EditionError, match="99_broken.ipynb"):
        edition.write_edition(src, tmp_path / "out", "student")
    assert not (tmp_path / "out").exists()


def test_editions_of_editions_are_refused_or_idempotent():
    nb = nbformat.read(NOTEBOOKS[2], as_version=4)
    ins = edition.instructor_edition(nb)
    assert json.dumps(edition.instructor_edition(ins)) == json.dumps(ins)  # no double wrap
    with pytest.raises(edition.EditionError, match="already"):
        edition.student_edition(ins)
    with pytest.raises(edition.EditionError, match="student edition"):
        edition.instructor_edition(edition.student_edition(nb))
