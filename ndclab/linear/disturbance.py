"""Disturbance rejection: static stiffness and torque-to-position closed loops (§6.3i-6.10i)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import control
import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from ndclab.linear._loops import check_law, eval_coeffs, plant_fr
from ndclab.rig.ecp205 import KE, PlantParams, plant_matrices

if TYPE_CHECKING:
    from ndclab.linear.design import ControlLaw
    from ndclab.rig.controllers import StateFeedback

__all__ = [
    "StaticStiffness",
    "static_stiffness",
    "disturbance_closed_loop",
]


@dataclass(frozen=True)
class StaticStiffness:
    """Static stiffness ``T_d / theta_j`` (N·m/rad) for a constant torque at one disk.

    Attributes
    ----------
    disk : int
        Disk (1-based) where the disturbance torque acts.
    stiffness : numpy.ndarray
        Closed form from the static equilibrium, one value per disk ``j`` (``inf`` where the
        disk does not move; negative where it moves against the torque).
    numeric : numpy.ndarray
        The same from the closed-loop frequency response at 1e-6 rad/s (a check).
    """

    disk: int
    stiffness: np.ndarray
    numeric: np.ndarray


def static_stiffness(params: PlantParams, law: ControlLaw | ArrayLike,
                     disk: int) -> StaticStiffness:
    """Compute the static stiffness at every disk for a constant torque at `disk`.

    Eq. 6.4-3i, 6.5-4i...6i, 6.6-7i...9i. Equilibrium:
    ``K_spring theta = T_d e_disk - khw (sum_j Cy_j(0) theta_j) e_1`` (radians).
    A channel with an integrator forces its disk to zero (at most one such channel).

    Parameters
    ----------
    params : PlantParams
        Plant parameters (springs ``k1``, ``k2`` and ``khw`` are used).
    law : ControlLaw or array_like
        A `ControlLaw`, or state-feedback gains ``K`` of length ``2 n_disks``.
    disk : int
        Disk number (1-based) where the torque acts.

    Returns
    -------
    StaticStiffness
        ``T_d / theta_j`` (N·m/rad) per disk, closed form and a low-frequency numeric check.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> K = [0.717, 0.0294, 0.283, 0.0847]  # §6.7i LQR, r = 1
    >>> np.round(static_stiffness(manual_plant(2), K, 1).stiffness, 1).tolist()
    [17.4, 17.4]
    >>> np.round(static_stiffness(manual_plant(2), K, 2).stiffness, 1).tolist()
    [-6.7, 1.7]

    (The manual prints 17.4, -4.9 and 1.3 N·m/rad, Eq. 6.7-4i...6i; its last two violate the
    static identity ``1/(T/theta1) = 1/(T/theta2) - 1/k1`` for a torque at disk 2.)
    """
    law = check_law(params, law)
    n = params.n_disks
    if not isinstance(disk, int | np.integer):
        raise TypeError(f"disk={disk!r} must be an int")
    if isinstance(disk, bool) or disk not in range(1, n + 1):
        raise ValueError(f"{disk=} must be a disk number 1..{n}")
    k = np.array([params.k1, params.k2])[: n - 1]
    Ksp = np.zeros((n, n))
    for i, ki in enumerate(k):
        Ksp[i : i + 2, i : i + 2] += ki * np.array([[1.0, -1.0], [-1.0, 1.0]])
    cy0, integ = np.zeros(n), []
    for j, (num, den) in enumerate(law.y):
        if abs(den[-1]) <= 1e-12 * max(abs(x) for x in den):
            integ.append(j)
        else:
            cy0[j] = num[-1] / den[-1]
    if len(integ) > 1:
        raise ValueError(f"{len(integ)} channels with integrators: static stiffness is undefined")
    M = Ksp + params.khw * np.outer(np.eye(n)[0], cy0)
    rhs = np.eye(n)[disk - 1]
    if integ:  # unknowns: theta (theta_I = 0) and the integrator's torque
        j = integ[0]
        M = np.vstack([np.column_stack([M, -np.eye(n)[0]]), np.append(np.eye(n)[j], 0.0)])
        rhs = np.append(rhs, 0.0)
    theta = np.linalg.solve(M, rhs)[:n]
    with np.errstate(divide="ignore"):
        closed = np.where(np.abs(theta) < 1e-12, np.inf, 1.0 / np.where(theta == 0, 1, theta))
    s = np.array([1e-6j])
    Gu, Gt = plant_fr(params, s)
    cy = np.array([eval_coeffs(c, s)[0] for c in law.y])
    Tcl = np.linalg.solve(np.eye(n) + np.outer(Gu[0], cy), Gt[0])[:, disk - 1] / KE
    num = np.where(np.abs(Tcl.real) < 1e-9, np.inf, 1.0 / np.where(Tcl.real == 0, 1, Tcl.real))
    return StaticStiffness(disk=int(disk), stiffness=closed, numeric=num)


def disturbance_closed_loop(params: PlantParams, law: ControlLaw | StateFeedback | ArrayLike,
                            disk: int = 2) -> control.StateSpace:
    """Return the continuous closed loop from a torque ``T_d`` (N·m) at `disk` to every disk.

    The reference is held at 0, so ``u = -sum_j Cy_j(s) theta_j`` for a `ControlLaw`, state
    gains ``K`` or a `ndclab.rig.controllers.StateFeedback` (its rates taken as exact
    derivatives). A channel improper by one order, ``d1 s + d0 + rem/den``, uses the disk's
    rate state for ``d1 s``. Multiply by ``rig.DISTURBANCE_NM_PER_V`` for counts per
    volt of the disturbance drive (§6.10i, Fig. 6.10-1i model). The realization keeps every
    channel's states (not minimal when channels share poles, as `closed_loop_poles`).

    Parameters
    ----------
    params : PlantParams
        Plant parameters.
    law : ControlLaw or StateFeedback or array_like
        Feedback law: a `ControlLaw`, a `StateFeedback` or gains ``K`` of length ``2 n_disks``;
        its reference channel is not used.
    disk : int
        Disk number (1-based) where the torque acts.

    Returns
    -------
    control.StateSpace
        Input ``"Td"`` (N·m), outputs ``"theta1"``... (counts), one per disk.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> T = disturbance_closed_loop(manual_plant(2), [0.717, 0.0294, 0.283, 0.0847], disk=2)
    >>> T.input_labels, T.output_labels
    (['Td'], ['theta1', 'theta2'])
    >>> np.round(KE / control.dcgain(T).ravel(), 1).tolist()  # static stiffness (N·m/rad)
    [-6.7, 1.7]
    """
    from ndclab.rig.controllers import StateFeedback

    if isinstance(law, StateFeedback):
        law = np.asarray(law.K, float)
    law = check_law(params, law)
    n = params.n_disks
    if not isinstance(disk, int | np.integer):
        raise TypeError(f"disk={disk!r} must be an int")
    if isinstance(disk, bool) or disk not in range(1, n + 1):
        raise ValueError(f"{disk=} must be a disk number 1..{n}")
    A, Bu, Bt = plant_matrices(params)
    nx = A.shape[0]
    Ak, Bk, Ck, Dk = [], [], [], np.zeros(nx)  # controller x -> Cy theta (u = -that)
    for j, (num, den) in enumerate(law.y):
        q, rem = np.polydiv(np.asarray(num, float), np.asarray(den, float))
        if q.size > 2:
            raise ValueError(f"feedback channel {j + 1} is improper by more than one order")
        d1, d0 = (q[0], q[1]) if q.size == 2 else (0.0, q[-1])
        Dk[2 * j] += d0
        Dk[2 * j + 1] += d1
        rem = np.trim_zeros(rem, "f")
        if rem.size and np.any(rem != 0):
            sj = control.tf2ss(rem, den)
            Ak.append(sj.A)
            Bk.append(np.outer(sj.B.ravel(), np.eye(nx)[2 * j]))
            Ck.append(sj.C.ravel())
            Dk[2 * j] += float(sj.D[0, 0])
    if Ak:
        Ak_, Bk_, Ck_ = scipy.linalg.block_diag(*Ak), np.vstack(Bk), np.concatenate(Ck)
    else:
        Ak_, Bk_, Ck_ = np.zeros((0, 0)), np.zeros((0, nx)), np.zeros(0)
    nk = Ak_.shape[0]
    Acl = np.block([[A - np.outer(Bu, Dk), -np.outer(Bu, Ck_)], [Bk_, Ak_]])
    Bcl = np.concatenate([Bt[:, disk - 1], np.zeros(nk)]).reshape(-1, 1)
    Ccl = np.zeros((n, nx + nk))
    Ccl[np.arange(n), 2 * np.arange(n)] = 1.0
    return control.ss(Acl, Bcl, Ccl, np.zeros((n, 1)), inputs=["Td"],
                      outputs=[f"theta{i + 1}" for i in range(n)])
