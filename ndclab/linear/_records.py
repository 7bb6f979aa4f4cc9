"""Validation of a sampled record (t, y) shared by identification and analysis functions."""

from __future__ import annotations

import numpy as np

from ndclab.linear._common import numeric

__all__ = ["check_record"]


def check_record(t, y, name: str = "y", min_samples: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Return ``t, y`` as float arrays after checking them as one sampled signal.

    Both 1-D of equal length, at least `min_samples` samples, finite, ``t`` strictly
    increasing; each failure raises ValueError naming the argument.

    Examples
    --------
    >>> t, y = check_record([0.0, 0.1, 0.2], [1, 2, 3], min_samples=3)
    >>> y.dtype.name
    'float64'
    """
    numeric(t, "t")
    numeric(y, name)
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.ndim != 1 or y.shape != t.shape:
        raise ValueError(f"t and {name} must be 1-D of equal length; got {t.shape=}, {y.shape=}")
    if t.size < min_samples:
        raise ValueError(f"need at least {min_samples} samples; got {t.size=}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(y))):
        raise ValueError(f"t and {name} must be finite")
    if not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    return t, y
