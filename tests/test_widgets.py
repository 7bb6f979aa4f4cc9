"""Live panels: they build, their figure functions draw, and bad gains are refused.

A panel update re-simulates and updates the same figure's artists in place (no new figure,
no new lines), its PNG is the figure as ``savefig`` renders it, and building a panel in a
process without a front end returns at once with one image.
"""

import io
import subprocess
import sys
import textwrap

import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image

from ndclab.course import widgets


def test_pd_step_and_sweep_matches_the_closed_form():
    run, f, mag, (wn_hz, zeta) = widgets.pd_step_and_sweep(0.10, 0.016)
    # ECP manual §6.2i: kp = 0.10, kd = 0.016 is the critically damped 2 Hz design
    np.testing.assert_allclose([wn_hz, zeta], [2.0, 1.0], rtol=0.05)
    np.testing.assert_allclose(mag[0], 0.0, atol=0.05)  # unity DC gain of the PD loop
    assert not run.aborted


def test_figures_draw_on_the_given_axes():
    fig, axes = plt.subplots(1, 2)
    assert widgets.pd_figure(axes=axes) is axes
    assert len(axes[0].lines) == 2 and len(axes[1].lines) >= 1
    fig2, axes2 = plt.subplots(1, 2)
    widgets.notch_figure(axes=axes2)
    assert len(axes2[0].lines) == 2
    run, f, mag = widgets.notch_step_and_loop()
    np.testing.assert_array_equal(axes2[0].lines[1].get_ydata(), run.encoders[1])
    np.testing.assert_array_equal(axes2[1].lines[0].get_ydata(), mag)
    plt.close("all")


def test_panels_build():
    assert len(widgets.pd_panel().children) == 3
    assert len(widgets.notch_panel().children) == 3


def test_bad_gains():
    with pytest.raises(ValueError, match="kp=-0.1"):
        widgets.pd_step_and_sweep(-0.1, 0.01)
    with pytest.raises(ValueError, match="kd=-0.01"):
        widgets.pd_step_and_sweep(0.1, -0.01)
    with pytest.raises(ValueError, match="kp=0.0"):
        widgets.notch_step_and_loop(kp=0.0)


def test_plr_figure_draws_and_refuses_bad_thresholds():
    fig, axes = plt.subplots(1, 2)
    assert widgets.plr_figure(axes=axes, duration_s=1.0) is axes
    assert len(axes[0].lines) == 2 and len(axes[1].lines) == 3  # 2 feedback curves + 0 dB line
    # the PLRQC lowers the 1-10 Hz feedback against the PLR (quiescent loop CAS P, Lab 14)
    f1, fb_plr = axes[1].lines[0].get_data()
    _, fb_q = axes[1].lines[1].get_data()
    lo = (f1 >= 1) & (f1 <= 10)
    assert np.mean(fb_q[lo]) < np.mean(fb_plr[lo]) - 6.0
    plt.close("all")
    with pytest.raises(ValueError, match="u12=0.012 must be below u11=0.005.*strictly decreasing"):
        widgets.plr_figure(0.005, 0.012, 0.004, 0.003)
    assert plt.get_fignums() == []  # refused before any figure was made


def test_plr_spectra_is_what_the_figure_draws():
    out = widgets.plr_spectra(duration_s=1.0)
    assert list(out) == ["PLR (paper limits)", "PLRQC"]
    fig, axes = plt.subplots(1, 2)
    widgets.plr_figure(axes=axes, duration_s=1.0)
    for line, (r, f, fb) in zip(axes[1].lines[:2], out.values(), strict=True):
        np.testing.assert_array_equal(line.get_xdata(), f)
        assert r.y.size == 5000 and not r.diverged
        np.testing.assert_array_equal(line.get_ydata(), fb)  # deterministic (seed 14)
    plt.close("all")


def test_plr_spectra_runs_both_like_one_paired_batch():
    # the PLR (paper limits) run is simulated once and shared; it must be the very run a
    # joint batch with the PLRQC gives (same disturbance record), and changing thresholds
    # must not change it
    from ndclab.nonlinear import ndcsim
    from ndclab.nonlinear.architectures import PLRQC, U1Path
    from ndclab.obrien2019 import voicecoil

    lims = (0.02, 0.012, 0.005, 0.003)
    out = widgets.plr_spectra(*lims)
    P, mech, plr, q0 = widgets._plr_designs()
    q = PLRQC(q0.C, q0.u3, tuple(U1Path(p.N, v) for p, v in zip(q0.paths, lims, strict=True)))
    joint = ndcsim.simulate_batch({"PLR (paper limits)": plr, "PLRQC": q}, mech,
                                  levels=voicecoil.disturbance_levels((1,)),
                                  rng=np.random.default_rng(14), duration_s=1.0)
    for (name, _), r in joint.items():
        np.testing.assert_array_equal(out[name][0].y, r.y)
        np.testing.assert_array_equal(out[name][2], ndcsim.spectral_feedback_db(r, P)[1])
    ref = out["PLR (paper limits)"][0]
    assert widgets.plr_spectra(0.016)["PLR (paper limits)"][0] is ref
    assert not ref.y.flags.writeable  # shared between calls: read-only


def test_plr_panel_builds():
    assert len(widgets.plr_panel().children) == 3


# --------------------------------------------------------------------------- live updates
def _png_pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))


def test_pd_update_redraws_the_same_figure_with_the_new_simulation():
    box = widgets.pd_panel()
    panel = box.ndclab_panel
    fig, lines = panel.figure, [*panel.axes[0].lines, *panel.axes[1].lines]
    n_figs = len(plt.get_fignums())
    for k, kp in enumerate(np.geomspace(0.06, 0.3, 10)):
        kd = 0.012 + 0.002 * k
        png = box.ndclab_update(kp=kp, kd=kd)
        run, f, mag, _ = widgets.pd_step_and_sweep(kp, kd)
        np.testing.assert_array_equal(panel.axes[0].lines[1].get_ydata(), run.encoders[0])
        np.testing.assert_array_equal(panel.axes[0].lines[0].get_ydata(), run.reference)
        np.testing.assert_array_equal(panel.axes[1].lines[0].get_data(), (f, mag))
        assert f"kp={kp:.3f}" in panel.axes[0].get_title()
        assert png == panel.image.value and png.startswith(b"\x89PNG")
    assert panel.figure is fig and panel.axes[0].figure is fig  # no new figure
    assert [*panel.axes[0].lines, *panel.axes[1].lines] == lines  # no new lines
    assert len(plt.get_fignums()) == n_figs  # nothing opened in pyplot
    # the image shows the current data: the PNG is what savefig renders for this state
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    np.testing.assert_array_equal(_png_pixels(png), _png_pixels(buf.getvalue()))
    assert 1 <= panel.full_redraws <= 11


def test_notch_and_plr_updates_draw_their_simulation():
    box = widgets.notch_panel()
    panel = box.ndclab_panel
    fig = panel.figure
    box.ndclab_update(Kv=0.014, notch_hz=12.0)  # kp keeps its slider value
    run, f, mag = widgets.notch_step_and_loop(0.014, 12.0, panel.sliders["kp"].value)
    np.testing.assert_array_equal(panel.axes[0].lines[1].get_ydata(), run.encoders[1])
    np.testing.assert_array_equal(panel.axes[1].lines[0].get_ydata(), mag)
    assert panel.figure is fig

    box = widgets.plr_panel()
    panel = box.ndclab_panel
    png = box.ndclab_update(u11=0.02)
    out = widgets.plr_spectra(0.02)
    for line, (_, f, fb) in zip(panel.axes[1].lines[:2], out.values(), strict=True):
        np.testing.assert_array_equal(line.get_data(), (f, fb))
    r = out["PLRQC"][0]
    fp, p = r.spectrum("y")
    np.testing.assert_array_equal(panel.axes[0].lines[1].get_ydata(),
                                  10 * np.log10(np.maximum(p[1:], 1e-300)))
    buf = io.BytesIO()
    panel.figure.savefig(buf, format="png")
    np.testing.assert_array_equal(_png_pixels(png), _png_pixels(buf.getvalue()))


def test_bad_slider_values_are_refused_naming_the_parameter():
    pd = widgets.pd_panel()
    before = pd.ndclab_panel.image.value
    with pytest.raises(ValueError, match="kp=-0.1"):
        pd.ndclab_update(kp=-0.1)
    with pytest.raises(ValueError, match="kd=nan"):
        pd.ndclab_update(kd=float("nan"))
    with pytest.raises(ValueError, match="'kq'"):
        pd.ndclab_update(kq=0.1)
    with pytest.raises(ValueError, match="kp='0.1'"):
        pd.ndclab_update(kp="0.1")
    assert pd.ndclab_panel.image.value == before  # left as it was
    with pytest.raises(ValueError, match="Kv="):
        widgets.notch_panel().ndclab_update(Kv=-0.01)
    plr = widgets.plr_panel()
    with pytest.raises(ValueError, match="u12=0.02 must be below u11=0.014"):
        plr.ndclab_update(u12=0.02)
    # a slider move to such a value is not an exception in the front end: the status says why
    plr.ndclab_panel.sliders["u12"].value = 0.02
    assert plr.children[1].value.startswith("not redrawn: u12=0.02")


def test_live_panel_of():
    box = widgets.pd_panel()
    assert widgets.live_panel_of(box) is box.ndclab_panel
    assert widgets.live_panel_of(box).update(kp=0.12)[:4] == b"\x89PNG"
    with pytest.raises(TypeError, match="not a LivePanel"):
        widgets.live_panel_of(object())


def test_slider_move_updates_the_image():
    box = widgets.pd_panel()
    panel = box.ndclab_panel
    before = panel.image.value
    panel.sliders["kp"].value = 0.2
    assert panel.image.value != before
    assert panel.axes[0].get_title().startswith("kp=0.200")
    assert box.children[1].value.startswith("updated in")


def test_panels_return_at_once_without_a_front_end():
    # plain python, no kernel, no event loop: building each panel renders one PNG and returns
    code = textwrap.dedent("""
        import matplotlib.pyplot as plt
        from ndclab.course import widgets
        for name in ("pd_panel", "notch_panel", "plr_panel"):
            box = getattr(widgets, name)()
            png = bytes(box.children[2].value)
            assert png.startswith(b"\\x89PNG") and box.ndclab_panel.full_redraws == 1, name
            print(name, "ok", len(png))
        assert plt.get_fignums() == []
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stderr
    assert [line.split()[:2] for line in proc.stdout.splitlines()] == [
        ["pd_panel", "ok"], ["notch_panel", "ok"], ["plr_panel", "ok"]]
