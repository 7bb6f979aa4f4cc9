"""The grader runs a student's labs in order in one work folder: Lab 02 designs from the model
the student's Lab 01 saved (or, without a Lab 01 submission, from its reference)."""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest

from ndclab.course import grading
from ndclab.course.edition import student_edition

pytestmark = pytest.mark.xdist_group("grading")

SETUP = "import numpy as np\nimport ndclab as ndl\n\nUNIT = None"
# Lab 01 stands in for the identification: it saves the unit's Plant #1 (the truth, which the
# real Lab 01 identifies within 1 %) in the work folder
LAB01 = ("saved = ndl.course.save_identified({1: ndl.Rig(config=1, unit=UNIT).params}, "
         "unit=UNIT)\nprint(saved)")
EX = """# Exercise 2.1: kp for 1 Hz from your Plant #1 model.
### BEGIN SOLUTION
p = ndl.course.design_plant(1, unit=UNIT)
kp_1hz = ndl.linear.design.pd_gains(1.0, zeta=0.0, J=p.J1, khw=p.khw).kp
### END SOLUTION
ndl.check.exercise("2.1", kp_1hz=kp_1hz, unit=UNIT)"""
UNIT = 42  # the manual's J1/khw is 7.9 % off this unit's: a design from it fails the 5 %


def _labs(tmp: Path) -> Path:
    labs = tmp / "labs"
    labs.mkdir()
    for name, cells in (("01_fake_ident.ipynb", [(LAB01, [])]),
                        ("02_fake_pd.ipynb", [(EX, ["exercise"])])):
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_code_cell(SETUP)]
        for src, tags in cells:
            c = nbformat.v4.new_code_cell(src)
            c.metadata["tags"] = tags
            nb.cells.append(c)
        nbformat.write(nb, labs / name)
    return labs


def _solved(labs: Path, name: str, lab: int) -> nbformat.NotebookNode:
    nb = student_edition(nbformat.read(labs / name, as_version=4), unit=UNIT, lab=lab)
    for cell in nb.cells:
        if cell.source.startswith("# Exercise 2.1:"):
            lines = [ln for ln in cell.source.splitlines() if "# your answer" not in ln]
            body = EX.split("### BEGIN SOLUTION\n")[1].split("\n### END")[0]
            cell.source = "\n".join([lines[0], body, *lines[1:]])
    return nb


def test_lab02_designs_from_the_students_lab01(tmp_path, sandbox_numba_cache):
    labs = _labs(tmp_path)
    subs = tmp_path / "submissions"
    for student, names in (("both", ("01_fake_ident.ipynb", "02_fake_pd.ipynb")),
                           ("no_lab01", ("02_fake_pd.ipynb",))):
        (subs / student).mkdir(parents=True)
        for name in names:
            nbformat.write(_solved(labs, name, int(name[:2])), subs / student / name)
    rows = grading.grade_submissions(subs, {"both": UNIT, "no_lab01": UNIT},
                                     grading.answer_key(labs), timeout_s=60, hide=[labs])
    got = {(r.student, r.lab, r.exercise): r.verdict for r in rows}
    assert got[("both", "02", "2.1")] == "pass", rows
    assert got[("no_lab01", "02", "2.1")] == "pass", rows
    assert got[("no_lab01", "01", "-")] == "note"
    assert ("both", "01", "-") not in got
