"""A figure redrawn in place on every slider move, shown as a PNG in an ipywidgets.Image."""

from __future__ import annotations

import math
import numbers
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from io import BytesIO
from typing import TYPE_CHECKING, Any

import numpy as np

from ndclab import validate

if TYPE_CHECKING:
    import ipywidgets
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["LivePanel"]


def _real(value: object, name: str) -> float:
    """Return `value` as a float; ValueError naming `name` unless it is a finite real number."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) \
            or not math.isfinite(value):
        raise ValueError(f"{name}={value!r} must be a finite number")
    return float(value)


class LivePanel:
    """Sliders, a status line and a figure that each slider move redraws in place.

    The figure (a plain :class:`matplotlib.figure.Figure` with an Agg canvas, never a pyplot
    figure) and its artists are created once; its layout is computed once (tight layout on
    the first data) and then kept. :meth:`update` re-simulates, updates the artists and puts
    the PNG of the figure in :attr:`image`; the sliders call it on every value change.
    Building the panel renders once and returns: nothing ever waits for a front end.

    Rendering is split in two layers. The data layer (every line in ``ax.lines``, the
    legends, the titles and the spines) is drawn on each update; the rest (axes background,
    patches, grid, ticks and labels) is drawn only when an axis' limits change, and is
    otherwise restored from a saved copy (blitting). The PNG is the same, pixel for pixel,
    as ``figure.savefig`` of the same state. So that the limits do not change on every move,
    the y limits of the panel are rounded out to major ticks
    (``axes.autolimit_mode = "round_numbers"``), and the limits shown are kept while the new
    rounded ones fit inside them and span at least :attr:`KEEP_FILL` of them; the book's
    static figures keep matplotlib's default data limits. A change to any other artist in
    `build`'s ``draw`` must come with a limit change, or it is not redrawn.

    Parameters
    ----------
    simulate : callable
        ``simulate(**values)`` runs the simulation for the slider values (keyword arguments
        named as in `sliders`) and returns the data to draw; it raises ValueError, naming the
        parameter, on bad values.
    build : callable
        ``build(axes)`` creates the artists on the panel's two Axes (left, right) and returns
        ``draw(data)``, which updates them in place for what `simulate` returned and
        autoscales the Axes (``relim``, ``autoscale_view``).
    sliders : mapping of str to ipywidgets.ValueWidget
        The controls, by parameter name; their current values are the defaults of
        :meth:`update` and are drawn once on construction.
    figsize : tuple of float
        Figure size (inches).
    dpi : float
        Figure resolution (dots per inch): the PNG is ``figsize * dpi`` pixels.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The figure, the same object for the panel's whole life.
    axes : tuple of matplotlib.axes.Axes
        Its two Axes (left, right).
    simulate : callable
        The `simulate` argument (what :meth:`update` calls first).
    sliders : dict of str to ipywidgets.ValueWidget
        The controls, by parameter name.
    status : ipywidgets.Label
        Time of the last update, a warning of the simulation, or why values were refused.
    image : ipywidgets.Image
        The PNG of the figure after the last update.
    widget : ipywidgets.VBox
        What a notebook displays: the sliders in a row, `status` and `image`. It carries the
        panel as ``widget.ndclab_panel`` and its update as ``widget.ndclab_update``.
    full_redraws : int
        How many updates redrew the background layer (the limits changed), for benches.
    KEEP_FILL : float
        Class constant 0.6: the y limits shown stay while the data's rounded range spans at
        least this fraction of them (fewer redraws of the background, steadier axes).
    """

    KEEP_FILL = 0.6

    def __init__(self, simulate: Callable[..., Any], build: Callable[[Sequence[Axes]],
                 Callable[[Any], None]], sliders: Mapping[str, ipywidgets.ValueWidget], *,
                 figsize: tuple[float, float] = (8.0, 3.0), dpi: float = 80.0) -> None:
        import ipywidgets as w
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        for name, fn in (("simulate", simulate), ("build", build)):
            if not callable(fn):
                raise TypeError(f"{name}={fn!r} must be callable")
        if not isinstance(sliders, Mapping):
            raise TypeError(f"sliders={sliders!r} must be a mapping {{name: ipywidgets slider}}")
        if not sliders or not all(isinstance(s, w.ValueWidget) for s in sliders.values()):
            raise (ValueError if not sliders else TypeError)(
                f"sliders={dict(sliders)!r} must map names to ipywidgets sliders")
        if not isinstance(figsize, tuple | list):
            raise TypeError(f"{figsize=} must be (width, height) in inches")
        if len(figsize) != 2:
            raise ValueError(f"{figsize=} must be (width, height) in inches")
        for v in figsize:
            validate.real(v, "figsize item", ">0")
        validate.real(dpi, "dpi", ">0")
        self.simulate = simulate
        self.sliders = dict(sliders)
        self.figure: Figure = Figure(figsize=figsize, dpi=dpi, layout="none")
        FigureCanvasAgg(self.figure)
        self.axes = tuple(self.figure.subplots(1, 2))
        self._draw = build(self.axes)
        self.status = w.Label()
        self.image = w.Image(format="png")
        self.widget = w.VBox([w.HBox(list(self.sliders.values())), self.status, self.image])
        self.widget.ndclab_panel = self
        self.widget.ndclab_update = self.update
        self.full_redraws = 0
        self._background: tuple[object, object] | None = None  # (limits, saved pixels)
        self.update()
        for slider in self.sliders.values():
            slider.observe(self._on_change, names="value")

    def slider_values(self) -> dict[str, float]:
        """Return the sliders' current values.

        Returns
        -------
        dict of str to float
            ``{parameter name: value}`` in the order of the sliders.
        """
        return {name: s.value for name, s in self.sliders.items()}

    def update(self, **values: float) -> bytes:
        """Re-simulate, update the figure's artists in place and show the new PNG.

        This is what a slider move calls (with no arguments). The sliders themselves are not
        moved; a warning of the simulation (e.g. an unstable design) is shown in
        :attr:`status` and issued again.

        Parameters
        ----------
        **values : float
            Parameter values by slider name; the ones not given take the sliders' values.

        Returns
        -------
        bytes
            The PNG now shown by :attr:`image` (``image.value`` holds the same bytes).

        Raises
        ------
        ValueError
            If a name is not one of the sliders', a value is not a finite number, or the
            simulation refuses a value; the message names the parameter. The figure is then
            left as it was.
        """
        t0 = time.perf_counter()
        unknown = sorted(set(values) - set(self.sliders))
        if unknown:
            raise ValueError(f"unknown parameter {unknown[0]!r}: this panel's parameters "
                             f"are {', '.join(self.sliders)}")
        merged = self.slider_values() | values
        merged = {name: _real(v, name) for name, v in merged.items()}
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            data = self.simulate(**merged)
        t_sim = time.perf_counter()
        self._draw(data)
        png = self._render()
        self.image.value = png
        t1 = time.perf_counter()
        note = f"; {caught[0].message}" if caught else ""
        self.status.value = (f"updated in {1e3 * (t1 - t0):.0f} ms "
                             f"(simulation {1e3 * (t_sim - t0):.0f} ms){note}")
        for wm in caught:
            warnings.warn_explicit(wm.message, wm.category, wm.filename, wm.lineno)
        return png

    def _layer(self) -> list:
        """Return the data layer in z-order, marked animated (drawn by us, not ``draw()``)."""
        layer = []
        for ax in self.axes:
            layer += [*ax.lines, ax.title, *ax.spines.values()]
            if ax.get_legend() is not None:
                layer.append(ax.get_legend())
        for a in layer:
            a.set_animated(True)
        return sorted(layer, key=lambda a: a.get_zorder())

    def _render(self) -> bytes:
        """Draw the figure (background restored when the limits did not change) as PNG."""
        import matplotlib as mpl
        from matplotlib.layout_engine import TightLayoutEngine
        from PIL import Image

        with mpl.rc_context({"axes.autolimit_mode": "round_numbers"}):
            for k, ax in enumerate(self.axes):
                if not ax.get_autoscaley_on():
                    continue
                ax.autoscale_view(scalex=False)  # y only: x keeps what ``draw`` chose
                lo, hi = ax.get_ylim()
                if self._background is not None:  # keep the shown limits if they still fit
                    lo0, hi0 = self._background[0][k][1]
                    if lo0 <= lo and hi <= hi0 and hi - lo >= self.KEEP_FILL * (hi0 - lo0):
                        ax.set_ylim(lo0, hi0, auto=True)
        if self._background is None:  # first data: fix the layout once, for good
            TightLayoutEngine().execute(self.figure)
        layer = self._layer()
        canvas = self.figure.canvas
        limits = tuple((ax.get_xlim(), ax.get_ylim()) for ax in self.axes)
        if self._background is None or self._background[0] != limits:
            canvas.draw()  # everything but the data layer
            self._background = (limits, canvas.copy_from_bbox(self.figure.bbox))
            self.full_redraws += 1
        else:
            canvas.restore_region(self._background[1])
        for artist in layer:
            self.figure.draw_artist(artist)
        buf = BytesIO()
        Image.fromarray(np.asarray(canvas.buffer_rgba())).save(buf, format="png",
                                                                compress_level=1)
        return buf.getvalue()

    def _on_change(self, change: dict) -> None:
        """Slider observer: redraw, or say in the status line why the values were refused."""
        try:
            self.update()
        except ValueError as exc:
            self.status.value = f"not redrawn: {exc}"
