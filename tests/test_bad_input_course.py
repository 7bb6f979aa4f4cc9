"""Bad input to the public callables of ``ndclab.course`` (issue #15): a table of cases.

Each case calls one function with valid keyword arguments except one parameter, set to a bad
value, and expects ``ValueError`` (bad value) or ``TypeError`` (bad type) whose message names
the parameter (docs/STYLE.md), or, for a missing file or folder, ``FileNotFoundError`` naming
it. A student's *answer* is never an error: ``check.*`` turns a bad answer (None, a string,
NaN, the wrong shape) into a failing :class:`~ndclab.course.check.CheckReport` whose text
names the quantity; those cases expect `FAIL`. The command line (``python -m ndclab``) must
answer a bad argument with a message and exit status 2, never a traceback (`CLI_CASES`).

``test_valid_calls_succeed`` runs every valid call of the table, so no case passes because its
valid call is itself broken; ``test_every_public_callable_is_covered`` checks that each public
callable of the room is in the table or in `EXEMPT` with a reason. The build tools
(``ndclab.course.build``), used only by ``make``, are exempt as a whole (`EXEMPT_MODULES`).
"""

from __future__ import annotations

import atexit
import contextlib
import inspect
import io
import re
import shutil
import tempfile
import warnings
from pathlib import Path

import matplotlib
import nbformat
import numpy as np
import pytest
from bad_input_table import (
    FLAG,
    INF,
    NAN,
    NONNEG,
    POS,
    REAL,
    Case,
    T,
    V,
    case_adder,
    check_bad_input,
    ints,
    table_tests,
    xfail_params,
)

matplotlib.use("Agg")

from ndclab.course import (  # noqa: E402
    answers,
    calibration,
    check,
    cli,
    coursemap,
    diagrams,
    edition,
    exercises,
    grading,
    livepanel,
    myst,
    ndcfigures,
    progress,
    repro,
    sandbox,
    selftest,
    warm,
    widgets,
    workspace,
)
from ndclab.rig.apparatus import Rig  # noqa: E402
from ndclab.rig.ecp205 import manual_plant  # noqa: E402


class FAIL:  # noqa: N801 - a marker, used like an exception class in the table
    """Expected outcome: a failing CheckReport whose text matches the regex."""


# ----------------------------------------------------------------- cheap valid arguments
TMP = Path(tempfile.mkdtemp(prefix="ndclab-badinput-"))
atexit.register(shutil.rmtree, TMP, ignore_errors=True)
P1, P2 = manual_plant(1), manual_plant(2)
RIG1 = Rig(config=1)
EX_SOURCE = ("# Exercise 2.1: the proportional gain for 1 Hz\n### BEGIN SOLUTION\n"
             "kp_1hz = 0.0245\n### END SOLUTION\n"
             "ndl.check.exercise(\"2.1\", kp_1hz=kp_1hz, unit=UNIT)")
NB = nbformat.v4.new_notebook()
NB.cells = [nbformat.v4.new_code_cell("import numpy as np\nimport ndclab as ndl"),
            nbformat.v4.new_code_cell("UNIT = None"),
            nbformat.v4.new_markdown_cell("$$ x = 1 $$ (eq-one)\n\nSee {eq}`eq-one`."),
            nbformat.v4.new_code_cell("x = 1  # a worked solution line",
                                      metadata={"tags": ["solution"]}),
            nbformat.v4.new_code_cell(EX_SOURCE, metadata={"tags": ["exercise"]})]
CELL = NB.cells[3]
EXERCISE = exercises.exercises(NB)[0]
SRC = TMP / "src"
SRC.mkdir()
nbformat.write(NB, SRC / "02_tiny.ipynb")
(TMP / "roster").mkdir()  # the grader hides the roster's folder: one of its own
ROSTER = TMP / "roster" / "roster.csv"
ROSTER.write_text("student,unit\nada,3\n")
ROSTER_BAD = TMP / "roster" / "roster_bad.csv"
ROSTER_BAD.write_text("name,unit\nada,3\n")
ROSTER_BAD_UNIT = TMP / "roster" / "roster_bad_unit.csv"
ROSTER_BAD_UNIT.write_text("student,unit\nada,three\n")
SUBMISSIONS = TMP / "submissions"
SUBMISSIONS.mkdir()
MISSING = TMP / "missing"
WORK = TMP / "work"
WORK.mkdir()
KEY = grading.answer_key(SRC)
ROW = grading.GradeRow("ada", 3, "02", "2.1", "pass", "ok")
TABLE = repro.ReproTable("lab99")
LABS2 = coursemap.LABS[:2]
CAL_ROWS = calibration.parts_rows()


def _panel() -> livepanel.LivePanel:
    import ipywidgets as w

    return livepanel.LivePanel(lambda a: a, lambda axes: (lambda data: None),
                               {"a": w.FloatSlider(value=1.0)})


PANEL = _panel()


def _sliders():
    import ipywidgets as w

    return {"a": w.FloatSlider(value=1.0)}


def _diagram() -> diagrams.Diagram:
    d = diagrams.Diagram()
    d.block("C", "C", at=(1.0, 0.0))
    d.sum("e", at=(0.0, 0.0))
    d.connect("e", "C")
    return d


DIAGRAM = _diagram()
CONNECTION = DIAGRAM.connections[0]
_DIAGRAM_STATE = (dict(DIAGRAM.elements), list(DIAGRAM.connections))

# ----------------------------------------------------------------- standard bad values
F = FileNotFoundError  # T, V: bad_input_table
#: Not a number at all: a string number, None, a list, a bool.
# NOT_REAL, REAL, NONNEG, POS, FLAG, ints(): bad_input_table
UNIT = [("1", T), (1.5, T), (True, T), (-1, V)]  # None is valid: the manual's apparatus
TEXT = [(None, T), (1, T), (b"x", T)]
NOTEBOOK = [("abc", T), (None, T), ({"cells": []}, T)]
FOLDER = [(None, T), (1, T), (MISSING, F)]
#: A student's answer: never an error, a failing report.
ANSWER = [(None, FAIL), ("1", FAIL), (NAN, FAIL), (INF, FAIL), ([1.0, 2.0], FAIL), (True, FAIL)]


# ----------------------------------------------------------------- the table
def _label(b: object) -> str:
    """A short readable name of a bad value for the test id."""
    if isinstance(b, np.ndarray):
        return "array" + "x".join(map(str, b.shape)) + (
            "-nan" if np.isnan(b).any() else "-neg" if (b < 0).any() else "")
    if isinstance(b, str):
        return f"str:{b}"
    if isinstance(b, Path):
        return f"path:{b.name}"
    label = repr(b)
    return label if len(label) <= 24 else type(b).__name__


CASES: list[Case] = []
XFAIL: dict[str, str] = {}  # case id -> reason (filled below, after the table)
add = case_adder(CASES, _label)


# --- check: the lab's settings raise, the student's answers fail the check
v = dict(exercise_id="2.1", unit=None, kp_1hz=0.0245)
add(check.exercise, v, "exercise_id", [("9.9", V), ("x", V), (None, T), (2.1, T)])
add(check.exercise, v, "unit", UNIT)
add(check.exercise, v, "kp_1hz", ANSWER)
add(check.exercise, v, "kp_2hz", [(0.1, T)])  # not an answer of 2.1
v = dict(unit=None, J1=0.0108, k1=1.37)
add(check.identified_parameters, v, "unit", UNIT)
add(check.identified_parameters, v, "J1", ANSWER)
add(check.identified_parameters, v, "k1", ANSWER)
v = dict(kp=0.10, kd=0.016, wn_hz=2.0, zeta=1.0, unit=None, inertia="nominal")
add(check.pd_gains, v, "kp", ANSWER)
add(check.pd_gains, v, "kd", ANSWER)
add(check.pd_gains, v, "wn_hz", POS)
add(check.pd_gains, v, "zeta", NONNEG)
add(check.pd_gains, v, "unit", UNIT)
add(check.pd_gains, v, "inertia", [("heavy", V), (None, V), (1, V)])
v = dict(K=[0.717, 0.0294, 0.283, 0.0847], r=1.0, Q=None, unit=None)
add(check.lqr_gain, v, "K", ANSWER + [([0.7, 0.03, 0.28], FAIL)])
add(check.lqr_gain, v, "r", POS)
add(check.lqr_gain, v, "Q", [("abc", T), (np.eye(2), V), (np.diag([NAN, 0, 1, 0]), V),
                             (-np.eye(4), V)])
add(check.lqr_gain, v, "unit", UNIT)
v = dict(zeros_rad_s=[-2.79 + 13.80j, -2.79 - 13.80j], Kv=0.01, unit=None)
add(check.notch_zeros, v, "zeros_rad_s", [(None, FAIL), ("abc", FAIL), ([NAN, NAN], FAIL),
                                          ([1.0], FAIL), ([1.0, 2.0, 3.0], FAIL)])
add(check.notch_zeros, v, "Kv", POS)
add(check.notch_zeros, v, "unit", UNIT)
v = dict(limits=[0.014, 0.012, 0.005, 0.003], eps1=0.04, actuator_limit=0.2)
add(check.ndc_thresholds, v, "limits", [(None, FAIL), ("abc", FAIL), ([], FAIL),
                                        ([NAN], FAIL), ([0.014, "x"], FAIL)])
add(check.ndc_thresholds, v, "eps1", POS)
add(check.ndc_thresholds, v, "actuator_limit", POS)
v = dict(domain=0.0061, limit=0.0055, kmin=0.9)
add(check.ndc_domain, v, "domain", [(None, FAIL), ("1", FAIL), (NAN, FAIL), ([1.0, 2.0], FAIL)])
add(check.ndc_domain, v, "limit", POS)
add(check.ndc_domain, v, "kmin", POS + [(1.5, V)])

# --- answers (the registry the checks use)
v = dict(ex_id="99.1", hint="", kp=answers.rel(0.05))
add(answers.answer, v, "ex_id", [(None, T), (99.1, T), ("x", V)])
add(answers.answer, v, "hint", TEXT)
add(answers.answer, v, "kp", [(0.05, T), (None, T)])
add(answers.entry, dict(ex_id="2.1"), "ex_id", [("9.9", V), (None, T), (2.1, T)])
add(answers.rel, dict(tol=0.05, shape=None), "tol", POS)
add(answers.rel, dict(tol=0.05, shape=None), "shape", [("abc", T), (4, T), ((0,), V),
                                                       ((-1,), V), ((1.5,), T)])
add(answers.absolute, dict(tol=0.05, shape=None), "tol", POS)
add(answers.absolute, dict(tol=0.05, shape=None), "shape", [("abc", T), (4, T), ((0,), V)])
add(answers.factor, dict(low=2.0, high=4.0), "low", POS)
add(answers.factor, dict(low=2.0, high=4.0), "high", POS)
add(answers.choice, dict(words=("stable", "unstable")), "words",
    [((), V), ((None,), T), (("stable", 1), T)])
v = dict(name="kp", value=0.103, ref=0.1, tol=answers.rel(0.05))
add(answers.judge, v, "name", TEXT)
add(answers.judge, v, "tol", [(0.05, T), (None, T)])

# --- workspace
v = dict(config=2, unit=None, inertia="nominal", folder=None, verbose=False)
add(workspace.design_plant, v, "config", ints(1, 3))
add(workspace.design_plant, v, "unit", UNIT)
add(workspace.design_plant, v, "inertia", [("heavy", V), (None, V)])
add(workspace.design_plant, v, "folder", [(1, T), (MISSING, F)])
add(workspace.design_plant, v, "verbose", FLAG)
v = dict(plants={2: P2}, unit=3, folder=WORK)
add(workspace.save_identified, v, "plants", [("abc", T), (None, T), ({2: "x"}, T), ({1: P2}, V),
                                             ({}, V)])
add(workspace.save_identified, v, "unit", UNIT)
add(workspace.save_identified, v, "folder", [(1, T), (MISSING, F)])
v = dict(unit=3, folder=WORK)
add(workspace.identified_path, v, "unit", UNIT)
add(workspace.identified_path, v, "folder", [(1, T)])

# --- coursemap
add(coursemap.Lab, dict(number=1, slug="01_x", title="X", source="this package"), "number",
    ints(0, None))
for name in ("slug", "title", "source"):
    add(coursemap.Lab, dict(number=1, slug="01_x", title="X", source="this package"), name, TEXT)
add(coursemap.Lab, dict(number=1, slug="01_x", title="X", source="s"), "requires",
    [("abc", T), (None, T), ((1.5,), T), ((1,), V)])  # a lab cannot require itself
add(coursemap.course_map_markdown, dict(labs=LABS2, image=""), "labs",
    [("abc", T), (None, T), ((1, 2), T)])
add(coursemap.course_map_markdown, dict(labs=LABS2, image=""), "image", [(1, T), (b"x", T)])
add(coursemap.course_table, dict(labs=LABS2), "labs", [("abc", T), (None, T), ((1, 2), T)])

# --- repro
add(repro.ReproTable, dict(lab="lab99"), "lab", [(None, T), (99, T), ("", V), ("../lab99", V)])
v = dict(section="§6.1i", quantity="khw", unit="", source_value=17.4, ndclab_value=17.41,
         note="", kind="printed", basis="", quote="")
for name in ("section", "quantity", "unit", "note", "basis", "quote"):
    add(TABLE.add, v, name, TEXT)
add(TABLE.add, v, "source_value", [("1", T), ([1.0], T), (True, T), (NAN, V), (INF, V)])
add(TABLE.add, v, "ndclab_value", REAL)
add(TABLE.add, v, "kind", [("claim", V), (None, V)])
v = dict(section="§6.2i", quantity="kp khw", unit="", source_value=0.435, ndclab_value=0.44,
         formula="0.025 x 17.4", note="")
add(TABLE.derived, v, "source_value", [("1", T), (None, T), (NAN, V)])
add(TABLE.derived, v, "ndclab_value", REAL)
add(TABLE.derived, v, "formula", [("", V), ("  ", V), (None, T)])
v = dict(section="§6.2i", quantity="overshoot", ndclab_value=0.0, holds=True,
         note="no overshoot for zeta >= 1", test="")
add(TABLE.claim, v, "ndclab_value", REAL)
add(TABLE.claim, v, "holds", [("yes", T), (None, T), (1, T)])
add(TABLE.claim, v, "note", [("", V), (None, T)])
add(TABLE.claim, v, "test", TEXT)
add(TABLE.write, dict(directory=TMP / "repro"), "directory", [(1, T)])
v = dict(source_value=17.4, ndclab_value=17.41, printed="")
add(repro.classify, v, "source_value", [("1", T), ([1.0], T), (True, T), (NAN, V), (INF, V)])
add(repro.classify, v, "ndclab_value", REAL)
add(repro.classify, v, "printed", TEXT)
add(repro.printed_half_unit, dict(value=0.04, printed=""), "value", REAL)
add(repro.printed_half_unit, dict(value=0.04, printed=""), "printed", TEXT)

# --- edition
add(edition.is_solution, dict(cell=CELL), "cell", [("abc", T), (None, T)])
add(edition.instructor_edition, dict(nb=NB), "nb", NOTEBOOK)
v = dict(nb=NB, unit=None, lab=2, book=False)
add(edition.student_edition, v, "nb", NOTEBOOK)
add(edition.student_edition, v, "unit", [("1", V), (1.5, V), (True, V), (-1, V)])
add(edition.student_edition, v, "lab", ints(0, None, none_ok=True))
add(edition.student_edition, v, "book", FLAG)
add(edition.namespace_equations, dict(nb=NB, prefix="lab02"), "nb", NOTEBOOK)
add(edition.namespace_equations, dict(nb=NB, prefix="lab02"), "prefix", TEXT + [("", V)])
v = dict(nb=NB, min_chars=25, shared=None)
add(edition.solution_texts, v, "nb", NOTEBOOK)
add(edition.solution_texts, v, "min_chars", ints(0, None))
add(edition.solution_texts, v, "shared", [("abc", T), (1, T)])
v = dict(src_dir=SRC, out_dir=TMP / "ed", edition="student", unit=3, force=True,
         keep_existing=False, book=False)
add(edition.write_edition, v, "src_dir", [(None, T), (MISSING, V), (ROSTER, V)])
add(edition.write_edition, v, "out_dir", [(None, T), (SRC, V), (ROSTER, V)])
add(edition.write_edition, v, "edition", [("teacher", V), (None, V)])
add(edition.write_edition, v, "unit", [("1", V), (True, V), (-1, V)])
for name in ("force", "keep_existing", "book"):
    add(edition.write_edition, v, name, FLAG)

# --- exercises
add(exercises.exercises, dict(nb=NB), "nb", NOTEBOOK)
add(exercises.is_exercise, dict(cell=CELL), "cell", [("abc", T), (None, T)])
add(exercises.parse_exercise, dict(source=EX_SOURCE, index=0), "source",
    TEXT + [("", V), ("# Exercise 2.1: x\nkp = 1", V)])
add(exercises.parse_exercise, dict(source=EX_SOURCE, index=0), "index", ints(0, None))
add(exercises.student_source, dict(source=EX_SOURCE), "source", TEXT + [("", V)])

# --- myst
add(myst.equation_numbers, dict(sources=["$$ x $$ (eq-a)"], lab=2), "sources",
    [("abc", T), (None, T), ([1], T)])
add(myst.equation_numbers, dict(sources=["$$ x $$ (eq-a)"], lab=2), "lab", ints(0, None))
v = dict(source="see {eq}`eq-a`", numbers={"eq-a": "(2.1)"})
add(myst.to_jupyter_markdown, v, "source", TEXT)
add(myst.to_jupyter_markdown, v, "numbers", [("abc", T), (None, T)])
add(myst.myst_leftovers, dict(source="x"), "source", TEXT)

# --- progress
v = dict(iterable=[1, 2], desc="x", total=None, unit="it")
add(progress.progress, v, "iterable", [(1, T), (None, T)])
add(progress.progress, v, "desc", [(None, T), (1, T)])
add(progress.progress, v, "total", ints(0, None, none_ok=True))

# --- grading
add(grading.read_roster, dict(path=ROSTER), "path", [(None, T), (MISSING, F), (ROSTER_BAD, V),
                                                     (ROSTER_BAD_UNIT, V)])
add(grading.answer_key, dict(labs_dir=SRC), "labs_dir", [(None, T), (MISSING, F), (ROSTER, F)])
v = dict(ex=EXERCISE, values={"kp_1hz": 0.0245}, unit=None)
add(grading.check_values, v, "ex", [("abc", T), (None, T)])
add(grading.check_values, v, "values", [("abc", T), (None, T)])
add(grading.check_values, v, "unit", UNIT)
add(grading.export_answers, dict(values={"kp": 0.1}), "values", [("abc", T), (None, T)])
v = dict(path=SRC / "02_tiny.ipynb", student="ada", unit=3, key={})
add(grading.grade_notebook, v, "path", [(None, T), (1, T)])
add(grading.grade_notebook, v, "student", TEXT + [("", V)])
add(grading.grade_notebook, v, "unit", UNIT)
add(grading.grade_notebook, v, "key", [("abc", T), (None, T)])
v = dict(submissions=SUBMISSIONS, roster={"ada": 3}, key=KEY)
add(grading.grade_submissions, v, "submissions", [(None, T), (MISSING, F), (ROSTER, V)])
add(grading.grade_submissions, v, "roster", [("abc", T), (None, T), ({"ada": "3"}, T),
                                             ({1: 3}, T)])
add(grading.grade_submissions, v, "key", [("abc", T), (None, T)])
add(grading.set_unit_line, dict(nb=NB, unit=3), "nb", NOTEBOOK)
add(grading.set_unit_line, dict(nb=NB, unit=3), "unit", UNIT)
v = dict(rows=[ROW], out=TMP / "grades.csv", feedback_dir=None)
add(grading.write_grades, v, "rows", [("abc", T), (None, T), (["x"], T)])
add(grading.write_grades, v, "out", [(None, T), (1, T)])
add(grading.write_grades, v, "feedback_dir", [(1, T)])

# --- selftest
v = dict(student=NB, instructor=NB)
add(selftest.inject_solutions, v, "student", NOTEBOOK)
add(selftest.inject_solutions, v, "instructor", NOTEBOOK)

# --- cli
add(cli.unit_for, dict(student="ada"), "student", TEXT)

# --- livepanel and widgets
v = dict(simulate=lambda a: a, build=lambda axes: (lambda data: None), sliders=_sliders(),
         figsize=(8.0, 3.0), dpi=80.0)
add(livepanel.LivePanel, v, "simulate", [("abc", T), (None, T)])
add(livepanel.LivePanel, v, "build", [("abc", T), (None, T)])
add(livepanel.LivePanel, v, "sliders", [("abc", T), (None, T), ({}, V), ({"a": 1.0}, T)])
add(livepanel.LivePanel, v, "figsize", [("abc", T), (None, T), ((8.0,), V), ((-1.0, 3.0), V),
                                        ((NAN, 3.0), V)])
add(livepanel.LivePanel, v, "dpi", POS)
# a slider value: ValueError by the panel's contract (the status line shows it)
add(PANEL.update, dict(a=2.0), "a", [("abc", V), (None, V), (NAN, V), (INF, V), (True, V)])
add(PANEL.update, dict(a=2.0), "b", [(1.0, V)])
add(widgets.live_panel_of, dict(widget=PANEL.widget), "widget", [("abc", T), (None, T)])
v = dict(kp=0.1, kd=0.016, rig=RIG1, amplitude=500.0)
add(widgets.pd_step_and_sweep, v, "kp", POS)
add(widgets.pd_step_and_sweep, v, "kd", NONNEG)
add(widgets.pd_step_and_sweep, v, "rig", [("abc", T), (P1, T)])
add(widgets.pd_step_and_sweep, v, "amplitude", REAL)
add(widgets.pd_figure, dict(kp=0.1, kd=0.016, rig=RIG1), "kp", POS)
add(widgets.pd_figure, dict(kp=0.1, kd=0.016, rig=RIG1), "kd", NONNEG)
v = dict(Kv=0.01, notch_hz=10.0, kp=0.06, rig=None)
add(widgets.notch_step_and_loop, v, "Kv", POS)
add(widgets.notch_step_and_loop, v, "notch_hz", POS)
add(widgets.notch_step_and_loop, v, "kp", POS)
add(widgets.notch_step_and_loop, v, "rig", [("abc", T), (P2, T)])
add(widgets.notch_figure, dict(Kv=0.01, notch_hz=10.0, kp=0.06), "Kv", POS)
add(widgets.notch_figure, dict(Kv=0.01, notch_hz=10.0, kp=0.06), "notch_hz", POS)
v = dict(u11=0.014, u12=0.012, u13=0.005, u14=0.003, level=1, duration_s=0.2, seed=14)
for name in ("u11", "u12", "u13", "u14"):
    add(widgets.plr_spectra, v, name, POS)
add(widgets.plr_spectra, v, "u12", [(0.02, V)])  # not below u11
add(widgets.plr_spectra, v, "level", ints(0, 4))
add(widgets.plr_spectra, v, "duration_s", POS)
add(widgets.plr_spectra, v, "seed", ints(0, None))
add(widgets.plr_figure, dict(duration_s=0.2), "u11", POS)
add(widgets.plr_figure, dict(duration_s=0.2), "level", ints(0, 4))

# --- calibration (the data file's generator, also called from the book)
add(calibration.drive_models, dict(base=None), "base", [("abc", T), (1, T)])
add(calibration.lag_for_gain_margin, dict(target_db=14.0), "target_db", POS + [(200.0, V)])
v = dict(ratio=0.1, belt_hz=50.0, belt_zeta=0.1)
add(calibration.belt_compliance, v, "ratio", POS + [(1.0, V), (1.5, V)])
add(calibration.belt_compliance, v, "belt_hz", POS)
add(calibration.belt_compliance, v, "belt_zeta", [(-0.1, V), (float("nan"), V), ("a", T)])
v = dict(target_db=14.0, rtol=0.1, grid=((0.1,), (50.0,), (0.1,)))
add(calibration.belt_row, v, "target_db", POS)
add(calibration.belt_row, v, "rtol", POS)
add(calibration.belt_row, v, "grid", [(None, T), ((0.1, 50.0), T), (((0.1,), (), (0.1,)), V),
                                      (((0.1,), ("a",), (0.1,)), T)])
add(calibration.study, dict(models=[]), "models", [("abc", T), (1, T), (["x"], T)])
add(calibration.write_csv, dict(rows=CAL_ROWS, path=TMP / "cal.csv"), "rows",
    [("abc", T), (None, T), ([], V), ([1], T)])
add(calibration.write_csv, dict(rows=CAL_ROWS, path=TMP / "cal.csv"), "path", [(None, T), (1, T)])
add(calibration.calibration_markdown, dict(rows=CAL_ROWS), "rows",
    [("abc", T), (None, T), ([1], T)])

# --- diagrams and ndcfigures
v = dict(name="P", label="P", at=(2.0, 0.0), width=1.2, height=0.7)
add(DIAGRAM.block, v, "name", [(None, T), (1, T), ("C", V), ("", V)])
add(DIAGRAM.block, v, "label", [(None, T)])
add(DIAGRAM.block, v, "at", [("ab", T), (None, T), ((1.0,), V), ((NAN, 0.0), V), ((INF, 0.0), V)])
add(DIAGRAM.block, v, "width", POS)
add(DIAGRAM.block, v, "height", POS)
v = dict(name="s2", at=(3.0, 0.0), radius=0.2)
add(DIAGRAM.sum, v, "name", [(None, T), ("C", V)])
add(DIAGRAM.sum, v, "at", [(None, T), ((NAN, 0.0), V)])
add(DIAGRAM.sum, v, "radius", POS)
add(DIAGRAM.branch, dict(name="b", at=(1.5, 0.0)), "at", [(None, T), ((NAN, 0.0), V)])
add(DIAGRAM.point, dict(name="r", at=(-1.0, 0.0), label=""), "at", [(None, T), ((NAN, 0.0), V)])
add(DIAGRAM.point, dict(name="r", at=(-1.0, 0.0), label=""), "label", [(None, T)])
v = dict(src="C", dst="e", label="", sign="-", route="auto", depth=1.0, label_at=0.5,
         arrow=None, via=())
add(DIAGRAM.connect, v, "src", [("nope", V), (None, V)])
add(DIAGRAM.connect, v, "dst", [("nope", V), ("C", V)])  # "C" is no sum: sign "-" fails
add(DIAGRAM.connect, v, "sign", [("*", V), (None, V)])
add(DIAGRAM.connect, v, "route", [("zigzag", V), (None, V)])
add(DIAGRAM.connect, v, "depth", REAL)
add(DIAGRAM.connect, v, "label_at", REAL + [(1.5, V)])
add(DIAGRAM.connect, v, "arrow", [("yes", T), (2, T)])
add(DIAGRAM.connect, v, "via", [("ab", T), (((NAN, 0.0),), V), ((1.0,), T)])
add(DIAGRAM.path, dict(connection=CONNECTION), "connection", [("abc", T), (None, T)])
add(DIAGRAM.draw, dict(title=""), "title", [(None, T), (1, T)])
add(ndcfigures.ndc_block_diagram, dict(paths=[("N11", "B11")], title="", row_gap=1.2), "paths",
    [("abc", T), (None, T), ([], V), ([("N11",)], V), ([(1, 2)], T)])
add(ndcfigures.ndc_block_diagram, dict(paths=[("N11", "B11")], title="", row_gap=1.2),
    "row_gap", POS)
add(ndcfigures.ndc_block_diagram, dict(paths=[("N11", "B11")], title="", row_gap=1.2), "title",
    [(None, T)])

# ----------------------------------------------------------------- the command line
#: argv -> the exit status and a regex of what ``python -m ndclab`` prints on stderr.
CLI_CASES = [
    ([], 2, "required"),
    (["bogus"], 2, "invalid choice"),
    (["student-edition", str(SRC)], 2, "out"),
    (["student-edition", str(SRC), str(TMP / "cli_ed"), "--unit", "x"], 2, "--unit"),
    (["student-edition", str(MISSING), str(TMP / "cli_ed")], 2, "not a folder"),
    (["student-edition", str(SRC), str(SRC)], 2, "inside the input"),
    (["student-edition", str(SRC), str(TMP / "cli_ed"), "--unit", "-1"], 2, "unit=-1"),
    (["handouts", str(SRC), str(TMP / "cli_h")], 2, "--roster"),
    (["handouts", str(SRC), str(TMP / "cli_h"), "--roster", str(MISSING)], 2, "missing"),
    (["handouts", str(SRC), str(TMP / "cli_h"), "--roster", str(ROSTER_BAD)], 2, "student"),
    (["handouts", str(SRC), str(TMP / "cli_h"), "--roster", str(ROSTER_BAD_UNIT)], 2, "three"),
    (["lab", str(TMP / "cli_lab"), "--unit", "1.5"], 2, "--unit"),
    (["lab", str(TMP / "cli_lab"), "--labs", str(MISSING)], 2, "not a folder"),
    (["units"], 2, "--roster"),
    (["units", "--roster", str(MISSING)], 2, "missing"),
    (["units", "--roster", str(ROSTER_BAD)], 2, "student"),
    (["grade", str(SUBMISSIONS), "--roster", str(ROSTER)], 2, "--out"),
    (["grade", str(SUBMISSIONS), "--roster", str(ROSTER), "--out", str(TMP / "g.csv"),
      "--timeout", "x"], 2, "--timeout"),
    (["grade", str(SUBMISSIONS), "--roster", str(ROSTER), "--out", str(TMP / "g.csv"),
      "--timeout", "-1"], 2, "timeout"),
    (["grade", str(SUBMISSIONS), "--roster", str(ROSTER), "--out", str(TMP / "g.csv"),
      "--mem-mb", "0"], 2, "mem"),
    (["grade", str(MISSING), "--roster", str(ROSTER), "--out", str(TMP / "g.csv")], 2,
     "missing"),
    (["grade", str(SUBMISSIONS), "--roster", str(ROSTER), "--out", str(TMP / "g.csv"),
      "--labs", str(MISSING)], 2, "missing"),
    (["warm", "--bogus"], 2, "unrecognized"),
]

# ----------------------------------------------------------------- exemptions
OWNED = (answers, calibration, check, cli, coursemap, diagrams, edition, exercises, grading,
         livepanel, myst, ndcfigures, progress, repro, sandbox, selftest, warm, widgets,
         workspace)
#: Whole modules left out, with the reason.
EXEMPT_MODULES = {
    "ndclab.course.build": "build tools run only by make (run_notebooks, repro_report, "
                           "stage_book, check_site, handouts, seedcheck, coverage, ...)",
    "ndclab.course.answers.labNN": "reference functions registered with @answer; no public "
                                   "names (each __all__ is empty)",
}
_RESULT = "frozen result record returned by the library (fields not validated on construction)"
_PLOT = "plotting only: takes an optional matplotlib Axes"
_NOPARAM = "no parameters"
EXEMPT = {
    "answers.Tolerance": "record built by rel/absolute/factor/choice, which are in the table",
    "answers.Entry": "record built by @answer, which is in the table",
    "calibration.DriveModel": _RESULT + " (built by drive_models)",
    "calibration.Observation": "the fixed table OBSERVATIONS; not built by users",
    "calibration.parts_rows": _NOPARAM,
    "check.CheckReport": _RESULT,
    "check.CheckResult": _RESULT,
    "cli.main": "argument errors are tested by CLI_CASES (exit status and message)",
    "coursemap.plot_course_map": _PLOT + " (its labs as course_table's, in the table)",
    "diagrams.Connection": "record built by Diagram.connect, which is in the table",
    "diagrams.Element": "record built by Diagram.block/sum/branch/point, in the table",
    "diagrams.Diagram": _NOPARAM,
    "exercises.Exercise": _RESULT + " (built by parse_exercise)",
    "grading.GradeRow": _RESULT,
    "grading.run_submission": "starts a Jupyter kernel per call (seconds); its notebook and "
                              "exercises come from answer_key/set_unit_line, in the table",
    "progress.progress_enabled": _NOPARAM,
    "repro.Comparison": _RESULT + " (built by ReproTable.add/derived/claim)",
    "repro.reproduction_dir": _NOPARAM,
    "workspace.work_dir": _NOPARAM,
    "sandbox.apply_limits": "sets resource limits of the calling process: runs only inside "
                            "the grader's sandbox subprocess",
    "sandbox.isolate": "mounts tmpfs/bind mounts (needs root and a private mount namespace): "
                       "runs only inside the grader's sandbox subprocess",
    "sandbox.main": "the sandbox subprocess' entry point (execs a kernel)",
    "selftest.selftest": "executes a whole lab twice (minutes); tests/test_exercises.py runs it",
    "selftest.main": "the command line of selftest (same)",
    "selftest.wrong_values": "takes an Exercise and the values selftest captured from a run",
    "warm.warm_kernels": "compiles every numba kernel (about 10 s); its one flag only shows a "
                         "progress bar",
    "widgets.pd_panel": _NOPARAM,
    "widgets.notch_panel": _NOPARAM,
    "widgets.plr_panel": _NOPARAM,
}


# ----------------------------------------------------------------- the tests
def _call(case: Case, **override):
    kw = {**case.valid, **override}
    if getattr(case.func, "__self__", None) is DIAGRAM:  # each call starts from the same
        DIAGRAM.elements, DIAGRAM.connections = dict(_DIAGRAM_STATE[0]), list(_DIAGRAM_STATE[1])
    args = ()
    for name, p in inspect.signature(case.func).parameters.items():
        if p.kind is p.VAR_POSITIONAL and name in kw:
            args = tuple(kw.pop(name))
    with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
        warnings.simplefilter("ignore")
        out = case.func(*args, **kw)
    if isinstance(out, tuple) and out and hasattr(out[0], "axes"):
        import matplotlib.pyplot as plt

        plt.close("all")
    return out


@pytest.mark.parametrize("case", xfail_params(CASES, XFAIL))
def test_bad_input_is_named(case: Case):
    if case.exc is FAIL:
        assert case.param in case.match, "the regex must name the parameter"
        report = _call(case, **{case.param: case.bad})
        assert isinstance(report, check.CheckReport) and not report.passed
        assert re.search(case.match, str(report)), str(report)
        return
    check_bad_input(case, _call)


def _passes(case: Case, out: object) -> None:
    if isinstance(out, check.CheckReport):
        assert out.passed, f"{case.name}(**valid) does not pass:\n{out}"


# test_bad_input_is_named is the one above (it knows FAIL); the table's other three tests:
(_, test_valid_calls_succeed, test_case_ids_are_unique,
 test_every_public_callable_is_covered) = table_tests(
    CASES, XFAIL, EXEMPT, OWNED, call=_call, check=_passes, defined_here=True,
    skip_exceptions=True)


@pytest.mark.parametrize(("argv", "status", "match"), CLI_CASES,
                         ids=[" ".join(a[:1] + [Path(x).name for x in a[1:]]) or "no-args"
                              for a, _, _ in CLI_CASES])
def test_cli_bad_arguments_exit_2_with_a_message(argv, status, match):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = cli.main(argv)
        except SystemExit as exc:  # argparse
            code = exc.code
    assert code == status, err.getvalue()
    assert re.search(match, err.getvalue()), err.getvalue()
    assert "Traceback" not in err.getvalue()
