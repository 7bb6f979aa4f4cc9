"""Sampling and quantization effects of the digital loop (§6.8i): lag, Ts limits, stability.

The plant is sampled exactly (ZOH, as the rig does); controllers are the rig's own compiled
controllers, so these numbers describe the loop the rig runs, without its nonlinearities.
"""

from __future__ import annotations

import math

import control
import numpy as np
from numpy.typing import ArrayLike

from ndclab.linear._common import numeric
from ndclab.rig.controllers import CompiledController, Controller
from ndclab.rig.ecp205 import KAKTKP, KC, KS, PlantParams
from ndclab.rig.zoh import loop_radius, zoh_plant
from ndclab.validate import flag, integer, nonnegative, positive, show

__all__ = [
    "sampling_phase_lag_deg",
    "ts_max",
    "control_torque_quantization_step",
    "sampled_loop_radius",
    "sampled_open_loop",
]


def sampling_phase_lag_deg(f_hz: ArrayLike, Ts: float, compute_delay: bool = False) -> np.ndarray:
    """Return the phase lag (deg) of sampling at frequency `f_hz`.

    The ZOH lags ``w Ts / 2``; a one-sample computation delay (`compute_delay`) adds ``w Ts``.

    Parameters
    ----------
    f_hz : array_like
        Frequencies (Hz), >= 0, any shape.
    Ts : float
        Sampling period (s), > 0.
    compute_delay : bool
        Add one sample of computation delay to the ZOH's half sample.

    Returns
    -------
    numpy.ndarray
        Phase lag in degrees, same shape as `f_hz` (0-d for a scalar).

    Examples
    --------
    >>> float(np.round(sampling_phase_lag_deg(10.0, 0.01), 3))  # 360 f Ts / 2
    18.0
    """
    positive(Ts, "Ts")
    flag(compute_delay, "compute_delay")
    numeric(f_hz, "f_hz")
    f = np.asarray(f_hz, float)
    if not np.all(np.isfinite(f) & (f >= 0)):
        raise ValueError(f"{f_hz=} must be non-negative frequencies (Hz)")
    samples = 1.5 if compute_delay else 0.5
    return np.degrees(2 * np.pi * f * Ts * samples)


def ts_max(pm_deg: float, wc_rad_s: float) -> float:
    """Return the sampling period (s) whose delay lag ``w Ts`` uses up the phase margin.

    Eq. 6.8-1i: ``Ts_max = PM / wc`` with PM in radians. It uses one crossover; for a loop
    with several gain crossovers the smallest destabilising delay is
    ``analysis.loop_margins(L).delay_margin_s``.

    Parameters
    ----------
    pm_deg : float
        Phase margin of the continuous loop (deg), > 0.
    wc_rad_s : float
        Gain-crossover frequency (rad/s), > 0.

    Returns
    -------
    float
        Sampling period (s) at which the lag ``wc Ts`` equals the phase margin.

    Examples
    --------
    >>> round(ts_max(76.0, 26.0) * 1e3)  # §6.8i: 51 ms for the 2 Hz PD system
    51
    """
    positive(pm_deg, "pm_deg")
    positive(wc_rad_s, "wc_rad_s")
    return math.radians(pm_deg) / wc_rad_s


def control_torque_quantization_step(kd: float, Ts: float, counts: int = 1) -> float:
    """Return the torque step (N·m) of `counts` encoder counts through ``kd/Ts`` (§6.8i).

    ``kd/Ts`` effort per count, times ``ks`` DAC counts per effort unit, times ``kc kaktkp``
    N·m per DAC count.

    Parameters
    ----------
    kd : float
        Derivative gain (s/count), >= 0.
    Ts : float
        Sampling period (s), > 0.
    counts : int
        Encoder step (counts) seen by the backward difference.

    Returns
    -------
    float
        Motor torque step (N·m) for one sampling period.

    Examples
    --------
    >>> round(control_torque_quantization_step(0.016, 0.000884), 3)
    0.124
    """
    nonnegative(kd, "kd")
    positive(Ts, "Ts")
    integer(counts, "counts")
    return float(counts) * kd / Ts * KS * KC * KAKTKP


def sampled_loop_radius(params: PlantParams, controller: Controller, Ts: float,
                        delay: bool = False, amp_lag_s: float = 0.0) -> float:
    """Return the spectral radius of the ZOH plant at `Ts` closed by a rig controller (§6.8i).

    `controller` is anything with ``compile(Ts, n_disks)`` (PID, GeneralForm, StateFeedback,
    `ControlLaw`); `delay` adds one sample of computation delay; `amp_lag_s` puts the rig's
    first-order amplifier lag between the DAC and the torque. Stable when < 1.

    Parameters
    ----------
    params : PlantParams
        Plant parameters.
    controller : Controller
        Rig controller, compiled at `Ts` for ``params.n_disks`` encoders.
    Ts : float
        Sampling period (s), > 0.
    delay : bool
        Add one sample of computation delay.
    amp_lag_s : float
        Amplifier time constant (s), >= 0; 0 means no lag.

    Returns
    -------
    float
        Largest eigenvalue magnitude of the closed-loop transition matrix.

    Examples
    --------
    >>> from ndclab.rig.controllers import PID
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> pd = PID(kp=0.0989, kd=0.0157)  # 2 Hz, zeta = 1 on Plant #1
    >>> [sampled_loop_radius(manual_plant(1), pd, Ts) < 1 for Ts in (0.03, 0.09)]
    [True, False]
    """
    flag(delay, "delay")
    return loop_radius(params, _compiled(params, controller, Ts, amp_lag_s), Ts, delay, amp_lag_s)


def sampled_open_loop(params: PlantParams, controller: Controller, Ts: float,
                      amp_lag_s: float = 0.0) -> control.StateSpace:
    """Return the discrete loop gain ``L(z) = -C_y(z) P(z)`` of a rig controller.

    ``P`` is the ZOH plant at `Ts` (with a first-order amplifier lag `amp_lag_s` like
    `ndclab.rig.apparatus.Imperfections`), ``C_y`` the compiled controller from the encoders to the
    effort (for `StateFeedback`, rates are backward differences). ``1 + L(z)`` is the sampled
    loop's characteristic function, so its margins include the sampling and lag losses.
    The loop is broken at the DAC.

    Parameters
    ----------
    params : PlantParams
        Plant parameters.
    controller : Controller
        Rig controller, compiled at `Ts` for ``params.n_disks`` encoders.
    Ts : float
        Sampling period (s), > 0.
    amp_lag_s : float
        Amplifier time constant (s), >= 0; 0 means no lag.

    Returns
    -------
    control.StateSpace
        SISO discrete system (sampling time `Ts`) from the effort back to the effort.

    Examples
    --------
    >>> from ndclab.linear.analysis import loop_margins
    >>> from ndclab.rig.controllers import StateFeedback
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> sf = StateFeedback(K=[0.717, 0.0294, 0.283, 0.0847])
    >>> L = sampled_open_loop(manual_plant(2), sf, 0.000884)
    >>> w = 2 * np.pi * np.logspace(-1, 2, 2000)
    >>> round(loop_margins(control.frd(L, w)).pm_deg)  # 60 deg without sampling
    58
    """
    cc = _compiled(params, controller, Ts, amp_lag_s)
    n = params.n_disks
    Ad, Bu, _, pos, _ = zoh_plant(params, amp_lag_s, Ts)  # the rig's own sampled plant
    C = np.zeros((n, Ad.shape[0]))
    C[np.arange(n), pos[:n]] = 1.0
    P = control.ss(Ad, Bu.reshape(-1, 1), C, np.zeros((n, 1)), Ts)
    nc = cc.Ac.shape[0]
    Dy = -cc.Dc[1 : 1 + n].reshape(1, n)
    if nc:
        Cy = control.ss(cc.Ac, cc.Bc[:, 1 : 1 + n], -cc.Cc.reshape(1, nc), Dy, Ts)
    else:
        Cy = control.ss([], [], [], Dy, Ts)
    return control.series(P, Cy)


def _compiled(params: PlantParams, controller: Controller, Ts: float,
              amp_lag_s: float) -> CompiledController:
    """Validate the common arguments; the controller compiled at `Ts`, unobservable states cut."""
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    positive(Ts, "Ts")
    nonnegative(amp_lag_s, "amp_lag_s")
    if not callable(getattr(controller, "compile", None)):
        raise TypeError(f"controller={show(controller)} must be a rig controller (with compile)")
    return _drop_unobservable(controller.compile(Ts, params.n_disks))


def _drop_unobservable(cc: CompiledController) -> CompiledController:
    """Remove controller states with no path to the output (e.g. a PID's unused integrator)."""
    keep = np.ones(cc.Ac.shape[0], dtype=bool)
    changed = True
    while changed:
        changed = False
        for j in np.flatnonzero(keep):
            others = keep.copy()
            others[j] = False
            if cc.Cc[j] == 0.0 and not np.any(cc.Ac[others, j] != 0.0):
                keep[j], changed = False, True
    return CompiledController(cc.Ac[np.ix_(keep, keep)], cc.Bc[keep], cc.Cc[keep], cc.Dc,
                              cc.y_states[keep], cc.open_loop)
