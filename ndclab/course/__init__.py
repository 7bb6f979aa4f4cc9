"""Course tooling: answer checks, editions, widgets, course map, reproduction, build tools.

Every module and name is imported on first use (PEP 562): ``ndl.course.design_plant`` loads
the workspace module only, and the modules that need heavy or optional packages
(``edition``: nbformat; ``widgets``: matplotlib and ipywidgets; ``grading``, ``sandbox``:
nbclient and a kernel) load only when a lab or a command uses them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ndclab.lazy import lazy_attributes

_SUBMODULES = ("check", "coursemap", "diagrams", "edition", "exercises", "myst", "ndcfigures",
               "repro", "workspace")

#: name -> module that defines it
_NAMES = {
    **{n: "ndclab.course.coursemap" for n in ("LABS", "SEMESTER", "Lab", "course_map_markdown",
                                              "course_table", "plot_course_map")},
    **{n: "ndclab.course.diagrams" for n in ("Diagram",)},
    **{n: "ndclab.course.repro" for n in ("COLUMNS", "STATUSES", "Comparison", "ReproTable",
                                          "classify", "reproduction_dir")},
    **{n: "ndclab.course.workspace" for n in ("design_plant", "save_identified", "work_dir")},
}

__all__ = [*_SUBMODULES, *_NAMES]

if TYPE_CHECKING:  # pragma: no cover - for static analysers only
    from ndclab.course import (  # noqa: F401
        check,
        coursemap,
        diagrams,
        edition,
        exercises,
        myst,
        ndcfigures,
        repro,
        workspace,
    )
    from ndclab.course.coursemap import (  # noqa: F401
        LABS,
        SEMESTER,
        Lab,
        course_map_markdown,
        course_table,
        plot_course_map,
    )
    from ndclab.course.diagrams import Diagram  # noqa: F401
    from ndclab.course.repro import (  # noqa: F401
        COLUMNS,
        STATUSES,
        Comparison,
        ReproTable,
        classify,
        reproduction_dir,
    )
    from ndclab.course.workspace import design_plant, save_identified, work_dir  # noqa: F401

__getattr__, __dir__ = lazy_attributes(__name__, _SUBMODULES, _NAMES)
