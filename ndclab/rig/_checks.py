"""The rig's own argument checks: disk/config numbers and sampling periods.

The generic checks (real, positive, real_array, flag...) are in :mod:`ndclab.validate`.
"""

from __future__ import annotations

import numpy as np

from ndclab.validate import positive

__all__ = ["check_ts", "one_to_three", "resolve_ts"]


def one_to_three(value: int, name: str) -> int:
    """`value` as an int of 1, 2, 3 (a config, disk, encoder or number of disks)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise TypeError(f"{name}={value!r} must be an int")
    if value not in (1, 2, 3):
        raise ValueError(f"{name}={value!r} must be 1, 2 or 3")
    return int(value)


def check_ts(Ts: float | None) -> float | None:
    """Check a controller's own sampling period: None (the rig's) or a positive number."""
    return None if Ts is None else positive(Ts, "Ts")


def resolve_ts(own: float | None, Ts: float) -> float:
    """Check the sampling period `Ts` (required, positive); a controller's `own` must match."""
    Ts = check_ts(Ts)
    if Ts is None:
        raise ValueError("Ts=None: the sampling period must be given")
    if own is not None and abs(own - Ts) > 1e-12 * Ts:
        raise ValueError(f"controller Ts={own!r} differs from the rig's sampling period {Ts=}")
    return Ts
