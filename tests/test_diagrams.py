"""Tests for ndclab.course.diagrams: elements and lines land on the Axes where placed; errors."""

import matplotlib.pyplot as plt  # the Agg backend is set in conftest.py
import numpy as np
import pytest
from matplotlib.patches import Circle, Rectangle

from ndclab.course.diagrams import Diagram


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def loop() -> Diagram:
    """Unity feedback: r -> (+) -> C -> P -> y, y fed back below to the minus input."""
    d = Diagram()
    d.point("r", at=(0, 0), label="$r$")
    d.sum("e", at=(1.5, 0), radius=0.25)
    d.block("C", r"$k_p k_{hw}$", at=(3, 0))
    d.block("P", r"$P(s)$", at=(5, 0), width=1.0, height=0.8)
    d.branch("b", at=(6.5, 0))
    d.point("y", at=(7.5, 0))
    d.connect("r", "e", sign="+")
    d.connect("e", "C", label="$e$")
    d.connect("C", "P", label="$u$")
    d.connect("P", "b")
    d.connect("b", "y", label="$y$")
    d.connect("b", "e", route="below", depth=1.0, sign="-")
    return d


def test_draw_returns_the_axes_with_blocks_sums_and_texts(ax):
    out = loop().draw(ax=ax, title="Loop")
    assert out is ax
    assert ax.get_title() == "Loop"
    rects = [p for p in ax.patches if isinstance(p, Rectangle)]
    circles = [p for p in ax.patches if isinstance(p, Circle)]
    assert len(rects) == 2
    # block C centred at (3, 0), 1.2 x 0.7 (the default size); P 1.0 x 0.8 at (5, 0)
    np.testing.assert_allclose(sorted((r.get_x(), r.get_y(), r.get_width(), r.get_height())
                                      for r in rects),
                               [(2.4, -0.35, 1.2, 0.7), (4.5, -0.4, 1.0, 0.8)], atol=1e-12)
    # the sum (radius 0.25) and the branch dot
    np.testing.assert_allclose(sorted(c.center + (c.radius,) for c in circles),
                               [(1.5, 0.0, 0.25), (6.5, 0.0, 0.05)], atol=1e-12)
    texts = {t.get_text(): t.get_position() for t in ax.texts}
    assert {r"$k_p k_{hw}$", "$P(s)$", "$r$", "$e$", "$u$", "$y$", "$+$", "$-$"} <= set(texts)
    np.testing.assert_allclose(texts[r"$k_p k_{hw}$"], (3, 0), atol=1e-12)
    # a signal label sits above the middle of its line, between the two blocks
    x, y = texts["$u$"]
    assert 3.6 < x < 4.5 and y > 0
    # the minus sign is next to the lower entry of the sum, left of it
    x, y = texts["$-$"]
    assert x < 1.5 and y < 0
    assert not ax.axison
    assert ax.get_xlim()[0] < 0 and ax.get_xlim()[1] > 7.5
    assert ax.get_ylim()[0] < -1.0  # the feedback line below the forward path is in view


def test_paths_start_and_end_on_the_outlines():
    d = loop()
    paths = {(c.src, c.dst): d.path(c) for c in d.connections}
    assert paths[("C", "P")] == [(3.6, 0.0), (4.5, 0.0)]        # block edges
    assert paths[("r", "e")] == [(0.0, 0.0), (1.25, 0.0)]       # circle of radius 0.25
    # feedback: down 1 from the branch, across below the forward path, up into the sum
    assert paths[("b", "e")] == [(6.5, 0.0), (6.5, -1.0), (1.5, -1.0), (1.5, -0.25)]
    d.block("H", "$H$", at=(8, 2))
    d.connect("b", "H", route="vh")
    assert d.path(d.connections[-1]) == [(6.5, 0.0), (6.5, 2.0), (7.4, 2.0)]
    d.connect("H", "y", route="auto")  # not aligned: horizontal, then vertical
    assert d.path(d.connections[-1]) == [(7.4, 2.0), (7.5, 2.0), (7.5, 0.0)]
    d.connect("y", "H", via=((7.5, 3.0), (8.0, 3.0)))
    assert d.path(d.connections[-1]) == [(7.5, 0.0), (7.5, 3.0), (8.0, 3.0), (8.0, 2.35)]


def test_arrow_heads_and_lines(ax):
    d = loop()
    d.draw(ax=ax)
    arrows = [c for c in ax.get_children() if type(c).__name__ == "Annotation"]
    # every connection except the one into the branch point ends in an arrow head
    assert len(arrows) == len(d.connections) - 1
    assert [c.arrow for c in d.connections if c.dst == "b"] == [False]


def test_draw_without_axes_makes_a_figure():
    d = Diagram()
    d.block("G", "$G$", at=(0, 0))
    ax = d.draw()
    assert [t.get_text() for t in ax.texts] == ["$G$"]
    plt.close(ax.figure)


def test_bad_input_names_the_culprit():
    d = loop()
    with pytest.raises(ValueError, match="duplicate element name 'C'"):
        d.block("C", "$C$", at=(9, 9))
    with pytest.raises(ValueError, match="dst='Q' is not an element"):
        d.connect("C", "Q")
    with pytest.raises(ValueError, match="src='nope' is not an element"):
        d.connect("nope", "C")
    with pytest.raises(ValueError, match="sign='\\*'"):
        d.connect("r", "e", sign="*")
    with pytest.raises(ValueError, match="dst='P' is not a sum"):
        d.connect("C", "P", sign="-")
    with pytest.raises(ValueError, match="route='diagonal'"):
        d.connect("C", "P", route="diagonal")
    with pytest.raises(ValueError, match="depth=0"):
        d.connect("C", "P", route="below", depth=0)
    with pytest.raises(ValueError, match="label_at=2"):
        d.connect("C", "P", label_at=2)
    with pytest.raises(ValueError, match="width=0"):
        d.block("Z", "$Z$", at=(0, 0), width=0)
    with pytest.raises(ValueError, match="radius=-1"):
        d.sum("s2", at=(0, 0), radius=-1)
    with pytest.raises(ValueError, match=r"at=\(0,\) must be a pair"):
        d.block("Z", "$Z$", at=(0,))
    with pytest.raises(ValueError, match="name=''"):
        d.branch("", at=(0, 0))
    with pytest.raises(ValueError, match="no elements"):
        Diagram().draw()
