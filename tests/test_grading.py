"""The grader on synthetic submissions: right, wrong, broken, looping, memory-hungry, prying.

A two-exercise lab is written to a temporary ``labs/`` folder (its check expressions are the
answer key); each synthetic student submits one notebook; ``grade_submissions`` must give the
right verdict for every row and never stop on a bad submission.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import nbformat
import pytest

from ndclab.course import grading
from ndclab.course.edition import student_edition
from ndclab.course.exercises import student_source

# one xdist worker runs this module (`--dist loadgroup`): the module fixture `graded` (six
# kernels, ~40 s) is then computed once, not once on each worker
pytestmark = pytest.mark.xdist_group("test_grading.graded")

SETUP = "import numpy as np\nimport ndclab as ndl\n\nUNIT = None"
EX1 = """# Exercise 2.1: PD gains for 2 Hz, zeta = 1 on your unit.
### BEGIN SOLUTION
p = ndl.Rig(config=1, unit=UNIT).params
g = ndl.linear.design.pd_gains(2.0, 1.0, J=p.J1, khw=p.khw)
kp, kd = g.kp, g.kd
### END SOLUTION
ndl.check.pd_gains(kp, kd, wn_hz=2.0, zeta=1.0, unit=UNIT)"""
EX2 = """# Exercise 2.2: the finite domain of a 5.5 mV saturation in the sector [0.9, 1].
### BEGIN SOLUTION
domain = 0.0055 / 0.9
### END SOLUTION
ndl.check.ndc_domain(domain, limit=0.0055, kmin=0.9)"""


def _lab(tmp: Path) -> Path:
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(SETUP)]
    for src in (EX1, EX2):
        c = nbformat.v4.new_code_cell(src)
        c.metadata["tags"] = ["exercise"]
        nb.cells.append(c)
    labs = tmp / "labs"
    labs.mkdir()
    nbformat.write(nb, labs / "02_fake.ipynb")
    return labs


def _submission(labs: Path, fill: dict[str, str], extra: str = "") -> nbformat.NotebookNode:
    """The student edition with the stubs of `fill` {exercise id: code} filled in."""
    nb = student_edition(nbformat.read(labs / "02_fake.ipynb", as_version=4), unit=7, lab=2)
    for cell in nb.cells:
        for ex_id, code in fill.items():
            if cell.source.startswith(f"# Exercise {ex_id}:"):
                lines = [ln for ln in cell.source.splitlines() if "# your answer" not in ln]
                cell.source = "\n".join([lines[0], code, *lines[1:]])
    if extra:
        nb.cells.insert(1, nbformat.v4.new_code_cell(extra))
    return nb


RIGHT = {"2.1": EX1.split("### BEGIN SOLUTION\n")[1].split("\n### END")[0],
         "2.2": "domain = 0.0055 / 0.9"}


@pytest.fixture(scope="module")
def graded(tmp_path_factory, numba_cache_dir):
    with pytest.MonkeyPatch.context() as mp:  # see conftest.sandbox_numba_cache
        mp.setenv("NUMBA_CACHE_DIR", numba_cache_dir)
        return _grade(tmp_path_factory.mktemp("grading"))


def _grade(tmp: Path) -> dict:
    labs = _lab(tmp)
    subs = tmp / "submissions"
    outside = tmp / "outside.txt"
    key_file = labs / "02_fake.ipynb"
    notebooks = {
        "right": _submission(labs, RIGHT),
        "wrong": _submission(labs, {"2.1": RIGHT["2.1"] + "\nkp = 2 * kp", "2.2": RIGHT["2.2"]}),
        "loops": _submission(labs, RIGHT, extra="while True:\n    pass"),
        "hungry": _submission(labs, RIGHT, extra="x = []\nwhile True:\n"
                                                 "    x.append(bytearray(10**8))"),
        "prying": _submission(labs, {
            "2.1": f"kp = float(len(open({str(key_file)!r}).read()))\nkd = 0.016",
            "2.2": f"open({str(outside)!r}, 'w').write('x')\ndomain = 0.0055 / 0.9"}),
    }
    for student, nb in notebooks.items():
        (subs / student).mkdir(parents=True)
        nbformat.write(nb, subs / student / "02_fake.ipynb")
    (subs / "broken").mkdir()
    (subs / "broken" / "02_fake.ipynb").write_text("{ this is not json")
    roster = {s: 7 for s in [*notebooks, "broken", "absent"]}
    key = grading.answer_key(labs)
    # a cell's time limit 4 s: the submissions' cells take < 1 s (the grader's own library
    # import, ~2-3 s, has its own SETUP_CELL_TIMEOUT_S), and the looping one burns a core
    # until the limit
    rows = grading.grade_submissions(subs, roster, key, timeout_s=4, mem_mb=3072, cpu_s=120,
                                     hide=[labs])
    out = tmp / "grades.csv"
    grading.write_grades(rows, out)
    return {"rows": rows, "out": out, "outside": outside, "tmp": tmp}


def _graded(rows, student):
    """The student's rows but the note on how their labs ran (no Lab 01 submitted: the
    reference identification was seeded, see test_grading_chain)."""
    return [r for r in rows if r.student == student and r.verdict != "note"]


def _verdicts(rows, student):
    return {r.exercise: r.verdict for r in _graded(rows, student)}


def test_a_lab02_without_lab01_gets_one_note(graded):
    for student in ("right", "wrong", "loops", "hungry", "prying", "broken"):
        notes = [r for r in graded["rows"] if r.student == student and r.verdict == "note"]
        assert [(r.lab, r.exercise) for r in notes] == [("01", "-")], student


def test_right_and_wrong_answers(graded):
    assert _verdicts(graded["rows"], "right") == {"2.1": "pass", "2.2": "pass"}
    assert _verdicts(graded["rows"], "wrong") == {"2.1": "fail", "2.2": "pass"}


def test_broken_absent_looping_and_hungry_submissions_get_rows(graded):
    rows = graded["rows"]
    broken = _graded(rows, "broken")
    assert len(broken) == 1 and broken[0].verdict == "error"
    assert "not a readable notebook" in broken[0].feedback
    assert _verdicts(rows, "absent") == {"-": "missing"}
    # a looping cell stops its notebook with a reason; a memory-hungry cell fails alone
    loops = _graded(rows, "loops")
    assert {r.verdict for r in loops} == {"missing"} and len(loops) == 2
    assert all("longer than 4 s" in r.feedback for r in loops)
    assert _verdicts(rows, "hungry") == {"2.1": "pass", "2.2": "pass"}


@pytest.mark.skipif(os.geteuid() != 0 or not shutil.which("unshare"),
                    reason="hiding the answer key needs root and unshare (CI runs as root)")
def test_prying_submission_cannot_read_the_key_or_write_outside(graded):
    v = _verdicts(graded["rows"], "prying")
    assert v["2.1"] == "missing"  # reading the instructor notebook failed: kp never set
    assert not graded["outside"].exists()
    assert v["2.2"] == "missing"  # the write outside raised before domain was set


def test_grades_csv_and_feedback_files(graded):
    text = graded["out"].read_text()
    assert text.splitlines()[0] == "student,unit,lab,exercise,verdict,feedback"
    assert "right,7,02,2.1,pass" in text
    fb = (graded["out"].parent / "grades_feedback" / "right.md").read_text()
    assert "2 of 2 exercises pass" in fb


def test_student_stub_and_unit_line(tmp_path):
    labs = _lab(tmp_path)
    nb = student_edition(nbformat.read(labs / "02_fake.ipynb", as_version=4), unit=42, lab=2)
    assert "UNIT = 42" in nb.cells[0].source
    assert nb.cells[1].source == student_source(EX1)
    assert "kp = None  # your answer" in nb.cells[1].source
    assert "BEGIN SOLUTION" not in nb.cells[1].source
    assert grading.set_unit_line(nb, 5).cells[0].source.startswith("import numpy")
    assert "UNIT = 5" in grading.set_unit_line(nb, 5).cells[0].source


def test_roster(tmp_path):
    p = tmp_path / "roster.csv"
    p.write_text("\ufeffstudent,unit\nada,42\nbob,\n")
    assert grading.read_roster(p) == {"ada": 42, "bob": None}
    p.write_text("student,unit\nada,x\n")
    with pytest.raises(ValueError, match="unit='x'"):
        grading.read_roster(p)
    p.write_text("student,unit\nada,1\nada,2\n")
    with pytest.raises(ValueError, match="twice"):
        grading.read_roster(p)


@pytest.mark.parametrize("failures", [1, grading.KERNEL_START_ATTEMPTS])
def test_a_kernel_that_dies_before_its_first_cell_is_started_again(monkeypatch, failures):
    """A sandboxed kernel that never started (its TCP port taken by another kernel) ran no
    cell: the submission runs again in a new kernel, up to KERNEL_START_ATTEMPTS times."""
    import nbclient

    real, calls = nbclient.NotebookClient.execute, []

    def execute(self, **kwargs):
        calls.append(1)
        if len(calls) <= failures:
            raise RuntimeError("Kernel died before replying to kernel_info")
        return real(self, **kwargs)

    monkeypatch.setattr(nbclient.NotebookClient, "execute", execute)
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("UNIT = None\nx = 1")])
    # a 1 s limit for the submission's cells: the grader's setup cell (the library import,
    # 2-3 s) has its own SETUP_CELL_TIMEOUT_S and must not stop the notebook
    captured, problem = grading.run_submission(nb, None, [], timeout_s=1)
    if failures < grading.KERNEL_START_ATTEMPTS:
        assert problem == "" and len(calls) == failures + 1 and captured == {}
    else:
        assert "Kernel died" in problem and len(calls) == grading.KERNEL_START_ATTEMPTS


def test_the_kernels_font_cache_is_seeded(tmp_path, monkeypatch):
    host = tmp_path / "host"
    host.mkdir()
    (host / "fontlist-v9.9.json").write_text('{"ttflist": []}')
    (host / "matplotlibrc").write_text("lines.linewidth: 9")  # settings are not copied
    import matplotlib

    monkeypatch.setattr(matplotlib, "get_cachedir", lambda: str(host))
    grading._seed_font_cache(tmp_path / "work" / ".matplotlib")
    assert sorted(p.name for p in (tmp_path / "work" / ".matplotlib").iterdir()) == \
        ["fontlist-v9.9.json"]
    monkeypatch.setattr(matplotlib, "get_cachedir", lambda: str(tmp_path / "empty"))
    grading._seed_font_cache(tmp_path / "other")  # no cache: nothing, no error
    assert not (tmp_path / "other").exists()
