"""The rig's ideal sampled loop simulated through python-control, a reference for its kernel."""

from __future__ import annotations

from typing import TYPE_CHECKING

import control
import numpy as np

from ndclab.rig.controllers import Callback, Controller, compile_controller
from ndclab.rig.ecp205 import plant_ss
from ndclab.rig.hardware import Imperfections
from ndclab.rig.trajectory import Trajectory
from ndclab.validate import positive

if TYPE_CHECKING:
    from ndclab.rig.apparatus import Rig

__all__ = ["closed_loop", "simulate_python_control"]


def closed_loop(rig: Rig, controller: Controller) -> control.StateSpace:
    """Return the rig's ideal sampled loop as one discrete python-control system, from r.

    The plant is ``control.c2d(plant_ss(rig.params), Ts, 'zoh')``, the controller its
    discrete `StateSpace`, joined by ``control.interconnect``.

    Parameters
    ----------
    rig : Rig
        The apparatus; it must have ``Imperfections.ideal()`` and ``servo_multiple == 1``.
    controller : Controller
        The controller, compiled at ``rig.Ts`` (not a `Callback`).

    Returns
    -------
    control.StateSpace
        Discrete (``dt = rig.Ts``) system with input ``r`` (counts) and outputs the disk
        positions ``y1..yn`` (counts, unquantized) and the effort ``u``.
    """
    from ndclab.rig.apparatus import Rig

    if not isinstance(rig, Rig):
        raise TypeError(f"rig={rig!r} must be an ndclab.rig.Rig")
    if isinstance(controller, Callback):
        raise TypeError(f"controller={controller!r}: a Callback has no linear model to simulate")
    imp = rig.imperfections
    if imp != Imperfections.ideal() or rig.servo_multiple != 1:
        raise ValueError("rig: the ideal loop needs Imperfections.ideal() and servo_multiple=1, "
                         f"got {imp!r} and servo_multiple={rig.servo_multiple}")
    n = rig.params.n_disks
    Ts = rig.Ts
    cc = compile_controller(controller, Ts, n)
    P = control.c2d(plant_ss(rig.params), Ts, method="zoh")
    P = control.ss(P.A, P.B, P.C, P.D, Ts, inputs=["u"], outputs=[f"y{i + 1}" for i in range(n)])
    nc = cc.Ac.shape[0]
    cols = list(range(n + 1))
    names = ["r"] + [f"y{i + 1}" for i in range(n)]
    if nc:
        C = control.ss(cc.Ac, cc.Bc[:, cols], cc.Cc.reshape(1, nc), cc.Dc[cols].reshape(1, -1),
                       Ts, inputs=names, outputs=["u"])
    else:
        C = control.ss([], [], [], cc.Dc[cols].reshape(1, -1), Ts, inputs=names, outputs=["u"])
    return control.interconnect([P, C], inplist=["r"], outlist=P.output_labels + ["u"])


def simulate_python_control(rig: Rig, controller: Controller, trajectory: Trajectory,
                            duration_s: float | None = None, *,
                            method: str = "input_output_response") -> np.ndarray:
    """Simulate the same ideal sampled loop through python-control, as a reference.

    The loop is `closed_loop` (ZOH plant and discrete controller joined by
    ``control.interconnect``), simulated with ``control.input_output_response`` (python-
    control's generic path) or ``control.forced_response`` (its linear path).

    Parameters
    ----------
    rig : Rig
        The apparatus; it must have ``Imperfections.ideal()`` and ``servo_multiple == 1``.
    controller : Controller
        The controller, compiled at ``rig.Ts`` (not a `Callback`).
    trajectory : Trajectory
        The reference (counts).
    duration_s : float or None
        Length of the simulation (s); None uses ``trajectory.duration_s``.
    method : {"input_output_response", "forced_response"}
        The python-control simulation function.

    Returns
    -------
    numpy.ndarray
        Shape ``(n_disks + 1, n_steps)``: the disk positions (counts, unquantized) then the
        control effort, at ``t = k * rig.Ts``.
    """
    sims = {"input_output_response": control.input_output_response,
            "forced_response": control.forced_response}
    if method not in sims:
        raise ValueError(f"method={method!r} must be one of {sorted(sims)}")
    if not isinstance(trajectory, Trajectory):
        raise TypeError(f"trajectory={trajectory!r} must be an ndclab.rig.Trajectory")
    if duration_s is not None:
        positive(duration_s, "duration_s")
    loop = closed_loop(rig, controller)
    T = trajectory.duration_s if duration_s is None else duration_s
    t = np.arange(int(round(T / rig.Ts))) * rig.Ts
    resp = sims[method](loop, t, trajectory.sample(t))
    return np.asarray(resp.outputs)
