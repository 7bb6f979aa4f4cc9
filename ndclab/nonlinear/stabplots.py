"""Plots for absolute-stability results: characteristic loci, lambda_min(Z + Z^H), circle, Popov."""

from __future__ import annotations

from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Circle

from ndclab.rig.style import styled

if TYPE_CHECKING:
    from ndclab.nonlinear.absstab import CircleCriterionResult, SisoCircleResult
    from ndclab.nonlinear.popov import PopovResult

__all__ = [
    "plot_characteristic_loci",
    "plot_circle",
    "plot_min_eigenvalue",
    "plot_popov",
]


#: a legend with short handles and little padding, for crowded axes
_COMPACT_LEGEND = {"handlelength": 1.2, "handletextpad": 0.5, "columnspacing": 1.0,
                   "borderaxespad": 0.3}


def _axes(ax: Axes | None) -> Axes:
    return plt.gca() if ax is None else ax


@styled
def plot_characteristic_loci(result: CircleCriterionResult, ax: Axes | None = None) -> Axes:
    """Characteristic loci of Kmin G over the full contour, with the critical point -1.

    Parameters
    ----------
    result : CircleCriterionResult
        From `absstab.circle_criterion_mimo`.
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None draws on the current axes (``plt.gca()``).

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Examples
    --------
    >>> import control as ct
    >>> from ndclab.nonlinear.absstab import circle_criterion_mimo
    >>> r = circle_criterion_mimo(ct.tf([1], [1, 3, 3, 1]), [[1.0]], [[2.0]])
    >>> fig, ax = plt.subplots()
    >>> plot_characteristic_loci(r, ax=ax) is ax
    True
    >>> plt.close(fig)
    """
    ax = _axes(ax)
    for i, branch in enumerate(result.loci):
        (line,) = ax.plot(branch.real, branch.imag, lw=1.2, label=f"locus {i + 1}")
        ax.plot(branch.real, -branch.imag, lw=0.8, ls="--", color=line.get_color())
    ax.plot([-1.0], [0.0], "r+", ms=10, mew=2, label="-1")
    ax.set_xlabel("Re")
    ax.set_ylabel("Im")
    ax.set_title(f"Characteristic loci of Kmin G ({result.n_encirclements} encirclements)")
    ax.axhline(0, color="0.8", lw=0.5)
    ax.axvline(0, color="0.8", lw=0.5)
    # one entry per locus and one for -1: from four entries on, two compact columns (one
    # column of the 6x6 Teq of Lab 14 covered most of an axes half a lab figure wide)
    ax.legend(ncol=1 if len(result.loci) < 3 else 2, **_COMPACT_LEGEND)
    return ax


@styled
def plot_min_eigenvalue(result: CircleCriterionResult, ax: Axes | None = None) -> Axes:
    """Plot lambda_min(Z(jw) + Z(jw)^H) versus frequency (rad/s), marking the minimum.

    Parameters
    ----------
    result : CircleCriterionResult
        From `absstab.circle_criterion_mimo`; `omega` and `min_eig` are drawn.
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None draws on the current axes (``plt.gca()``).

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Examples
    --------
    >>> import control as ct
    >>> from ndclab.nonlinear.absstab import circle_criterion_mimo
    >>> r = circle_criterion_mimo(ct.tf([1], [1, 3, 3, 1]), [[0.0]], [[2.0]])
    >>> fig, ax = plt.subplots()
    >>> plot_min_eigenvalue(r, ax=ax) is ax
    True
    >>> plt.close(fig)
    """
    ax = _axes(ax)
    w = result.omega
    keep = w > 0
    ax.semilogx(w[keep], result.min_eig[keep], lw=1.2)
    ax.axhline(0.0, color="r", lw=0.8)
    if result.omega_min_eig > 0:
        ax.plot([result.omega_min_eig], [result.min_eig_value], "ko", ms=4,
                label=f"min {result.min_eig_value:.3g} at {result.omega_min_eig:.3g} rad/s")
        ax.legend()
    ax.set_xlabel("frequency (rad/s)")
    ax.set_ylabel(r"$\lambda_{min}(Z + Z^H)$")
    return ax


@styled
def plot_circle(result: SisoCircleResult, ax: Axes | None = None) -> Axes:
    """Plot the Nyquist curve of G with the disc D(k1, k2) (or the half plane for k1 = 0).

    Parameters
    ----------
    result : SisoCircleResult
        From `absstab.circle_criterion`; the disc is green when it passed, red when not.
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None draws on the current axes (``plt.gca()``).

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Examples
    --------
    >>> import control as ct
    >>> from ndclab.nonlinear.absstab import circle_criterion
    >>> r = circle_criterion(ct.tf([1], [1, 3, 3, 1]), 0.5, 2.0)
    >>> fig, ax = plt.subplots()
    >>> plot_circle(r, ax=ax) is ax
    True
    >>> plt.close(fig)
    """
    ax = _axes(ax)
    g = result.nyquist
    ax.plot(g.real, g.imag, lw=1.2, label="G(jw)")
    ax.plot(g.real, -g.imag, lw=0.8, ls="--", color="C0")
    color = "C2" if result.passed else "C3"
    if np.isfinite(result.radius):
        ax.add_patch(Circle((result.center, 0.0), result.radius, color=color, alpha=0.3,
                            label=f"D({result.k1:g}, {result.k2:g})"))
    else:
        ax.axvline(result.center, color=color, label=f"Re = {result.center:.3g}")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("Re")
    ax.set_ylabel("Im")
    ax.set_title("Circle criterion: " + ("passed" if result.passed else "failed"))
    ax.legend()
    return ax


@styled
def plot_popov(result: PopovResult, ax: Axes | None = None) -> Axes:
    """Draw the Popov plot (Re G, w Im G) with the Popov line through -1/k of slope 1/q.

    Parameters
    ----------
    result : PopovResult
        From `popov.popov_criterion`; the line uses `q`, or `q_k_max` when infeasible.
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None draws on the current axes (``plt.gca()``).

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Examples
    --------
    >>> import control as ct
    >>> from ndclab.nonlinear.popov import popov_criterion
    >>> r = popov_criterion(ct.tf([1], [1, 3, 3, 1]), 6.0)
    >>> fig, ax = plt.subplots()
    >>> plot_popov(r, ax=ax) is ax
    True
    >>> plt.close(fig)
    """
    ax = _axes(ax)
    ax.plot(result.x, result.y, lw=1.2, label=r"$(\mathrm{Re}\,G, \omega\,\mathrm{Im}\,G)$")
    x0 = -1.0 / result.k
    q = result.q if np.isfinite(result.q) else result.q_k_max
    ylim = np.array([result.y.min(), result.y.max()])
    span = max(1e-9, ylim[1] - ylim[0])
    yy = np.array([ylim[0] - 0.2 * span, ylim[1] + 0.2 * span])
    ax.plot(x0 + q * yy, yy, "r--", lw=1.0, label=f"Popov line, q = {q:.3g}")
    ax.plot([x0], [0.0], "r+", ms=10, mew=2)
    ax.set_xlabel(r"Re $G(j\omega)$")
    ax.set_ylabel(r"$\omega$ Im $G(j\omega)$")
    ax.set_title(f"Popov: k = {result.k:g}, " + ("passed" if result.passed else "failed"))
    ax.legend()
    return ax
