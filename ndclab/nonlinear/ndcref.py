"""A python-control reference of the sampled NDC loop of ``ndcsim`` (slow; for checks)."""

from __future__ import annotations

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from ndclab import validate
from ndclab.nonlinear import mechanism_kernel as MK
from ndclab.nonlinear.architectures import Architecture
from ndclab.nonlinear.ndcsim import (
    Plant,
    channel_gains,
    discretize_bank,
    tustin_blocks,
    zoh_plant,
)

__all__ = ["reference_nlsys", "reference_simulation"]


def _ref_solve_u(v: float, D: np.ndarray, lims: np.ndarray, kg: np.ndarray) -> float:
    """Independent algebraic-loop solve (bracketing root finder) for the reference loop."""
    from scipy.optimize import brentq

    def g(u):
        sat = np.clip(u, -lims, lims)
        return u - v + np.sum(D[1:-1] * kg[1:-1] * sat[:-1]) + D[-1] * (u - kg[-1] * sat[-1])

    lo, hi = -1.0 - abs(v), 1.0 + abs(v)
    while g(lo) > 0:
        lo *= 2
    while g(hi) < 0:
        hi *= 2
    return brentq(g, lo, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)


def reference_nlsys(arch: Architecture, plant: Plant, fs: float = 5000.0,
                    gains: ArrayLike | None = None) -> ct.NonlinearIOSystem:
    """Build the same sampled loop as a python-control discrete ``nlsys`` (slow; for checks).

    Input: the disturbance d; outputs: [y, u]; states: the Tustin controller blocks then the
    plant (ZOH linear plant, or the mechanism stepped by its own kernel).  The controller
    blocks are python-control's own ``c2d(..., 'tustin')`` realisations, not the sparse
    (modal/Schur) forms of ``ndcsim.Bank``, and the algebraic loop is solved by a bracketing
    root finder, so the comparison with ``ndcsim.simulate`` checks those too.

    Parameters
    ----------
    arch : Architecture
        The compensator.
    plant : KernelMechanism, control.StateSpace or control.TransferFunction
        The plant, as in ``ndcsim.simulate``.
    fs : float
        Sample rate, Hz.
    gains : array_like or None
        Channel gains [k0, k1..km, k3], as in ``ndcsim.simulate`` (None: ones).

    Returns
    -------
    control.NonlinearIOSystem
        Discrete-time (dt = 1/fs) system with input ``d``, outputs ``y``, ``u`` and the
        controller states followed by the plant states.
    """
    kg = channel_gains(arch, gains)
    bank = discretize_bank(arch, fs, kg)  # validates; its Ts, D and limits are reused
    blocks = [(np.asarray(b.A), np.asarray(b.B)[:, 0], np.asarray(b.C)[0])
              for b in tustin_blocks(arch, bank.Ts)]
    idx = np.cumsum([0] + [int(k) for k in bank.n])
    nc = int(idx[-1])
    if isinstance(plant, MK.KernelMechanism):
        p = plant.params_array(bank.Ts)
        n_plant = plant.initial_state().size

        def sensor(xp):
            return float(MK.mech_output(xp, p))

        def plant_next(xp, a):
            return MK.mech_step(xp, a, p, bank.Ts)[0]
    else:
        Ap, Bp, Cp = zoh_plant(plant, bank.Ts)
        n_plant = Bp.size

        def sensor(xp):
            return float(Cp @ xp)

        def plant_next(xp, a):
            return Ap @ xp + Bp * a

    def control_law(x):
        y = sensor(x[nc:])
        v = bank.D[0] * -y + blocks[0][2] @ x[idx[0] : idx[1]]
        for i in range(1, len(blocks)):
            v -= blocks[i][2] @ x[idx[i] : idx[i + 1]]
        return y, _ref_solve_u(float(v), bank.D, bank.limits, kg)

    def upd(t, x, d, params):
        y, u = control_law(x)
        sat = np.clip(u, -bank.limits, bank.limits)
        inp = np.concatenate([[-y], kg[1:-1] * sat[:-1], [u - kg[-1] * sat[-1]]])
        xn = np.empty_like(x)
        for i, (A, B, _) in enumerate(blocks):
            xn[idx[i] : idx[i + 1]] = A @ x[idx[i] : idx[i + 1]] + B * inp[i]
        xn[nc:] = plant_next(x[nc:], kg[0] * sat[-1] + float(np.squeeze(d)))
        return xn

    def out(t, x, d, params):
        return np.array(control_law(x))

    return ct.nlsys(upd, out, inputs=["d"], outputs=["y", "u"], states=nc + n_plant,
                    dt=bank.Ts, name="ndc_loop")


def reference_simulation(arch: Architecture, plant: Plant, d: ArrayLike, fs: float = 5000.0,
                         gains: ArrayLike | None = None, *,
                         method: str = "input_output_response") -> tuple[np.ndarray, np.ndarray]:
    """Run ``reference_nlsys`` with python-control's ``input_output_response``, or bare.

    Returns (y, u), each (n_steps,), to compare with ``ndcsim.simulate`` on the same ``d``.
    ``method="loop"`` calls the system's own update and output functions in a plain Python
    loop (the bare per-step reference, without ``input_output_response``'s machinery).

    Parameters
    ----------
    arch : Architecture
        The compensator.
    plant : KernelMechanism, control.StateSpace or control.TransferFunction
        The plant, as in ``ndcsim.simulate``.
    d : array_like
        Disturbance at the driver input, shape (n_steps,).
    fs : float
        Sample rate, Hz.
    gains : array_like or None
        Channel gains [k0, k1..km, k3], as in ``ndcsim.simulate`` (None: ones).
    method : {"input_output_response", "loop"}
        How the system is stepped.

    Returns
    -------
    y, u : numpy.ndarray
        Sensor signal and controller output, each (n_steps,), from zero initial state.
    """
    if method not in ("input_output_response", "loop"):
        raise ValueError(f"method={method!r} must be 'input_output_response' or 'loop'")
    d = validate.array(d, "d", ndim=1, min_size=1)
    sys = reference_nlsys(arch, plant, fs, gains)
    if method == "loop":
        x, out = np.zeros(sys.nstates), np.empty((2, d.size))
        for k in range(d.size):
            out[:, k] = sys.outfcn(k / fs, x, d[k:k + 1], None)
            x = sys.updfcn(k / fs, x, d[k:k + 1], None)
        return out[0], out[1]
    T = np.arange(d.size) / fs
    r = ct.input_output_response(sys, T, d[None, :], X0=np.zeros(sys.nstates))
    return r.outputs[0], r.outputs[1]
