"""The course's matplotlib style and sharp (2x) inline figures: ``ndl.use_style()``."""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["STYLE", "use_style"]

#: The style sheet (a matplotlib ``.mplstyle`` file shipped with the package).
STYLE = Path(__file__).with_name("ndclab.mplstyle")


def use_style(retina: bool = True) -> None:
    """Apply the course style to matplotlib and, in a notebook, draw figures at 2x.

    Every lab calls it in its first cell. The style sets fonts of at least 9 pt at the
    displayed size of the labs' 80-dpi figures, light grids and thin lines; it changes no
    number. With `retina`, a Jupyter kernel's inline backend renders PNGs at twice the
    resolution and shows them at their natural size (sharp on high-density screens, in the
    book and in the handouts); outside a kernel only the style is applied.

    Parameters
    ----------
    retina : bool
        Ask the inline backend for 2x PNGs when running in an IPython kernel.

    Returns
    -------
    None
        The style is applied to ``matplotlib.rcParams`` in place.

    Raises
    ------
    TypeError
        If `retina` is not a bool.

    Examples
    --------
    >>> import matplotlib
    >>> use_style()
    >>> matplotlib.rcParams["font.size"] >= 9 * 72 / matplotlib.rcParams["figure.dpi"] * 96 / 72
    True
    """
    if not isinstance(retina, bool):
        raise TypeError(f"retina={retina!r} must be a bool")
    import matplotlib.pyplot as plt

    plt.style.use(STYLE)
    shell = getattr(sys.modules.get("IPython"), "get_ipython", lambda: None)()
    if retina and shell is not None and getattr(shell, "kernel", None) is not None:
        from matplotlib_inline.backend_inline import set_matplotlib_formats

        set_matplotlib_formats("retina")
