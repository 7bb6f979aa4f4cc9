"""Argument checks shared by the rig modules (messages name the parameter and show its value).

TypeError for a bad type, ValueError for a bad value (``Ts=-1.0 must be positive``).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["flag", "nonneg", "one_to_three", "positive", "real", "real_array", "check_ts",
           "resolve_ts"]


def real(value: float, name: str) -> float:
    """`value` as a float: a real number (not a bool), finite."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise TypeError(f"{name}={value!r} must be a real number")
    if not math.isfinite(value):
        raise ValueError(f"{name}={value!r} must be finite")
    return float(value)


def nonneg(value: float, name: str) -> float:
    """`value` as a float: a real number (not a bool), finite and >= 0."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise TypeError(f"{name}={value!r} must be a real number")
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{name}={value!r} must be finite and non-negative")
    return float(value)


def positive(value: float, name: str) -> float:
    """`value` as a float: a real number (not a bool), finite and > 0."""
    if nonneg(value, name) == 0.0:
        raise ValueError(f"{name}={value!r} must be positive")
    return float(value)


def real_array(value: ArrayLike, name: str) -> np.ndarray:
    """`value` as a float array (NaN passes); TypeError unless it holds real numbers."""
    kind = "O" if value is None else np.asarray(value).dtype.kind
    if kind in "USVc" or value is None:
        raise TypeError(f"{name}={value!r} must be a real number or an array of them")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name}={value!r} must be a real number or an array of them") from None


def flag(value: bool, name: str) -> bool:
    """`value` as a bool: True or False (numpy's too), not a str or an int."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name}={value!r} must be True or False")
    return bool(value)


def one_to_three(value: int, name: str) -> int:
    """`value` as an int of 1, 2, 3 (a config, disk, encoder or number of disks)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{name}={value!r} must be an int")
    if value not in (1, 2, 3):
        raise ValueError(f"{name}={value!r} must be 1, 2 or 3")
    return int(value)


def check_ts(Ts: float | None) -> float | None:
    """Check a controller's own sampling period: None (the rig's) or a positive number."""
    if Ts is None:
        return None
    Ts = real(Ts, "Ts")
    if not Ts > 0:
        raise ValueError(f"{Ts=} must be positive")
    return Ts


def resolve_ts(own: float | None, Ts: float) -> float:
    """Check the sampling period `Ts` (required, positive); a controller's `own` must match."""
    Ts = check_ts(Ts)
    if Ts is None:
        raise ValueError("Ts=None: the sampling period must be given")
    if own is not None and abs(own - Ts) > 1e-12 * Ts:
        raise ValueError(f"controller Ts={own!r} differs from the rig's sampling period {Ts=}")
    return Ts
