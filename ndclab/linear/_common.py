"""Argument checks and transfer-function construction shared by the design modules."""

from __future__ import annotations

import math

import control
import numpy as np

from ndclab.rig.ecp205 import PlantParams

__all__ = ["brief", "positive", "real", "nonnegative", "integer", "flag", "numeric", "check_params",
           "tf"]


def positive(value: float, name: str) -> float:
    """Return `value` as a float after checking it is a positive, finite real number."""
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value[()]  # a 0-d real array counts as a number
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise TypeError(f"{name}={value!r} must be a real number")
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name}={value!r} must be positive and finite")
    return float(value)


def check_params(params: object) -> PlantParams:
    """Return `params` after checking it is a `PlantParams` (TypeError otherwise)."""
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    return params


def tf(num: object, den: object = (1.0,)) -> control.TransferFunction:
    """Build a SISO transfer function from coefficient sequences (descending powers)."""
    return control.tf(np.atleast_1d(np.asarray(num, float)), np.atleast_1d(np.asarray(den, float)))


def brief(value: object) -> str:
    """``repr(value)``, cut to 60 characters (arrays in messages stay readable)."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def real(value: float, name: str, *, allow_inf: bool = False) -> float:
    """Return `value` as a float after checking it is a finite real number (not a bool).

    With `allow_inf`, +-inf pass too (NaN never does). A 0-d real array counts as a number.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value[()]
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise TypeError(f"{name}={brief(value)} must be a real number")
    if math.isnan(value) or not (allow_inf or math.isfinite(value)):
        raise ValueError(f"{name}={value!r} must be {'a number' if allow_inf else 'finite'}")
    return float(value)


def nonnegative(value: float, name: str) -> float:
    """Return `value` as a float after checking it is a finite real number >= 0."""
    if real(value, name) < 0:
        raise ValueError(f"{name}={value!r} must be non-negative")
    return float(value)


def integer(value: int, name: str, low: int | None = None, high: int | None = None) -> int:
    """Return `value` as an int after checking it is an int (not a bool) in ``[low, high]``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{name}={brief(value)} must be an int")
    if (low is not None and value < low) or (high is not None and value > high):
        span = f"{low if low is not None else '-inf'}..{high if high is not None else 'inf'}"
        raise ValueError(f"{name}={value!r} must be in {span}")
    return int(value)


def flag(value: bool, name: str) -> bool:
    """Return `value` as a bool after checking it is True or False."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name}={brief(value)} must be True or False")
    return bool(value)


def numeric(value: object, name: str, *, complex_ok: bool = False) -> None:
    """Check that `value` converts to a numeric array (TypeError for strings, None, objects)."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as err:  # ragged nesting
        raise ValueError(f"{name}={brief(value)} is not a rectangular array: {err}") from None
    kind = arr.dtype.kind
    if kind == "c" and not complex_ok and not np.any(arr.imag):
        return  # complex dtype, real values: numpy's float conversion keeps them
    if kind == "O" and not any(x is None or isinstance(x, str) for x in arr.ravel()):
        try:  # e.g. Fractions: fine if each one converts
            np.asarray(value, dtype=complex if complex_ok else float)
            return
        except (TypeError, ValueError):
            pass
    if kind not in ("biufc" if complex_ok else "biuf"):
        raise TypeError(f"{name}={brief(value)} must be {'complex' if complex_ok else 'real'} "
                        "numbers (an array_like)")
