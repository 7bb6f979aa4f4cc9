"""The command line behind ``python -m ndclab``: editions, work folders, units, grading."""

from __future__ import annotations

import argparse
import sys
import zlib
from pathlib import Path

__all__ = ["main", "unit_for"]

_LABS = Path(__file__).resolve().parents[2] / "labs"


def unit_for(student: str) -> int:
    """Return a stable unit number for a student id (used when the roster gives none).

    Parameters
    ----------
    student : str
        Student id.

    Returns
    -------
    int
        A unit in 1000-9999, the same on every machine and run.

    Examples
    --------
    >>> unit_for("ada") == unit_for("ada"), 1000 <= unit_for("ada") <= 9999
    (True, True)
    """
    if not isinstance(student, str):
        raise TypeError(f"student={student!r} must be a str")
    return 1000 + zlib.crc32(student.encode("utf-8")) % 9000


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an int") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive int")
    return value


def _roster_units(path: str) -> dict[str, int | None]:
    from ndclab.course.grading import read_roster

    return {s: (unit_for(s) if u is None else u) for s, u in read_roster(path).items()}


def _cmd_edition(args: argparse.Namespace) -> int:
    from ndclab.course.edition import write_edition

    edition = args.command.split("-")[0]
    for path in write_edition(args.src, args.out, edition, unit=getattr(args, "unit", None),
                              force=args.force):
        print(path)
    return 0


def _cmd_handouts(args: argparse.Namespace) -> int:
    from ndclab.course.edition import write_edition
    from ndclab.course.workspace import MARKER

    for student, unit in _roster_units(args.roster).items():
        folder = Path(args.out) / student
        n = len(write_edition(args.src, folder, "student", unit=unit, force=args.force))
        # a work folder, as `make lab` writes: Lab 01 saves the unit's model there and
        # Labs 02-10 design from it
        (folder / MARKER).write_text(repr(unit) + "\n")
        print(f"{student}: unit {unit}, {n} notebooks in {folder}")
    return 0


def _cmd_lab(args: argparse.Namespace) -> int:
    from ndclab.course.edition import write_edition
    from ndclab.course.workspace import MARKER

    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    marker = work / MARKER
    old = marker.read_text().strip() if marker.is_file() else None
    if old is not None and old != repr(args.unit):
        print(f"note: {work} was made for unit {old}; notebooks already there keep it "
              f"(delete them to start again with unit {args.unit!r})")
    marker.write_text(repr(args.unit) + "\n")
    written = write_edition(args.labs, work, "student", unit=args.unit, keep_existing=True)
    kept = len(list(work.glob("[0-9][0-9]_*.ipynb"))) - len(written)
    print(f"{work}: {len(written)} new student notebooks for unit {args.unit!r}, "
          f"{kept} of yours kept as they are")
    return 0


def _cmd_units(args: argparse.Namespace) -> int:
    from ndclab.rig.apparatus import Rig

    print("student         unit    khw     J1 (P#1)  J1 (P#2)  J2 (P#2)  k1 (P#2)  c1 (P#2)  "
          "c2 (P#2)")
    for student, unit in _roster_units(args.roster).items():
        p1, p2 = Rig(config=1, unit=unit).params, Rig(config=2, unit=unit).params
        print(f"{student:<15} {unit!s:>5}  {p2.khw:6.2f}  {p1.J1:.5f}   {p2.J1:.5f}   "
              f"{p2.J2:.5f}   {p2.k1:.4f}    {p2.c1:.5f}   {p2.c2:.5f}")
    return 0


def _cmd_grade(args: argparse.Namespace) -> int:
    from ndclab.course.grading import answer_key, grade_submissions, write_grades

    roster = _roster_units(args.roster)
    key = answer_key(args.labs)
    roster_dir = Path(args.roster).resolve().parent
    # the roster's folder (student ids -> units, the key to the units) is hidden from the
    # students' code: it must not hold what the kernels need
    needed = {"the Python environment": Path(sys.prefix).resolve(),
              "the ndclab package": Path(__file__).resolve().parents[1],
              "the submissions": Path(args.submissions).resolve()}
    for what, path in needed.items():
        if path == roster_dir or roster_dir in path.parents:
            print(f"python -m ndclab grade: --roster {args.roster} is in {roster_dir}, which "
                  f"holds {what} ({path}); the grader hides the roster's folder from the "
                  "students' code, so keep the roster in a folder of its own (e.g. "
                  "~/grading/roster.csv)", file=sys.stderr)
            return 2
    hide = [Path(args.labs).resolve(), roster_dir]
    rows = grade_submissions(args.submissions, roster, key, timeout_s=args.timeout,
                             mem_mb=args.mem_mb, cpu_s=args.cpu_s,
                             hide=[h for h in hide if h != Path(args.submissions).resolve()])
    write_grades(rows, args.out)
    n_pass = sum(r.verdict == "pass" for r in rows)
    print(f"{len(roster)} students, {len(rows)} rows, {n_pass} passing exercises -> {args.out}")
    return 0


def _cmd_warm(args: argparse.Namespace) -> int:
    from ndclab.course.warm import warm_kernels

    times = warm_kernels(progress=not args.quiet)
    print("kernels ready: " + ", ".join(f"{k} {v:.1f} s" for k, v in times.items()))
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run ``python -m ndclab COMMAND ...``; see ``python -m ndclab --help``.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        Exit status: 0 on success, 2 on a refused request (the reason is printed).
    """
    parser = argparse.ArgumentParser(prog="python -m ndclab", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    for name in ("student-edition", "instructor-edition"):
        p = sub.add_parser(name, help=f"write the {name.split('-')[0]} notebooks")
        p.add_argument("src", help="folder with the instructor notebooks, e.g. labs/")
        p.add_argument("out", help="output folder (not inside src)")
        p.add_argument("--force", action="store_true", help="overwrite notebooks in out")
        if name == "student-edition":
            p.add_argument("--unit", type=int, default=None, help="the student's unit")
        p.set_defaults(run=_cmd_edition)
    p = sub.add_parser("handouts", help="a student edition per student of a roster")
    p.add_argument("src")
    p.add_argument("out")
    p.add_argument("--roster", required=True, help="CSV with columns student,unit")
    p.add_argument("--force", action="store_true")
    p.set_defaults(run=_cmd_handouts)
    p = sub.add_parser("lab", help="a student's work folder (what make lab writes)")
    p.add_argument("work")
    p.add_argument("--unit", type=int, default=None)
    p.add_argument("--labs", default=str(_LABS))
    p.set_defaults(run=_cmd_lab)
    p = sub.add_parser("units", help="each student's unit and its true parameters (the key)")
    p.add_argument("--roster", required=True)
    p.set_defaults(run=_cmd_units)
    p = sub.add_parser("grade", help="execute and grade submitted notebooks")
    p.add_argument("submissions", help="folder with one sub-folder of notebooks per student")
    p.add_argument("--roster", required=True)
    p.add_argument("--out", required=True, help="grades CSV (feedback next to it)")
    p.add_argument("--labs", default=str(_LABS), help="instructor notebooks (answer key)")
    p.add_argument("--timeout", type=_positive_int, default=120, help="per-cell time limit, s")
    p.add_argument("--mem-mb", type=_positive_int, default=4096, help="kernel memory limit, MiB")
    p.add_argument("--cpu-s", type=_positive_int, default=600, help="kernel CPU-time limit, s")
    p.set_defaults(run=_cmd_grade)
    p = sub.add_parser("warm", help="compile the simulation kernels once (numba's disk cache)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=_cmd_warm)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (ValueError, FileNotFoundError) as exc:  # EditionError, a bad roster or folder
        print(f"python -m ndclab {args.command}: {exc}", file=sys.stderr)
        return 2
