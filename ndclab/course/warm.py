"""Compile every simulation kernel once, so that no student pays numba's compile time in a lab.

numba keeps compiled kernels on disk (``cache=True``) next to their source; its cache is keyed
on the source file, so an edited kernel recompiles. ``make test``, ``make book`` and ``make lab``
call ``python -m ndclab warm`` after installing, which compiles (or, when the cache is already
warm, just loads) each kernel with the argument types the labs use: a single rig run, a rig
batch (the parallel kernel), the NDC loop on a linear plant and on the nonlinear mechanism,
the mechanism alone, and the per-step reference loop of the benches.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

__all__ = ["KERNEL_JOBS", "warm_kernels"]


def _rig_single() -> None:
    from ndclab.rig import PID, Rig, dwell

    Rig(config=1).run(PID(kp=0.025, kd=0.006), dwell(0.01))


def _rig_batch() -> None:
    from ndclab.rig import PID, Rig, dwell

    Rig(config=1).run_batch([PID(kp=0.025, kd=0.006), PID(kp=0.03, kd=0.006)], dwell(0.01))


def _ndc_linear() -> None:
    from ndclab.nonlinear import ndcsim
    from ndclab.obrien2019.paper import surrogate_gdndc

    P, _, gd = surrogate_gdndc()
    ndcsim.simulate(gd, P, duration_s=0.01, d_rms=0.01, rng=0)


def _ndc_mechanism() -> None:
    from ndclab.nonlinear import ndcsim
    from ndclab.obrien2019 import voicecoil
    from ndclab.obrien2019.paper import surrogate_gdndc

    gd = surrogate_gdndc()[2]
    ndcsim.simulate(gd, voicecoil.Mechanism(), duration_s=0.01, d_rms=0.01, rng=0)


def _mechanism_alone() -> None:
    from ndclab.obrien2019 import voicecoil

    voicecoil.simulate_open_loop(voicecoil.Mechanism(), np.zeros(50), 5000.0)


def _reference_loop() -> None:
    from ndclab.nonlinear import ndcref
    from ndclab.obrien2019 import voicecoil
    from ndclab.obrien2019.paper import surrogate_gdndc

    gd = surrogate_gdndc()[2]
    ndcref.reference_simulation(gd, voicecoil.Mechanism(), np.zeros(20))


#: (name, job) of each kernel family, in the order `warm_kernels` runs them
KERNEL_JOBS: tuple[tuple[str, Callable[[], None]], ...] = (
    ("rig run", _rig_single),
    ("rig batch (parallel)", _rig_batch),
    ("NDC loop, linear plant", _ndc_linear),
    ("NDC loop, mechanism", _ndc_mechanism),
    ("mechanism, open loop", _mechanism_alone),
    ("NDC reference loop", _reference_loop),
)


def warm_kernels(*, progress: bool = True) -> dict[str, float]:
    """Compile (or load from numba's on-disk cache) every simulation kernel of ndclab once.

    Parameters
    ----------
    progress : bool
        Show a progress bar (tqdm) with the kernel being compiled.

    Returns
    -------
    dict of str to float
        Seconds spent on each kernel family of `KERNEL_JOBS` (about 0.1 s each when the
        cache is warm; several seconds each when they compile).
    """
    jobs = KERNEL_JOBS
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(jobs), desc="compiling kernels", unit="kernel")
    times = {}
    for name, job in jobs:
        if bar is not None:
            bar.set_postfix_str(name)
        t0 = time.perf_counter()
        job()
        times[name] = time.perf_counter() - t0
        if bar is not None:
            bar.update()
    if bar is not None:
        bar.close()
    return times
