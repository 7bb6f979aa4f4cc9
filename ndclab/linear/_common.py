"""Argument checks and transfer-function construction shared by the design modules."""

from __future__ import annotations

import math

import control
import numpy as np

from ndclab.rig.ecp205 import PlantParams

__all__ = ["positive", "check_params", "tf"]


def positive(value: float, name: str) -> float:
    """Return `value` as a float after checking it is a positive, finite real number."""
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
