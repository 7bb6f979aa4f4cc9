"""Grading: execute each student's notebooks for their unit, check every exercise, write grades.

``python -m ndclab grade SUBMISSIONS/ --roster roster.csv --out grades.csv`` runs every
``SUBMISSIONS/<student>/NN_*.ipynb`` in a fresh, resource-limited kernel (see
:mod:`ndclab.course.sandbox`) in its own temporary folder, with the ``UNIT = ...`` line set to
the student's unit from the roster. After each exercise cell the grader inserts a cell that
prints the answer values; the checks themselves run here, in the grader's process, with the
check expressions of the instructor's notebook (the answer key), never the submission's.
A broken, non-JSON, looping or crashing submission gets rows that say so.
"""

from __future__ import annotations

import copy
import csv
import json
import os
import re
import shutil
import sys
import tempfile
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ndclab import validate
from ndclab.course import _checks
from ndclab.course.exercises import UNIT_LINE, Exercise, exercises, is_exercise

if TYPE_CHECKING:
    import nbformat
# nbformat is imported where it is used: importing it pulls jsonschema's format checkers
# (rfc3987-syntax builds a grammar: ~2.5 s), and the sandboxed kernel imports this module
# for export_answers alone

__all__ = ["GradeRow", "MARK", "answer_key", "check_values", "export_answers",
           "grade_notebook", "run_submission", "grade_submissions", "read_roster", "set_unit_line",
           "write_grades"]

MARK = "NDCLAB-ANSWERS"
#: Attempts at starting the sandboxed kernel: one that died before its first cell ran nothing
#: (another kernel starting at the same moment can take the TCP port it was given).
KERNEL_START_ATTEMPTS = 3
#: Time limit (s) of the grader's own setup cell (importing the library: ~2-3 s).
SETUP_CELL_TIMEOUT_S = 120
_LAB_FILE = re.compile(r"^(?P<lab>\d\d)_[\w-]+\.ipynb$")


@dataclass(frozen=True)
class GradeRow:
    """One student's verdict on one exercise.

    Attributes
    ----------
    student : str
        Student id from the roster.
    unit : int or None
        Their unit.
    lab : str
        Two-digit lab number.
    exercise : str
        Exercise id (``"2.1"``), or ``"-"`` for a row about the whole notebook.
    verdict : str
        ``"pass"``, ``"fail"``, ``"missing"`` (never assigned or not run), ``"error"``, or
        ``"note"`` (a remark on how the notebooks were run, e.g. no Lab 01 submitted).
    feedback : str
        What the check said, or what went wrong.
    """

    student: str
    unit: int | None
    lab: str
    exercise: str
    verdict: str
    feedback: str


def read_roster(path: str | Path) -> dict[str, int | None]:
    """Read ``student,unit`` rows of a CSV roster.

    Parameters
    ----------
    path : str or pathlib.Path
        CSV file with a header ``student,unit``; an empty unit means the manual's apparatus.

    Returns
    -------
    dict
        ``{student: unit}``.

    Raises
    ------
    ValueError
        On a missing column, a duplicate student or a unit that is not an integer.
    """
    path = _checks.path(path, "path")
    if not path.is_file():
        raise FileNotFoundError(f"roster path={str(path)!r} is not a file")
    rows: dict[str, int | None] = {}
    with open(path, newline="", encoding="utf-8-sig") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames is None or "student" not in reader.fieldnames:
            raise ValueError(f"roster path={str(path)!r} needs a header with a 'student' "
                             "column")
        for i, row in enumerate(reader, start=2):
            student = (row.get("student") or "").strip()
            if not student:
                continue
            if student in rows:
                raise ValueError(f"roster path={str(path)!r} line {i}: student {student!r} "
                                 "appears twice")
            raw = (row.get("unit") or "").strip()
            try:
                rows[student] = int(raw) if raw else None
            except ValueError:
                raise ValueError(f"roster path={str(path)!r} line {i}: unit={raw!r} is not an "
                                 "integer") from None
    return rows


def answer_key(labs_dir: str | Path) -> dict[str, list[Exercise]]:
    """Return the exercises of every instructor lab in `labs_dir`, by two-digit lab number.

    Parameters
    ----------
    labs_dir : str or pathlib.Path
        Folder of the instructor notebooks.

    Returns
    -------
    dict
        ``{"02": [Exercise, ...], ...}``.
    """
    labs_dir = _checks.path(labs_dir, "labs_dir")
    if not labs_dir.is_dir():
        raise FileNotFoundError(f"labs_dir={str(labs_dir)!r} is not a folder")
    import nbformat

    key = {}
    for p in sorted(Path(labs_dir).glob("[0-9][0-9]_*.ipynb")):
        key[p.name[:2]] = exercises(nbformat.read(p, as_version=4))
    return key


def set_unit_line(nb: nbformat.NotebookNode, unit: int | None) -> nbformat.NotebookNode:
    """Return a copy of `nb` whose ``UNIT = ...`` line says `unit` (the first one found).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        A student notebook.
    unit : int or None
        The unit to impose.

    Returns
    -------
    nbformat.NotebookNode
        The copy; a first code cell ``UNIT = unit`` is inserted if no cell has the line.
    """
    _checks.notebook(nb)
    _checks.unit(unit)
    out = copy.deepcopy(nb)
    for cell in out.cells:
        if cell.cell_type == "code" and UNIT_LINE.search(cell.source):
            cell.source = UNIT_LINE.sub(f"UNIT = {unit!r}", cell.source, count=1)
            return out
    import nbformat

    out.cells.insert(0, nbformat.v4.new_code_cell(f"UNIT = {unit!r}"))
    return out


def export_answers(values: dict[str, Any]) -> str:
    """Return the line a capture cell prints: the answer values as JSON (student kernel).

    Parameters
    ----------
    values : dict
        ``{name: value}`` of one exercise; numbers, arrays and short strings (word answers)
        are kept, anything else is described by its type.

    Returns
    -------
    str
        A JSON text.

    Examples
    --------
    >>> export_answers({"kp": 0.1, "K": [1, 2], "x": None, "s": "pass", "b": True})
    '{"kp": 0.1, "K": [1.0, 2.0], "x": null, "s": "pass", "b": {"__type__": "bool"}}'
    """
    if not isinstance(values, dict):
        raise TypeError(f"values must be a dict {{name: value}}, got {type(values).__name__}")
    import numpy as np

    def one(v):
        if v is None:
            return None
        if isinstance(v, str) and len(v) <= 100:
            return v  # a word answer (a choice)
        if isinstance(v, bool) or isinstance(v, str | bytes | dict):
            return {"__type__": type(v).__name__}
        try:
            arr = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            return {"__type__": type(v).__name__}
        if arr.size > 10_000:
            return {"__type__": f"array of {arr.size} values"}
        return float(arr) if arr.ndim == 0 else arr.tolist()

    return json.dumps({k: one(v) for k, v in values.items()})


def _capture_cell(ex: Exercise):
    import nbformat

    names = ", ".join(f"{n!r}: globals().get({n!r})" for n in ex.answers)
    src = ("from ndclab.course.grading import export_answers as _ndl_export\n"
           f"print({MARK!r}, {ex.id!r}, _ndl_export({{{names}}}))")
    cell = nbformat.v4.new_code_cell(src)
    cell.metadata["ndclab_capture"] = ex.id
    return cell


def _revive(v: Any) -> Any:
    if isinstance(v, dict):
        return f"<{v.get('__type__', 'object')}>"
    return v


def check_values(ex: Exercise, values: dict[str, Any], unit: int | None) -> tuple[str, str]:
    """Evaluate the key's check of `ex` on a submission's answer values.

    Parameters
    ----------
    ex : Exercise
        The exercise, from the instructor's notebook.
    values : dict
        ``{name: value}`` as printed by the capture cell.
    unit : int or None
        The student's unit.

    Returns
    -------
    tuple of str
        ``(verdict, feedback)``: verdict ``"pass"``, ``"fail"`` or ``"missing"``.
    """
    if not isinstance(ex, Exercise):
        raise TypeError(f"ex must be an Exercise, got {type(ex).__name__}")
    if not isinstance(values, dict):
        raise TypeError(f"values must be a dict {{name: value}}, got {type(values).__name__}")
    _checks.unit(unit)
    import numpy as np

    import ndclab

    missing = [n for n in ex.answers if values.get(n) is None]
    if missing:
        return "missing", f"{', '.join(missing)} not assigned (still None)"
    scope = {"ndl": ndclab, "np": np, "UNIT": unit,
             **{n: _revive(values[n]) for n in ex.answers}}
    try:
        report = eval(ex.check, {"__builtins__": {}}, scope)  # noqa: S307 - the key's own text
    except (TypeError, ValueError) as exc:
        return "fail", f"not accepted: {exc}"
    return ("pass" if report.passed else "fail"), str(report).replace("\n", " | ")


def _seed_font_cache(mplconfig: Path) -> None:
    """Copy this process's matplotlib font list into the kernel's fresh config folder.

    Each submission runs with its own ``MPLCONFIGDIR``; without the list, matplotlib scans
    the fonts again in every kernel (~0.25 s). Only the cache file is copied (font paths,
    no settings); a missing cache is not an error.
    """
    import matplotlib

    for cache in Path(matplotlib.get_cachedir()).glob("fontlist-v*.json"):
        mplconfig.mkdir(parents=True, exist_ok=True)
        shutil.copy2(cache, mplconfig / cache.name)


def _kernel_spec(root: Path, workdir: Path, mem_mb: int, cpu_s: int,
                 hide: Iterable[Path], readonly: Iterable[Path]) -> str:
    argv = [sys.executable, "-m", "ndclab.course.sandbox", "--workdir", str(workdir),
            "--mem-mb", str(mem_mb), "--cpu-s", str(cpu_s)]
    if os.geteuid() == 0 and shutil.which("unshare") and shutil.which("setpriv"):
        argv += [f"--hide={p}" for p in hide] + [f"--readonly={p}" for p in readonly]
        argv = ["unshare", "--mount", "--propagation", "private", *argv]
    spec = root / "kernels" / "ndclab-sandbox"
    spec.mkdir(parents=True, exist_ok=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [*argv, "-f", "{connection_file}"], "display_name": "ndclab sandbox",
        "language": "python"}))
    return str(root / "kernels")


def run_submission(nb: nbformat.NotebookNode, unit: int | None, exs: list[Exercise], *,
                   timeout_s: int = 120, mem_mb: int = 4096, cpu_s: int = 600,
                   hide: Iterable[Path] = (), readonly: Iterable[Path] = (Path("/"),),
                   workdir: Path | None = None) -> tuple[dict[str, dict], str]:
    """Execute a student notebook for `unit` in the sandbox and capture its answer values.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The student's notebook (its ``UNIT`` line is overwritten with `unit`).
    unit : int or None
        The unit imposed.
    exs : list of Exercise
        The lab's exercises (from the instructor notebook).
    timeout_s : int
        Per-cell time limit (s) of the submission's cells; a cell that runs longer stops the
        notebook there (the exercises after it are "missing"). The grader's own first cell
        (the library import the answer checks need) has at least
        :data:`SETUP_CELL_TIMEOUT_S`, so a tight limit for students does not fail it.
    mem_mb, cpu_s : int
        Memory (address space, MiB) and CPU-time (s) limits of the kernel.
    hide, readonly : iterable of pathlib.Path
        Folders hidden from (or read-only for) the kernel, when running as root; by default
        the whole file system is read-only for it but for its working folder.
    workdir : pathlib.Path, optional
        Working folder to use (and keep), e.g. to run Lab 01 then Lab 02 in one folder; by
        default a fresh temporary folder, deleted afterwards.

    Returns
    -------
    tuple
        ``({exercise id: {name: value}}, problem)``; `problem` is "" when the notebook ran
        to its end.
    """
    _checks.notebook(nb)
    _checks.unit(unit)
    for name, val in (("timeout_s", timeout_s), ("mem_mb", mem_mb), ("cpu_s", cpu_s)):
        validate.integer(val, name, 1)
    import nbformat
    from jupyter_client import AsyncKernelManager
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_core.utils import run_sync
    from nbclient import NotebookClient
    from nbclient.exceptions import CellTimeoutError, DeadKernelError

    nb = set_unit_line(nb, unit)
    ids = {ex.id: ex for ex in exs}
    # the library the answer checks and their capture need is loaded before the student's
    # code runs: a cell that exhausts the kernel's memory then cannot make a later import of
    # it (numba's llvmlite, python-control) fail and take the other answers with it
    setup = nbformat.v4.new_code_cell("import ndclab.course.check\nimport ndclab.course.grading")
    setup.metadata["ndclab_capture"] = "setup"
    cells = [setup]
    for cell in nb.cells:
        cells.append(cell)
        if is_exercise(cell):
            first = cell.source.splitlines()[0] if cell.source else ""
            hit = re.match(r"^#\s*Exercise\s+(\d+\.\d+)", first)
            if hit and hit.group(1) in ids:
                cells.append(_capture_cell(ids[hit.group(1)]))
    nb.cells = cells
    problem = ""
    with tempfile.TemporaryDirectory(prefix="ndclab-grade-") as tmp:
        root = Path(tmp)
        work = Path(workdir) if workdir is not None else root / "work"
        work.mkdir(parents=True, exist_ok=True)
        _seed_font_cache(work / ".matplotlib")
        if os.geteuid() == 0:
            os.chmod(root, 0o755)
        ksm = KernelSpecManager(kernel_dirs=[_kernel_spec(root, work, mem_mb, cpu_s, hide,
                                                          readonly)])
        km = AsyncKernelManager(kernel_name="ndclab-sandbox", kernel_spec_manager=ksm)
        env = {k: v for k, v in os.environ.items() if not k.startswith(("NDCLAB_", "JPY_"))}
        env.update(HOME=str(work), MPLBACKEND="agg", PYDEVD_DISABLE_FILE_VALIDATION="1",
                   MPLCONFIGDIR=str(work / ".matplotlib"), NDCLAB_WORK=str(work),
                   NDCLAB_PROGRESS="0")

        def cell_timeout(cell) -> int:
            setup_cell = cell.metadata.get("ndclab_capture") == "setup"
            return max(timeout_s, SETUP_CELL_TIMEOUT_S) if setup_cell else timeout_s

        client = NotebookClient(nb, km=km, timeout=timeout_s, timeout_func=cell_timeout,
                                allow_errors=True, iopub_timeout=60,
                                kernel_name="ndclab-sandbox",
                                resources={"metadata": {"path": str(work)}})
        for _ in range(KERNEL_START_ATTEMPTS):
            retry = False
            try:
                client.execute(env=env)
                problem = ""
            except DeadKernelError:
                problem = "the kernel died (memory or CPU limit reached?)"
            except CellTimeoutError:
                problem = f"a cell ran longer than {timeout_s} s; execution stopped there"
            except Exception as exc:  # noqa: BLE001 - never let one submission stop the run
                problem = f"execution stopped: {type(exc).__name__}: {exc}"[:300]
                # a kernel that died before it replied (a TCP port taken by another kernel
                # starting at the same moment) ran no cell: start it again
                retry = client.code_cells_executed == 0
            finally:
                if km.has_kernel:
                    run_sync(km.shutdown_kernel)(now=True)
            if not retry:
                break
    captured: dict[str, dict] = {}
    for cell in nb.cells:
        if "ndclab_capture" not in cell.metadata:
            continue
        # stream chunks may split a line: join the cell's stdout before reading it
        text = "".join(out.get("text", "") for out in cell.get("outputs", [])
                       if out.get("output_type") == "stream" and out.get("name") == "stdout")
        for line in text.splitlines():
            if line.startswith(MARK + " "):
                _, ex_id, payload = line.split(" ", 2)
                try:
                    captured[ex_id] = json.loads(payload)
                except json.JSONDecodeError:
                    pass
    return captured, problem


def grade_notebook(path: Path, student: str, unit: int | None, key: dict[str, list[Exercise]],
                   **kw: Any) -> list[GradeRow]:
    """Execute one submitted notebook for `unit` and grade its exercises.

    Parameters
    ----------
    path : pathlib.Path
        The submitted notebook, named like the lab (``02_rigid_body_pd_pid.ipynb``).
    student : str
        Student id (for the rows).
    unit : int or None
        The student's unit, imposed on the notebook's ``UNIT`` line.
    key : dict
        :func:`answer_key` of the instructor labs.
    **kw
        Limits and folders, passed to :func:`run_submission`.

    Returns
    -------
    list of GradeRow
        One row per exercise of the lab; one ``"-"`` row when the notebook cannot be run.
    """
    path = _checks.path(path, "path")
    validate.text(student, "student", blank_ok=False)
    _checks.unit(unit)
    if not isinstance(key, dict):
        raise TypeError(f"key must be a dict (answer_key), got {type(key).__name__}")
    m = _LAB_FILE.match(path.name)
    lab = m.group("lab") if m else "??"
    if lab not in key:
        return [GradeRow(student, unit, lab, "-", "error", f"{path.name} is not a lab of the key")]
    exs = key[lab]
    import nbformat

    try:
        nb = nbformat.read(path, as_version=4)
    except Exception as exc:  # noqa: BLE001 - any unreadable file is reported, not raised
        return [GradeRow(student, unit, lab, "-", "error",
                         f"not a readable notebook: {type(exc).__name__}: {exc}"[:300])]
    captured, problem = run_submission(nb, unit, exs, **kw)
    rows = []
    for ex in exs:
        if ex.id not in captured:
            why = problem or "the exercise cell was not found or did not run"
            rows.append(GradeRow(student, unit, lab, ex.id, "missing", why))
            continue
        verdict, feedback = check_values(ex, captured[ex.id], unit)
        rows.append(GradeRow(student, unit, lab, ex.id, verdict, feedback))
    if problem and captured:
        rows.append(GradeRow(student, unit, lab, "-", "error", problem))
    return rows


def grade_submissions(submissions: str | Path, roster: dict[str, int | None],
                      key: dict[str, list[Exercise]], **kw: Any) -> list[GradeRow]:
    """Grade every ``<submissions>/<student>/NN_*.ipynb`` of the students in `roster`.

    A student's notebooks run in lab order in one work folder, so Labs 02-10 design from the
    model that the student's Lab 01 identified and saved, as on their own machine. Without a
    Lab 01 submission the folder gets Lab 01's reference identification of the unit (a
    ``"note"`` row says so).

    Parameters
    ----------
    submissions : str or pathlib.Path
        Folder with one sub-folder per student.
    roster : dict
        ``{student: unit}`` (:func:`read_roster`).
    key : dict
        :func:`answer_key`.
    **kw
        Passed to :func:`grade_notebook` (limits, hidden folders).

    Returns
    -------
    list of GradeRow
        All rows, student by student; a student without a folder gets one ``"-"`` row.
    """
    base = _checks.path(submissions, "submissions")
    if not base.is_dir():
        raise (ValueError if base.exists() else FileNotFoundError)(
            f"submissions={str(submissions)!r} is not a folder")
    if not isinstance(roster, dict):
        raise TypeError(f"roster must be a dict {{student: unit}}, got {type(roster).__name__}")
    for student, unit in roster.items():
        validate.text(student, "roster key")
        _checks.unit(unit, f"roster[{student!r}]")
    if not isinstance(key, dict):
        raise TypeError(f"key must be a dict (answer_key), got {type(key).__name__}")
    from tqdm.auto import tqdm
    rows = []
    base = Path(submissions)
    jobs: dict[str, list[Path]] = {}
    for student, unit in roster.items():
        folder = base / student
        nbs = sorted(folder.glob("*.ipynb")) if folder.is_dir() else []
        if not nbs:
            rows.append(GradeRow(student, unit, "-", "-", "missing", "no submission found"))
        else:
            jobs[student] = nbs
    with tqdm(total=sum(map(len, jobs.values())), desc="grading", unit="notebook") as bar:
        for student, nbs in jobs.items():
            unit = roster[student]
            # one work folder per student, the labs in order: Labs 02-10 design from the model
            # the student's Lab 01 saved there, as they did on their own machine
            with tempfile.TemporaryDirectory(prefix="ndclab-grade-work-") as work:
                if not any(_LAB_FILE.match(p.name) and p.name.startswith("01_") for p in nbs) \
                        and any(p.name[:2] in _DESIGNS_FROM_LAB01 for p in nbs):
                    rows.append(_seed_identified(Path(work), student, unit))
                for p in nbs:
                    rows += grade_notebook(p, student, unit, key, workdir=Path(work), **kw)
                    bar.update()
    return rows


#: the labs that design from the model Lab 01 saved (``ndl.course.design_plant``)
_DESIGNS_FROM_LAB01 = {f"{n:02d}" for n in range(2, 11)}


def _seed_identified(work: Path, student: str, unit: int | None) -> GradeRow:
    """Save Lab 01's reference identification of `unit` in `work` (no Lab 01 submitted)."""
    from ndclab.course.workspace import MARKER, save_identified
    from ndclab.linear.unitid import identify_unit

    (work / MARKER).touch()
    save_identified(identify_unit(unit).plants, unit=unit, folder=work)
    return GradeRow(student, unit, "01", "-", "note",
                    f"no Lab 01 submitted: Labs 02-10 designed from the reference "
                    f"identification of unit {unit}")


def write_grades(rows: list[GradeRow], out: str | Path,
                 feedback_dir: str | Path | None = None) -> None:
    """Write the grade rows as CSV, and one feedback file per student.

    Parameters
    ----------
    rows : list of GradeRow
        From :func:`grade_submissions`.
    out : str or pathlib.Path
        CSV file, columns ``student, unit, lab, exercise, verdict, feedback``.
    feedback_dir : str or pathlib.Path, optional
        Folder for ``<student>.md`` feedback files (default: next to `out`,
        ``<out stem>_feedback/``).
    """
    if not isinstance(rows, list | tuple) or not all(isinstance(r, GradeRow) for r in rows):
        raise TypeError(f"rows must be a list of GradeRow, got {type(rows).__name__}")
    _checks.path(out, "out")
    if feedback_dir is not None:
        _checks.path(feedback_dir, "feedback_dir")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    cols = ["student", "unit", "lab", "exercise", "verdict", "feedback"]
    with open(out, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow(["" if getattr(r, c) is None else getattr(r, c) for c in cols])
    fb = Path(feedback_dir) if feedback_dir else out.with_name(out.stem + "_feedback")
    fb.mkdir(parents=True, exist_ok=True)
    by_student: dict[str, list[GradeRow]] = {}
    for r in rows:
        by_student.setdefault(r.student, []).append(r)
    for student, rs in by_student.items():
        n_pass = sum(r.verdict == "pass" for r in rs)
        n_ex = sum(r.exercise != "-" for r in rs)
        lines = [f"# Feedback for {student} (unit {rs[0].unit})", "",
                 f"{n_pass} of {n_ex} exercises pass.", ""]
        lines += [f"- Lab {r.lab}, exercise {r.exercise}: **{r.verdict}**. {r.feedback}"
                  for r in rs]
        (fb / f"{student}.md").write_text("\n".join(lines) + "\n", encoding="utf-8")

