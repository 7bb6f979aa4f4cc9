"""Answer checks: feedback on a student's own numbers, for their own virtual unit."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ndclab.linear import design
from ndclab.rig import Rig
from ndclab.rig.ecp205 import PlantParams

__all__ = [
    "CheckReport",
    "CheckResult",
    "identified_parameters",
    "lqr_gain",
    "ndc_domain",
    "ndc_thresholds",
    "notch_zeros",
    "pd_gains",
]

#: Relative tolerances. J, k and khw follow from frequencies that a free-decay record gives to
#: about 1 %, so 5 % leaves room for peak picking on quantized data. Damping is only an order
#: of magnitude: Coulomb friction makes the apparent viscous coefficient amplitude dependent
#: (ECP manual §6.1i), so c passes within a factor of [0.5, 4] of the viscous value.
TOLERANCES = {"J": 0.05, "k": 0.05, "khw": 0.05, "gain": 0.05, "lqr": 0.02, "notch": 0.03}
C_RANGE = (0.5, 4.0)


@dataclass(frozen=True)
class CheckResult:
    """The verdict on one number. It never holds the reference value.

    Attributes
    ----------
    name : str
        The quantity checked.
    passed : bool
        Whether the student's number is within tolerance.
    direction : str
        ``"ok"``, ``"too high"`` or ``"too low"``.
    tolerance : str
        The tolerance, in words.
    hint : str
        What to look at when the check fails.
    """

    name: str
    passed: bool
    direction: str
    tolerance: str
    hint: str

    def __str__(self) -> str:
        if self.passed:
            return f"PASS  {self.name}: within {self.tolerance}"
        return (f"FAIL  {self.name}: {self.direction} (tolerance {self.tolerance}). "
                f"Hint: {self.hint}")


@dataclass(frozen=True)
class CheckReport:
    """Several checks at once.

    Attributes
    ----------
    results : tuple of CheckResult
        One result per quantity given.
    """

    results: tuple[CheckResult, ...]

    @property
    def passed(self) -> bool:
        """True when every check passed."""
        return all(r.passed for r in self.results)

    def __str__(self) -> str:
        return "\n".join(str(r) for r in self.results)

    def _repr_pretty_(self, p, cycle) -> None:  # IPython display without the values
        p.text(str(self))


def _value(name: str, value: float) -> float:
    v = float(value)
    if not np.isfinite(v):
        raise ValueError(f"{name}={value!r} must be a finite number")
    return v


def _relative(name: str, value: float, ref: float, rtol: float, hint: str) -> CheckResult:
    v = _value(name, value)
    rel = (v - ref) / abs(ref)
    ok = abs(rel) <= rtol
    direction = "ok" if ok else ("too high" if rel > 0 else "too low")
    return CheckResult(name, ok, direction, f"{100 * rtol:.0f} %", hint)


def _params(unit: int | None, config: int, inertia: str = "nominal") -> PlantParams:
    return Rig(config=config, inertia=inertia, unit=unit).params


def identified_parameters(*, unit: int | None = None, J1: float | None = None,
                          J2: float | None = None, k1: float | None = None,
                          c1: float | None = None, c2: float | None = None,
                          khw: float | None = None) -> CheckReport:
    """Check identified Plant #2 parameters (§6.1i) against the student's own unit.

    Pass only the quantities you want checked.

    Examples
    --------
    >>> print(identified_parameters(J1=0.0108, k1=1.37))
    PASS  J1: within 5 %
    PASS  k1: within 5 %
    """
    p = _params(unit, 2)
    given = {"J1": J1, "J2": J2, "k1": k1, "c1": c1, "c2": c2, "khw": khw}
    if all(v is None for v in given.values()):
        raise ValueError("give at least one of J1, J2, k1, c1, c2, khw")
    hints = {
        "J1": "J follows from the drop of the natural frequency when the known brass-weight "
              "inertia is added: J = Jw wn_w^2 / (wn^2 - wn_w^2).",
        "J2": "use the upper-disk test, with the lower disk clamped.",
        "k1": "k = J wn^2, with wn from the damped frequency and the log decrement.",
        "khw": "fit theta = khw u t^2 / (2 J) to the open-loop step of the rigid body, with "
               "u in controller units (not volts).",
    }
    results = []
    for name, v in given.items():
        if v is None:
            continue
        ref = getattr(p, name)
        if name.startswith("c"):
            lo, hi = C_RANGE
            val = _value(name, v)
            ok = lo * ref <= val <= hi * ref
            direction = "ok" if ok else ("too high" if val > hi * ref else "too low")
            results.append(CheckResult(
                name, ok, direction, "a factor of 2 low to 4 high",
                "c = 2 zeta wn J from the logarithmic decrement over several cycles; "
                "Coulomb friction makes it larger at small amplitude."))
        else:
            tol = TOLERANCES["khw" if name == "khw" else name[0]]
            results.append(_relative(name, v, ref, tol, hints[name]))
    return CheckReport(tuple(results))


def pd_gains(kp: float, kd: float, *, wn_hz: float, zeta: float, unit: int | None = None,
             inertia: str = "nominal") -> CheckReport:
    """Check PD gains chosen for a rigid body (Plant #1) to reach ``wn_hz``, ``zeta`` (§6.2i).

    Examples
    --------
    >>> print(pd_gains(0.10, 0.016, wn_hz=2.0, zeta=1.0))
    PASS  kp: within 5 %
    PASS  kd: within 5 %
    """
    p = _params(unit, 1, inertia)
    ref = design.pd_gains(wn_hz, zeta, J=p.J1, khw=p.khw)
    hint = "kp khw is a spring and kd khw a damper: wn^2 = kp khw / J, 2 zeta wn = kd khw / J."
    tol = TOLERANCES["gain"]
    return CheckReport((_relative("kp", kp, ref.kp, tol, hint),
                        _relative("kd", kd, ref.kd, tol, hint)))


def lqr_gain(K, *, r: float = 1.0, Q=None, unit: int | None = None) -> CheckReport:
    """Check an LQR gain for Plant #2 with control weight ``r`` (§6.7i, A.4i).

    ``Q`` defaults to weighting theta2 only, ``diag(0, 0, 1, 0)``.

    Examples
    --------
    >>> print(lqr_gain([0.717, 0.0294, 0.283, 0.0847], r=1.0))
    PASS  K: within 2 % (vector norm)
    """
    K = np.asarray(K, dtype=float).ravel()
    if K.shape != (4,):
        raise ValueError(f"K must have 4 entries (Plant #2 states), got shape {K.shape}")
    Q = np.diag([0.0, 0.0, 1.0, 0.0]) if Q is None else np.asarray(Q, dtype=float)
    ref = design.lqr_family(_params(unit, 2), Q, [r]).gains[0]
    rel = np.linalg.norm(K - ref) / np.linalg.norm(ref)
    ok = rel <= TOLERANCES["lqr"]
    direction = "ok" if ok else ("too high" if np.linalg.norm(K) > np.linalg.norm(ref)
                                 else "too low")
    return CheckReport((CheckResult("K", ok, direction, "2 % (vector norm)",
                                    "use control.lqr on the J, c, k state-space model with "
                                    "states [theta1, omega1, theta2, omega2] in counts."),))


def notch_zeros(zeros_rad_s, *, Kv: float = 0.01, unit: int | None = None) -> CheckReport:
    """Check the notch zeros (rad/s) placed on the lightly damped rate-feedback roots (§6.5i).

    Examples
    --------
    >>> print(notch_zeros([-2.79 + 13.80j, -2.79 - 13.80j]))
    PASS  notch zeros: within 3 % of the root magnitude
    """
    z = np.sort_complex(np.asarray(zeros_rad_s, dtype=complex).ravel())
    if z.shape != (2,):
        raise ValueError(f"zeros_rad_s must hold one complex pair, got shape {z.shape}")
    ref = np.sort_complex(design.rate_feedback_notch(_params(unit, 2), Kv=Kv).lightly_damped)
    rel = np.max(np.abs(z - ref)) / np.abs(ref[0])
    ok = rel <= TOLERANCES["notch"]
    direction = "ok" if ok else ("too high" if abs(z[0]) > abs(ref[0]) else "too low")
    return CheckReport((CheckResult(
        "notch zeros", ok, direction, "3 % of the root magnitude",
        "the zeros go on the lightly damped roots of D(s) + Kv s khw N1(s), the loop "
        "closed by the collocated rate feedback."),))


def ndc_thresholds(limits, *, eps1: float = 0.04, actuator_limit: float = 0.2) -> CheckReport:
    """Check PLR saturation limits u11 > u12 > ... > u1m > 0, inside U1 (paper Eq. 13).

    Examples
    --------
    >>> print(ndc_thresholds([0.014, 0.012, 0.005, 0.003]))
    PASS  thresholds: within the rules of Eq. (13)
    """
    u = np.asarray(limits, dtype=float).ravel()
    if u.size == 0:
        raise ValueError("limits must hold at least one threshold")
    problems = []
    if np.any(u <= 0):
        problems.append("every threshold must be positive")
    if np.any(np.diff(u) >= 0):
        problems.append("thresholds must decrease strictly: u11 > u12 > ... > u1m")
    if np.any(u >= eps1):
        problems.append(f"thresholds must lie in U1, below eps1 = {eps1:g} V")
    if np.any(u >= actuator_limit):
        problems.append("thresholds must be below the actuator limit")
    ok = not problems
    return CheckReport((CheckResult("thresholds", ok, "ok" if ok else "out of order or range",
                                    "the rules of Eq. (13)", "; ".join(problems) or "-"),))


def ndc_domain(domain: float, *, limit: float, kmin: float) -> CheckReport:
    """Check a finite domain of absolute stability: saturation ``limit`` over sector ``kmin``.

    Examples
    --------
    >>> print(ndc_domain(0.0061, limit=0.0055, kmin=0.9))
    PASS  domain: within 2 %
    """
    if limit <= 0 or not 0 < kmin <= 1:
        raise ValueError(f"{limit=} must be positive and {kmin=} in (0, 1]")
    return CheckReport((_relative(
        "domain", domain, limit / kmin, 0.02,
        "a saturation with limit b stays above the line kmin*u up to |u| = b / kmin."),))
