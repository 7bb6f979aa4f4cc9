"""Argument checks shared by the course modules (messages name the parameter and its value)."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

__all__ = ["array", "flag", "integer", "notebook", "path", "real", "text", "unit"]

_REAL = (int, float, np.integer, np.floating)


def _show(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def real(value: object, name: str, sign: str = "", *, inf_ok: bool = False) -> float:
    """Return `value` as a float after checking it is a real number (not a bool) and finite.

    ``+inf`` passes too if `inf_ok`; `sign` ``"positive"`` asks ``> 0``, ``"non-negative"``
    asks ``>= 0``.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value[()]
    if isinstance(value, bool) or not isinstance(value, _REAL):
        raise TypeError(f"{name}={_show(value)} must be a real number")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not (inf_ok and v > 0)):
        raise ValueError(f"{name}={value!r} must be {sign + ' and ' if sign else ''}finite")
    if (sign == "positive" and v <= 0) or (sign == "non-negative" and v < 0):
        raise ValueError(f"{name}={value!r} must be {sign}")
    return v


def integer(value: object, name: str, low: int | None = None, high: int | None = None) -> int:
    """Return `value` as an int after checking it is an int (not a bool) in ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{name}={_show(value)} must be an int")
    if (low is not None and value < low) or (high is not None and value > high):
        span = f">= {low}" if high is None else f"<= {high}" if low is None else \
            f"in {low}..{high}"
        raise ValueError(f"{name}={value!r} must be {span}")
    return int(value)


def flag(value: object, name: str) -> bool:
    """Return `value` as a bool after checking it is True or False."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name}={_show(value)} must be True or False")
    return bool(value)


def array(value: object, name: str) -> np.ndarray:
    """Return `value` as a finite float array (TypeError for strings, None and objects)."""
    try:
        kind = np.asarray(value).dtype.kind
    except ValueError:  # ragged nesting
        raise ValueError(f"{name}={_show(value)} is not a rectangular array") from None
    if kind not in "biuf":
        raise TypeError(f"{name}={_show(value)} must be an array of real numbers")
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}={_show(value)} must be finite")
    return a


def text(value: object, name: str, *, blank_ok: bool = True) -> str:
    """Return `value` after checking it is a str (and not blank unless `blank_ok`)."""
    if not isinstance(value, str):
        raise TypeError(f"{name}={_show(value)} must be a str")
    if not blank_ok and not value.strip():
        raise ValueError(f"{name}={value!r} must not be blank")
    return value


def unit(value: object, name: str = "unit") -> int | None:
    """Return `value` after checking it is None or a non-negative int (a unit's seed)."""
    return None if value is None else integer(value, name, 0)


def path(value: object, name: str) -> Path:
    """Return `value` as a Path after checking it is a str or an os.PathLike."""
    if not isinstance(value, str | os.PathLike):
        raise TypeError(f"{name}={_show(value)} must be a path (str or pathlib.Path)")
    return Path(value)


def notebook(value: object, name: str = "nb") -> object:
    """Return `value` after checking it is an nbformat NotebookNode with cells."""
    from nbformat import NotebookNode

    if not isinstance(value, NotebookNode) or "cells" not in value:
        raise TypeError(f"{name} must be an nbformat NotebookNode, got {type(value).__name__}")
    return value
