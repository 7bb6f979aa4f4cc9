"""The course's matplotlib style and sharp (2x) inline figures: ``ndl.use_style()``."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, ParamSpec, TypeVar

__all__ = ["STYLE", "styled", "use_style"]

#: The style sheet (a matplotlib ``.mplstyle`` file shipped with the package).
STYLE = Path(__file__).with_name("ndclab.mplstyle")

_P = ParamSpec("_P")
_R = TypeVar("_R")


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


@functools.cache
def _style_rc() -> dict[str, Any]:
    """Return the style sheet's settings, read and validated once."""
    import matplotlib

    return dict(matplotlib.rc_params_from_file(STYLE, use_default_template=False))


def styled(func: Callable[_P, _R]) -> Callable[_P, _R]:
    """Make a plotting function draw in the course style, wherever it is called.

    The wrapped function runs with the style sheet's settings in ``matplotlib.rcParams``
    (what ``matplotlib.style.context(STYLE)`` applies), which are put back as they were when
    it returns or raises. A figure or text the function creates gets the style's fonts and
    dpi even outside a lab; inside a lab (:func:`use_style` already applied) nothing changes,
    and the figures are the same to the byte. Only the sheet's own settings are saved and
    restored (17 values, parsed once): a call costs about 13 us, where ``style.context``,
    which copies and restores all of ``rcParams``, costs about 0.3 ms (matplotlib 3.11).
    Settings matplotlib reads only when a figure is drawn or saved (``savefig.*``, and the
    tick-label size from which an axis picks its number of ticks) still come from
    ``rcParams`` at that time.

    Parameters
    ----------
    func : callable
        The plotting function or method.

    Returns
    -------
    callable
        `func` with the same signature and docstring, run under the course style.

    Examples
    --------
    >>> import matplotlib
    >>> @styled
    ... def font_size() -> float:
    ...     return matplotlib.rcParams["font.size"]
    >>> with matplotlib.rc_context({"font.size": 10.0}):
    ...     font_size(), matplotlib.rcParams["font.size"]
    (11.0, 10.0)
    """

    @functools.wraps(func)
    def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        import matplotlib

        rc, style = matplotlib.rcParams, _style_rc()
        # _get/_set bypass re-validation (the values are validated already); matplotlib
        # keeps them stable under its deprecation policy (see RcParams._set)
        saved = {key: rc._get(key) for key in style}
        for key, value in style.items():
            rc._set(key, value)
        try:
            return func(*args, **kwargs)
        finally:
            for key, value in saved.items():
                rc._set(key, value)

    return wrapper
