"""ndclab: a virtual ECP Model 205 lab and a nonlinear dynamic compensation toolkit.

Notebooks write ``import ndclab as ndl``. The library has five rooms, imported on first use
(``import ndclab`` itself imports neither python-control nor numba):

- :mod:`ndclab.rig`: the virtual Model 205 (units, plants, controllers, trajectories, runs);
- :mod:`ndclab.linear`: identification, classical design, loop analysis, sampling effects;
- :mod:`ndclab.nonlinear`: absolute stability, describing functions, loop shaping, NDC;
- :mod:`ndclab.obrien2019`: the paper's surrogate plant, compensators and sectors (data);
- :mod:`ndclab.course`: answer checks, editions, widgets, reproduction tables, build tools.

The few names a lab's first cells use are also here: ``ndl.Rig``, ``ndl.PID``, ``ndl.step``...
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ndclab.lazy import lazy_attributes

__version__ = "0.1.0"

_SUBPACKAGES = ("rig", "linear", "nonlinear", "obrien2019", "course")

#: name -> module that defines it (imported on first access)
_NAMES = {
    "Rig": "ndclab.rig.apparatus",
    "Imperfections": "ndclab.rig.apparatus",
    "Disturbance": "ndclab.rig.apparatus",
    "SafetyLimits": "ndclab.rig.apparatus",
    "Run": "ndclab.rig.run",
    "read_ecp_export": "ndclab.rig.run",
    "PID": "ndclab.rig.controllers",
    "GeneralForm": "ndclab.rig.controllers",
    "StateFeedback": "ndclab.rig.controllers",
    "OpenLoop": "ndclab.rig.controllers",
    "Callback": "ndclab.rig.controllers",
    "step": "ndclab.rig.trajectory",
    "ramp": "ndclab.rig.trajectory",
    "sine": "ndclab.rig.trajectory",
    "sweep": "ndclab.rig.trajectory",
    "dwell": "ndclab.rig.trajectory",
    "impulse": "ndclab.rig.trajectory",
    "PlantParams": "ndclab.rig.ecp205",
    "manual_plant": "ndclab.rig.ecp205",
    "khw_nominal": "ndclab.rig.ecp205",
    "check": "ndclab.course.check",  # the module itself
    "use_style": "ndclab.rig.style",
}

__all__ = ["__version__", *_SUBPACKAGES, *_NAMES]

if TYPE_CHECKING:  # pragma: no cover - for static analysers only
    from ndclab import course, linear, nonlinear, obrien2019, rig  # noqa: F401
    from ndclab.course import check  # noqa: F401
    from ndclab.rig import Disturbance, Imperfections, Rig, SafetyLimits  # noqa: F401
    from ndclab.rig.controllers import (  # noqa: F401
        PID,
        Callback,
        GeneralForm,
        OpenLoop,
        StateFeedback,
    )
    from ndclab.rig.ecp205 import PlantParams, khw_nominal, manual_plant  # noqa: F401
    from ndclab.rig.run import Run, read_ecp_export  # noqa: F401
    from ndclab.rig.style import use_style  # noqa: F401
    from ndclab.rig.trajectory import dwell, impulse, ramp, sine, step, sweep  # noqa: F401


__getattr__, __dir__ = lazy_attributes(__name__, _SUBPACKAGES, _NAMES)
