"""The design modules' own checks (numeric arrays, plant parameters) and transfer functions."""

from __future__ import annotations

import control
import numpy as np

from ndclab.rig.ecp205 import PlantParams
from ndclab.validate import show

__all__ = ["check_params", "numeric", "tf"]


def check_params(params: object) -> PlantParams:
    """Return `params` after checking it is a `PlantParams` (TypeError otherwise)."""
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    return params


def tf(num: object, den: object = (1.0,)) -> control.TransferFunction:
    """Build a SISO transfer function from coefficient sequences (descending powers)."""
    return control.tf(np.atleast_1d(np.asarray(num, float)), np.atleast_1d(np.asarray(den, float)))


def numeric(value: object, name: str, *, complex_ok: bool = False) -> None:
    """Check that `value` converts to a numeric array (TypeError for strings, None, objects)."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as err:  # ragged nesting
        raise ValueError(f"{name}={show(value)} is not a rectangular array: {err}") from None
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
        raise TypeError(f"{name}={show(value)} must be {'complex' if complex_ok else 'real'} "
                        "numbers (an array_like)")
