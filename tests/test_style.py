"""ndl.use_style: the course's matplotlib style and 2x inline figures (issue #17 item 2)."""

from __future__ import annotations

import json
import types
from pathlib import Path

import matplotlib
import pytest

from ndclab.rig import style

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
