"""Course tooling: answer checks, editions, widgets, course map, reproduction, build tools."""

from __future__ import annotations

from ndclab.course import build, check, cli, coursemap, edition, repro, widgets  # noqa: F401
from ndclab.course.cli import (
    main,
)
from ndclab.course.coursemap import (
    LABS,
    SEMESTER,
    Lab,
    course_map_markdown,
    course_table,
    plot_course_map,
)
from ndclab.course.repro import (
    COLUMNS,
    STATUSES,
    Comparison,
    ReproTable,
    classify,
    reproduction_dir,
)

__all__ = [
    "check",
    "cli",
    "coursemap",
    "edition",
    "repro",
    "widgets",
    "build",
    "main",
    "LABS",
    "SEMESTER",
    "Lab",
    "course_map_markdown",
    "course_table",
    "plot_course_map",
    "COLUMNS",
    "STATUSES",
    "Comparison",
    "ReproTable",
    "classify",
    "reproduction_dir",
]
