"""The reference answers of the graded exercises, computed for any unit, and their tolerances.

Each exercise ``"N.n"`` of the labs registers a function of the unit that returns the true
values of its answers (from the unit's own physics: ``Rig(unit=...)``), with one
:class:`Tolerance` per answer::

    @answer("2.1", kp=rel(0.05), kd=rel(0.05),
            hint="wn^2 = kp khw / J and 2 zeta wn = kd khw / J")
    def _pd_gains(unit):
        p = Rig(config=1, unit=unit).params
        g = design.pd_gains(2.0, 1.0, J=p.J1, khw=p.khw)
        return {"kp": g.kp, "kd": g.kd}

``ndl.check.exercise("2.1", kp=kp, kd=kd, unit=UNIT)`` then grades a student's numbers without
showing the reference. The functions live in the ``labNN`` modules of this package.
"""

from __future__ import annotations

import importlib
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ndclab import validate

__all__ = ["Tolerance", "REGISTRY", "Entry", "answer", "choice", "entry", "judge", "rel",
           "absolute", "factor"]


@dataclass(frozen=True)
class Tolerance:
    """How close an answer must be to the reference.

    Attributes
    ----------
    kind : str
        ``"rel"`` (relative, vector norm for arrays), ``"abs"`` (absolute), ``"factor"``
        (within ``[ref / lo, ref * hi]``) or ``"choice"`` (one of a set of words, exact).
    value : float
        The tolerance (``rel``: fraction, ``abs``: in the answer's unit, ``factor``: lo).
    high : float
        Upper factor of ``"factor"`` (unused otherwise).
    shape : tuple of int or None
        Required shape of an array answer (None: a scalar).
    words : tuple of str
        The accepted words of a ``"choice"`` answer.
    """

    kind: str
    value: float = 0.0
    high: float = 0.0
    shape: tuple[int, ...] | None = None
    words: tuple[str, ...] = ()

    def describe(self) -> str:
        """Return the tolerance in words, e.g. ``"5 %"``."""
        if self.kind == "rel":
            return f"{100 * self.value:g} %" + (" (vector norm)" if self.shape else "")
        if self.kind == "abs":
            return f"±{self.value:g}"
        if self.kind == "factor":
            return f"a factor of {self.value:g} low to {self.high:g} high"
        return "one of " + ", ".join(repr(w) for w in self.words)


def _shape(shape: object) -> tuple[int, ...] | None:
    if shape is not None and not isinstance(shape, tuple):
        raise TypeError(f"shape={shape!r} must be a tuple of ints or None")
    for n in shape or ():
        validate.integer(n, "shape item", 1)
    return shape


def rel(tol: float, shape: tuple[int, ...] | None = None) -> Tolerance:
    """Return a relative tolerance (a fraction; arrays: relative error of the vector norm)."""
    return Tolerance("rel", validate.real(tol, "tol", ">0"), shape=_shape(shape))


def absolute(tol: float, shape: tuple[int, ...] | None = None) -> Tolerance:
    """Return an absolute tolerance, in the answer's own unit."""
    return Tolerance("abs", validate.real(tol, "tol", ">0"), shape=_shape(shape))


def factor(low: float, high: float) -> Tolerance:
    """Return a tolerance by factors: pass within ``[ref / low, ref * high]``."""
    return Tolerance("factor", validate.real(low, "low", ">0"),
                     validate.real(high, "high", ">0"))


def choice(*words: str) -> Tolerance:
    """Return an exact-word answer (case and surrounding spaces ignored)."""
    if not words:
        raise ValueError("words must name at least one accepted word")
    for w in words:
        validate.text(w, "words item")
    return Tolerance("choice", words=tuple(w.lower() for w in words))


@dataclass(frozen=True)
class Entry:
    """One registered exercise.

    Attributes
    ----------
    id : str
        Exercise id ``"N.n"``.
    tolerances : dict
        ``{answer name: Tolerance}``.
    reference : callable
        ``reference(unit) -> {answer name: value}``.
    hint : str
        What to look at when an answer fails.
    """

    id: str
    tolerances: dict[str, Tolerance]
    reference: Callable[[int | None], dict[str, Any]]
    hint: str


REGISTRY: dict[str, Entry] = {}


def answer(ex_id: str, *, hint: str = "", **tolerances: Tolerance) -> Callable:
    """Register the reference function of exercise `ex_id` (a decorator).

    Parameters
    ----------
    ex_id : str
        Exercise id ``"N.n"``.
    hint : str
        Shown with a failing answer.
    **tolerances : Tolerance
        One per answer name.

    Returns
    -------
    callable
        The decorator; it returns the function unchanged.
    """
    validate.text(ex_id, "ex_id")
    if not re.fullmatch(r"\d+\.\d+", ex_id):
        raise ValueError(f"{ex_id=} must be 'N.n', e.g. '2.1'")
    validate.text(hint, "hint")
    for name, tol in tolerances.items():
        if not isinstance(tol, Tolerance):
            raise TypeError(f"{name}={tol!r} must be a Tolerance (rel, absolute, factor, choice)")

    def register(fn: Callable[[int | None], dict[str, Any]]) -> Callable:
        if ex_id in REGISTRY:
            raise ValueError(f"exercise {ex_id} is registered twice")
        REGISTRY[ex_id] = Entry(ex_id, dict(tolerances), fn, hint)
        return fn
    return register


def entry(ex_id: str) -> Entry:
    """Return the registered exercise `ex_id` (importing its lab's module on first use).

    Parameters
    ----------
    ex_id : str
        Exercise id ``"N.n"``.

    Returns
    -------
    Entry
        The registry entry.

    Raises
    ------
    ValueError
        If no lab registers `ex_id`.
    """
    validate.text(ex_id, "ex_id")
    if ex_id not in REGISTRY:
        lab = str(ex_id).split(".")[0]
        try:
            importlib.import_module(f"ndclab.course.answers.lab{int(lab):02d}")
        except (ModuleNotFoundError, ValueError):
            pass
    if ex_id not in REGISTRY:
        raise ValueError(f"{ex_id=} is not a known exercise")
    return REGISTRY[ex_id]


def _as_number(value: Any) -> tuple[float | None, str]:
    if value is None:
        return None, "is not assigned yet (None): assign your number"
    if isinstance(value, bool) or isinstance(value, str | bytes):
        return None, f"must be a number, got {type(value).__name__} {value!r}"[:120]
    try:
        v = float(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        return None, f"must be a single number, got {type(value).__name__}"
    if not math.isfinite(v):
        return None, f"must be a finite number, got {v}"
    return v, ""


def _as_array(value: Any, shape: tuple[int, ...]) -> tuple[np.ndarray | None, str]:
    if value is None:
        return None, "is not assigned yet (None): assign your numbers"
    if isinstance(value, str | bytes | bool):
        return None, f"must be {shape} numbers, got {type(value).__name__}"
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None, f"must be an array of {shape} numbers, got {type(value).__name__}"
    if a.size != int(np.prod(shape)):
        return None, f"must have {int(np.prod(shape))} entries (shape {shape}), got {a.size}"
    if not np.all(np.isfinite(a)):
        return None, "must hold finite numbers only (found NaN or inf)"
    return a.reshape(shape), ""


def judge(name: str, value: Any, ref: Any, tol: Tolerance) -> tuple[bool, str]:
    """Judge one answer against its reference; the message never shows the reference.

    Within the tolerance: pass. Within twice the tolerance: "close" (no direction), so that
    repeated guessing does not home in on the value. Beyond: "too high" / "too low".

    Parameters
    ----------
    name : str
        Answer name (for the message).
    value : object
        The student's answer.
    ref : object
        The reference value.
    tol : Tolerance
        The tolerance.

    Returns
    -------
    tuple
        ``(passed, message)``.

    Examples
    --------
    >>> judge("kp", 0.103, 0.1, rel(0.05))
    (True, 'within 5 %')
    >>> judge("kp", 0.108, 0.1, rel(0.05))
    (False, 'close, but not within 5 %')
    >>> judge("kp", None, 0.1, rel(0.05))
    (False, 'is not assigned yet (None): assign your number')
    """
    validate.text(name, "name")
    if not isinstance(tol, Tolerance):
        raise TypeError(f"tol={tol!r} must be a Tolerance")
    if tol.kind == "choice":
        if not isinstance(value, str):
            return False, f"must be one of the words {list(tol.words)}, got {value!r}"[:120]
        word = value.strip().lower()
        if word not in tol.words:
            return False, f"must be one of {list(tol.words)}, got {value!r}"[:120]
        return word == str(ref).lower(), "correct" if word == str(ref).lower() else "not right"
    if tol.shape is not None:
        v, problem = _as_array(value, tol.shape)
        r = np.asarray(ref, dtype=float).reshape(tol.shape)
        if v is None:
            return False, problem
        err = float(np.linalg.norm(v - r))
        scale = float(np.linalg.norm(r)) if tol.kind == "rel" else 1.0
        x, direction = err / scale, "off"
    else:
        v, problem = _as_number(value)
        if v is None:
            return False, problem
        r = float(ref)
        if tol.kind == "factor":
            if r / tol.value <= v <= r * tol.high:
                return True, f"within {tol.describe()}"
            return False, "too high" if v > r else "too low"
        x = abs(v - r) / (abs(r) if tol.kind == "rel" else 1.0)
        direction = "too high" if v > r else "too low"
    limit = tol.value
    if x <= limit:
        return True, f"within {tol.describe()}"
    if x <= 2 * limit:
        return False, f"close, but not within {tol.describe()}"
    return False, direction if tol.shape is None else f"off by more than {tol.describe()}"
