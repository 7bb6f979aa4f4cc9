"""Stage the lab notebooks into the book source tree as one edition (used by ``make book``)."""

from __future__ import annotations

import argparse
import csv
import shutil
import sys
from pathlib import Path

from ndclab.course.build.repro_report import load_tables, report_markdown
from ndclab.course.calibration import calibration_markdown
from ndclab.course.edition import write_edition
from ndclab.course.repro import reproduction_dir

__all__ = ["main"]


def _write_course_map(course_dir: Path) -> None:
    """Write the course-map page and its figure (generated, so they never go stale)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ndclab.course.coursemap import course_map_markdown, plot_course_map

    fig, ax = plt.subplots(figsize=(8, 3.2), dpi=100)
    plot_course_map(ax=ax)
    fig.tight_layout()
    fig.savefig(course_dir / "course_map.png")
    plt.close(fig)
    (course_dir / "map.md").write_text(course_map_markdown(image="course_map.png"),
                                       encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    """Run ``python -m ndclab.course.build.stage_book --edition student labs book/labs``.

    Replaces the destination folder with the edition of the labs, then writes the course
    map (``course/map.md``, ``course/course_map.png``), the reproduction report
    (``course/reproduction.md``) and the calibration page (``course/calibration.md``, from
    ``data/calibration.csv``) next to it.

    Parameters
    ----------
    argv : list of str or None
        Command-line arguments without the program name; None reads ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status, 0.
    """
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("src", type=Path)
    parser.add_argument("dst", type=Path)
    parser.add_argument("--edition", default="instructor", choices=["instructor", "student"])
    args = parser.parse_args(argv)
    if args.dst.exists():
        shutil.rmtree(args.dst)
    written = write_edition(args.src, args.dst, args.edition, book=True)
    print(f"staged {len(written)} lab notebooks ({args.edition} edition) into {args.dst}")
    course = args.dst.parent / "course"
    _write_course_map(course)
    report = course / "reproduction.md"
    report.write_text(report_markdown(load_tables(reproduction_dir())), encoding="utf-8")
    print(f"wrote {report}")
    cal_rows = list(csv.DictReader((reproduction_dir().parent / "calibration.csv").open(
        encoding="utf-8")))
    (course / "calibration.md").write_text(calibration_markdown(cal_rows), encoding="utf-8")
    print(f"wrote {course / 'calibration.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
