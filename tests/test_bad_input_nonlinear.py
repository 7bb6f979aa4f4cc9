"""Bad input to every public callable of ``ndclab.nonlinear`` (issue #15): a table of cases.

Each case is (callable, valid keyword arguments, parameter, bad value, exception class, regex):
the call with the bad value must raise that class (ValueError for a bad value, TypeError for
a bad type) with a message that names the parameter, not fail deep inside numpy or LAPACK.
``test_valid_calls_succeed`` runs every valid call once, so that no case passes because its
valid call is broken; ``test_every_public_callable_is_covered`` checks that each public
function, class and method of the room is in the table or in ``EXEMPT`` with a reason.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
from dataclasses import dataclass, field
from typing import Any, Callable

import control as ct
import matplotlib.pyplot as plt
import numpy as np
import pytest
from bad_input_table import check_covered, public_callables

import ndclab.nonlinear as nl
from ndclab.nonlinear import (
    absstab,
    architectures,
    charloci,
    descfcn,
    domains,
    limitcycle,
    loopfactors,
    loopshape,
    lti,
    mechanism_kernel,
    ndcdesign,
    ndcref,
    ndcsim,
    popov,
)

NAN, INF = float("nan"), float("inf")

# ------------------------------------------------------------------ cheap valid arguments
s = ct.tf("s")
G3 = ct.tf([1], [1, 3, 3, 1])                      # 1/(s+1)^3
G_NAN = ct.ss([[NAN]], [[1.0]], [[1.0]], [[0.0]])  # a model with a NaN entry
G_2X1 = ct.ss([[-1.0]], [[1.0]], [[1.0], [1.0]], [[0.0], [0.0]])
G_DT = ct.tf([1], [1, 0.5], 0.1)
SS1 = ct.ss(ct.tf([1.0], [1.0, 1.0]))
T_INT = ct.tf([2 * np.pi * 40.0], [1.0, 0.0])      # integrator crossing 0 dB at 40 Hz
P1 = 1 / (s + 1)
PLANT = 100 / (s + 100)
LIN = architectures.LinearLoop(2.0)
GD = ndcdesign.design_gdndc(P1, 10.0, 1.0)
GI = ndcdesign.design_gindc(P1, 10.0, 0.5 * P1, limit=0.01)
PLR = ndcdesign.design_plr(P1, 10.0, [0.8 * P1, 0.5 * P1], [0.01, 0.005])
SECTOR = architectures.Sector(np.diag([0.0, 0.5, 0.5]), np.eye(3))
RUN = ndcsim.simulate(LIN, PLANT, duration_s=0.2, d_rms=0.01, rng=1)
DZ = descfcn.DeadZoneNonlinearity(0.5)
GT = descfcn.GainTableNonlinearity([0.01, 0.1], [0.2, 1.0])
U3 = architectures.U3NDC(ct.ss(ct.tf([1.0], [1.0, 10.0])), 0.2)
PATH = architectures.U1Path(ct.ss(ct.tf([1.0], [1.0, 10.0])), 0.0055)
W = np.logspace(-2, 2, 200)
Y_LC = np.sin(2 * np.pi * 5.0 * np.arange(800) / 100.0)
NR = 1
HEAD = np.array([2e-4, 4, 1e-2, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0, INF, NR], float)
PACK = dict(head=HEAD, Ad=np.eye(NR), Bd=np.ones(NR), Cd=np.ones(NR), Dd=0.0)


@dataclass
class Case:
    """One bad-input case."""

    func: Callable
    valid: dict[str, Any]
    param: str
    bad: Any
    exc: type[Exception]
    match: str | None = None      # default: the parameter name as a whole word
    label: str | None = None      # id of the bad value (default: its short repr)
    marks: tuple = field(default_factory=tuple)

    def key(self) -> str:
        f = getattr(self.func, "__func__", self.func)
        return f"{f.__module__.rsplit('.', 1)[-1]}.{f.__qualname__}"

    def call(self, **kw: Any) -> Any:
        kw = {**self.valid, **kw}
        star = [k for k in kw if k.startswith("*")]
        args = kw.pop(star[0]) if star else ()
        return self.func(*args, **kw)

    def regex(self) -> str:
        name = self.param.lstrip("*")
        return self.match or rf"(?<![\w.]){re.escape(name)}(?!\w)"

    def id(self) -> str:
        bad = self.label or repr(self.bad)
        bad = bad if len(bad) <= 24 else bad[:21] + "..."
        return f"{self.key()}-{self.param.lstrip('*')}-{bad}"


def cases(func: Callable, valid: dict[str, Any], param: str,
          *bad: tuple, marks: tuple = ()) -> list[Case]:
    """Cases for one parameter: each ``bad`` is (value, exc) or (value, exc, label)."""
    out = []
    for b in bad:
        value, exc, *rest = b
        out.append(Case(func, valid, param, value, exc, label=rest[0] if rest else None,
                        marks=marks))
    return out


V, T = ValueError, TypeError
# the bad values most scalar parameters share
REAL = [("1", T), (None, T), ([1.0, 2.0], T, "list"), (NAN, V), (INF, V)]
POS = REAL + [(0.0, V), (-1.0, V)]
POS_INT = [("2", T), (None, T), (2.5, T), (True, T), (NAN, T), (0, V), (-1, V)]
LTI_SISO = [("1", T), (None, T), (G_2X1, V, "2x1"), (G_NAN, V, "nan-model")]

K_MIMO = dict(G=G3, Kmin=[[0.0]], Kmax=[[3.9]])
K_SISO = dict(G=G3, k1=0.0, k2=3.0)
TABLE: list[Case] = [
    # ---------------------------------------------------------------- absstab / domains
    *cases(absstab.circle_criterion_mimo, K_MIMO, "G", ("1", T), (None, T),
           (G_2X1, V, "2x1"), (G_NAN, V, "nan-model")),
    *cases(absstab.circle_criterion_mimo, K_MIMO, "Kmin", ("a", T), (None, T),
           ([[NAN]], V, "nan"), ([[INF]], V, "inf"), (np.zeros((2, 2)), V, "shape2x2"),
           ([], V, "empty"), ([[5.0]], V, "above-Kmax")),
    *cases(absstab.circle_criterion_mimo, K_MIMO, "Kmax", ("a", T), ([[NAN]], V, "nan"),
           ([[-INF]], V, "-inf"), (np.eye(3), V, "shape3x3")),
    *cases(absstab.circle_criterion_mimo, K_MIMO, "n_unstable", ("1", T), (True, T),
           (1.5, V), (NAN, V), (-1, V)),
    *cases(absstab.circle_criterion_mimo, K_MIMO, "omega", ("a", T), ([NAN, 1.0], V, "nan"),
           ([0.0, INF], V, "inf"), ([2.0, 1.0], V, "decreasing"), ([-1.0, 1.0], V, "negative"),
           ([], V, "empty"), (np.ones((2, 2)), V, "2-d")),
    *cases(absstab.circle_criterion, K_SISO, "G", *LTI_SISO),
    *cases(absstab.circle_criterion, K_SISO, "k1", *REAL, (5.0, V, "above-k2")),
    *cases(absstab.circle_criterion, K_SISO, "k2", *REAL, (-1.0, V, "below-k1")),
    *cases(absstab.circle_criterion, K_SISO, "n_unstable", ("0", T), (-1, V)),
    *cases(absstab.circle_criterion, K_SISO, "omega", ([1.0, NAN], V, "nan"),
           ([], V, "empty")),
    *cases(domains.finite_domain, dict(saturation_limits=[0.0055], sector_lower_bounds=[0.9]),
           "saturation_limits", ("a", T), (None, T), ([NAN], V, "nan"), ([-1.0], V),
           ([], V, "empty"), ([0.1, 0.2], V, "length2")),
    *cases(domains.finite_domain, dict(saturation_limits=[0.0055], sector_lower_bounds=[0.9]),
           "sector_lower_bounds", ("a", T), ([NAN], V, "nan"), ([0.0], V), ([1.5], V)),
    *cases(domains.finite_domain, dict(saturation_limits=[0.0055], sector_lower_bounds=[0.9]),
           "actuator_range", *POS),
    *cases(domains.sector_from_saturation, dict(limit=0.0055, domain=0.2), "limit", *POS),
    *cases(domains.sector_from_saturation, dict(limit=0.0055, domain=0.2), "domain", *POS),
    # ---------------------------------------------------------------- architectures
    *cases(architectures.U3NDC, dict(TNDC3=SS1, B3=0.2), "TNDC3", *LTI_SISO),
    *cases(architectures.U3NDC, dict(TNDC3=SS1, B3=0.2), "B3", *POS, (True, T)),
    *cases(architectures.U1Path, dict(N=SS1, limit=0.0055), "N", *LTI_SISO),
    *cases(architectures.U1Path, dict(N=SS1, limit=0.0055), "limit", *POS),
    *cases(architectures.Sector, dict(Kmin=np.zeros((2, 2)), Kmax=np.eye(2)), "Kmin",
           ("a", T), (None, T), (np.full((2, 2), NAN), V, "nan"), (np.zeros((3, 3)), V, "3x3"),
           (np.zeros(2), V, "1-d"), (2 * np.eye(2), V, "above-Kmax")),
    *cases(architectures.Sector, dict(Kmin=np.zeros((2, 2)), Kmax=np.eye(2)), "Kmax",
           ("a", T), (np.diag([1.0, INF]), V, "inf"), (np.zeros((2, 3)), V, "2x3")),
    *cases(architectures.Sector, dict(Kmin=np.zeros((2, 2)), Kmax=np.eye(2)), "name",
           (3, T), (None, T)),
    *cases(SECTOR.finite_domain, dict(limits=[0.01, 0.2]), "limits", ("a", T), (None, T),
           ([NAN, 0.2], V, "nan"), ([-0.01, 0.2], V, "negative"), ([0.01], V, "length1"),
           ([], V, "empty")),
    *cases(architectures.GDNDC, dict(C=SS1, u3=U3, path=PATH), "C", *LTI_SISO),
    *cases(architectures.GDNDC, dict(C=SS1, u3=U3, path=PATH), "u3", (None, T), ("x", T)),
    *cases(architectures.GDNDC, dict(C=SS1, u3=U3, path=PATH), "path", (None, T), ("x", T)),
    *cases(architectures.GINDC, dict(C=SS1, u3=U3, path=PATH), "C", ("1", T),
           (G_NAN, V, "nan-model")),
    *cases(architectures.GINDC, dict(C=SS1, u3=U3, path=PATH), "path", (None, T)),
    *cases(architectures.PLR, dict(C=SS1, u3=U3, paths=(PATH,)), "C", ("1", T)),
    *cases(architectures.PLR, dict(C=SS1, u3=U3, paths=(PATH,)), "u3", (None, T)),
    *cases(architectures.PLR, dict(C=SS1, u3=U3, paths=(PATH,)), "paths", (None, T),
           ("x", T), ([SS1], T, "[ss]"), ((), V, "empty"), ((PATH, PATH), V, "equal-limits")),
    *cases(architectures.PLRQC, dict(C=SS1, u3=U3, paths=(PATH,)), "paths", (None, T),
           ((), V, "empty")),
    *cases(architectures.LinearLoop, dict(C=2.0), "C", ("1", T), (None, T), (G_2X1, V, "2x1"),
           (NAN, V), (INF, V)),
    *cases(architectures.LinearLoop, dict(C=2.0), "limits_u1", ("a", T), (None, T),
           ((), V, "empty"), ((NAN,), V, "nan"), ((-0.01,), V, "negative"),
           ((0.5,), V, "above-B3"), ((0.001, 0.002), V, "increasing")),
    *cases(architectures.LinearLoop, dict(C=2.0), "B3", *POS),
    *cases(GD.row, dict(P=P1), "P", *LTI_SISO),
    *cases(GD.teq, dict(P=P1), "P", ("1", T), (None, T), (G_NAN, V, "nan-model")),
    *cases(GD.loop_transmission, dict(P=P1, gains=[1.0, 1.0, 1.0]), "P", ("1", T),
           (G_NAN, V, "nan-model")),
    *cases(GD.loop_transmission, dict(P=P1, gains=[1.0, 1.0, 1.0]), "gains", ("a", T),
           (None, T), ([1.0, NAN, 1.0], V, "nan"), ([1.0, 1.0], V, "length2"), ([], V, "empty")),
    *cases(GD.sector_for_domain, dict(u_max=0.2), "u_max", *POS),
    *cases(GD.sector_for_domain, dict(u_max=0.2), "actuator", ("ab", T), (None, T),
           ((0.0, NAN), V, "nan"), ((1.0, 0.0), V, "reversed"), ((-1.0, 1.0), V, "negative"),
           ((0.0, 1.0, 2.0), V, "3-tuple")),
    *cases(GD.sector_for_domain, dict(u_max=0.2), "margin", *REAL, (-0.1, V), (1.0, V)),
    # ---------------------------------------------------------------- charloci
    *cases(charloci.as_statespace, dict(G=G3), "G", ("1", T), (None, T), (G_DT, V, "discrete"),
           (G_NAN, V, "nan-model")),
    *cases(charloci.characteristic_loci, dict(G=G3, omega=W), "G", ("1", T), (G_2X1, V, "2x1"),
           (G_NAN, V, "nan-model")),
    *cases(charloci.characteristic_loci, dict(G=G3, omega=W), "omega", ("a", T), (None, T),
           ([NAN], V, "nan"), (np.ones((2, 2)), V, "2-d")),
    *cases(charloci.characteristic_loci, dict(G=G3, omega=W), "K", ("a", T),
           ([[NAN]], V, "nan"), (np.eye(2), V, "2x2")),
    *cases(charloci.classify_poles, dict(poles=[-1.0, 1.0]), "poles", ("a", T), (None, T),
           ([NAN], V, "nan"), ([complex(1, INF)], V, "inf")),
    *cases(charloci.contour_response, dict(L=SS1), "L", ("1", T), (None, T),
           (G3, T, "tf"), (G_2X1, V, "2x1"), (G_NAN, V, "nan-model")),
    *cases(charloci.contour_response, dict(L=SS1), "omega", ("a", T), ([NAN, 1.0], V, "nan"),
           ([], V, "empty"), ([0.0, 0.0], V, "no-positive")),
    *cases(charloci.count_encirclements, dict(curve=np.exp(2j * np.pi * np.linspace(0, 1, 50)),
                                              point=0.0),
           "curve", ("a", T), (None, T), ([NAN, 1.0, 1j], V, "nan"), ([], V, "empty")),
    *cases(charloci.count_encirclements, dict(curve=np.exp(2j * np.pi * np.linspace(0, 1, 50)),
                                              point=0.0),
           "point", ("a", T), (None, T), (NAN, V), (complex(0, INF), V, "inf"), ([0.0, 1.0], T)),
    *cases(charloci.default_omega, dict(poles=[-1.0, -10.0]), "poles", ("a", T), (None, T),
           ([NAN], V, "nan"), ([INF], V, "inf")),
    *cases(charloci.default_omega, dict(poles=[-1.0, -10.0]), "n", *POS_INT, (1, V)),
    *cases(charloci.eval_ss, dict(A=-np.eye(1), B=np.eye(1), C=np.eye(1), D=np.zeros((1, 1)),
                                  s=[0j, 1j]), "A",
           ("a", T), (None, T), (np.full((1, 1), NAN), V, "nan"), (np.eye(2), V, "2x2"),
           (np.ones((1, 2)), V, "1x2")),
    *cases(charloci.eval_ss, dict(A=-np.eye(1), B=np.eye(1), C=np.eye(1), D=np.zeros((1, 1)),
                                  s=[0j, 1j]), "B", (np.ones((2, 1)), V, "2x1"), (None, T)),
    *cases(charloci.eval_ss, dict(A=-np.eye(1), B=np.eye(1), C=np.eye(1), D=np.zeros((1, 1)),
                                  s=[0j, 1j]), "C", (np.ones((1, 2)), V, "1x2"),
           ([[INF]], V, "inf")),
    *cases(charloci.eval_ss, dict(A=-np.eye(1), B=np.eye(1), C=np.eye(1), D=np.zeros((1, 1)),
                                  s=[0j, 1j]), "D", (np.zeros((2, 2)), V, "2x2"),
           ([[NAN]], V, "nan")),
    *cases(charloci.eval_ss, dict(A=-np.eye(1), B=np.eye(1), C=np.eye(1), D=np.zeros((1, 1)),
                                  s=[0j, 1j]), "s", ("a", T), (None, T), ([NAN], V, "nan")),
    *cases(charloci.generalized_nyquist, dict(L=SS1), "L", ("1", T), (G3, T, "tf"),
           (G_2X1, V, "2x1"), (G_NAN, V, "nan-model")),
    *cases(charloci.generalized_nyquist, dict(L=SS1), "omega", ([1.0, NAN], V, "nan"),
           ([3.0, 2.0], V, "decreasing")),
    *cases(charloci.nyquist_contour, dict(omega=[1.0, 2.0], poles=[0.0]), "omega", ("a", T),
           (None, T), ([NAN, 1.0], V, "nan"), ([], V, "empty"), ([0.0], V, "no-positive"),
           ([2.0, 1.0], V, "decreasing")),
    *cases(charloci.nyquist_contour, dict(omega=[1.0, 2.0], poles=[0.0]), "poles", ("a", T),
           ([NAN], V, "nan")),
    # ---------------------------------------------------------------- descfcn
    *cases(descfcn.saturation_df, dict(amplitude=2.0), "amplitude", ("a", T), (None, T),
           (NAN, V), (INF, V), (0.0, V), ([1.0, -1.0], V, "negative")),
    *cases(descfcn.saturation_df, dict(amplitude=2.0), "limit", *POS),
    *cases(descfcn.saturation_df, dict(amplitude=2.0), "slope", *POS),
    *cases(descfcn.coulomb_df, dict(amplitude=1.0, force=0.5), "amplitude", ("a", T),
           (NAN, V), (-1.0, V)),
    *cases(descfcn.coulomb_df, dict(amplitude=1.0, force=0.5), "force", *POS),
    *cases(descfcn.deadzone_df, dict(amplitude=1.0, width=0.5), "amplitude", ("a", T), (NAN, V)),
    *cases(descfcn.deadzone_df, dict(amplitude=1.0, width=0.5), "width", *POS),
    *cases(descfcn.deadzone_df, dict(amplitude=1.0, width=0.5), "slope", *POS),
    *cases(descfcn.relay_hysteresis_df, dict(amplitude=1.0, b=1.0, c=0.1), "amplitude",
           ("a", T), (None, T), (NAN, V), (0.05, V, "below-c")),
    *cases(descfcn.relay_hysteresis_df, dict(amplitude=1.0, b=1.0, c=0.1), "b", *POS),
    *cases(descfcn.relay_hysteresis_df, dict(amplitude=1.0, b=1.0, c=0.1), "c", *REAL,
           (-0.1, V)),
    *cases(descfcn.DeadZoneNonlinearity, dict(width=0.5), "width", *POS),
    *cases(DZ.describing_function, dict(A=2.0), "A", ("1", T), (None, T), (NAN, V), (-1.0, V)),
    *cases(descfcn.predict_limit_cycles,
           dict(G=ct.tf([8], [1, 2, 2, 1]), nonlinearity=ct.saturation_nonlinearity(1),
                amplitudes=np.linspace(1, 5, 10)), "G", *LTI_SISO),
    *cases(descfcn.predict_limit_cycles,
           dict(G=ct.tf([8], [1, 2, 2, 1]), nonlinearity=ct.saturation_nonlinearity(1),
                amplitudes=np.linspace(1, 5, 10)), "nonlinearity", (None, T), ("x", T),
           (lambda x: None, T, "returns-None"), (lambda x: "a", T, "returns-str"),
           (lambda x: NAN, V, "returns-nan")),
    *cases(descfcn.predict_limit_cycles,
           dict(G=ct.tf([8], [1, 2, 2, 1]), nonlinearity=ct.saturation_nonlinearity(1),
                amplitudes=np.linspace(1, 5, 10)), "amplitudes", ("a", T), (None, T),
           ([1.0, NAN], V, "nan"), ([], V, "empty"), ([2.0, 1.0], V, "decreasing"),
           ([-1.0, 1.0], V, "negative")),
    *cases(descfcn.predict_limit_cycles,
           dict(G=ct.tf([8], [1, 2, 2, 1]), nonlinearity=ct.saturation_nonlinearity(1),
                amplitudes=np.linspace(1, 5, 10)), "omega", ("a", T), ([1.0, NAN], V, "nan"),
           ([2.0, 1.0], V, "decreasing")),
    *cases(descfcn.GainTableNonlinearity, dict(amplitudes=[0.01, 0.1], gains=[0.2, 1.0]),
           "amplitudes", ("a", T), (None, T), ([0.01, NAN], V, "nan"), ([0.1, 0.01], V,
                                                                        "decreasing"),
           ([0.01], V, "length1")),
    *cases(descfcn.GainTableNonlinearity, dict(amplitudes=[0.01, 0.1], gains=[0.2, 1.0]),
           # ValueError for text, as tests/test_descfcn.py pins (gains may be complex)
           "gains", ("a", V), (None, V), ([0.2, NAN], V, "nan"), ([0.2], V, "length1"),
           ([-0.2, 1.0], V, "negative")),
    *cases(GT.describing_function, dict(A=0.05), "A", ("1", T), (None, T), (NAN, V),
           (-1.0, V)),
    # ---------------------------------------------------------------- limitcycle
    *cases(limitcycle.detect_limit_cycle, dict(y=Y_LC, fs=100.0), "y", ("a", T), (None, T),
           (np.ones((2, 400)), V, "2-d"), ([], V, "empty")),
    *cases(limitcycle.detect_limit_cycle, dict(y=Y_LC, fs=100.0), "fs", *POS),
    *cases(limitcycle.detect_limit_cycle, dict(y=Y_LC, fs=100.0), "n_segments", *POS_INT,
           (1, V)),
    *cases(limitcycle.detect_limit_cycle, dict(y=Y_LC, fs=100.0), "resolution_hz", *POS),
    *cases(limitcycle.detect_limit_cycle, dict(y=Y_LC, fs=100.0), "min_concentration",
           *POS, (1.5, V)),
    *cases(limitcycle.detect_limit_cycle, dict(y=Y_LC, fs=100.0), "min_amplitude", *REAL,
           (-1.0, V)),
    # ---------------------------------------------------------------- loopfactors
    *cases(loopfactors.real_zero, dict(f_hz=4.0), "f_hz", *POS),
    *cases(loopfactors.real_pole, dict(f_hz=4.0), "f_hz", *POS),
    *cases(loopfactors.complex_zeros, dict(f_hz=60.0, zeta=0.25), "f_hz", *POS),
    *cases(loopfactors.complex_zeros, dict(f_hz=60.0, zeta=0.25), "zeta", *POS),
    *cases(loopfactors.complex_poles, dict(f_hz=10.0, zeta=0.1), "f_hz", *POS),
    *cases(loopfactors.complex_poles, dict(f_hz=10.0, zeta=0.1), "zeta", *POS),
    *cases(loopfactors.lead, dict(f_center_hz=100.0), "f_center_hz", *POS),
    *cases(loopfactors.lead, dict(f_center_hz=100.0), "octaves", *POS),
    *cases(loopfactors.zpk_hz, dict(zeros=[4.0], poles=[(7.0, 0.5), 100.0]), "zeros",
           (None, T), ("a", T), ([-4.0], V, "[-4]"), ([NAN], V, "[nan]"), ([(1.0,)], V, "[(1,)]"),
           ([4.0, 5.0, 6.0, 7.0], V, "improper")),
    *cases(loopfactors.zpk_hz, dict(zeros=[4.0], poles=[(7.0, 0.5), 100.0]), "poles",
           (None, T), ([(7.0, -0.5)], V, "[(7,-0.5)]"), (["a"], T, "['a']")),
    *cases(loopfactors.zpk_hz, dict(zeros=[4.0], poles=[(7.0, 0.5), 100.0]), "gain", *REAL),
    *cases(loopfactors.cascade, {"*factors": (loopfactors.real_pole(4.0),)}, "*factors",
           ((), V, "empty"), (("x",), T, "('x',)"), ((G_2X1,), T, "2x1"),
           ((ct.tf([1], [1, 1, 1, 1]),), V, "order3"), ((loopfactors.real_zero(4.0),), V,
                                                         "improper")),
    *cases(loopfactors.cascade, {"*factors": (loopfactors.real_pole(4.0),)}, "gain", *REAL),
    # ---------------------------------------------------------------- loopshape
    *cases(loopshape.feedback_db, dict(T=T_INT, f_hz=1.0), "T", ("1", T), (None, T),
           (G_2X1, V, "2x1"), (G_DT, V, "discrete"), (G_NAN, V, "nan-model")),
    *cases(loopshape.feedback_db, dict(T=T_INT, f_hz=1.0), "f_hz", ("a", T), (None, T),
           (NAN, V), (-1.0, V), ([1.0, INF], V, "inf")),
    *cases(loopshape.min_feedback_db, dict(T=T_INT), "T", ("1", T), (G_NAN, V, "nan-model")),
    *cases(loopshape.min_feedback_db, dict(T=T_INT), "f_band", ("ab", T), (None, T), (5.0, V),
           ((1.0, NAN), V, "nan"), ((10.0, 1.0), V, "reversed"), ((0.0, 1.0), V, "zero"),
           ((1.0, 2.0, 3.0), V, "3-tuple")),
    *cases(loopshape.crossover_hz, dict(T=T_INT), "T", ("1", T), (None, T), (G_2X1, V, "2x1"),
           (G_NAN, V, "nan-model")),
    *cases(loopshape.worst_positive_feedback_db, dict(T=T_INT), "T", ("1", T), (G_2X1, V, "2x1"),
           (G_NAN, V, "nan-model")),
    *cases(loopshape.functional_bandwidth_hz, dict(T=T_INT), "T", ("1", T),
           (G_NAN, V, "nan-model")),
    *cases(loopshape.functional_bandwidth_hz, dict(T=T_INT), "tol_db", *POS),
    *cases(loopshape.functional_bandwidth_hz, dict(T=T_INT), "large_db", *REAL),
    *cases(loopshape.is_nyquist_stable, dict(T=T_INT), "T", ("1", T), (None, T),
           (G_2X1, V, "2x1"), (G_NAN, V, "nan-model")),
    *cases(loopshape.gain_margins, dict(T=T_INT), "T", ("1", T), (G_2X1, V, "2x1"),
           (G_NAN, V, "nan-model"), (ct.tf([1], [1, -1]) * 0.5, V, "unstable-loop")),
    *cases(loopshape.loop_report, dict(T=T_INT), "T", ("1", T), (G_NAN, V, "nan-model")),
    *cases(loopshape.loop_report, dict(T=T_INT), "f_functional_hz", *POS),
    *cases(loopshape.plot_nichols, dict(T=G3), "T", ("1", T), (G_2X1, V, "2x1"),
           (G_NAN, V, "nan-model")),
    *cases(loopshape.plot_nichols, dict(T=G3), "m_db", *POS),
    *cases(loopshape.plot_nichols, dict(T=G3), "f_hz", ("a", T), ([1.0, NAN], V, "nan"),
           ([-1.0, 1.0], V, "negative"), ([], V, "empty")),
    # ---------------------------------------------------------------- lti
    *cases(lti.as_siso, dict(sys=SS1, name="sys"), "sys", ("1", T), (None, T), (True, T),
           (G_2X1, V, "2x1"), (G_DT, V, "discrete"), (G_NAN, V, "nan-model"), (NAN, V), (INF, V)),
    *cases(lti.as_siso, dict(sys=SS1, name="sys"), "name", (None, T), (3, T)),
    *cases(lti.freqresp_siso, dict(sys=SS1, s=[0.0, 1j]), "sys", ("1", T), (G3, T, "tf"),
           (G_NAN, V, "nan-model")),
    *cases(lti.freqresp_siso, dict(sys=SS1, s=[0.0, 1j]), "s", ("a", T), (None, T),
           ([NAN], V, "nan")),
    *cases(lti.hstack, dict(blocks=[SS1, SS1]), "blocks", (None, T), ("a", T), ([], V, "empty"),
           ([SS1, G3], T, "[ss,tf]"), ([SS1, G_2X1], V, "[ss,2x1]")),
    *cases(lti.minimal_realization, dict(sys=SS1), "sys", ("1", T), (None, T), (G3, T, "tf"),
           (G_NAN, V, "nan-model")),
    *cases(lti.minimal_realization, dict(sys=SS1), "rtol", *REAL, (-1e-9, V), (0.0, V)),
    *cases(lti.siso_ratio, dict(num=2 / (s + 1), den=1 / (s + 1)), "num", *LTI_SISO),
    *cases(lti.siso_ratio, dict(num=2 / (s + 1), den=1 / (s + 1)), "den", *LTI_SISO,
           (0.0, V, "zero")),
    *cases(lti.siso_ratio, dict(num=2 / (s + 1), den=1 / (s + 1)), "roll_off_hz", *POS),
    *cases(lti.siso_ratio, dict(num=2 / (s + 1), den=1 / (s + 1)), "rtol", *POS),
    *cases(lti.sparse_realization, dict(A=-np.eye(2), B=np.ones(2), C=np.ones(2)), "A",
           ("a", T), (None, T), (np.full((2, 2), NAN), V, "nan"), (np.ones((2, 3)), V, "2x3")),
    *cases(lti.sparse_realization, dict(A=-np.eye(2), B=np.ones(2), C=np.ones(2)), "B",
           (None, T), (np.ones(3), V, "length3"), ([NAN, 1.0], V, "nan")),
    *cases(lti.sparse_realization, dict(A=-np.eye(2), B=np.ones(2), C=np.ones(2)), "C",
           ("a", T), (np.ones(1), V, "length1"), ([INF, 1.0], V, "inf")),
    *cases(lti.zpk_to_ss, dict(z=[], p=[-1.0], k=2.0), "z", ("a", T), (None, T),
           ([NAN], V, "nan"), ([-1.0, -2.0], V, "improper")),
    *cases(lti.zpk_to_ss, dict(z=[], p=[-1.0], k=2.0), "p", ("a", T), (None, T),
           ([NAN], V, "nan")),
    *cases(lti.zpk_to_ss, dict(z=[], p=[-1.0], k=2.0), "k", *REAL),
    # ---------------------------------------------------------------- mechanism_kernel
    *cases(mechanism_kernel.pack_params, PACK, "head",
           ("a", T), (None, T), (HEAD[:5], V, "length5"),
           (np.where(np.arange(13) == 2, NAN, HEAD), V, "nan")),
    *cases(mechanism_kernel.pack_params, PACK, "Ad",
           (None, T), (np.eye(2), V, "2x2"), ([[NAN]], V, "nan")),
    *cases(mechanism_kernel.pack_params, PACK, "Bd",
           (None, T), (np.ones(2), V, "length2")),
    *cases(mechanism_kernel.pack_params, PACK, "Cd",
           ("a", T), ([INF], V, "inf")),
    *cases(mechanism_kernel.pack_params, PACK, "Dd", *REAL),
    # ---------------------------------------------------------------- ndcdesign
    *cases(ndcdesign.design_u3ndc, dict(P=P1, C=10.0, CAS=1.0), "P", *LTI_SISO, (NAN, V)),
    *cases(ndcdesign.design_u3ndc, dict(P=P1, C=10.0, CAS=1.0), "C", ("1", T), (INF, V)),
    *cases(ndcdesign.design_u3ndc, dict(P=P1, C=10.0, CAS=1.0), "CAS", (None, T),
           (G_NAN, V, "nan-model")),
    *cases(ndcdesign.design_u3ndc, dict(P=P1, C=10.0, CAS=1.0), "B3", *POS),
    *cases(ndcdesign.design_gdndc, dict(P=P1, C=10.0, CAS=1.0), "P", ("1", T), (G_2X1, V, "2x1")),
    *cases(ndcdesign.design_gdndc, dict(P=P1, C=10.0, CAS=1.0), "C", ("1", T), (NAN, V)),
    *cases(ndcdesign.design_gdndc, dict(P=P1, C=10.0, CAS=1.0), "CAS", ("1", T),
           (G_NAN, V, "nan-model"), (0.0, V, "zero")),
    *cases(ndcdesign.design_gdndc, dict(P=P1, C=10.0, CAS=1.0, u3=U3), "CAS", ("1", T),
           (G_2X1, V, "2x1")),
    *cases(ndcdesign.design_gdndc, dict(P=P1, C=10.0, CAS=1.0), "limit", *POS,
           (0.5, V, "above-B3")),
    *cases(ndcdesign.design_gdndc, dict(P=P1, C=10.0, CAS=1.0), "u3", ("x", T)),
    *cases(ndcdesign.design_gindc, dict(P=P1, C=10.0, P1=0.5 * P1, limit=0.01), "P",
           ("1", T), (None, T), (G_NAN, V, "nan-model")),
    *cases(ndcdesign.design_gindc, dict(P=P1, C=10.0, P1=0.5 * P1, limit=0.01), "C",
           ("1", T), (G_2X1, V, "2x1")),
    *cases(ndcdesign.design_gindc, dict(P=P1, C=10.0, P1=0.5 * P1, limit=0.01), "P1",
           ("1", T), (None, T), (G_2X1, V, "2x1"), (G_NAN, V, "nan-model")),
    *cases(ndcdesign.design_gindc, dict(P=P1, C=10.0, P1=0.5 * P1, limit=0.01), "limit", *POS),
    *cases(ndcdesign.design_gindc, dict(P=P1, C=10.0, P1=0.5 * P1, limit=0.01), "u3",
           ("x", T)),
    *cases(ndcdesign.design_plr, dict(P=P1, C=10.0, models=[0.8 * P1], limits=[0.01]), "P",
           ("1", T), (G_NAN, V, "nan-model")),
    *cases(ndcdesign.design_plr, dict(P=P1, C=10.0, models=[0.8 * P1], limits=[0.01]), "C",
           ("1", T)),
    *cases(ndcdesign.design_plr, dict(P=P1, C=10.0, models=[0.8 * P1], limits=[0.01]),
           "models", (None, T), ("x", T), (["x"], T, "['x']"), ([], V, "empty"),
           ([0.8 * P1, 0.5 * P1], V, "length2")),
    *cases(ndcdesign.design_plr, dict(P=P1, C=10.0, models=[0.8 * P1], limits=[0.01]),
           "limits", ("a", T), (None, T), ([NAN], V, "nan"), ([], V, "empty"),
           ([0.5], V, "above-B3")),
    *cases(ndcdesign.design_plr, dict(P=P1, C=10.0, models=[0.8 * P1], limits=[0.01]), "u3",
           ("x", T)),
    *cases(ndcdesign.design_plrqc,
           dict(P=P1, C=10.0, models=[0.8 * P1], limits=[0.01, 0.005], quiescent=2.0), "P",
           ("1", T)),
    *cases(ndcdesign.design_plrqc,
           dict(P=P1, C=10.0, models=[0.8 * P1], limits=[0.01, 0.005], quiescent=2.0), "C",
           ("1", T), (G_NAN, V, "nan-model")),
    *cases(ndcdesign.design_plrqc,
           dict(P=P1, C=10.0, models=[0.8 * P1], limits=[0.01, 0.005], quiescent=2.0),
           "models", (None, T), (["x"], T, "['x']"), ([0.8 * P1, 0.5 * P1], V, "length2")),
    *cases(ndcdesign.design_plrqc,
           dict(P=P1, C=10.0, models=[0.8 * P1], limits=[0.01, 0.005], quiescent=2.0),
           "limits", ("a", T), ([0.005, 0.01], V, "increasing"), ([NAN, 0.005], V, "nan")),
    *cases(ndcdesign.design_plrqc,
           dict(P=P1, C=10.0, models=[0.8 * P1], limits=[0.01, 0.005], quiescent=2.0),
           "quiescent", ("1", T), (None, T), (G_2X1, V, "2x1"), (G_NAN, V, "nan-model"),
           (0.0, V, "zero")),
    *cases(ndcdesign.design_plrqc,
           dict(P=P1, C=10.0, models=[0.8 * P1], limits=[0.01, 0.005], quiescent=2.0), "u3",
           ("x", T)),
    # ---------------------------------------------------------------- ndcsim
    *cases(ndcsim.discretize_bank, dict(arch=GD, fs=5000.0), "arch", ("x", T), (None, T),
           (SS1, T, "ss")),
    *cases(ndcsim.discretize_bank, dict(arch=GD, fs=5000.0), "fs", *POS),
    *cases(ndcsim.discretize_bank, dict(arch=GD, fs=5000.0), "gains", ("a", T),
           ([1.0, NAN, 1.0], V, "nan"), ([1.0, 1.0], V, "length2")),
    *cases(ndcsim.simulate, dict(arch=LIN, plant=PLANT, duration_s=0.01), "arch", ("x", T),
           (None, T), (PLANT, T, "tf")),
    *cases(ndcsim.simulate, dict(arch=LIN, plant=PLANT, duration_s=0.01), "plant", ("x", T),
           (None, T), (G_2X1, V, "2x1"), (G_NAN, V, "nan-model"), (ct.tf([1.0], [1.0]), V,
                                                                    "not-strictly-proper")),
    *cases(ndcsim.simulate, dict(arch=LIN, plant=PLANT, duration_s=0.01), "duration_s", *POS,
           (1e-9, V, "below-one-sample")),
    *cases(ndcsim.simulate, dict(arch=LIN, plant=PLANT, duration_s=0.01), "fs", *POS),
    *cases(ndcsim.simulate, dict(arch=LIN, plant=PLANT, duration_s=0.01), "d_rms", *REAL,
           (-1.0, V)),
    *cases(ndcsim.simulate, dict(arch=LIN, plant=PLANT, duration_s=0.01, d_rms=0.01), "rng",
           ("x", T), (1.5, T)),
    *cases(ndcsim.simulate, dict(arch=LIN, plant=PLANT, duration_s=0.01), "d", ("a", T),
           ([0.0, NAN], V, "nan"), ([], V, "empty"), (np.zeros((2, 3)), V, "2-d")),
    *cases(ndcsim.simulate, dict(arch=LIN, plant=PLANT, duration_s=0.01), "gains", ("a", T),
           ([1.0, NAN, 1.0], V, "nan"), ([1.0], V, "length1")),
    *cases(ndcsim.simulate, dict(arch=LIN, plant=PLANT, duration_s=0.01), "blowup", *POS),
    *cases(ndcsim.simulate, dict(arch=LIN, plant=PLANT, duration_s=0.01), "label", (3, T)),
    *cases(ndcsim.simulate_batch, dict(archs={"lin": LIN}, plant=PLANT, duration_s=0.01),
           "archs", (None, T), ([LIN], T, "list"), ({}, V, "empty"), ({"x": "y"}, T, "{str}")),
    *cases(ndcsim.simulate_batch, dict(archs={"lin": LIN}, plant=PLANT, duration_s=0.01),
           "levels", (None, T), ("a", T), ([NAN], V, "[nan]"), ([-0.1], V, "[-0.1]"),
           ([], V, "empty"), ({"a": "b"}, T, "{str}")),
    *cases(ndcsim.simulate_batch, dict(archs={"lin": LIN}, plant=PLANT, duration_s=0.01),
           "rng", ("x", T)),
    *cases(ndcsim.simulate_batch, dict(archs={"lin": LIN}, plant=PLANT, duration_s=0.01),
           "duration_s", ("1", T), (NAN, V), (-1.0, V)),
    *cases(ndcsim.spectral_feedback_db, dict(result=RUN, plant=PLANT, resolution_hz=10.0),
           "result", ("x", T), (None, T)),
    *cases(ndcsim.spectral_feedback_db, dict(result=RUN, plant=PLANT, resolution_hz=10.0),
           "plant", ("x", T), (G_2X1, V, "2x1"), (G_NAN, V, "nan-model")),
    *cases(ndcsim.spectral_feedback_db, dict(result=RUN, plant=PLANT, resolution_hz=10.0),
           "resolution_hz", *POS),
    *cases(RUN.spectrum, dict(signal="y"), "signal", ("z", V), (None, T), (1, T)),
    *cases(RUN.spectrum, dict(signal="y"), "resolution_hz", *POS),
    # ---------------------------------------------------------------- ndcref
    *cases(ndcref.reference_nlsys, dict(arch=LIN, plant=PLANT), "arch", ("x", T), (None, T)),
    *cases(ndcref.reference_nlsys, dict(arch=LIN, plant=PLANT), "plant", ("x", T),
           (G_NAN, V, "nan-model")),
    *cases(ndcref.reference_nlsys, dict(arch=LIN, plant=PLANT), "fs", *POS),
    *cases(ndcref.reference_nlsys, dict(arch=LIN, plant=PLANT), "gains", ("a", T),
           ([1.0, NAN, 1.0], V, "nan"), ([1.0], V, "length1")),
    *cases(ndcref.reference_simulation, dict(arch=LIN, plant=PLANT, d=np.zeros(5)), "arch",
           ("x", T)),
    *cases(ndcref.reference_simulation, dict(arch=LIN, plant=PLANT, d=np.zeros(5)), "d",
           ("a", T), (None, T), ([0.0, NAN], V, "nan"), ([], V, "empty"),
           (np.zeros((2, 3)), V, "2-d")),
    *cases(ndcref.reference_simulation, dict(arch=LIN, plant=PLANT, d=np.zeros(5)), "fs",
           ("1", T), (NAN, V), (-1.0, V)),
    *cases(ndcref.reference_simulation, dict(arch=LIN, plant=PLANT, d=np.zeros(5)), "gains",
           ([1.0, NAN, 1.0], V, "nan")),
    *cases(ndcref.reference_simulation, dict(arch=LIN, plant=PLANT, d=np.zeros(5)), "method",
           ("euler", V), (None, V), (1, V)),
    # ---------------------------------------------------------------- popov
    *cases(popov.popov_criterion, dict(G=G3, k=6.0), "G", *LTI_SISO,
           (ct.tf([1], [1, -1]), V, "unstable"), (ct.tf([1, 1], [1, 2]), V, "not-strictly-proper")),
    *cases(popov.popov_criterion, dict(G=G3, k=6.0), "k", *POS),
    *cases(popov.popov_criterion, dict(G=G3, k=6.0), "omega", ("a", T), ([1.0, NAN], V, "nan"),
           ([2.0, 1.0], V, "decreasing"), ([], V, "empty")),
    *cases(popov.critical_frequencies, dict(G=G3), "G", *LTI_SISO),
]

# Public callables of the room without a case, and why.
EXEMPT = {
    "absstab.CircleCriterionResult": "result container, built by circle_criterion_mimo",
    "absstab.CircleCriterionResult.plot": "plotting-only method of a result (ax only)",
    "absstab.CircleCriterionResult.plot_min_eig": "plotting-only method of a result (ax only)",
    "absstab.SisoCircleResult": "result container, built by circle_criterion",
    "absstab.SisoCircleResult.plot": "plotting-only method of a result (ax only)",
    "absstab.GridResolutionWarning": "warning class, no parameters",
    "domains.FiniteDomainResult": "result container, built by finite_domain",
    "architectures.Architecture": "abstract base (its methods are cases on a GDNDC)",
    "architectures.Architecture.blocks": "no user parameters",
    "architectures.Architecture.describe": "no user parameters",
    "charloci.NyquistCount": "result container, built by generalized_nyquist",
    "descfcn.LimitCycleResult": "result container, built by predict_limit_cycles",
    "limitcycle.LimitCycle": "result container, built by detect_limit_cycle",
    "loopshape.NyquistStableReport": "result container, built by is_nyquist_stable",
    "loopshape.GainMargins": "result container, built by gain_margins",
    "loopshape.LoopReport": "result container, built by loop_report",
    "loopshape.LoopReport.plot_nichols": "plotting-only method of a result (ax only)",
    "mechanism_kernel.KernelMechanism": "typing Protocol, no code",
    "mechanism_kernel.KernelMechanism.params_array": "Protocol stub (implemented elsewhere)",
    "mechanism_kernel.KernelMechanism.initial_state": "Protocol stub, no parameters",
    **{f"mechanism_kernel.{n}": "numba kernel on plain arrays, called per sample by the "
       "simulator after simulate() validated its inputs" for n in (
           "state_size", "mech_output", "mech_step_inplace", "mech_step_buffered",
           "mech_step", "mech_run")},
    "ndcsim.Bank": "result container, built by discretize_bank",
    "ndcsim.Result": "result container, built by simulate",
    "ndcsim.Result.limit_cycle": "forwards its keywords to detect_limit_cycle (cases there)",
    "ndcsim.Result.plot": "plotting-only method of a result (ax and line keywords)",
    "ndcsim.Result.plot_spectrum": "plotting-only method of a result (signal: see spectrum)",
    "popov.PopovResult": "result container, built by popov_criterion",
    "popov.PopovResult.plot": "plotting-only method of a result (ax only)",
    "stabplots.plot_characteristic_loci": "plotting-only; takes only a result object",
    "stabplots.plot_circle": "plotting-only; takes only a result object",
    "stabplots.plot_min_eigenvalue": "plotting-only; takes only a result object",
    "stabplots.plot_popov": "plotting-only; takes only a result object",
}

#: modules of ndclab/nonlinear that are not this table's (new today, owned elsewhere)
NOT_OWNED = {"ndccompare"}


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id(), marks=c.marks) for c in TABLE])
def test_bad_input_raises_a_named_error(case: Case):
    with pytest.raises(case.exc, match=case.regex()) as info:
        case.call(**{case.param: case.bad})
    assert type(info.value) in (ValueError, TypeError), type(info.value)


def _valid_calls() -> dict[str, Case]:
    out: dict[str, Case] = {}
    for c in TABLE:
        out.setdefault(f"{c.key()}({sorted(c.valid)})", c)
    return out


@pytest.mark.parametrize("name", sorted(_valid_calls()))
def test_valid_calls_succeed(name: str):
    _valid_calls()[name].call()


def test_every_public_callable_is_covered():
    mods = [(info.name, importlib.import_module(f"ndclab.nonlinear.{info.name}"))
            for info in pkgutil.iter_modules(nl.__path__)
            if not info.name.startswith("_") and info.name not in NOT_OWNED]
    public = public_callables(mods, defined_here=True, methods="functions")
    check_covered(public, {c.key() for c in TABLE}, EXEMPT)


def test_every_case_names_its_parameter():
    for c in TABLE:
        name = c.param.lstrip("*")
        assert re.escape(name) in c.regex(), c.id()
        params = inspect.signature(c.func).parameters
        assert name in params or any(p.kind is p.VAR_KEYWORD for p in params.values()), c.id()
