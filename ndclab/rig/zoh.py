"""Exact ZOH sampling of the Model 205 plant and the spectral radius of its sampled loop.

Shared by the rig (its unstable-design check and its kernel's matrices) and
:mod:`ndclab.linear.sampling` (the §6.8i analysis), so both see the same sampled plant.
"""

from __future__ import annotations

import functools

import numpy as np
import scipy.linalg

from ndclab.rig._checks import resolve_ts
from ndclab.rig.controllers import CompiledController
from ndclab.rig.ecp205 import PlantParams, plant_matrices
from ndclab.validate import flag, nonnegative

__all__ = ["zoh_plant", "loop_radius"]


def zoh_plant(
    params: PlantParams, amp_lag_s: float, Ts: float, clamp: tuple[int, ...] = ()
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Exact ZOH of plant (+ amplifier lag): Ad, Bu, Bt, position and velocity indices.

    Cached (the matrix exponential is the costliest part of a short run); callers must not
    modify the returned arrays (all five are read-only).

    Parameters
    ----------
    params : PlantParams
        The plant (``2 * n_disks`` states, see `plant_matrices`).
    amp_lag_s : float
        Time constant (s) of the first-order amplifier lag; > 0 adds its state last,
        0 means none.
    Ts : float
        Sampling period (s).
    clamp : tuple of int
        Disks (1-based) held fixed: their state rows (and inputs) are zeroed.

    Returns
    -------
    Ad : numpy.ndarray
        Sampled state matrix, shape ``(nx, nx)`` with ``nx = 2 n_disks (+ 1 with a lag)``.
    Bu : numpy.ndarray
        Sampled control-effort input, shape ``(nx,)``.
    Bt : numpy.ndarray
        Sampled torque inputs (N·m on each disk), shape ``(nx, n_disks)``.
    pos, vel : numpy.ndarray
        State index of the position and of the velocity of disks 1, 2, 3, shape ``(3,)``
        (int64; 0 for absent disks).
    """
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    nonnegative(amp_lag_s, "amp_lag_s")
    resolve_ts(None, Ts)
    if isinstance(clamp, str) or not hasattr(clamp, "__iter__"):
        raise TypeError(f"clamp={clamp!r} must be a sequence of disk numbers")
    for d in clamp:
        if isinstance(d, bool) or not isinstance(d, int | np.integer):
            raise TypeError(f"clamp={clamp!r} must hold ints (disk numbers)")
        if not 1 <= d <= params.n_disks:
            raise ValueError(f"clamp={clamp!r}: disks must be in 1..{params.n_disks}")
    return _zoh_plant(params, amp_lag_s, Ts, tuple(clamp))


@functools.lru_cache(maxsize=256)
def _zoh_plant(
    params: PlantParams, amp_lag_s: float, Ts: float, clamp: tuple[int, ...]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """`zoh_plant` of checked arguments, cached."""
    A, Bu, Bt = plant_matrices(params)
    n = params.n_disks
    if amp_lag_s > 0:
        nx = 2 * n + 1
        A2 = np.zeros((nx, nx))
        A2[:-1, :-1] = A
        A2[1, -1] = Bu[1]
        A2[-1, -1] = -1.0 / amp_lag_s
        Bu2 = np.zeros(nx)
        Bu2[-1] = 1.0 / amp_lag_s
        Bt = np.vstack([Bt, np.zeros((1, n))])
        A, Bu = A2, Bu2
    for d in clamp:
        rows = [2 * (d - 1), 2 * (d - 1) + 1]
        A[rows] = 0.0
        Bt[rows] = 0.0
        if amp_lag_s == 0:
            Bu[rows] = 0.0
        elif d == 1:
            A[1, -1] = 0.0
    nx = A.shape[0]
    M = np.zeros((nx + 1 + n, nx + 1 + n))
    M[:nx, :nx] = A
    M[:nx, nx] = Bu
    M[:nx, nx + 1:] = Bt
    E = scipy.linalg.expm(M * Ts)
    pos = np.array([2 * i if i < n else 0 for i in range(3)], dtype=np.int64)
    vel = np.array([2 * i + 1 if i < n else 0 for i in range(3)], dtype=np.int64)
    out = (E[:nx, :nx].copy(), E[:nx, nx].copy(), E[:nx, nx + 1:].copy(), pos, vel)
    for a in out:
        a.flags.writeable = False
    return out


def loop_radius(params: PlantParams, cc: CompiledController, Ts: float, delay: bool,
                amp_lag_s: float = 0.0) -> float:
    """Spectral radius of the sampled loop of `cc` around the ZOH plant (+ amplifier lag).

    The loop of the rig without its nonlinearities; `delay` adds the one-sample computation
    delay. Stable when < 1.

    Parameters
    ----------
    params : PlantParams
        The plant.
    cc : CompiledController
        The controller, compiled at `Ts`.
    Ts : float
        Controller sampling period (s), also the ZOH period.
    delay : bool
        Apply the control effort one sample late (``Imperfections.computation_delay``).
    amp_lag_s : float
        Time constant (s) of the amplifier lag; 0 for none.

    Returns
    -------
    float
        The largest eigenvalue magnitude of the closed-loop state matrix.
    """
    if not isinstance(cc, CompiledController):
        raise TypeError(f"cc={cc!r} must be a CompiledController (from Controller.compile)")
    flag(delay, "delay")
    Ad, Bu, _, pos, _ = zoh_plant(params, amp_lag_s, Ts)
    n = params.n_disks
    nx, nc = Ad.shape[0], cc.Ac.shape[0]
    Cy = np.zeros((3, nx))
    for i in range(n):
        Cy[i, pos[i]] = 1.0
    Dy, By = cc.Dc[1:], cc.Bc[:, 1:]
    if not delay:
        top = np.hstack([Ad + np.outer(Bu, Dy @ Cy), np.outer(Bu, cc.Cc)])
        bot = np.hstack([By @ Cy, cc.Ac])
        Acl = np.vstack([top, bot])
    else:
        Acl = np.zeros((nx + nc + 1, nx + nc + 1))
        Acl[:nx, :nx] = Ad
        Acl[:nx, -1] = Bu
        Acl[nx:nx + nc, :nx] = By @ Cy
        Acl[nx:nx + nc, nx:nx + nc] = cc.Ac
        Acl[-1, :nx] = Dy @ Cy
        Acl[-1, nx:nx + nc] = cc.Cc
    return float(np.max(np.abs(np.linalg.eigvals(Acl))))
