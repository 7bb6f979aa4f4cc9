"""Stage the lab notebooks into the book source tree as one edition (used by ``make book``)."""

from __future__ import annotations

import argparse
import csv
import shutil
import sys
from pathlib import Path

import nbformat

from ndclab.course.build import differences
from ndclab.course.build.coverage import coverage_markdown, load_coverage
from ndclab.course.build.repro_report import LAB_PAGES, load_tables, write_report_pages
from ndclab.course.calibration import calibration_markdown
from ndclab.course.edition import write_edition
from ndclab.course.repro import reproduction_dir

__all__ = ["REPORT_LINK_TAG", "link_lab_reports", "main"]

#: Tag of the markdown cell that links a staged lab to its reproduction page (the print
#: stylesheet leaves it out of the handouts).
REPORT_LINK_TAG = "repro-link"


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


def link_lab_reports(labs_dir: Path, tables: dict[str, list[dict[str, str]]]) -> list[Path]:
    """Append a link to its reproduction page to each staged lab that has a table.

    The cell (markdown, tagged :data:`REPORT_LINK_TAG`, its text in a container of that
    class, which the print stylesheet leaves out) goes at the end of the staged copy in the
    book's ``labs/``; the notebooks in the repository's ``labs/`` are not touched.

    Parameters
    ----------
    labs_dir : pathlib.Path
        The staged labs (``book/labs``).
    tables : dict of str to list of dict
        ``{"labNN": rows}`` as :func:`ndclab.course.build.repro_report.load_tables` reads
        them.

    Returns
    -------
    list of pathlib.Path
        The notebooks that got the link.
    """
    linked = []
    for path in sorted(Path(labs_dir).glob("[0-9][0-9]_*.ipynb")):
        name = f"lab{path.name[:2]}"
        if name not in tables:
            continue
        nb = nbformat.read(path, as_version=4)
        cell = nbformat.v4.new_markdown_cell(
            f"```{{container}} {REPORT_LINK_TAG}\n"
            f"**Reproduction.** Every number of this lab next to its source's value, row by "
            f"row: {{doc}}`Lab {path.name[:2]} reproduction </course/{LAB_PAGES}/{name}>` "
            f"({len(tables[name])} rows; all labs: {{doc}}`/course/reproduction`).\n```")
        cell.metadata["tags"] = [REPORT_LINK_TAG]
        nb.cells.append(cell)
        nbformat.write(nb, path)
        linked.append(path)
    return linked


def main(argv: list[str] | None = None) -> int:
    """Run ``python -m ndclab.course.build.stage_book --edition student labs book/labs``.

    Replaces the destination folder with the edition of the labs, then writes the course
    map (``course/map.md``, ``course/course_map.png``), the reproduction report (the summary
    ``course/reproduction.md`` with its chart, and one page per lab in
    ``course/reproduction/``, linked from the end of each staged lab) and the calibration
    page (``course/calibration.md``, from ``data/calibration.csv``) and the coverage table
    (``course/coverage.md``, from ``data/coverage.csv``) next to it.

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
    tables = load_tables(reproduction_dir())
    pages = write_report_pages(course, tables,
                               differences.load(reproduction_dir() / differences.FILE))
    linked = link_lab_reports(args.dst, tables)
    print(f"wrote {pages[0]} and {len(pages) - 2} lab report pages in {course / LAB_PAGES} "
          f"(linked from {len(linked)} labs)")
    cal_rows = list(csv.DictReader((reproduction_dir().parent / "calibration.csv").open(
        encoding="utf-8")))
    (course / "calibration.md").write_text(calibration_markdown(cal_rows), encoding="utf-8")
    print(f"wrote {course / 'calibration.md'}")
    coverage = load_coverage(reproduction_dir().parent / "coverage.csv")
    (course / "coverage.md").write_text(coverage_markdown(coverage), encoding="utf-8")
    print(f"wrote {course / 'coverage.md'} ({len(coverage)} items of the sources)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
