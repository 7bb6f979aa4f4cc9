"""Course tooling: answer checks, editions, widgets, course map, reproduction, build tools.

The modules that need heavy or optional packages (``widgets``: matplotlib and ipywidgets;
``grading``, ``sandbox``: nbclient and a kernel) are imported when used:
``from ndclab.course import widgets``.
"""

from __future__ import annotations

from ndclab.course import check, coursemap, edition, exercises, myst, repro, workspace  # noqa: F401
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
from ndclab.course.workspace import design_plant, save_identified, work_dir

__all__ = [
    "check",
    "coursemap",
    "edition",
    "exercises",
    "myst",
    "workspace",
    "design_plant",
    "save_identified",
    "work_dir",
    "repro",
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
