"""The surrogate of O'Brien & O'Brien (2019): voice-coil plant, mechanism, C(s), CAS, sectors."""

from __future__ import annotations

from ndclab.obrien2019 import identification, paper, voicecoil  # noqa: F401
from ndclab.obrien2019.identification import (
    DiminishingModels,
    ModulusShape,
    choose_eps1,
    fit_diminishing_models,
    identify_at_rms,
    modulus_shape,
)
from ndclab.obrien2019.paper import (
    NscDesign,
    nyquist_stable_controller,
    paper_sector,
    surrogate_cas,
)
from ndclab.obrien2019.voicecoil import (
    DEFAULT_EPS1_V,
    DISTURBANCE_LEVELS_VRMS,
    InputDomains,
    Mechanism,
    disturbance,
    disturbance_levels,
    disturbance_rms,
    simulate_open_loop,
    surrogate_plant,
)

__all__ = [
    "identification",
    "paper",
    "voicecoil",
    "NscDesign",
    "nyquist_stable_controller",
    "paper_sector",
    "surrogate_cas",
    "Mechanism",
    "surrogate_plant",
    "simulate_open_loop",
    "InputDomains",
    "DEFAULT_EPS1_V",
    "choose_eps1",
    "identify_at_rms",
    "DiminishingModels",
    "fit_diminishing_models",
    "DISTURBANCE_LEVELS_VRMS",
    "disturbance_rms",
    "disturbance_levels",
    "disturbance",
    "ModulusShape",
    "modulus_shape",
]
