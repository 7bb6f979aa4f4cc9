"""Block diagrams of the paper's NDC loops (O'Brien & O'Brien 2019, Figs. 2-3), reconstructed."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from ndclab.course.diagrams import Diagram
from ndclab.rig.style import styled
from ndclab.validate import positive, show, text

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["ndc_block_diagram"]


@styled
def ndc_block_diagram(paths: Sequence[tuple[str, str]], *, ax: Axes | None = None,
                      title: str = "", row_gap: float = 1.2) -> Axes:
    """Draw the NDC loop: C(s), the actuator A(u), P(s), U1 paths B1i -> N1i and the U3 NDC.

    The reconstruction of ``ndclab.nonlinear.architectures`` (the paper's Figs. 2 and 3 are
    lost in its OCR): every nonlinearity takes the controller output u,
    ``u = C e - sum_i N1i B1i(u) - TNDC3 (u - B3(u))``, ``y = P (A(u) + d)``, ``e = -y``.
    The U1 paths are drawn one row each, the U3 NDC in the bottom row; their outputs are summed
    and subtracted at the output of C.

    Parameters
    ----------
    paths : sequence of (str, str)
        Mathtext labels (B1i block, N1i block) of the U1 paths, top row first, at least one.
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None makes a new figure sized to the diagram.
    title : str
        Title of the axes.
    row_gap : float
        Vertical distance between the rows (diagram units), positive.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> ax = ndc_block_diagram([(r"$B_{11}(u)$", r"$N_{11}(s)$")], title="Fig. 2")
    >>> ax.get_title()
    'Fig. 2'
    >>> plt.close(ax.figure)
    """
    rows = _label_pairs(paths)
    positive(row_gap, "row_gap")
    text(title, "title")
    d = Diagram()
    d.point("r", at=(0.0, 0.0))
    d.sum("e", at=(1.0, 0.0))
    d.block("C", r"$C(s)$", at=(2.3, 0.0))
    d.sum("s", at=(3.6, 0.0))
    d.branch("bu", at=(8.4, 0.0))
    d.block("A", r"$A(u)$", at=(9.6, 0.0))
    d.sum("sd", at=(10.9, 0.0))
    d.point("d", at=(10.9, -1.0))
    d.block("P", r"$P(s)$", at=(12.2, 0.0))
    d.branch("by", at=(13.4, 0.0))
    d.point("y", at=(14.4, 0.0))
    d.connect("r", "e", sign="+")
    d.connect("e", "C", label=r"$e$")
    d.connect("C", "s", sign="+")
    d.connect("s", "bu", label=r"$u$")
    d.connect("bu", "A")
    d.connect("A", "sd", sign="+")
    d.connect("d", "sd", label=r"$d$", sign="+")
    d.connect("sd", "P")
    d.connect("P", "by")
    d.connect("by", "y", label=r"$y$")
    d.connect("by", "e", route="above", depth=1.0, sign="-")
    labels = rows + [(r"$u - B_3(u)$", r"$T_{NDC3}(s)$")]
    n = len(labels)
    for i, (b_lab, n_lab) in enumerate(labels):
        yr = -(i + 1) * row_gap
        d.branch(f"bp{i}", at=(8.4, yr)) if i < n - 1 else d.point(f"bp{i}", at=(8.4, yr))
        d.block(f"B{i}", b_lab, at=(6.9, yr), width=1.6)
        d.block(f"N{i}", n_lab, at=(5.0, yr), width=1.6)
        if i < n - 1:
            d.sum(f"ret{i}", at=(3.6, yr))  # one sum per row; the last row joins the one above
        d.connect("bu" if i == 0 else f"bp{i - 1}", f"bp{i}", arrow=False)
        d.connect(f"bp{i}", f"B{i}")
        d.connect(f"B{i}", f"N{i}")
        if i < n - 1:
            d.connect(f"N{i}", f"ret{i}", sign="+")
        else:
            d.connect(f"N{i}", f"ret{i - 1}", route="hv", sign="+")
        if 0 < i < n - 1:
            d.connect(f"ret{i}", f"ret{i - 1}", sign="+")
    d.connect("ret0", "s", sign="-")
    return d.draw(ax=ax, title=title)


def _label_pairs(paths: object) -> list[tuple[str, str]]:
    """Return `paths` as a non-empty list of (str, str) pairs, or raise naming the bad entry."""
    if isinstance(paths, str) or not isinstance(paths, Sequence):
        raise TypeError(f"paths={show(paths)} must be a sequence of (str, str) pairs")
    if not paths:
        raise ValueError(f"paths={show(paths)} must hold at least one (B1i, N1i) pair")
    for i, p in enumerate(paths):
        if isinstance(p, str) or not isinstance(p, Sequence):
            raise TypeError(f"paths[{i}]={show(p)} must be a pair (str, str)")
        if len(p) != 2:
            raise ValueError(f"paths[{i}]={show(p)} must be a pair (str, str), not {len(p)}")
        text(p[0], f"paths[{i}][0]")
        text(p[1], f"paths[{i}][1]")
    return [(p[0], p[1]) for p in paths]
