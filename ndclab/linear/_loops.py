"""Law validation and plant frequency responses shared by the loop-analysis modules."""

from __future__ import annotations

import control
import numpy as np

from ndclab.linear._common import numeric
from ndclab.linear.design import ControlLaw
from ndclab.rig.ecp205 import PlantParams, plant_matrices
from ndclab.validate import show

__all__ = ["check_law", "eval_coeffs", "plant_fr"]


def check_law(params: PlantParams, law: object) -> ControlLaw:
    """Return `law` as a `ControlLaw` for `params` (state gains K become PD channels)."""
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    if not isinstance(law, ControlLaw):
        numeric(law, "law")
        arr = np.atleast_1d(np.asarray(law, float))
        if arr.ndim != 1 or arr.size != 2 * params.n_disks:
            raise ValueError(f"law={show(law)}: state-feedback gains must have length "
                             f"{2 * params.n_disks}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"law={show(law)}: state-feedback gains must be finite")
        tfs = [control.tf([arr[2 * j + 1], arr[2 * j]], [1.0]) for j in range(params.n_disks)]
        law = ControlLaw.from_tfs(float(arr[0::2].sum()), tfs)
    if len(law.y) != params.n_disks:
        raise ValueError(f"law has {len(law.y)} feedback channels; the plant has {params.n_disks}")
    return law


def eval_coeffs(coeffs: tuple, s: np.ndarray) -> np.ndarray:
    """Evaluate the rational function ``(num, den)`` at the complex points `s`."""
    num, den = coeffs
    return np.polyval(num, s) / np.polyval(den, s)


def plant_fr(params: PlantParams, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``Gu (len(s), n)`` counts per effort and ``Gt (len(s), n, n)`` counts per N·m."""
    A, Bu, Bt = plant_matrices(params)
    n = params.n_disks
    B = np.column_stack([Bu, Bt])
    out = np.array([np.linalg.solve(sk * np.eye(A.shape[0]) - A, B)[0::2] for sk in s])
    return out[:, :, 0], out[:, :, 1 : 1 + n]
