"""The virtual Model 205: units, plants, controllers, trajectories, the rig, runs, plots.

Its modules and names are imported on first use (PEP 562), so ``from ndclab.rig import Rig``
loads the rig and its numba kernel but not python-control, scipy.signal or matplotlib, which
only the models (``plant_ss``), the reference loop and the plots need.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ndclab.lazy import lazy_attributes

#: the submodules of the room
_SUBMODULES = ("apparatus", "controllers", "ecp205", "feedforward", "hardware", "plots",
               "reference_loop", "run", "signals", "style", "trajectory", "units", "zoh")

#: name -> submodule that defines it
_NAMES = {
    "Rig": "apparatus",
    "PID": "controllers",
    "Callback": "controllers",
    "CompiledController": "controllers",
    "Controller": "controllers",
    "GeneralForm": "controllers",
    "OpenLoop": "controllers",
    "StateFeedback": "controllers",
    "general_form_from_continuous": "controllers",
    "Feedforward": "feedforward",
    "STYLE": "style",
    "styled": "style",
    "use_style": "style",
    "cycloid": "trajectory",
    "DISK_PARTS": "ecp205",
    "KAKTKP": "ecp205",
    "KC": "ecp205",
    "KE": "ecp205",
    "KHW_MANUAL": "ecp205",
    "KS": "ecp205",
    "NOMINAL_UNIT": "ecp205",
    "WEIGHT_MASS_KG": "ecp205",
    "WEIGHT_RADIUS_M": "ecp205",
    "PlantParams": "ecp205",
    "UnitHardware": "ecp205",
    "brass_weight_inertia": "ecp205",
    "khw_nominal": "ecp205",
    "manual_plant": "ecp205",
    "plant_matrices": "ecp205",
    "plant_ss": "ecp205",
    "plant_tf_modal": "ecp205",
    "DISTURBANCE_NM_PER_V": "hardware",
    "UNIT_TOLERANCES": "hardware",
    "Disturbance": "hardware",
    "Imperfections": "hardware",
    "SafetyLimits": "hardware",
    "UnstableDesignWarning": "hardware",
    "draw_unit": "hardware",
    "plant_coulomb": "hardware",
    "plot_bode": "plots",
    "plot_poles_hz": "plots",
    "plot_sweep": "plots",
    "plot_time": "plots",
    "plot_trajectory": "plots",
    "closed_loop": "reference_loop",
    "simulate_python_control": "reference_loop",
    "CSV_COLUMNS": "run",
    "CSV_MAGIC": "run",
    "Abort": "run",
    "Run": "run",
    "read_ecp_export": "run",
    "SIGNAL_ALIASES": "signals",
    "SIGNAL_LABELS": "signals",
    "signal_label": "signals",
    "KINDS": "trajectory",
    "Trajectory": "trajectory",
    "dwell": "trajectory",
    "impulse": "trajectory",
    "ramp": "trajectory",
    "sine": "trajectory",
    "step": "trajectory",
    "sweep": "trajectory",
    "COUNTS_PER_REV": "units",
    "counts_to_deg": "units",
    "counts_to_rad": "units",
    "deg_to_counts": "units",
    "rad_to_counts": "units",
    "loop_radius": "zoh",
    "zoh_plant": "zoh",
}

__all__ = [*_SUBMODULES, *_NAMES]

if TYPE_CHECKING:  # pragma: no cover - for static analysers only
    from ndclab.rig import (  # noqa: F401
        apparatus,
        controllers,
        ecp205,
        feedforward,
        hardware,
        plots,
        reference_loop,
        run,
        signals,
        style,
        trajectory,
        units,
        zoh,
    )
    from ndclab.rig.apparatus import (  # noqa: F401
        Rig,
    )
    from ndclab.rig.controllers import (  # noqa: F401
        PID,
        Callback,
        CompiledController,
        Controller,
        GeneralForm,
        OpenLoop,
        StateFeedback,
        general_form_from_continuous,
    )
    from ndclab.rig.ecp205 import (  # noqa: F401
        DISK_PARTS,
        KAKTKP,
        KC,
        KE,
        KHW_MANUAL,
        KS,
        NOMINAL_UNIT,
        WEIGHT_MASS_KG,
        WEIGHT_RADIUS_M,
        PlantParams,
        UnitHardware,
        brass_weight_inertia,
        khw_nominal,
        manual_plant,
        plant_matrices,
        plant_ss,
        plant_tf_modal,
    )
    from ndclab.rig.feedforward import (  # noqa: F401
        Feedforward,
    )
    from ndclab.rig.hardware import (  # noqa: F401
        DISTURBANCE_NM_PER_V,
        UNIT_TOLERANCES,
        Disturbance,
        Imperfections,
        SafetyLimits,
        UnstableDesignWarning,
        draw_unit,
        plant_coulomb,
    )
    from ndclab.rig.plots import (  # noqa: F401
        plot_bode,
        plot_poles_hz,
        plot_sweep,
        plot_time,
        plot_trajectory,
    )
    from ndclab.rig.reference_loop import (  # noqa: F401
        closed_loop,
        simulate_python_control,
    )
    from ndclab.rig.run import (  # noqa: F401
        CSV_COLUMNS,
        CSV_MAGIC,
        Abort,
        Run,
        read_ecp_export,
    )
    from ndclab.rig.signals import (  # noqa: F401
        SIGNAL_ALIASES,
        SIGNAL_LABELS,
        signal_label,
    )
    from ndclab.rig.style import STYLE, styled, use_style  # noqa: F401
    from ndclab.rig.trajectory import (  # noqa: F401
        KINDS,
        Trajectory,
        cycloid,
        dwell,
        impulse,
        ramp,
        sine,
        step,
        sweep,
    )
    from ndclab.rig.units import (  # noqa: F401
        COUNTS_PER_REV,
        counts_to_deg,
        counts_to_rad,
        deg_to_counts,
        rad_to_counts,
    )
    from ndclab.rig.zoh import (  # noqa: F401
        loop_radius,
        zoh_plant,
    )


__getattr__, __dir__ = lazy_attributes(__name__, _SUBMODULES,
                                       {k: f"{__name__}.{m}" for k, m in _NAMES.items()})
