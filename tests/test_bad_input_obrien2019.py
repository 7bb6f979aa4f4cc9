"""Bad input to every public callable of ``ndclab.obrien2019`` (issue #15): a table of cases.

Each case calls one function with valid keyword arguments except one parameter, set to a bad
value, and expects ``ValueError`` (bad value) or ``TypeError`` (bad type) whose message names
the parameter (docs/STYLE.md). Conventions (those of ``test_bad_input_linear.py``): a real
parameter rejects strings, None, lists and bools with TypeError; an int parameter rejects
floats and bools with TypeError. ``test_valid_calls_succeed`` runs every valid call of the
table, so no case passes because its valid call is itself broken;
``test_every_public_callable_is_covered`` checks that each public callable is in the table or
in `EXEMPT` with a reason.
"""

from __future__ import annotations

from dataclasses import fields

import control
import numpy as np
from bad_input_table import (
    FLAG,
    INF,
    NAN,
    NONNEG,
    NOT_REAL,
    POS,
    Case,
    T,
    V,
    case_adder,
    ints,
    table_tests,
)

from ndclab.linear.frf import FrfEstimate
from ndclab.obrien2019 import identification, paper, voicecoil
from ndclab.obrien2019.identification import (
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
    surrogate_gdndc,
)
from ndclab.obrien2019.voicecoil import (
    InputDomains,
    Mechanism,
    as_generator,
    disturbance,
    disturbance_levels,
    disturbance_rms,
    simulate_open_loop,
    surrogate_plant,
)

# ----------------------------------------------------------------- cheap valid arguments
MECH = Mechanism()
P = surrogate_plant()
P_DISCRETE = control.c2d(P, 2e-4)
MIMO = control.ss(np.zeros((1, 1)), np.ones((1, 2)), np.ones((2, 1)), np.zeros((2, 2)))
TF_NAN = control.tf([NAN], [1.0, 1.0])
EST = identify_at_rms(MECH, 0.1, rng=0, duration_s=0.5)  # 2 Hz grid up to 2.5 kHz
EST_COARSE = identify_at_rms(MECH, 0.1, rng=0, duration_s=0.5, nperseg=625)  # 8 Hz grid
EST_2D = FrfEstimate(EST.freq_hz, np.ones((2, EST.freq_hz.size), complex),
                     np.ones((2, EST.freq_hz.size)), 4.0)
DOMAINS = InputDomains(0.05, 0.2)

# ----------------------------------------------------------------- standard bad values
# NOT_REAL, NONNEG, POS, FLAG, ints(): bad_input_table
RNG = [("1", T), (None, T), (1.5, T), (True, T), ([0], T), (-1, V)]
MECHS = [("abc", T), (None, T), (P, T)]
PLANTS = [("abc", T), (None, T), (1.0, T), (MIMO, V), (P_DISCRETE, V), (TF_NAN, V)]
DESIGNS = [("abc", T), ({"zeta_a": 0.5}, T)]
BAND = [("abc", T), (None, T), (5.0, T), ((5.0,), V), ((5.0, 50.0, 60.0), V), ((50.0, 5.0), V),
        ((0.0, 50.0), V), ((NAN, 50.0), V), ((5.0, INF), V), (("5", "50"), T)]
SAMPLES = [("abc", T), (None, T), ([NAN], V), ([INF], V), ([[1.0], [1.0, 2.0]], V)]


# ----------------------------------------------------------------- the table
def _label(b: object) -> str:
    """A short readable name of a bad value for the test id."""
    if isinstance(b, np.ndarray):
        return "array" + "x".join(map(str, b.shape))
    if isinstance(b, str):
        return f"str:{b}"
    if isinstance(b, control.LTI):
        return type(b).__name__ + ("-nan" if b is TF_NAN else "-discrete" if b.dt else
                                   f"-{b.ninputs}x{b.noutputs}")
    if isinstance(b, Mechanism | FrfEstimate):
        return type(b).__name__ + ("-2d" if b is EST_2D else "-coarse" if b is EST_COARSE
                                   else "")
    label = repr(b)
    return label if len(label) <= 24 else type(b).__name__


CASES: list[Case] = []
XFAIL: dict[str, str] = {}  # case id -> reason
add = case_adder(CASES, _label)


# --- voicecoil
add(as_generator, dict(rng=0), "rng", RNG)
for f in fields(Mechanism):
    if f.name in ("rest_zeros", "rest_poles"):
        add(Mechanism, {}, f.name, [("abc", T), (None, T), (75.0, T), (((75.0, 0.15, 1.0),), V),
                                    ((-75.0,), V), ((NAN,), V), (((75.0, -0.1),), V),
                                    (("75",), T)])
    elif f.name in ("spring_n_per_m", "friction_n", "breakaway_n", "presliding_n_per_m"):
        add(Mechanism, {}, f.name, NONNEG)
    elif f.name == "u_limit_v":  # np.inf removes the saturation
        add(Mechanism, {}, f.name, NOT_REAL + [(NAN, V), (-INF, V), (0.0, V), (-1.0, V)])
    else:
        add(Mechanism, {}, f.name, POS)
add(Mechanism, {}, "breakaway_n", [(0.001, V)])  # below friction_n
add(MECH.params_array, dict(dt=2e-4), "dt", POS)
v = dict(mech=MECH, u=np.zeros(50), fs=5000.0)
add(simulate_open_loop, v, "mech", MECHS)
add(simulate_open_loop, v, "u", SAMPLES + [([], V), (np.zeros((2, 3)), V)])
add(simulate_open_loop, v, "fs", POS)
v = dict(eps1=0.05, act=0.2)
add(InputDomains, v, "eps1", POS + [(0.3, V)])
add(InputDomains, v, "act", POS)
add(DOMAINS.classify, dict(u=[0.01, 0.3]), "u", SAMPLES)
add(DOMAINS.fractions, dict(u=[0.01, 0.3]), "u", SAMPLES + [([], V)])
v = dict(level=2, fs=5000.0)
add(disturbance_rms, v, "level", ints(0, 4))
add(disturbance_rms, v, "fs", POS)
v = dict(levels=(0, 4), fs=5000.0)
add(disturbance_levels, v, "levels", [("abc", T), (None, T), (3, T), ([], V), ([5], V),
                                      ([1.5], T), ([True], T)])
add(disturbance_levels, v, "fs", POS)
v = dict(level=2, n=100, fs=5000.0, rng=0)
add(disturbance, v, "level", ints(0, 4))
add(disturbance, v, "n", ints(0, None))
add(disturbance, v, "fs", POS)
add(disturbance, v, "rng", RNG)

# --- identification
v = dict(mech=MECH, rms_v=0.1, rng=0, fs=5000.0, duration_s=0.5, nperseg=None, saturate=False)
add(identify_at_rms, v, "mech", MECHS)
add(identify_at_rms, v, "rms_v", POS)
add(identify_at_rms, v, "rng", RNG)
add(identify_at_rms, v, "fs", POS)
add(identify_at_rms, v, "duration_s", POS + [(1e-4, V)])  # 1e-4 s: a single sample
add(identify_at_rms, v, "nperseg", ints(8, 2500, none_ok=True))
add(identify_at_rms, v, "saturate", FLAG)
v = dict(mech=MECH, rng=0, tol_db=6.0, rms_grid=(0.02, 0.05, 0.1), ref_rms=0.5,
         f_band=(5.0, 50.0), fs=5000.0, duration_s=1.0)
add(choose_eps1, v, "mech", MECHS)
add(choose_eps1, v, "rng", RNG)
add(choose_eps1, v, "tol_db", POS)
add(choose_eps1, v, "rms_grid", SAMPLES + [([], V), ([0.05], V), ([-0.1, 0.1], V),
                                           ([[0.02, 0.05]], V)])
add(choose_eps1, v, "ref_rms", POS)
add(choose_eps1, v, "f_band", BAND)
add(choose_eps1, v, "fs", POS)
add(choose_eps1, v, "duration_s", POS)
v = dict(mech=MECH, rng=0, rms_v=(0.1, 0.02), f_band=(5.0, 50.0), fs=5000.0, duration_s=0.5)
add(fit_diminishing_models, v, "mech", MECHS)
add(fit_diminishing_models, v, "rng", RNG)
add(fit_diminishing_models, v, "rms_v", SAMPLES + [([], V), ([0.1, 0.2], V), ([0.1, -0.1], V),
                                                   ([[0.1, 0.02]], V)])
add(fit_diminishing_models, v, "f_band", BAND)
add(fit_diminishing_models, v, "fs", POS)
add(fit_diminishing_models, v, "duration_s", POS)
v = dict(est=EST, reference=P, deficit_band=(16.0, 24.0), slope_band=(10.0, 50.0),
         hf_band=(300.0, 600.0))
add(modulus_shape, v, "est", [("abc", T), (None, T), (P, T), (EST_2D, V)])
add(modulus_shape, v, "reference", [("abc", T), (None, T), (1.0, T), (MIMO, V),
                                    (EST_COARSE, V), (EST_2D, V)])
for name in ("deficit_band", "slope_band", "hf_band"):
    add(modulus_shape, v, name, BAND + [((1000.0, 1001.0), V)])  # no bin of EST inside

# --- paper
for f in fields(NscDesign):
    add(NscDesign, {}, f.name, POS)
v = dict(P=P, design=None)
add(nyquist_stable_controller, v, "P", PLANTS)
add(nyquist_stable_controller, v, "design", DESIGNS)
add(paper_sector, dict(number=1), "number", ints(1, 3))
v = dict(P=P, design=None, pole_hz=100.0, pair_hz=18.0, pair_zeta=0.125)
add(surrogate_cas, v, "P", PLANTS)
add(surrogate_cas, v, "design", DESIGNS)
add(surrogate_cas, v, "pole_hz", POS)
add(surrogate_cas, v, "pair_hz", POS)
add(surrogate_cas, v, "pair_zeta", POS + [(1.0, V)])
v = dict(limit=0.0055, B3=0.2)
add(surrogate_gdndc, v, "limit", POS + [(0.3, V)])
add(surrogate_gdndc, v, "B3", POS + [(0.001, V)])

# ----------------------------------------------------------------- exemptions
OWNED = (voicecoil, identification, paper)
_RESULT = "frozen result record returned by the library (fields not validated on construction)"
EXEMPT = {
    "voicecoil.surrogate_plant": "no parameters",
    "identification.DiminishingModels": _RESULT + " (built by fit_diminishing_models)",
    "identification.ModulusShape": _RESULT + " (built by modulus_shape)",
}


# ----------------------------------------------------------------- the tests
(test_bad_input_is_named, test_valid_calls_succeed, test_case_ids_are_unique,
 test_every_public_callable_is_covered) = table_tests(CASES, XFAIL, EXEMPT, OWNED)
