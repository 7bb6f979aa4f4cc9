"""Self-test of a lab's exercises: solvable from the student edition, and every check can fail.

``python -m ndclab.course.selftest labs/02_rigid_body_pd_pid.ipynb --unit 42`` writes the
student edition for the unit, puts the instructor's worked solutions back into its exercise
cells, executes it in the grading sandbox, and grades each exercise twice: with the values
it produced (every check must pass) and with deliberately wrong values (every check must
fail). The exit status is 1 if either does not hold.
"""

from __future__ import annotations

import argparse
import ast
import copy
import sys
import tempfile
from pathlib import Path
from typing import Any

import nbformat
import numpy as np

from ndclab.course import _checks
from ndclab.course.answers import entry
from ndclab.course.coursemap import LABS
from ndclab.course.edition import student_edition
from ndclab.course.exercises import Exercise, exercises, is_exercise
from ndclab.course.grading import check_values, run_submission

__all__ = ["inject_solutions", "main", "selftest", "wrong_values"]


def inject_solutions(student: nbformat.NotebookNode,
                     instructor: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """Return a copy of the student edition with the worked solutions in its exercise cells.

    Parameters
    ----------
    student : nbformat.NotebookNode
        A student edition.
    instructor : nbformat.NotebookNode
        The instructor notebook it was made from.

    Returns
    -------
    nbformat.NotebookNode
        The student edition, each exercise cell holding the instructor's source.
    """
    _checks.notebook(student, "student")
    _checks.notebook(instructor, "instructor")
    sources = {ex.id: instructor.cells[ex.index].source for ex in exercises(instructor)}
    out = copy.deepcopy(student)
    for cell in out.cells:
        if is_exercise(cell):
            ex_id = cell.source.split(":", 1)[0].split()[-1]
            cell.source = sources.get(ex_id, cell.source)
    return out


def _tolerance_kinds(ex: Exercise) -> dict[str, str]:
    call = ast.parse(ex.check, mode="eval").body
    if isinstance(call, ast.Call) and getattr(call.func, "attr", "") == "exercise" \
            and call.args and isinstance(call.args[0], ast.Constant):
        return {n: t.kind for n, t in entry(call.args[0].value).tolerances.items()}
    if "identified_parameters" in ex.check:
        return {n: ("factor" if n.startswith("c") else "rel") for n in ex.answers}
    return {n: "rel" for n in ex.answers}


def _wrong(value: Any, kind: str, words: tuple[str, ...] = ()) -> Any:
    if kind == "choice":
        others = [w for w in words if w != str(value).strip().lower()]
        return others[0] if others else "wrong"
    scale = 10.0 if kind == "factor" else 1.5
    if isinstance(value, list):
        a = np.asarray(value, dtype=complex if any(isinstance(x, complex) for x in value)
                       else float)
        return (a * scale + (a == 0)).tolist()
    return value * scale if value else 1.0


def wrong_values(ex: Exercise, values: dict[str, Any]) -> dict[str, Any]:
    """Deliberately wrong answers: each value scaled by 1.5 (by 10 for a factor tolerance).

    Parameters
    ----------
    ex : Exercise
        The exercise.
    values : dict
        The right values, as captured.

    Returns
    -------
    dict
        The wrong values (a choice answer becomes another accepted word).
    """
    kinds = _tolerance_kinds(ex)
    words: dict[str, tuple[str, ...]] = {}
    call = ast.parse(ex.check, mode="eval").body
    if "choice" in kinds.values():
        words = {n: t.words for n, t in entry(call.args[0].value).tolerances.items()}
    return {n: _wrong(v, kinds.get(n, "rel"), words.get(n, ())) for n, v in values.items()}


def selftest(lab: str | Path, unit: int | None, *,
             workdir: Path | None = None) -> list[tuple[str, str, str, str]]:
    """Run the self-test of one lab for one unit.

    Parameters
    ----------
    lab : str or pathlib.Path
        The instructor notebook.
    unit : int or None
        The unit.
    workdir : pathlib.Path, optional
        Working folder to run in (kept; e.g. shared by Labs 01 and 02 for the identified
        model). By default a temporary one, in which, for Labs 02-10 and a unit, Lab 01
        runs first (as a student would: they design from the model Lab 01 identified).

    Returns
    -------
    list of tuple
        ``(exercise id, verdict with the right values, verdict with wrong values, feedback)``
        per exercise.
    """
    lab = Path(lab)
    number = int(lab.name[:2])
    first = sorted(lab.parent.glob("01_*.ipynb"))
    ecp = any(lab_.number == number and lab_.ecp for lab_ in LABS)
    if number >= 2 and ecp and unit is not None and first and workdir is None:
        # the student's chain: Labs 02-10 design from the model Lab 01 identified on the unit
        with tempfile.TemporaryDirectory(prefix="ndclab-selftest-") as tmp:
            selftest(first[0], unit, workdir=Path(tmp))
            return selftest(lab, unit, workdir=Path(tmp))
    ins = nbformat.read(lab, as_version=4)
    exs = exercises(ins)
    st = inject_solutions(student_edition(ins, unit=unit, lab=number), ins)
    captured, problem = run_submission(st, unit, exs, workdir=workdir, timeout_s=300)
    rows = []
    for ex in exs:
        if ex.id not in captured:
            rows.append((ex.id, "missing", "missing", problem or "not captured"))
            continue
        right, fb = check_values(ex, captured[ex.id], unit)
        wrong, _ = check_values(ex, wrong_values(ex, captured[ex.id]), unit)
        rows.append((ex.id, right, wrong, fb))
    return rows


def main(argv: list[str] | None = None) -> int:
    """Run ``python -m ndclab.course.selftest LAB.ipynb [--unit N]`` and print the verdicts.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        0 if every exercise passes with its right values and fails with wrong ones, else 1.
    """
    parser = argparse.ArgumentParser(prog="python -m ndclab.course.selftest")
    parser.add_argument("labs", nargs="+")
    parser.add_argument("--unit", type=int, default=None)
    args = parser.parse_args(argv)
    ok = True
    for lab in args.labs:
        for ex_id, right, wrong, fb in selftest(lab, args.unit):
            good = right == "pass" and wrong == "fail"
            ok &= good
            print(f"{Path(lab).name} {ex_id:>5}  right: {right:7s} wrong: {wrong:7s} "
                  f"{'ok' if good else 'PROBLEM'}  {fb}"[:200])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
