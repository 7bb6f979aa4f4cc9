"""The one timing rule of the benches: one warm-up call, then the median of `repeats` calls."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def median_s(fn: Callable[[], object], repeats: int) -> float:
    """Seconds per call of `fn`: median of `repeats` timed calls after one untimed warm-up."""
    fn()  # warm-up: numba cache load, discretisation caches
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)
