"""Tests for ndclab.rig.plots: every function draws on the given Axes, returns it, labels units."""

import control
import matplotlib.pyplot as plt  # the Agg backend is set in conftest.py
import numpy as np
import pytest

from ndclab.rig import plots
from ndclab.rig import trajectory as tj
from ndclab.rig.run import Run


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def sweep_run(log=True, offset=0.0):
    tr = tj.sweep(100.0, 0.1, 10.0, 10.0, log=log)
    t = np.arange(0.0, 10.0, 0.002)
    r = tr.sample(t)
    enc = np.vstack([r + offset, 0.5 * r, np.zeros_like(r)])
    return Run(t, r, enc, 0.01 * r, np.zeros_like(r), meta={"trajectory": tr})


def test_plot_time_lines_labels_and_dc_bias(ax):
    run = sweep_run(offset=37.0)
    out = plots.plot_time(run, ["reference", "enc1", "control"], ax=ax)
    assert out is ax
    assert len(ax.lines) == 3
    assert ax.get_xlabel() == "Time (s)"
    assert [ln.get_label() for ln in ax.lines] == [
        "Commanded Position (counts)", "Encoder 1 Position (counts)", "Control Effort (V)"]
    assert ax.get_ylabel() == "Value (V, counts)"
    np.testing.assert_allclose(ax.lines[1].get_ydata(), run.enc(1), rtol=0)
    fig, ax2 = plt.subplots()
    plots.plot_time(run, "enc1", ax=ax2, remove_dc_bias=True)
    np.testing.assert_allclose(np.mean(ax2.lines[0].get_ydata()), 0.0, atol=1e-9)
    assert ax2.get_ylabel() == "Encoder 1 Position (counts)"
    plt.close(fig)


def test_plot_sweep_linear_uses_instantaneous_frequency(ax):
    run = sweep_run(log=False)
    assert plots.plot_sweep(run, ["enc1", "enc2"], ax=ax) is ax
    assert len(ax.lines) == 2
    f = ax.lines[0].get_xdata()
    np.testing.assert_allclose(f[[0, -1]], [0.1, 0.1 + 9.9 * run.t[-1] / 10.0], rtol=1e-12)
    assert ax.get_xlabel() == "Frequency (Hz)"
    assert ax.get_xscale() == "linear"


def test_plot_sweep_db_is_20log10_abs(ax):
    run = sweep_run(log=True)
    plots.plot_sweep(run, "enc2", ax=ax, scale="db")
    y = ax.lines[0].get_ydata()
    keep = np.abs(run.enc(2)) > 0
    np.testing.assert_allclose(y, 20 * np.log10(np.abs(run.enc(2)[keep])), rtol=1e-12)
    assert np.all(np.isfinite(y))
    assert ax.get_xscale() == "log"
    assert ax.get_ylabel() == "Encoder 2 Position (dB counts)"


def test_plot_sweep_explicit_frequency_and_errors(ax):
    run = sweep_run()
    run_step = Run(run.t, run.reference, run.encoders, run.control_v, run.disturbance_v,
                   meta={"trajectory": tj.step(100)})
    f = np.linspace(1, 2, run.n)
    plots.plot_sweep(run_step, "enc1", ax=ax, freq_hz=f)
    np.testing.assert_allclose(ax.lines[0].get_xdata(), f, rtol=0)
    with pytest.raises(ValueError, match="kind='step'"):
        plots.plot_sweep(run_step, "enc1", ax=ax)
    with pytest.raises(ValueError, match=r"freq_hz has shape \(3,\)"):
        plots.plot_sweep(run, "enc1", ax=ax, freq_hz=np.ones(3))
    with pytest.raises(ValueError, match="scale='bels' must be"):
        plots.plot_sweep(run, "enc1", ax=ax, scale="bels")
    with pytest.raises(ValueError, match="needs xaxis='frequency'"):
        run.plot(ax=ax, scale="db")
    with pytest.raises(ValueError, match="signal='speed' is unknown"):
        plots.plot_time(run, "speed", ax=ax)


def test_run_plot_frequency_db(ax):
    run = sweep_run()
    assert run.plot(ax=ax, signals=("reference", "enc1"), xaxis="frequency", scale="db",
                    remove_dc_bias=True) is ax
    assert len(ax.lines) == 2
    assert ax.get_xscale() == "log"


def test_plot_bode_matches_closed_form():
    wc = 2 * np.pi * 5.0
    sys = control.tf([wc], [1, wc])  # first-order lag, corner 5 Hz
    f = np.array([0.5, 5.0, 50.0])
    mag_ax, ph_ax = plots.plot_bode(sys, freq_hz=f)
    h = wc / (1j * 2 * np.pi * f + wc)
    np.testing.assert_allclose(mag_ax.lines[0].get_xdata(), f, rtol=1e-12)
    np.testing.assert_allclose(mag_ax.lines[0].get_ydata(), 20 * np.log10(np.abs(h)), rtol=1e-9)
    np.testing.assert_allclose(ph_ax.lines[0].get_ydata(), np.degrees(np.angle(h)), rtol=1e-9)
    np.testing.assert_allclose(mag_ax.lines[0].get_ydata()[1], -3.0103, atol=1e-4)
    assert ph_ax.get_xlabel() == "Frequency (Hz)"
    plt.close(mag_ax.figure)


def test_plot_bode_on_given_axes_and_frd(ax):
    sys = control.tf([1], [1, 1])
    w = np.logspace(-1, 1, 20)
    frd = control.frd(sys, w)
    out = plots.plot_bode([sys, frd], ax=ax, labels=["tf", "frd"])
    assert out is ax
    assert len(ax.lines) == 2
    np.testing.assert_allclose(ax.lines[1].get_xdata(), w / (2 * np.pi), rtol=1e-12)
    fig, pair = plt.subplots(2, 1)
    assert plots.plot_bode(sys, ax=pair) is pair
    assert len(pair[0].lines) == 1 and len(pair[1].lines) == 1
    plt.close(fig)
    with pytest.raises(ValueError, match="must equal the number of systems"):
        plots.plot_bode([sys, sys], ax=ax, labels=["one"])
    with pytest.raises(TypeError, match="must be a python-control LTI"):
        plots.plot_bode(np.ones(3), ax=ax)
    with pytest.raises(ValueError, match="must be SISO"):
        plots.plot_bode(control.ss(np.eye(2) * -1, np.eye(2), np.eye(2), 0), ax=ax)


def test_plot_poles_hz_converts_rad_s_to_hz(ax):
    wn, zeta = 2 * np.pi * 2.0, 0.2
    p = np.roots([1, 2 * zeta * wn, wn**2])
    sysd = control.c2d(control.tf([wn**2], [1, 2 * zeta * wn, wn**2]), 0.001)
    out = plots.plot_poles_hz([p, sysd, np.array([-2 * np.pi * 10.0])], ax=ax,
                              labels=["PD", "PD (z->s)", "real"])
    assert out is ax
    assert len(ax.lines) == 3
    np.testing.assert_allclose(np.sort(ax.lines[0].get_xdata()), [-0.4, -0.4], rtol=1e-12)
    np.testing.assert_allclose(np.sort(ax.lines[0].get_ydata()),
                               [-2 * np.sqrt(1 - zeta**2), 2 * np.sqrt(1 - zeta**2)], rtol=1e-12)
    np.testing.assert_allclose(np.sort(ax.lines[1].get_ydata()), np.sort(ax.lines[0].get_ydata()),
                               rtol=1e-6)
    np.testing.assert_allclose(ax.lines[2].get_xdata(), [-10.0], rtol=1e-12)
    assert ax.get_xlabel() == "Real (Hz)" and ax.get_ylabel() == "Imaginary (Hz)"


def test_plot_poles_single_array_and_label_error(ax):
    plots.plot_poles_hz(np.array([-1.0 + 2j, -1.0 - 2j]), ax=ax)
    assert len(ax.lines) == 1
    with pytest.raises(ValueError, match="must equal the number of pole sets"):
        plots.plot_poles_hz([np.array([-1.0])], ax=ax, labels=["a", "b"])


def test_plot_trajectory_covers_duration(ax):
    tr = tj.step(500, dwell_s=1.0)
    assert plots.plot_trajectory(tr, ax=ax) is ax
    np.testing.assert_allclose(ax.lines[0].get_xdata()[-1], 2.1, rtol=1e-12)
    assert ax.get_ylabel() == "Commanded Position (counts)"
    with pytest.raises(ValueError, match="n=1 must be >= 2"):
        plots.plot_trajectory(tr, ax=ax, n=1)


def test_no_new_figures_when_ax_given(ax):
    before = plt.get_fignums()
    run = sweep_run()
    plots.plot_time(run, "enc1", ax=ax)
    plots.plot_sweep(run, "enc1", ax=ax, scale="db")
    plots.plot_bode(control.tf([1], [1, 1]), ax=ax)
    plots.plot_poles_hz([np.array([-1.0])], ax=ax)
    tj.dwell(1.0).plot(ax=ax)
    assert plt.get_fignums() == before
