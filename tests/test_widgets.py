"""Live panels: they build, their figure functions draw, and bad gains are refused."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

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
    plt.close("all")


def test_panels_build():
    assert len(widgets.pd_panel().children) == 3
    assert len(widgets.notch_panel().children) == 3


def test_bad_gains():
    with pytest.raises(ValueError, match="kp=-0.1"):
        widgets.pd_step_and_sweep(-0.1, 0.01)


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
    with pytest.raises(ValueError, match="strictly decreasing"):
        widgets.plr_figure(0.005, 0.012, 0.004, 0.003)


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


def test_plr_panel_builds():
    assert len(widgets.plr_panel().children) == 3
