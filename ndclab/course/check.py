"""Answer checks: feedback on a student's own numbers, for their own virtual unit."""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ndclab import validate
from ndclab.course import _checks
from ndclab.course.answers import entry, factor, judge, rel
from ndclab.linear import design, statefb
from ndclab.rig import Rig
from ndclab.rig.ecp205 import PlantParams

__all__ = [
    "exercise",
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
_UNSET: Any = object()  # marks a quantity that was not passed (None: passed, not computed)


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
        what = self.direction
        if what in ("too high", "too low", "off"):
            what += f" (tolerance {self.tolerance})"
        hint = textwrap.fill(f"Hint: {self.hint}", width=88, initial_indent="      ",
                             subsequent_indent="      ")
        return f"FAIL  {self.name}: {what}.\n{hint}"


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


def _relative(name: str, value: object, ref: float, rtol: float, hint: str) -> CheckResult:
    ok, message = judge(name, value, ref, rel(rtol))
    return CheckResult(name, ok, "ok" if ok else message, f"{100 * rtol:.0f} %", hint)


def _params(unit: int | None, config: int, inertia: str = "nominal") -> PlantParams:
    _checks.unit(unit)
    return Rig(config=config, inertia=inertia, unit=unit).params


def identified_parameters(*, unit: int | None = None, J1: float | None = _UNSET,
                          J2: float | None = _UNSET, k1: float | None = _UNSET,
                          c1: float | None = _UNSET, c2: float | None = _UNSET,
                          khw: float | None = _UNSET) -> CheckReport:
    """Check identified Plant #2 parameters (§6.1i) against the student's own unit.

    Pass only the quantities you want checked; one passed as None (not computed yet) fails
    with a note.

    Parameters
    ----------
    unit : int or None
        The student's apparatus: an int seeds an individual virtual unit (as
        ``Rig(unit=...)``); None is the manual's apparatus.
    J1, J2 : float or None
        Identified inertias of disks 1 and 2 (kg·m²); checked within 5 %.
    k1 : float or None
        Identified torsional stiffness between disks 1 and 2 (N·m/rad); checked within 5 %.
    c1, c2 : float or None
        Identified viscous friction coefficients of disks 1 and 2 (N·m·s/rad); pass when
        within a factor of 0.5 to 4 of the unit's viscous value (Coulomb friction inflates the
        apparent damping).
    khw : float or None
        Identified hardware gain (``theta_counts / u = khw / (J s^2)``, u in controller
        units); checked within 5 %.

    Returns
    -------
    CheckReport
        One result per quantity given, in the order J1, J2, k1, c1, c2, khw.

    Raises
    ------
    ValueError
        If no quantity is given.

    Examples
    --------
    >>> print(identified_parameters(J1=0.0108, k1=1.37))
    PASS  J1: within 5 %
    PASS  k1: within 5 %
    """
    p = _params(unit, 2)
    given = {"J1": J1, "J2": J2, "k1": k1, "c1": c1, "c2": c2, "khw": khw}
    given = {k: v for k, v in given.items() if v is not _UNSET}
    if not given:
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
        ref = getattr(p, name)
        if name.startswith("c"):
            lo, hi = C_RANGE
            ok, message = judge(name, v, ref, factor(1 / lo, hi))
            results.append(CheckResult(
                name, ok, "ok" if ok else message, "a factor of 2 low to 4 high",
                "c = 2 zeta wn J from the logarithmic decrement over several cycles; "
                "Coulomb friction makes it larger at small amplitude."))
        else:
            tol = TOLERANCES["khw" if name == "khw" else name[0]]
            results.append(_relative(name, v, ref, tol, hints[name]))
    return CheckReport(tuple(results))


def pd_gains(kp: float, kd: float, *, wn_hz: float, zeta: float, unit: int | None = None,
             inertia: str = "nominal") -> CheckReport:
    """Check PD gains chosen for a rigid body (Plant #1) to reach ``wn_hz``, ``zeta`` (§6.2i).

    Parameters
    ----------
    kp : float
        The student's proportional gain (controller units per count); checked within 5 %.
    kd : float
        The student's derivative gain (controller units per count/s); checked within 5 %.
    wn_hz : float
        Target closed-loop natural frequency (Hz).
    zeta : float
        Target closed-loop damping ratio.
    unit : int or None
        The student's apparatus: an int seeds an individual virtual unit (as
        ``Rig(unit=...)``); None is the manual's apparatus.
    inertia : str
        Payload of the rigid body, ``"nominal"``, ``"half"`` or ``"double"`` (§6.9i).

    Returns
    -------
    CheckReport
        Results for ``kp`` and ``kd``.

    Examples
    --------
    >>> print(pd_gains(0.10, 0.016, wn_hz=2.0, zeta=1.0))
    PASS  kp: within 5 %
    PASS  kd: within 5 %
    """
    validate.real(wn_hz, "wn_hz", ">0")
    validate.real(zeta, "zeta", ">=0")
    p = _params(unit, 1, inertia)
    ref = design.pd_gains(wn_hz, zeta, J=p.J1, khw=p.khw)
    hint = "kp khw is a spring and kd khw a damper: wn^2 = kp khw / J, 2 zeta wn = kd khw / J."
    tol = TOLERANCES["gain"]
    return CheckReport((_relative("kp", kp, ref.kp, tol, hint),
                        _relative("kd", kd, ref.kd, tol, hint)))


def lqr_gain(K: ArrayLike, *, r: float = 1.0, Q: ArrayLike | None = None,
             unit: int | None = None) -> CheckReport:
    """Check an LQR gain for Plant #2 with control weight ``r`` (§6.7i, A.4i).

    ``Q`` defaults to weighting theta2 only, ``diag(0, 0, 1, 0)``.

    Parameters
    ----------
    K : array_like
        The student's state-feedback gain, 4 entries for the states
        ``[theta1, omega1, theta2, omega2]`` (counts, counts/s); checked within 2 % in
        vector norm.
    r : float
        Control weight of the LQR cost.
    Q : array_like or None
        4 x 4 state weight; None weights theta2 only, ``diag(0, 0, 1, 0)``.
    unit : int or None
        The student's apparatus: an int seeds an individual virtual unit (as
        ``Rig(unit=...)``); None is the manual's apparatus.

    Returns
    -------
    CheckReport
        One result, for ``K``.

    Raises
    ------
    ValueError
        If `K` does not have 4 entries.

    Examples
    --------
    >>> print(lqr_gain([0.717, 0.0294, 0.283, 0.0847], r=1.0))
    PASS  K: within 2 % (vector norm)
    """
    validate.real(r, "r", ">0")
    Q = np.diag([0.0, 0.0, 1.0, 0.0]) if Q is None else validate.array(Q, "Q")
    ref = statefb.lqr_family(_params(unit, 2), Q, [r]).gains[0]
    ok, message = judge("K", K, ref, rel(TOLERANCES["lqr"], shape=(4,)))
    return CheckReport((CheckResult("K", ok, "ok" if ok else message, "2 % (vector norm)",
                                    "use control.lqr on the J, c, k state-space model with "
                                    "states [theta1, omega1, theta2, omega2] in counts."),))


def notch_zeros(zeros_rad_s: ArrayLike, *, Kv: float = 0.01,
                unit: int | None = None) -> CheckReport:
    """Check the notch zeros (rad/s) placed on the lightly damped rate-feedback roots (§6.5i).

    Parameters
    ----------
    zeros_rad_s : array_like
        One complex-conjugate pair of notch zeros (rad/s); checked within 3 % of the root
        magnitude.
    Kv : float
        Collocated rate-feedback gain (s/count) that closed the inner loop (A.2i: 0.01).
    unit : int or None
        The student's apparatus: an int seeds an individual virtual unit (as
        ``Rig(unit=...)``); None is the manual's apparatus.

    Returns
    -------
    CheckReport
        One result, for the pair.

    Raises
    ------
    ValueError
        If `zeros_rad_s` does not hold exactly two values.

    Examples
    --------
    >>> print(notch_zeros([-2.79 + 13.80j, -2.79 - 13.80j]))
    PASS  notch zeros: within 3 % of the root magnitude
    """
    hint = ("the zeros go on the lightly damped roots of D(s) + Kv s khw N1(s), the loop "
            "closed by the collocated rate feedback.")
    try:
        z = np.sort_complex(np.asarray(zeros_rad_s, dtype=complex).ravel())
    except (TypeError, ValueError):
        z = None
    if z is None or z.shape != (2,) or not np.all(np.isfinite(z)):
        return CheckReport((CheckResult(
            "notch zeros", False, "zeros_rad_s must be one complex-conjugate pair of finite "
            f"numbers (rad/s), got {zeros_rad_s!r}"[:150], "3 % of the root magnitude", hint),))
    ref = np.sort_complex(design.rate_feedback_notch(_params(unit, 2), Kv=Kv).lightly_damped)
    err = np.max(np.abs(z - ref)) / np.abs(ref[0])
    tol = TOLERANCES["notch"]
    ok = err <= tol
    direction = "ok" if ok else ("close, but not within 3 %" if err <= 2 * tol else
                                 "too high" if abs(z[0]) > abs(ref[0]) else "too low")
    return CheckReport((CheckResult(
        "notch zeros", ok, direction, "3 % of the root magnitude",
        hint),))


def ndc_thresholds(limits: ArrayLike, *, eps1: float = 0.04,
                   actuator_limit: float = 0.2) -> CheckReport:
    """Check PLR saturation limits u11 > u12 > ... > u1m > 0, inside U1 (paper Eq. 13).

    Parameters
    ----------
    limits : array_like
        The student's saturation limits u11, ..., u1m (V), in the order of the PLR stages.
    eps1 : float
        Width of the input domain U1 (V); every limit must lie below it.
    actuator_limit : float
        Actuator limit (V); every limit must lie below it.

    Returns
    -------
    CheckReport
        One result; its hint lists every rule broken.

    Raises
    ------
    ValueError
        If `limits` is empty.

    Examples
    --------
    >>> print(ndc_thresholds([0.014, 0.012, 0.005, 0.003]))
    PASS  thresholds: within the rules of Eq. (13)
    """
    validate.real(eps1, "eps1", ">0")
    validate.real(actuator_limit, "actuator_limit", ">0")
    try:
        u = np.asarray(limits, dtype=float).ravel()
    except (TypeError, ValueError):
        u = np.array([np.nan])
    if u.size == 0 or not np.all(np.isfinite(u)):
        return CheckReport((CheckResult(
            "thresholds", False, "limits must be one or more finite numbers (V), got "
            f"{limits!r}"[:150], "the rules of Eq. (13)", "give u11 > u12 > ... > 0 in volts"),))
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

    Parameters
    ----------
    domain : float
        The student's finite domain (V): the largest ``|u|`` for which the saturation stays in
        the sector; checked within 2 % of ``limit / kmin``.
    limit : float
        Saturation limit b (V), positive.
    kmin : float
        Lower slope of the sector, in (0, 1].

    Returns
    -------
    CheckReport
        One result, for the domain.

    Raises
    ------
    ValueError
        If `limit` is not positive or `kmin` is outside (0, 1].

    Examples
    --------
    >>> print(ndc_domain(0.0061, limit=0.0055, kmin=0.9))
    PASS  domain: within 2 %
    """
    validate.real(limit, "limit")
    validate.real(kmin, "kmin")
    if not (limit > 0 and 0 < kmin <= 1):
        raise ValueError(f"{limit=} must be positive and {kmin=} in (0, 1]")
    return CheckReport((_relative(
        "domain", domain, limit / kmin, 0.02,
        "a saturation with limit b stays above the line kmin*u up to |u| = b / kmin."),))


def exercise(exercise_id: str, *, unit: int | None = None, **answers: Any) -> CheckReport:
    """Check the answers of graded exercise `exercise_id` for the student's unit.

    The reference values are computed for `unit` from its own physics by the exercise's
    function in :mod:`ndclab.course.answers`; the report says pass, close, too high or too
    low, never the value.

    Parameters
    ----------
    exercise_id : str
        The exercise, e.g. ``"2.1"`` (the number in the cell's ``# Exercise 2.1:`` line).
    unit : int or None
        The student's apparatus (``UNIT`` in the notebook).
    **answers : object
        The student's values, by the names the exercise asks for.

    Returns
    -------
    CheckReport
        One result per answer of the exercise; answers not given fail.

    Raises
    ------
    ValueError
        If `exercise_id` is unknown.
    TypeError
        If an answer name is not one of the exercise's.
    """
    validate.text(exercise_id, "exercise_id")
    _checks.unit(unit)
    try:
        ex = entry(exercise_id)
    except ValueError:
        raise ValueError(f"{exercise_id=} is not a known exercise") from None
    unknown = sorted(set(answers) - set(ex.tolerances))
    if unknown:
        raise TypeError(f"exercise {exercise_id} has no answer {unknown}; its answers are "
                        f"{sorted(ex.tolerances)}")
    ref = ex.reference(unit)
    results = []
    for name, tol in ex.tolerances.items():
        if name not in answers:
            results.append(CheckResult(name, False, "not given", tol.describe(), ex.hint))
            continue
        ok, message = judge(name, answers[name], ref[name], tol)
        results.append(CheckResult(name, ok, "ok" if ok else message, tol.describe(), ex.hint))
    return CheckReport(tuple(results))

