"""Bad input to every public callable of ``ndclab.linear`` (issue #15): a table of cases.

Each case calls one function with valid keyword arguments except one parameter, set to a bad
value, and expects ``ValueError`` (bad value) or ``TypeError`` (bad type) whose message names
the parameter (docs/STYLE.md). Conventions: a parameter that takes one of a few strings
(``model``, ``pattern``, ...) raises ValueError for anything else; arrays of strings or None
raise TypeError. ``test_valid_calls_succeed`` runs every valid call of the table, so no case
passes because its valid call is itself broken; ``test_every_public_callable_is_covered``
checks that each public callable is in the table or in `EXEMPT` with a reason.

The modules added today by other work (digital, lqg, modes, phase, robustness, and
``measure.prony_poles`` / ``measure.slowest_modes``) are not covered here (`OTHER_OWNERS`).
"""

from __future__ import annotations

import control
import numpy as np
from bad_input_table import (
    FLAG,
    INF,
    NAN,
    NONNEG,
    NOT_REAL,
    POS,
    REAL,
    Case,
    T,
    V,
    case_adder,
    ints,
    table_tests,
)
from scipy.signal import chirp

from ndclab.linear import (
    analysis,
    design,
    disturbance,
    freedecay,
    frf,
    ident,
    measure,
    sampling,
    statefb,
    unitid,
)
from ndclab.rig.apparatus import Rig
from ndclab.rig.controllers import PID, StateFeedback
from ndclab.rig.ecp205 import manual_plant
from ndclab.rig.trajectory import step

# ----------------------------------------------------------------- cheap valid arguments
P1, P2, P3 = manual_plant(1), manual_plant(2), manual_plant(3)
K2 = [0.717, 0.0294, 0.283, 0.0847]  # §6.7i LQR, r = 1
LAW2 = design.ControlLaw.from_tfs(1.0, [control.tf([0.03, 0.7], [1]), control.tf([0.08, 0.3], [1])])
LAW2_ONE_CHANNEL = design.ControlLaw(r=LAW2.r, y=LAW2.y[:1])
L1 = control.tf([1.0], [1.0, 1.0, 0.0])
MIMO = control.ss(np.zeros((1, 1)), np.ones((1, 2)), np.ones((2, 1)), np.zeros((2, 2)))
TF_NAN = control.tf([NAN], [1.0])
PD2HZ = design.pd_gains(2.0, zeta=1.0, J=P1.J1, khw=P1.khw)
PD_CTRL = PID(kp=0.0989, kd=0.0157)
LQR = statefb.lqr_family(P2, np.diag([0, 0, 1.0, 0]), [1.0])

T_DECAY = np.arange(0.0, 8.0, 1e-3)


def _decay(wn: float, zeta: float) -> np.ndarray:
    return np.exp(-zeta * wn * T_DECAY) * np.cos(wn * np.sqrt(1 - zeta**2) * T_DECAY)


Y_DECAY = _decay(12.0, 0.02)
FR_UNLOADED = freedecay.free_response(T_DECAY, _decay(38.0, 0.01))
FR_LOADED = freedecay.free_response(T_DECAY, _decay(12.0, 0.01))
T_MODAL = np.arange(0.0, 20.0, 2e-3)
Y_MODAL = (np.exp(-0.03 * 35 * T_MODAL) * np.cos(35 * T_MODAL)
           + 0.5 * np.exp(-0.012 * 64 * T_MODAL) * np.cos(64 * T_MODAL))
_A = ("",)
DISK_LO = ident.DiskParams(0.0024, 0.0192, 2.7, 0.007, 0.007, 33.5, 11.9, 0.04, 0.04, _A)
DISK_UP = ident.DiskParams(0.0019, 0.0187, 2.8, 0.001, 0.001, 38.4, 12.2, 0.01, 0.01, _A)

T_KHW = np.arange(0.0, 1.0, 1e-3)
Y_KHW = 0.5 * 1780 * 0.5 / 0.02 * T_KHW**2
T_SPIN = np.arange(0.0, 3.0, 1e-3)
W_SPIN = (30.0 + 2.0 / 0.8) * np.exp(-0.8 * T_SPIN) - 2.0 / 0.8

U_NOISE = np.random.default_rng(0).standard_normal(512)
T_SWEEP = np.arange(0.0, 20.0, 0.01)
U_SWEEP = chirp(T_SWEEP, 0.5, 20, 5.0)
F_FRF = np.linspace(0.1, 5.0, 491)
FRF_1 = frf.FrfEstimate(F_FRF, (1 - (F_FRF / 2.0) ** 2) + 0.02j * F_FRF, np.ones_like(F_FRF), 1.0)
FRF_2D = frf.FrfEstimate(F_FRF, np.ones((2, F_FRF.size), complex), np.ones((2, F_FRF.size)), 1.0)
F_FIT = np.logspace(-1, 1, 40)
H_FIT = control.tf([2.0, 10.0], [1.0, 0.4, 25.0])(2j * np.pi * F_FIT)

T_SINE = np.arange(0.0, 2.0, 1e-3)
Y_SINE = 1.5 + 0.3 * np.sin(2 * np.pi * 2.0 * T_SINE + 0.5)
T_OSC = np.arange(0.0, 8.0, 1e-3)
Y_OSC = 100 * np.sin(2 * np.pi * 3 * T_OSC)

RIG2, RIG3 = Rig(config=2), Rig(config=3)
RUN2 = RIG2.run(PID(kp=0.05, kd=0.005), step(100, dwell_s=0.5), duration_s=0.5)

PARTS = dict(J_d1=0.0024, c_d1=0.007, k_d1=2.8, J_d2=0.0019, c_d2=0.001, k_d2=2.7, khw=17.4,
             c_star=0.65)

# ----------------------------------------------------------------- standard bad values
#: Not a number at all: a string number, None, a list, a bool.
# NOT_REAL, REAL, NONNEG, POS, FLAG, ints(): bad_input_table
FREQS = [("abc", T), (None, T), ([], V), ([NAN], V), ([INF], V), ([-1.0], V), ([[1.0, 2.0]], V)]
FINITE_ARRAY = [("abc", T), (None, T), ([], V), ([NAN], V), ([INF], V)]
RECORD_T = [("abc", T), (None, T), ([], V), (np.full(1000, NAN), V),
            (np.zeros((2, 500)), V), (np.arange(1000.0)[::-1], V)]


def record_y(n: int, ndim: int = 1) -> list:
    """Bad values for the samples of a record of `n` samples (`ndim`: most dimensions)."""
    y = np.ones(n)
    return [("abc", T), (None, T), (np.r_[y[:-1], NAN], V), (np.r_[y[:-1], INF], V),
            (y[:-1], V), (np.ones((2,) * ndim + (n,)), V), ([], V)]


# ----------------------------------------------------------------- the table
def _label(b: object) -> str:
    """A short readable name of a bad value for the test id."""
    if isinstance(b, np.ndarray):
        with np.errstate(invalid="ignore"):
            neg = bool((b < 0).any())
        tags = [t for t, hit in (("nan", np.isnan(b).any()), ("inf", np.isinf(b).any()),
                                 ("neg", neg), ("zeros", not b.any()),
                                 ("decreasing", b.ndim == 1 and b.size > 1 and b[1] < b[0]))
                if hit]
        return "array" + "x".join(map(str, b.shape)) + "".join(f"-{t}" for t in tags[:1])
    if isinstance(b, str):
        return f"str:{b}"
    if isinstance(b, control.LTI):
        return type(b).__name__ + ("-nan" if b is TF_NAN else f"-{b.ninputs}x{b.noutputs}")
    if isinstance(b, list | tuple) and any(not isinstance(x, int | float) for x in b):
        inner = ",".join(_label(x) for x in b)
        return f"[{inner}]" if isinstance(b, list) else f"({inner})"
    label = repr(b)
    return label if len(label) <= 24 else type(b).__name__


CASES: list[Case] = []
XFAIL: dict[str, str] = {}  # case id -> reason
add = case_adder(CASES, _label)


def add_params(func, valid: dict, law: str | None = None) -> None:
    """The bad values of ``params`` (and of a `law` argument) shared by the loop functions."""
    add(func, valid, "params", [("abc", T), (None, T), (K2, T)])
    if law:  # a ControlLaw is fine for `law` (if it has one channel per disk), not for `K`
        other = (LAW2_ONE_CHANNEL, V) if law == "law" else (LAW2, T)
        add(func, valid, law, [("abc", T), (None, T), ([1.0, 2.0, 3.0], V), ([NAN] * 4, V),
                               ([INF, 0, 0, 0], V), (np.ones((2, 4)), V), other])


# --- analysis
v = dict(L=L1)
add(analysis.loop_margins, v, "L", [("abc", T), (None, T), (1.0, T), (MIMO, V)])
v = dict(reduced=L1, full=L1, omega=[1.0, 2.0])
add(analysis.compare_loops, v, "reduced", [("abc", T), (None, T), (MIMO, T)])
add(analysis.compare_loops, v, "full", [("abc", T), (None, T), (MIMO, T)])
add(analysis.compare_loops, v, "omega", FREQS + [([0.0], V)])
v = dict(params=P2, law=K2, omega=[1.0, 10.0], output=2)
add_params(analysis.closed_loop_response, v, law="law")
add(analysis.closed_loop_response, v, "omega", FINITE_ARRAY + [([[1.0, 2.0]], V)])
add(analysis.closed_loop_response, v, "output", ints(1, 2))
v = dict(params=P2, law=LAW2)
add_params(analysis.closed_loop_poles, v, law="law")
v = dict(params=P2, law=K2, which="J1", omega=[1.0, 10.0], output=2)
add_params(analysis.inertia_sensitivity, v, law="law")
add(analysis.inertia_sensitivity, v, "which", [("J3", V), ("j1", V), (None, V), (1, V)])
add(analysis.inertia_sensitivity, v, "omega", [b for b in FREQS if b[0] is not None])
add(analysis.inertia_sensitivity, v, "output", ints(1, 2, none_ok=True))
v = dict(L=L1, gains=[0.25, 1.0])
add(analysis.root_locus_data, v, "L", [("abc", T), (None, T), (MIMO, V)])
add(analysis.root_locus_data, v, "gains", FINITE_ARRAY[:1] + FINITE_ARRAY[2:] + [([[1.0, 2.0]], V)])
v = dict(params=P2, K=K2)
add_params(analysis.state_feedback_open_loop, v, law="K")
v = dict(params=P2, K=K2, kpf=1.0)
add_params(analysis.state_feedback_closed_loop, v, law="K")
add(analysis.state_feedback_closed_loop, v, "kpf", [b for b in REAL if b[0] is not None])

# --- design
v = dict(wn_hz=2.0, zeta=1.0, J=0.0109, khw=17.4)
add(design.pd_gains, v, "wn_hz", [b for b in POS if b[0] is not None])
add(design.pd_gains, v, "zeta", NONNEG)
add(design.pd_gains, v, "J", [b for b in POS if b[0] is not None] + [(None, V)])
add(design.pd_gains, v, "khw", POS)
add(design.pd_gains, dict(wn=12.0, zeta=1.0, J=0.0109), "wn", [b for b in POS if b[0] is not None])
v = dict(kp=0.1, kd=0.016, J=0.0109, khw=17.4)
add(design.pd_natural_frequency, v, "kp", POS)
add(design.pd_natural_frequency, v, "kd", NONNEG)
add(design.pd_natural_frequency, v, "J", POS)
add(design.pd_natural_frequency, v, "khw", POS)
v = dict(derivative="forward", encoder=1)
add(PD2HZ.to_controller, v, "derivative", [("backward", V), (None, V)])
add(PD2HZ.to_controller, v, "encoder", ints(1, 3))
v = dict(Cr=1.0, Cy=[control.tf([0.03, 0.7], [1]), 0.0])
add(design.ControlLaw.from_tfs, v, "Cr", [("abc", T), (None, T), ([1.0], T), (NAN, V),
                                          (INF, V), (MIMO, T), (TF_NAN, V),
                                          (control.tf([[[1.0], [1.0]]], [[[1.0], [1.0]]]), V)])
add(design.ControlLaw.from_tfs, v, "Cy", [("abc", T), (None, T), (1.0, T), ([], V),
                                          (["abc"], T), ([NAN], V), ([MIMO], T), ([TF_NAN], V)])
v = dict(Ts=0.001, n_disks=2)
add(LAW2.compile, v, "Ts", POS)
add(LAW2.compile, v, "n_disks", ints(None, None) + [(3, V), (1, V)])
v = dict(gain=1.0, zero_hz=1.0, pole_hz=10.0)
add(design.lead_lag, v, "gain", REAL)
add(design.lead_lag, v, "zero_hz", POS)
add(design.lead_lag, v, "pole_hz", POS)
v = dict(params=P1, C=control.tf([0.016, 0.1], [1]))
add_params(design.disturbance_tfs, v)
add(design.disturbance_tfs, v, "C", [("abc", T), (None, T), (1.0, T), (MIMO, T), (TF_NAN, V)])
v = dict(params=P2, Kv=0.01, notch_hz=(10.0, 40.0), kp=0.06, kd=0.001, model="jck")
add_params(design.rate_feedback_notch, v)
add(design.rate_feedback_notch, v, "params", [(P1, V)])
add(design.rate_feedback_notch, v, "Kv", POS)
add(design.rate_feedback_notch, v, "notch_hz", FREQS)
add(design.rate_feedback_notch, v, "kp", REAL)
add(design.rate_feedback_notch, v, "kd", REAL)
add(design.rate_feedback_notch, v, "model", [("JCK", V), (None, V)])

# --- disturbance (disk=True keeps its ValueError: tests/test_analysis.py pins it)
for fn in (disturbance.static_stiffness, disturbance.disturbance_closed_loop):
    v = dict(params=P2, law=K2, disk=2)
    add_params(fn, v, law="law")
    add(fn, v, "disk", [("1", T), (1.5, T), (None, T), (True, V), (0, V), (3, V)])
add(disturbance.disturbance_closed_loop, v, "law", [(StateFeedback(K=K2[:2]), V)])

# --- freedecay
v = dict(peaks=[1.0, 0.5, 0.25], n=2)
add(freedecay.log_decrement, v, "peaks", [("abc", T), (None, T), ([], V), ([1.0, NAN, NAN], V),
                                          ([INF, 1.0, 0.5], V), ([-1.0, 0.5, 0.25], V),
                                          ([[1.0, 0.5, 0.25]], V)])
add(freedecay.log_decrement, v, "n", ints(1, 2))
v = dict(t=T_DECAY, y=Y_DECAY, n_cycles=None, remove_mean=True, min_fraction=0.1)
add(freedecay.free_response, v, "t", RECORD_T[:2] + [([], V), (np.r_[T_DECAY[:-1], NAN], V),
                                                     (T_DECAY[::-1], V)])
add(freedecay.free_response, v, "y", record_y(T_DECAY.size))
add(freedecay.free_response, v, "n_cycles", ints(1, None, none_ok=True))
add(freedecay.free_response, v, "remove_mean", FLAG)
add(freedecay.free_response, v, "min_fraction", NOT_REAL + [(NAN, V), (0.0, V), (1.0, V)])
v = dict(t=T_MODAL, y=Y_MODAL, bands_hz=[(4.0, 7.0), (8.5, 12.0)], order=2, trim_s=None,
         n_cycles=None)
add(freedecay.modal_free_decay, v, "y", record_y(T_MODAL.size)[:4])
add(freedecay.modal_free_decay, v, "bands_hz", [("abc", T), (None, T), ([], V),
                                                ([(NAN, 7.0)], V), ([(4.0, INF)], V),
                                                ([(7.0, 4.0)], V), ([(1.0, 2.0, 3.0)], V),
                                                ([(-1.0, 7.0)], V), ([(4.0, 300.0)], V)])
add(freedecay.modal_free_decay, v, "order", ints(1, None))
add(freedecay.modal_free_decay, v, "trim_s", [b for b in NONNEG if b[0] is not None])
add(freedecay.modal_free_decay, v, "n_cycles", ints(1, None, none_ok=True))

# --- frf
v = dict(u=U_NOISE, y=2.0 * U_NOISE, fs=100.0, nperseg=None, window="hann",
         detrend="constant", noverlap=None)
add(frf.estimate_frf, v, "u", [("abc", T), (None, T), ([], V), (np.r_[U_NOISE[:-1], NAN], V),
                               (np.ones((2, 512)), V)])
add(frf.estimate_frf, v, "y", record_y(512, ndim=2))
add(frf.estimate_frf, v, "fs", POS)
add(frf.estimate_frf, v, "nperseg", ints(8, 512, none_ok=True))
add(frf.estimate_frf, v, "noverlap", ints(0, 63, none_ok=True))
add(frf.estimate_frf, v, "window", [("nonsense", V), (None, T), (("tukey", "x"), V)])
add(frf.estimate_frf, v, "detrend", [("quadratic", V), (True, V), (1, V)])
v = dict(t=T_SWEEP, u=U_SWEEP, y=3.0 * U_SWEEP, f0=0.5, f1=5.0, smooth_bins=1,
         differentiate=False)
add(frf.sweep_frf, v, "t", [("abc", T), (None, T), ([], V), (np.r_[T_SWEEP[:-1], NAN], V),
                            (T_SWEEP[::-1], V)])
add(frf.sweep_frf, v, "u", [("abc", T), (None, T), (np.r_[U_SWEEP[:-1], NAN], V), ([], V)])
add(frf.sweep_frf, v, "y", record_y(T_SWEEP.size, ndim=2))
add(frf.sweep_frf, v, "f0", REAL + [(0.0, V), (6.0, V)])
add(frf.sweep_frf, v, "f1", REAL + [(0.4, V), (60.0, V)])
add(frf.sweep_frf, v, "smooth_bins", ints(1, None) + [(2, V)])
add(frf.sweep_frf, v, "differentiate", FLAG)
v = dict(frf=FRF_1, f_lo=1.0, f_hi=3.0)
add(frf.antiresonance_hz, v, "frf", [("abc", T), (None, T), (FRF_2D, V)])
add(frf.antiresonance_hz, v, "f_lo", NOT_REAL + [(NAN, V), (3.5, V)])
add(frf.antiresonance_hz, v, "f_hi", NOT_REAL + [(NAN, V), (0.5, V)])
v = dict(freq_hz=F_FIT, H=H_FIT, n_poles=2, n_zeros=1, weights=None, n_iter=30,
         n_integrators=0, tol=1e-12, stable=False)
add(frf.fit_tf, v, "freq_hz", [("abc", T), (None, T), ([], V), (np.r_[F_FIT[:-1], NAN], V),
                               (np.r_[F_FIT[:-1], INF], V), (np.r_[-1.0, F_FIT[1:]], V)])
add(frf.fit_tf, v, "H", [("abc", T), (None, T), (np.r_[H_FIT[:-1], NAN], V),
                         (np.r_[H_FIT[:-1], INF], V), (np.zeros(40), V), (H_FIT[:-1], V)])
add(frf.fit_tf, v, "n_poles", ints(1, None))
add(frf.fit_tf, v, "n_zeros", ints(0, 3))
add(frf.fit_tf, v, "weights", [("abc", T), (np.full(40, INF), V), (np.full(40, NAN), V),
                               (-np.ones(40), V), (np.zeros(40), V), (np.ones(39), V)])
add(frf.fit_tf, v, "n_iter", ints(1, None))
add(frf.fit_tf, v, "n_integrators", ints(0, None))
add(frf.fit_tf, v, "tol", NONNEG)
add(frf.fit_tf, v, "stable", FLAG)

# --- ident
v = dict(test_unloaded=FR_UNLOADED, test_loaded=FR_LOADED, J_added=0.016825)
add(ident.jck_from_free_oscillation, v, "test_unloaded", [("abc", T), (None, T), (DISK_LO, T)])
add(ident.jck_from_free_oscillation, v, "test_loaded", [("abc", T), (None, T),
                                                        (FR_UNLOADED, V)])
add(ident.jck_from_free_oscillation, v, "J_added", POS)
v = dict(lower=DISK_LO, upper=DISK_UP, J_added_each=0.0084)
add(ident.two_disk_params, v, "lower", [("abc", T), (None, T), (FR_LOADED, T)])
add(ident.two_disk_params, v, "upper", [("abc", T), (None, T)])
add(ident.two_disk_params, v, "J_added_each", NONNEG)
v = dict(t=T_KHW, y_counts=Y_KHW, u=0.5, J=0.02, u_units="V", kc=10 / 32768, ks=32.0,
         fit_damping=False)
add(ident.khw_from_acceleration, v, "t", [("abc", T), (None, T), ([], V),
                                          (np.r_[T_KHW[:-1], NAN], V)])
add(ident.khw_from_acceleration, v, "y_counts", record_y(T_KHW.size))
add(ident.khw_from_acceleration, v, "u", [("abc", T), (None, T), (NAN, V), (INF, V),
                                          (np.r_[np.ones(999), NAN], V), ([], V), (0.0, V),
                                          (np.ones((2, 1000)), V)])
add(ident.khw_from_acceleration, v, "J", POS)
add(ident.khw_from_acceleration, v, "u_units", [("volts", V), (None, V)])
add(ident.khw_from_acceleration, v, "kc", POS)
add(ident.khw_from_acceleration, v, "ks", POS)
add(ident.khw_from_acceleration, v, "fit_damping", FLAG)
v = dict(t=T_SPIN, omega=W_SPIN, v_min_fraction=0.05, window_s=None)
add(ident.spin_down, v, "t", [("abc", T), (None, T), ([], V), (T_SPIN[::-1], V)])
add(ident.spin_down, v, "omega", record_y(T_SPIN.size) + [(np.zeros(T_SPIN.size), V)])
add(ident.spin_down, v, "v_min_fraction", NOT_REAL + [(NAN, V), (0.0, V), (1.0, V)])
add(ident.spin_down, v, "window_s", NOT_REAL[:1] + NOT_REAL[2:] + [(NAN, V), (0.0, V),
                                                                    (-1.0, V), (1e-4, V)])

# --- measure
v = dict(t=T_SINE, y=Y_SINE, freq_hz=2.0)
add(measure.sine_fit, v, "t", [("abc", T), (None, T), ([], V), (np.r_[T_SINE[:-1], NAN], V)])
add(measure.sine_fit, v, "y", record_y(T_SINE.size))
add(measure.sine_fit, v, "freq_hz", POS)
v = dict(t=T_OSC, y=Y_OSC, early_s=(2.0, 3.0), last_s=1.0, keep_ratio=0.5, min_pp=20.0)
add(measure.sustained_oscillation, v, "t", [("abc", T), (None, T), ([], V)])
add(measure.sustained_oscillation, v, "y", record_y(T_OSC.size))
add(measure.sustained_oscillation, v, "early_s", [("abc", T), (None, T), (2.0, T), ((2.0,), V),
                                                  ((NAN, 3.0), V), ((3.0, 2.0), V),
                                                  ((2.0, 7.5), V), ((20.0, 30.0), V)])
add(measure.sustained_oscillation, v, "last_s", POS)
add(measure.sustained_oscillation, v, "keep_ratio", NONNEG)
add(measure.sustained_oscillation, v, "min_pp", NONNEG)
v = dict(run=RUN2, amplitude=100.0, effort_limit_v=10.0, encoder=2, last_s=0.2)
add(measure.describe_step, v, "run", [("abc", T), (None, T)])
add(measure.describe_step, v, "amplitude", REAL)
add(measure.describe_step, v, "effort_limit_v", POS)
add(measure.describe_step, v, "encoder", ints(1, 3))
add(measure.describe_step, v, "last_s", POS)
v = dict(rig=RIG2, controller=PD_CTRL, amplitudes=[100.0], dwell_s=0.3, encoder=2, last_s=0.1,
         min_pp=100.0)
add(measure.oscillation_onset, v, "rig", [("abc", T), (None, T)])
add(measure.oscillation_onset, v, "controller", [("abc", T), (None, T)])
add(measure.oscillation_onset, v, "amplitudes", [("abc", T), (None, T), (100.0, T), ([], V),
                                                 ([NAN], V), ([INF], V)])
add(measure.oscillation_onset, v, "dwell_s", POS)
add(measure.oscillation_onset, v, "encoder", ints(1, 3))
add(measure.oscillation_onset, v, "last_s", POS + [(0.3, V)])
add(measure.oscillation_onset, v, "min_pp", NONNEG)

# --- sampling
v = dict(f_hz=[1.0, 10.0], Ts=0.01, compute_delay=False)
add(sampling.sampling_phase_lag_deg, v, "f_hz", [("abc", T), ("10", T), (None, T), ([NAN], V),
                                                 ([INF], V), ([-1.0], V)])
add(sampling.sampling_phase_lag_deg, v, "Ts", POS)
add(sampling.sampling_phase_lag_deg, v, "compute_delay", FLAG)
v = dict(pm_deg=76.0, wc_rad_s=26.0)
add(sampling.ts_max, v, "pm_deg", POS)
add(sampling.ts_max, v, "wc_rad_s", POS)
v = dict(kd=0.016, Ts=0.000884, counts=1)
add(sampling.control_torque_quantization_step, v, "kd", NONNEG)
add(sampling.control_torque_quantization_step, v, "Ts", POS)
add(sampling.control_torque_quantization_step, v, "counts", ints(None, None))
for fn, extra in ((sampling.sampled_loop_radius, dict(delay=False)),
                  (sampling.sampled_open_loop, {})):
    v = dict(params=P1, controller=PD_CTRL, Ts=0.03, amp_lag_s=0.0, **extra)
    add_params(fn, v)
    add(fn, v, "controller", [("abc", T), (None, T), (K2, T)])
    add(fn, v, "Ts", POS)
    add(fn, v, "amp_lag_s", NONNEG)
    if extra:
        add(fn, v, "delay", FLAG)

# --- statefb
v = dict(D=[1.0, 0.1, 133.0], N=[133.0], n_r=1)
add(statefb.sylvester_matrix, v, "D", FINITE_ARRAY + [([[1.0, 0.1, 133.0]], V)])
add(statefb.sylvester_matrix, v, "N", FINITE_ARRAY + [([1.0, 2.0, 3.0, 4.0], V),
                                                      ([[133.0]], V)])
add(statefb.sylvester_matrix, v, "n_r", ints(0, None))
v = dict(params=P2, inner_wn_hz=10.0, inner_zeta=0.7, outer_wc_hz=2.5, pattern="135/180/225",
         a1=240.0)
add_params(statefb.pole_placement, v)
add(statefb.pole_placement, v, "params", [(P1, V)])
add(statefb.pole_placement, v, "inner_wn_hz", POS)
add(statefb.pole_placement, v, "inner_zeta", NONNEG)
add(statefb.pole_placement, v, "outer_wc_hz", POS)
add(statefb.pole_placement, v, "pattern", [("Butterworth", V), (None, V)])
add(statefb.pole_placement, v, "a1", POS)
v = dict(params=P2, Q=np.diag([0, 0, 1.0, 0]), r_values=[1.0, 0.1])
add_params(statefb.lqr_family, v)
add(statefb.lqr_family, v, "Q", [("abc", T), (None, T), (np.eye(2), V),
                                 (np.diag([NAN, 0, 1, 0]), V), (np.diag([INF, 0, 1, 0]), V),
                                 (-np.eye(4), V), (np.triu(np.ones((4, 4))), V)])
add(statefb.lqr_family, v, "r_values", [("abc", T), (None, T), ([], V), ([NAN], V), ([INF], V),
                                        ([0.0], V), ([-1.0], V), ([[1.0]], V)])
add(LQR.to_controller, dict(i=0), "i", ints(-1, 0))
add(LQR.law, dict(i=0), "i", ints(-1, 0))

# --- unitid
v = dict(rig3=RIG3, disk=1, loaded=False, deflection_counts=1000.0, duration_s=2.0, n_cycles=2)
add(unitid.disk_free_oscillation, v, "rig3", [("abc", T), (None, T), (RIG2, V)])
add(unitid.disk_free_oscillation, v, "disk", [("1", T), (1.5, T), (True, T), (None, T), (2, V),
                                              (0, V), (4, V)])
add(unitid.disk_free_oscillation, v, "loaded", FLAG)
add(unitid.disk_free_oscillation, v, "deflection_counts", REAL)
add(unitid.disk_free_oscillation, v, "duration_s", POS)
add(unitid.disk_free_oscillation, v, "n_cycles", ints(1, None, none_ok=True))
v = dict(unit=None, imperfections=None)
add(unitid.identify_unit, v, "unit", [("1", T), (1.5, T), (True, T), (-1, V)])
add(unitid.identify_unit, v, "imperfections", [("abc", T), (1, T)])
for name in ("J_d1", "k_d1", "J_d2", "k_d2", "khw"):
    add(unitid.plants_from_parts, PARTS, name, POS)
for name in ("c_d1", "c_d2", "c_star"):
    add(unitid.plants_from_parts, PARTS, name, NONNEG)

# ----------------------------------------------------------------- exemptions
OWNED = (analysis, design, disturbance, freedecay, frf, ident, measure, sampling, statefb, unitid)
OTHER_OWNERS = {
    "measure.prony_poles": "added today by the Prony work (tests/test_prony.py covers it)",
    "measure.slowest_modes": "added today by the Prony work (tests/test_prony.py covers it)",
}
_RESULT = "frozen result record returned by the library (fields not validated on construction)"
_PLOT = "plotting only: takes an optional matplotlib Axes"
EXEMPT = {
    **OTHER_OWNERS,
    "analysis.Margins": _RESULT,
    "analysis.LoopComparison": _RESULT,
    "analysis.LoopComparison.plot": _PLOT,
    "analysis.InertiaSensitivity": _RESULT,
    "analysis.InertiaSensitivity.plot": _PLOT,
    "design.PDGains": _RESULT + " (built by pd_gains, which is in the table)",
    "design.ControlLaw": "low-level coefficient record; built with ControlLaw.from_tfs (in the "
                         "table) and checked by check_law where a function uses it",
    "design.DisturbanceTFs": _RESULT,
    "design.NotchDesign": _RESULT,
    "disturbance.StaticStiffness": _RESULT,
    "freedecay.FreeResponse": _RESULT,
    "freedecay.FreeResponse.plot": _PLOT,
    "freedecay.ModalEstimate": _RESULT,
    "freedecay.ModalEstimate.plot": _PLOT,
    "frf.FrfEstimate": _RESULT + "; antiresonance_hz checks the one it is given",
    "frf.FrfEstimate.plot": _PLOT,
    "frf.TfFit": _RESULT,
    "ident.DiskParams": _RESULT + "; two_disk_params checks its type",
    "ident.KhwEstimate": _RESULT,
    "ident.SpinDown": _RESULT,
    "ident.TwoDiskParams": _RESULT,
    "measure.SineFit": _RESULT,
    "measure.OnsetSearch": _RESULT,
    "statefb.PolePlacementDesign": _RESULT,
    "statefb.LqrFamily": _RESULT,
    "statefb.LqrFamily.plot": _PLOT,
    "unitid.UnitIdentification": _RESULT,
}


# ----------------------------------------------------------------- the tests
(test_bad_input_is_named, test_valid_calls_succeed, test_case_ids_are_unique,
 test_every_public_callable_is_covered) = table_tests(CASES, XFAIL, EXEMPT, OWNED)
