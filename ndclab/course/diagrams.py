"""Block diagrams of control loops drawn with matplotlib: blocks, sums, branches, arrows."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ndclab.rig.style import styled
from ndclab.validate import flag, positive, real, show, text

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["ROUTES", "Connection", "Diagram", "Element"]

#: how :meth:`Diagram.connect` may route a line
ROUTES = ("auto", "hv", "vh", "below", "above")

_FONT = 11


@dataclass(frozen=True)
class Element:
    """One node of a diagram.

    Attributes
    ----------
    name : str
        Name that :meth:`Diagram.connect` refers to.
    kind : str
        ``"block"``, ``"sum"`` (summing junction), ``"branch"`` (pick-off dot) or
        ``"point"`` (a free end of a signal line, drawn as nothing).
    at : tuple of float
        Centre ``(x, y)`` in diagram units.
    label : str
        Text drawn in the block (mathtext such as ``r"$k_p$"``) or next to a point.
    size : tuple of float
        ``(width, height)`` of a block; ``(2 r, 2 r)`` of a sum; zeros otherwise.
    """

    name: str
    kind: str
    at: tuple[float, float]
    label: str = ""
    size: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class Connection:
    """One signal line from an element to another.

    Attributes
    ----------
    src, dst : str
        Names of the elements the line leaves and enters.
    label : str
        Signal name written next to the line (mathtext allowed).
    sign : str
        ``"+"``, ``"-"`` or ``""``: sign written where the line enters a sum.
    route : str
        One of :data:`ROUTES`.
    depth : float
        How far below (``"below"``) or above (``"above"``) the lower/upper end the line runs.
    label_at : float
        Where the label sits along the line, as a fraction of its length.
    arrow : bool
        Whether the line ends in an arrow head.
    via : tuple of tuple of float
        Corner points the line passes through; when not empty, they replace ``route``.
    """

    src: str
    dst: str
    label: str = ""
    sign: str = ""
    route: str = "auto"
    depth: float = 1.0
    label_at: float = 0.5
    arrow: bool = True
    via: tuple[tuple[float, float], ...] = ()


def _point(value: object, name: str) -> tuple[float, float]:
    """Return a position ``(x, y)`` (a tuple or list of two finite reals) as two floats."""
    if not isinstance(value, tuple | list):
        raise TypeError(f"{name}={show(value)} must be a pair (x, y) of numbers")
    if len(value) != 2:
        raise ValueError(f"{name}={show(value)} must be a pair (x, y), not {len(value)} numbers")
    return real(value[0], f"{name}[0]"), real(value[1], f"{name}[1]")


class Diagram:
    """A block diagram built by naming elements and connecting them, then drawn on an Axes.

    Coordinates are in diagram units (a block is 1.2 x 0.7 by default); :meth:`draw` keeps
    the aspect ratio equal, hides the axes and fits the limits to the elements.

    Attributes
    ----------
    elements : dict of str to Element
        The elements, by name, in the order they were added.
    connections : list of Connection
        The signal lines, in the order they were added.

    Examples
    --------
    >>> d = Diagram()
    >>> d.point("r", at=(0, 0))
    >>> d.sum("e", at=(1.5, 0))
    >>> d.block("C", r"$C(s)$", at=(3, 0))
    >>> d.block("P", r"$P(s)$", at=(5, 0))
    >>> d.branch("b", at=(6.5, 0))
    >>> d.point("y", at=(7.5, 0))
    >>> d.connect("r", "e", label=r"$r$", sign="+")
    >>> d.connect("e", "C", label=r"$e$")
    >>> d.connect("C", "P", label=r"$u$")
    >>> d.connect("P", "b")
    >>> d.connect("b", "y", label=r"$y$")
    >>> d.connect("b", "e", route="below", sign="-")
    >>> ax = d.draw(title="Unity feedback")
    >>> len(ax.patches) >= 3
    True
    """

    def __init__(self) -> None:
        self.elements: dict[str, Element] = {}
        self.connections: list[Connection] = []

    def _add(self, element: Element) -> None:
        text(element.name, "name", blank_ok=False)
        if element.name in self.elements:
            raise ValueError(f"duplicate element name {element.name!r}")
        self.elements[element.name] = element

    def block(self, name: str, label: str, at: tuple[float, float],
              width: float = 1.2, height: float = 0.7) -> None:
        r"""Add a rectangular block with ``label`` written in it.

        Parameters
        ----------
        name : str
            Name used by :meth:`connect`; unique in the diagram.
        label : str
            Text in the block, e.g. ``r"$k_p k_{hw}$"`` (mathtext, no MyST).
        at : tuple of float
            Centre ``(x, y)``.
        width, height : float
            Size of the rectangle in diagram units, positive.

        Examples
        --------
        >>> d = Diagram()
        >>> d.block("P", r"$\frac{1}{J s^2}$", at=(0, 0), width=1.5)
        >>> d.elements["P"].size
        (1.5, 0.7)
        """
        size = (positive(width, "width"), positive(height, "height"))
        self._add(Element(name, "block", _point(at, "at"), text(label, "label"), size))

    def sum(self, name: str, at: tuple[float, float], radius: float = 0.2) -> None:
        """Add a summing junction (a circle); signs come with :meth:`connect`.

        Parameters
        ----------
        name : str
            Name used by :meth:`connect`; unique in the diagram.
        at : tuple of float
            Centre ``(x, y)``.
        radius : float
            Radius of the circle, positive.

        Examples
        --------
        >>> d = Diagram()
        >>> d.sum("e", at=(1, 0))
        >>> d.elements["e"].kind
        'sum'
        """
        r = positive(radius, "radius")
        self._add(Element(name, "sum", _point(at, "at"), "", (2.0 * r, 2.0 * r)))

    def branch(self, name: str, at: tuple[float, float]) -> None:
        """Add a branch (pick-off) point, drawn as a dot.

        Parameters
        ----------
        name : str
            Name used by :meth:`connect`; unique in the diagram.
        at : tuple of float
            Position ``(x, y)``.

        Examples
        --------
        >>> d = Diagram()
        >>> d.branch("b", at=(4, 0))
        """
        self._add(Element(name, "branch", _point(at, "at")))

    def point(self, name: str, at: tuple[float, float], label: str = "") -> None:
        """Add a free end of a signal line (an input or an output), drawn as nothing.

        Parameters
        ----------
        name : str
            Name used by :meth:`connect`; unique in the diagram.
        at : tuple of float
            Position ``(x, y)``.
        label : str
            Optional text written just outside the end (left of an input, right of an
            output); a connection's own ``label`` is usually enough.

        Examples
        --------
        >>> d = Diagram()
        >>> d.point("r", at=(0, 0), label=r"$r$")
        """
        self._add(Element(name, "point", _point(at, "at"), text(label, "label")))

    def connect(self, src: str, dst: str, label: str = "", sign: str = "",
                route: str = "auto", depth: float = 1.0, label_at: float = 0.5,
                arrow: bool | None = None,
                via: tuple[tuple[float, float], ...] = ()) -> None:
        """Draw a signal line from ``src`` to ``dst``.

        Parameters
        ----------
        src, dst : str
            Names of elements added before.
        label : str
            Signal name written beside the line (above a horizontal, right of a vertical
            segment).
        sign : str
            ``"+"`` or ``"-"`` written where the line enters a sum, or ``""``.
        route : str
            ``"auto"``: straight if the ends share x or y, else ``"hv"``; ``"hv"``:
            horizontal then vertical; ``"vh"``: vertical then horizontal; ``"below"`` /
            ``"above"``: down (up) from ``src``, across, and up (down) into ``dst`` -- a
            feedback path drawn below (above) the forward path.
        depth : float
            For ``"below"``/``"above"``: distance of the return line from the lower
            (upper) of the two ends, positive.
        label_at : float
            Position of the label along the line, as a fraction of its length in [0, 1].
        arrow : bool or None
            Arrow head at ``dst``; None: yes, except into a branch point.
        via : tuple of tuple of float
            Corner points ``(x, y)`` the line passes through, in order; when given, they
            replace ``route``.

        Examples
        --------
        >>> d = Diagram()
        >>> d.sum("e", at=(0, 0)); d.block("K", "$K$", at=(2, 0))
        >>> d.connect("K", "e", route="below", sign="-", label="$y$")
        >>> d.connections[0].route
        'below'
        """
        for which, name in (("src", src), ("dst", dst)):
            if name not in self.elements:
                raise ValueError(f"{which}={name!r} is not an element of the diagram "
                                 f"(known: {sorted(self.elements)})")
        if sign not in ("", "+", "-"):
            raise ValueError(f"{sign=} must be '+', '-' or ''")
        if sign and self.elements[dst].kind != "sum":
            raise ValueError(f"{sign=} given but dst={dst!r} is not a sum")
        if route not in ROUTES:
            raise ValueError(f"{route=} must be one of {ROUTES}")
        text(label, "label")
        depth_f = positive(depth, "depth")
        if not 0.0 <= real(label_at, "label_at") <= 1.0:
            raise ValueError(f"{label_at=} must be in [0, 1]")
        arrow = self.elements[dst].kind != "branch" if arrow is None else flag(arrow, "arrow")
        if not isinstance(via, tuple | list):
            raise TypeError(f"via={show(via)} must be a sequence of pairs (x, y)")
        corners = tuple(_point(p, f"via[{i}]") for i, p in enumerate(via))
        self.connections.append(Connection(src, dst, label, sign, route, depth_f,
                                           float(label_at), arrow, corners))

    def path(self, connection: Connection) -> list[tuple[float, float]]:
        """Corner points of a connection's line, from the edge of ``src`` to that of ``dst``.

        Parameters
        ----------
        connection : Connection
            One of :attr:`connections`.

        Returns
        -------
        list of tuple of float
            The points ``(x, y)``; the first lies on the outline of ``src``, the last on the
            outline of ``dst``.

        Examples
        --------
        >>> d = Diagram()
        >>> d.block("A", "$A$", at=(0, 0)); d.block("B", "$B$", at=(3, 0))
        >>> d.connect("A", "B")
        >>> d.path(d.connections[0])
        [(0.6, 0.0), (2.4, 0.0)]
        """
        if not isinstance(connection, Connection):
            raise TypeError(f"connection={show(connection)} must be a Connection")
        a, b = self.elements[connection.src], self.elements[connection.dst]
        (xa, ya), (xb, yb) = a.at, b.at
        route = connection.route
        if connection.via:
            route = "via"
        if route == "auto":
            route = "straight" if (xa == xb or ya == yb) else "hv"
        if route == "hv":
            pts = [(xa, ya), (xb, ya), (xb, yb)]
        elif route == "vh":
            pts = [(xa, ya), (xa, yb), (xb, yb)]
        elif route in ("below", "above"):
            y = (min(ya, yb) - connection.depth if route == "below"
                 else max(ya, yb) + connection.depth)
            pts = [(xa, ya), (xa, y), (xb, y), (xb, yb)]
        elif route == "via":
            pts = [(xa, ya), *connection.via, (xb, yb)]
        else:
            pts = [(xa, ya), (xb, yb)]
        pts = [p for i, p in enumerate(pts) if i == 0 or p != pts[i - 1]]
        pts[0] = _clip(a, pts[0], pts[1])
        pts[-1] = _clip(b, pts[-1], pts[-2])
        return [(round(x, 12), round(y, 12)) for x, y in pts]

    @styled
    def draw(self, ax: Axes | None = None, title: str = "") -> Axes:
        """Draw the diagram on ``ax`` and return the Axes.

        Parameters
        ----------
        ax : matplotlib.axes.Axes or None
            Axes to draw on; None draws on a new figure sized to the diagram.
        title : str
            Title of the Axes.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on (aspect equal, axes hidden).

        Examples
        --------
        >>> d = Diagram(); d.block("G", "$G$", at=(0, 0))
        >>> d.draw().texts[0].get_text()
        '$G$'
        """
        import matplotlib.pyplot as plt

        text(title, "title")
        if not self.elements:
            raise ValueError("the diagram has no elements to draw")
        x0, y0, x1, y1 = self._extent()
        if ax is None:
            _, ax = plt.subplots(figsize=(min(10.0, 0.9 * (x1 - x0) + 0.4),
                                          min(6.0, 0.9 * (y1 - y0) + 0.6)))
        sources = {c.src for c in self.connections}
        for e in self.elements.values():
            _draw_element(ax, e, is_input=e.name in sources)
        for c in self.connections:
            self._draw_connection(ax, c)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("equal")
        ax.set_axis_off()
        if title:
            ax.set_title(title)
        return ax

    def _extent(self) -> tuple[float, float, float, float]:
        """Limits ``(x0, y0, x1, y1)`` that hold every element, line and label."""
        xs, ys = [], []
        for e in self.elements.values():
            w, h = e.size
            xs += [e.at[0] - w / 2, e.at[0] + w / 2]
            ys += [e.at[1] - h / 2, e.at[1] + h / 2]
        for c in self.connections:
            for x, y in self.path(c):
                xs.append(x)
                ys.append(y)
        return min(xs) - 0.5, min(ys) - 0.45, max(xs) + 0.5, max(ys) + 0.45

    def _draw_connection(self, ax: Axes, c: Connection) -> None:
        pts = self.path(c)
        line = pts[:-1] if c.arrow else pts  # the arrow draws the last segment
        if len(line) > 1:
            ax.plot([p[0] for p in line], [p[1] for p in line], color="k", lw=1.0)
        if c.arrow:
            ax.annotate("", xy=pts[-1], xytext=pts[-2],
                        arrowprops={"arrowstyle": "-|>", "color": "k", "lw": 1.0,
                                    "shrinkA": 0, "shrinkB": 0, "mutation_scale": 12})
        if c.label:
            (x, y), horizontal = _along(pts, c.label_at)
            if horizontal:
                ax.text(x, y + 0.08, c.label, ha="center", va="bottom", fontsize=_FONT)
            else:
                ax.text(x + 0.1, y, c.label, ha="left", va="center", fontsize=_FONT)
        if c.sign:
            (xe, ye), (xp, yp) = pts[-1], pts[-2]
            r = self.elements[c.dst].size[0] / 2
            dx, dy = _unit(xe - xp, ye - yp)
            # beside the arrow head, turned 90 deg counterclockwise from the direction of
            # travel: entries from the left, top, right and bottom get the four quadrants
            nx, ny = -dy, dx
            ax.text(xe - dx * 0.8 * r + nx * r, ye - dy * 0.8 * r + ny * r,
                    "$-$" if c.sign == "-" else "$+$", ha="center", va="center", fontsize=_FONT)


def _unit(dx: float, dy: float) -> tuple[float, float]:
    n = (dx * dx + dy * dy) ** 0.5
    return (dx / n, dy / n) if n else (0.0, 0.0)


def _clip(e: Element, p: tuple[float, float], toward: tuple[float, float]
          ) -> tuple[float, float]:
    """Move the end ``p`` (the centre of ``e``) to the outline of ``e`` toward ``toward``."""
    dx, dy = _unit(toward[0] - p[0], toward[1] - p[1])
    w, h = e.size
    if e.kind == "block":
        t = min(w / 2 / abs(dx) if dx else float("inf"), h / 2 / abs(dy) if dy else float("inf"))
    elif e.kind == "sum":
        t = w / 2
    else:
        t = 0.0
    return p[0] + t * dx, p[1] + t * dy


def _along(pts: list[tuple[float, float]], frac: float
           ) -> tuple[tuple[float, float], bool]:
    """Point at fraction ``frac`` of the length of a polyline and whether its segment is flat."""
    seg = [((x1 - x0) ** 2 + (y1 - y0) ** 2) ** 0.5
           for (x0, y0), (x1, y1) in zip(pts[:-1], pts[1:], strict=True)]
    target = frac * sum(seg)
    for i, s in enumerate(seg):
        (x0, y0), (x1, y1) = pts[i], pts[i + 1]
        if target <= s or i == len(seg) - 1:
            f = min(target / s, 1.0) if s else 0.0
            return (x0 + f * (x1 - x0), y0 + f * (y1 - y0)), abs(x1 - x0) >= abs(y1 - y0)
        target -= s
    return pts[-1], True  # pragma: no cover - a path has at least one segment


def _draw_element(ax: Axes, e: Element, is_input: bool) -> None:
    from matplotlib.patches import Circle, Rectangle

    (x, y), (w, h) = e.at, e.size
    if e.kind == "block":
        ax.add_patch(Rectangle((x - w / 2, y - h / 2), w, h, fill=False, lw=1.2,
                               edgecolor="k"))
        ax.text(x, y, e.label, ha="center", va="center", fontsize=_FONT)
    elif e.kind == "sum":
        ax.add_patch(Circle((x, y), w / 2, fill=False, lw=1.2, edgecolor="k"))
    elif e.kind == "branch":
        ax.add_patch(Circle((x, y), 0.05, color="k"))
    elif e.label:
        ax.text(x - 0.08 if is_input else x + 0.08, y, e.label,
                ha="right" if is_input else "left", va="center", fontsize=_FONT)
