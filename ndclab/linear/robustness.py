"""Robustness of a state-feedback design: the unit spread and parameter sweeps (§6.11i 3)."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from ndclab.linear._common import check_params
from ndclab.linear.analysis import loop_margins, state_feedback_open_loop
from ndclab.rig.ecp205 import plant_matrices
from ndclab.rig.hardware import draw_unit
from ndclab.rig.style import styled

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ndclab.rig.ecp205 import PlantParams

__all__ = ["SWEEPABLE", "ParameterSweep", "UnitSpread", "parameter_sweep", "unit_spread"]

#: Parameters `parameter_sweep` can scale; ``khw`` is the forward-path gain.
SWEEPABLE = ("khw", "J1", "J2", "J3", "k1", "k2", "c1", "c2", "c3")

#: Forward-path gain factors `unit_spread` scans for the gain limits.
_GAIN_GRID = np.geomspace(0.01, 100.0, 21)


def _gains(params: PlantParams, K: ArrayLike) -> np.ndarray:
    arr = np.asarray(K, dtype=float)
    if arr.ndim != 1 or arr.size != 2 * params.n_disks or not np.all(np.isfinite(arr)):
        raise ValueError(f"K={K!r} must be {2 * params.n_disks} finite state-feedback gains")
    return arr


def _poles(params: PlantParams, K: np.ndarray) -> np.ndarray:
    """Closed-loop poles ``eig(A - B K)`` (rad/s), sorted by magnitude, then imaginary part."""
    A, Bu, _ = plant_matrices(params)
    p = np.linalg.eigvals(A - np.outer(Bu, K))
    return p[np.lexsort((p.imag, np.abs(p)))]


@dataclass(frozen=True)
class UnitSpread:
    """One state-feedback design on many apparatus: closed-loop poles and loop margins.

    Attributes
    ----------
    units : tuple of int
        The unit seeds (``Rig(unit=...)``).
    params : tuple of PlantParams
        Each unit's plant (the ``params`` of ``Rig(config, unit=u)``).
    poles : numpy.ndarray
        Closed-loop poles (rad/s), shape ``(n_units, n_states)``.
    gain_low, gain_high : numpy.ndarray
        Forward-path gain factors (on ``khw``) nearest to 1 below and above which the loop
        is unstable, per unit (`parameter_sweep` over 0.01 ... 100): 0 when no reduction
        and ``inf`` when no increase down or up to there destabilizes it.
    pm_deg : numpy.ndarray
        Phase margin (deg) per unit.
    crossover_hz : numpy.ndarray
        Gain-crossover frequency (Hz) per unit.
    """

    units: tuple[int, ...]
    params: tuple[PlantParams, ...]
    poles: np.ndarray
    gain_low: np.ndarray
    gain_high: np.ndarray
    pm_deg: np.ndarray
    crossover_hz: np.ndarray

    @property
    def max_real_hz(self) -> np.ndarray:
        """Largest real part of the closed-loop poles per unit (Hz; < 0: stable)."""
        return self.poles.real.max(axis=1) / (2 * np.pi)

    @styled
    def plot(self, ax: Axes | None = None, label: str | None = None) -> Axes:
        """Draw the pole cloud of all units in the s-plane (Hz), as Fig. 6.7-2i.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None creates a new figure.
        label : str, optional
            Legend label of the cloud.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on.
        """
        from ndclab.rig.plots import plot_poles_hz

        ax = plot_poles_hz([self.poles.ravel()], ax=ax,
                           labels=None if label is None else [label], marker=".")
        ax.set_xlabel("Real (Hz)")
        ax.set_ylabel("Imaginary (Hz)")
        return ax


def unit_spread(K: ArrayLike, units: Iterable[int], *, config: int = 2) -> UnitSpread:
    """Run the analysis of one gain vector `K` on the Plant #`config` of every unit.

    Parameters
    ----------
    K : array_like
        State-feedback gains, length ``2 * config``, as designed (e.g. on the nominal model).
    units : iterable of int
        Unit seeds (>= 0); each is drawn as ``Rig(unit=u)`` draws it (`draw_unit`).
    config : int
        Plant number 1, 2 or 3.

    Returns
    -------
    UnitSpread
        Per unit: its plant, the closed-loop poles, the forward-path gain limits and the
        phase margin of ``K (sI - A)^-1 B``.

    Examples
    --------
    >>> s = unit_spread([0.717, 0.0294, 0.283, 0.0847], range(3))
    >>> s.poles.shape, bool(np.all(s.max_real_hz < 0)), bool(np.all(s.gain_high == np.inf))
    ((3, 4), True, True)
    """
    us = tuple(int(u) for u in units)
    if not us:
        raise ValueError("units must not be empty")
    if any(u < 0 for u in us):
        raise ValueError(f"units={list(us)} must be non-negative seeds")
    params = tuple(draw_unit(u)[0].plant(config) for u in us)
    K = _gains(params[0], K)
    poles, low, high, pm, wc = [], [], [], [], []
    for p in params:
        poles.append(_poles(p, K))
        lim = np.array(parameter_sweep(p, K, "khw", _GAIN_GRID).limits)
        low.append(float(lim[lim < 1].max()) if np.any(lim < 1) else 0.0)
        high.append(float(lim[lim > 1].min()) if np.any(lim > 1) else np.inf)
        m = loop_margins(state_feedback_open_loop(p, K))
        pm.append(m.pm_deg)
        wc.append(m.gain_crossover_hz)
    return UnitSpread(units=us, params=params, poles=np.array(poles), gain_low=np.array(low),
                      gain_high=np.array(high), pm_deg=np.array(pm), crossover_hz=np.array(wc))


@dataclass(frozen=True)
class ParameterSweep:
    """Closed-loop stability of one design while one plant parameter is scaled.

    Attributes
    ----------
    name : str
        The scaled parameter (one of `SWEEPABLE`; ``khw``: the forward-path gain).
    factors : numpy.ndarray
        Scale factors on the nominal value, increasing, shape ``(n,)``.
    max_real : numpy.ndarray
        Largest real part of the closed-loop poles (rad/s) at each factor.
    limits : tuple of float
        Factors where the loop changes between stable and unstable (refined between grid
        points), in increasing order; empty if it never does on the grid.
    """

    name: str
    factors: np.ndarray
    max_real: np.ndarray
    limits: tuple[float, ...]

    @property
    def stable(self) -> np.ndarray:
        """True where every closed-loop pole is in the open left half plane."""
        return self.max_real < 0

    @styled
    def plot(self, ax: Axes | None = None, label: str | None = None) -> Axes:
        """Draw the largest real part (Hz) against the factor, with the stability limits.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None uses the current Axes (``plt.gca()``).
        label : str, optional
            Legend label of the curve; None: the parameter name.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on (log factor axis).
        """
        if ax is None:
            import matplotlib.pyplot as plt

            ax = plt.gca()
        line, = ax.semilogx(self.factors, self.max_real / (2 * np.pi),
                            label=self.name if label is None else label)
        for f in self.limits:
            ax.axvline(f, color=line.get_color(), ls=":", lw=1.0)
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xlabel(f"factor on nominal {self.name}")
        ax.set_ylabel("largest real part of the poles (Hz)")
        return ax


def parameter_sweep(params: PlantParams, K: ArrayLike, name: str,
                    factors: ArrayLike) -> ParameterSweep:
    """Scale one parameter of `params` by each factor and track closed-loop stability (§6.11i 3b).

    Each sign change of the largest real part between neighbouring factors is refined by
    ``scipy.optimize.brentq`` to the factor where a pole crosses the imaginary axis.

    Parameters
    ----------
    params : PlantParams
        The nominal plant.
    K : array_like
        State-feedback gains, length ``2 * params.n_disks``, fixed during the sweep.
    name : str
        Parameter to scale, one of `SWEEPABLE` that `params` has (``khw``: forward-path
        gain, the same as scaling every gain of ``K``).
    factors : array_like
        Scale factors, positive and strictly increasing, at least 2.

    Returns
    -------
    ParameterSweep
        The largest real part at each factor and the refined stability limits.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> sw = parameter_sweep(manual_plant(2), [0.717, 0.0294, 0.283, 0.0847], "khw",
    ...                      np.geomspace(0.1, 10, 21))
    >>> [round(f, 3) for f in sw.limits]  # §6.7i: it tolerates a gain reduction to 0.33x
    [0.329]
    """
    p = check_params(params)
    if name not in SWEEPABLE:
        raise ValueError(f"name={name!r} must be one of {SWEEPABLE}")
    nominal = getattr(p, name)
    if nominal == 0:
        raise ValueError(f"{name}=0 in params: the plant (config={p.config}) has no {name}")
    K = _gains(p, K)
    f = np.asarray(factors, dtype=float)
    if f.ndim != 1 or f.size < 2 or not (np.all(np.isfinite(f)) and np.all(f > 0)):
        raise ValueError(f"factors={factors!r} must be at least 2 positive numbers")
    if not np.all(np.diff(f) > 0):
        raise ValueError("factors must be strictly increasing")

    def worst(x: float) -> float:
        return float(_poles(dataclasses.replace(p, **{name: x * nominal}), K).real.max())

    mr = np.array([worst(x) for x in f])
    limits = tuple(float(brentq(worst, f[i], f[i + 1], xtol=1e-7 * f[i + 1]))
                   for i in np.flatnonzero(np.sign(mr[:-1]) * np.sign(mr[1:]) < 0))
    return ParameterSweep(name=name, factors=f, max_real=mr, limits=limits)
