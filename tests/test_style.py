"""The course style: ndl.use_style(), 2x inline figures, and @styled plot functions (#17 item 2)."""

from __future__ import annotations

import importlib
import inspect
import io
import json
import re
import types
from pathlib import Path

import control
import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.text import Text

from ndclab.course import coursemap, widgets
from ndclab.course.build import repro_report
from ndclab.course.diagrams import Diagram
from ndclab.course.repro import STATUSES
from ndclab.linear.analysis import compare_loops
from ndclab.linear.modes import mode_shapes
from ndclab.nonlinear import stabplots
from ndclab.nonlinear.absstab import circle_criterion
from ndclab.nonlinear.popov import popov_criterion
from ndclab.rig import plots, style
from ndclab.rig.ecp205 import manual_plant
from ndclab.rig.run import Run

LABS = sorted((Path(__file__).resolve().parents[1] / "labs").glob("[0-9][0-9]_*.ipynb"))


@pytest.fixture(autouse=True)
def _restore_rc():
    with matplotlib.rc_context():
        yield


def test_fonts_are_at_least_9_pt_at_the_displayed_size():
    # a figure drawn at figure.dpi is shown at figure.dpi CSS px per inch (96 px = 72 pt):
    # a font of f pt is f * dpi / 72 px = f * dpi / 96 pt on screen
    style.use_style(retina=False)
    rc = matplotlib.rcParams
    for key in ("font.size", "axes.labelsize", "axes.titlesize", "xtick.labelsize",
                "ytick.labelsize", "legend.fontsize"):
        size = rc[key] if isinstance(rc[key], float) else rc["font.size"]
        assert size * rc["figure.dpi"] / 96 >= 9 - 1e-9, key


def test_retina_is_asked_for_only_inside_a_kernel(monkeypatch):
    asked = []
    monkeypatch.setattr("matplotlib_inline.backend_inline.set_matplotlib_formats",
                        lambda *f: asked.append(f))
    shell = types.SimpleNamespace(kernel=object())
    monkeypatch.setitem(__import__("sys").modules, "IPython",
                        types.SimpleNamespace(get_ipython=lambda: shell))
    style.use_style()
    assert asked == [("retina",)]
    style.use_style(retina=False)
    assert asked == [("retina",)]
    shell.kernel = None  # a terminal IPython: no inline backend
    style.use_style()
    assert asked == [("retina",)]


def test_bad_retina_is_refused():
    with pytest.raises(TypeError, match="retina='yes'"):
        style.use_style(retina="yes")


@pytest.mark.parametrize("path", LABS, ids=[p.stem for p in LABS])
def test_every_lab_applies_the_style_in_its_first_cell(path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    first = next(c for c in nb["cells"] if c["cell_type"] == "code")
    assert "ndl.use_style()" in "".join(first["source"]), path.name


# --------------------------------------------------------------------------- @styled
# The library's plot functions draw in the course style wherever they are called (issue #17
# item 2): with matplotlib's defaults (10 pt at 100 dpi) before the call, every text of the
# figure is at least the style's 11 pt and the figure has the style's 80 dpi.

STYLE_PT = 11.0  # ndclab.mplstyle: font.size and every text size
STYLE_DPI = 80.0  # ndclab.mplstyle: figure.dpi
#: what a public plotting function or method of the library is called; not the widgets'
#: ``*_panel``: a panel redraws after its builder returned, and matplotlib picks the number of
#: ticks from the rcParams' tick-label size at draw time, so a panel built in the style and
#: redrawn outside it would change its ticks on the first redraw (its fonts follow
#: ``use_style()``, as in a lab)
PLOT_NAME = re.compile(r"plot(_\w+)?|draw|\w+_figure|ndc_block_diagram")


G3 = control.tf([1], [1, 3, 3, 1])  # 1 / (s + 1)^3


def _diagram() -> Diagram:
    d = Diagram()
    d.point("r", at=(0, 0), label="$r$")
    d.sum("e", at=(1.5, 0), radius=0.25)
    d.block("C", r"$C(s)$", at=(3, 0))
    d.branch("b", at=(4.5, 0))
    d.point("y", at=(5.5, 0), label="$y$")
    d.connect("r", "e", sign="+")
    d.connect("e", "C", label="$e$")
    d.connect("C", "b")
    d.connect("b", "y")
    d.connect("b", "e", route="below", depth=1.0, sign="-")
    return d


def _run() -> Run:
    t = np.arange(50) * 0.01
    return Run(t, np.ones(50), np.vstack([np.sin(t), np.cos(t), t]), 0.1 * t, 0 * t)


#: one figure per plotting module, each drawn with ax=None (small inputs)
FIGURES = {
    "rig.plots.plot_bode": lambda: plots.plot_bode(
        [control.tf([1], [1, 1]), control.tf([10], [1, 10])], labels=["a", "b"]),
    "rig.run.Run.plot": lambda: _run().plot(signals=("reference", "enc1", "enc2")),
    "linear.analysis.LoopComparison.plot": lambda: compare_loops(
        control.tf([1], [1, 1, 0]), control.tf([1], [0.01, 1.01, 1, 0]),
        np.logspace(-1, 2, 50)).plot(),
    "linear.modes.Modes.plot": lambda: mode_shapes(manual_plant(3)).plot(),
    "nonlinear.stabplots.plot_circle": lambda: stabplots.plot_circle(
        circle_criterion(G3, 0.5, 2.0)),
    "nonlinear.popov.PopovResult.plot": lambda: popov_criterion(G3, 6.0).plot(),
    "course.coursemap.plot_course_map": lambda: coursemap.plot_course_map(),
    "course.diagrams.Diagram.draw": lambda: _diagram().draw(title="loop"),
    "course.build.repro_report.plot_status_per_lab": lambda: repro_report.plot_status_per_lab(
        {f"lab{n:02d}": [{"status": s} for s in STATUSES for _ in range(3)] for n in (1, 11)}),
    "course.widgets.pd_figure": lambda: widgets.pd_figure(),
}


@pytest.fixture
def mpl_defaults():
    """matplotlib's own defaults (no use_style) and no open figure (plt.gca() starts anew)."""
    plt.close("all")
    matplotlib.rcdefaults()
    yield
    plt.close("all")


def _figure(out):
    return (out if isinstance(out, Axes) else np.ravel(out)[0]).figure


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_plots_draw_in_the_course_style_without_use_style(name, mpl_defaults):
    assert matplotlib.rcParams["font.size"] == 10.0  # the defaults really are in force
    fig = _figure(FIGURES[name]())
    fig.canvas.draw()  # the tick labels a viewer sees exist only after a draw
    texts = [t for t in fig.findobj(Text) if t.get_visible() and t.get_text().strip()]
    assert len(texts) >= 3, name
    small = [(t.get_text(), t.get_fontsize()) for t in texts if t.get_fontsize() < STYLE_PT]
    assert not small, f"{name}: texts below {STYLE_PT} pt: {small[:8]}"
    assert fig.dpi == STYLE_DPI, name
    assert matplotlib.rcParams["font.size"] == 10.0  # and are in force again


def test_styled_applies_the_style_and_restores_rcparams_also_on_error():
    with matplotlib.rc_context({"font.size": 7.0, "figure.dpi": 50.0, "axes.grid": False}):
        before = dict(matplotlib.rcParams.copy())
        seen = {}

        @style.styled
        def boom(x: int) -> None:
            seen.update(size=matplotlib.rcParams["font.size"],
                        dpi=matplotlib.rcParams["figure.dpi"])
            raise RuntimeError(f"boom {x}")

        with pytest.raises(RuntimeError, match="boom 3"):
            boom(3)
        assert seen == {"size": STYLE_PT, "dpi": STYLE_DPI}
        assert dict(matplotlib.rcParams.copy()) == before
        assert boom.__name__ == "boom" and boom.__wrapped__.__name__ == "boom"


def test_styled_changes_no_pixel_once_use_style_is_applied():
    # inside a lab (use_style() in the first cell) the decorator must leave the PNGs as they
    # were: the same savefig bytes with and without it
    style.use_style(retina=False)
    pngs = []
    for fn in (plots.plot_time, plots.plot_time.__wrapped__):
        plt.close("all")
        buf = io.BytesIO()
        fn(_run(), ("reference", "enc1")).figure.savefig(buf, format="png")
        pngs.append(buf.getvalue())
    plt.close("all")
    assert pngs[0] == pngs[1]


def _plotting_objects():
    """Public plotting functions and methods of every module that mentions Axes."""
    root = Path(style.__file__).resolve().parents[1]
    for path in sorted(root.rglob("*.py")):
        if "Axes" not in path.read_text(encoding="utf-8"):
            continue
        name = ".".join(path.relative_to(root.parent).with_suffix("").parts)
        mod = importlib.import_module(name.removesuffix(".__init__"))
        for attr in getattr(mod, "__all__", ()):
            obj = getattr(mod, attr)
            if getattr(obj, "__module__", None) != mod.__name__:
                continue
            members = [(f"{attr}.{m}", v) for m, v in vars(obj).items()] \
                if inspect.isclass(obj) else [(attr, obj)]
            for qual, fn in members:
                if inspect.isfunction(fn) and PLOT_NAME.fullmatch(qual.rsplit(".", 1)[-1]):
                    yield f"{mod.__name__}.{qual}", fn


def test_every_public_plotting_function_is_styled():
    found = dict(_plotting_objects())
    assert len(found) >= 40  # 41 when written: rig, linear, nonlinear and course
    wrapper = style.styled(lambda: None).__code__
    bare = [name for name, fn in found.items() if fn.__code__ is not wrapper]
    assert not bare, f"plotting functions without @styled: {bare}"
