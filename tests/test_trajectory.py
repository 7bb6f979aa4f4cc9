"""Tests for ndclab.rig.trajectory: closed forms of the ECP trajectories, conversion, errors."""

import matplotlib.pyplot as plt  # the Agg backend is set in conftest.py
import numpy as np
import pytest
from scipy.signal import chirp

from ndclab.rig import trajectory as tj
from ndclab.rig.trajectory import Trajectory

COUNTS_PER_RAD = 16000 / (2 * np.pi)  # ECP manual ch. 6i: 1 rev = 2 pi rad = 16000 counts


def test_step_levels_and_repetitions():
    tr = tj.step(1000, dwell_s=0.5, repetitions=3)
    np.testing.assert_allclose(tr.duration_s, 3.0, rtol=0, atol=1e-15)
    t = np.array([0.0, 0.25, 0.49, 0.5, 0.75, 1.0, 1.3, 1.6, 2.2, 2.7, 2.99, 3.0, 5.0, -0.1])
    expected = [1000, 1000, 1000, 0, 0, 1000, 1000, 0, 1000, 0, 0, 0, 0, 0]
    np.testing.assert_allclose(tr.sample(t), expected, rtol=0, atol=0)


def test_ramp_slope_plateau_and_return():
    # ECP manual Sec. 6.10i: 8000 count ramp at 8000 counts/s
    tr = tj.ramp(8000, 8000, dwell_s=0.5, repetitions=2)
    np.testing.assert_allclose(tr.duration_s, 2 * (1 + 0.5 + 1 + 0.5), rtol=1e-15)
    t = np.linspace(0.0, 0.999, 50)
    np.testing.assert_allclose(tr.sample(t), 8000 * t, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(tr.sample(np.array([1.2, 1.49])), [8000, 8000], rtol=1e-15)
    np.testing.assert_allclose(tr.sample(np.array([2.0])), [4000.0], rtol=1e-12)
    np.testing.assert_allclose(tr.sample(np.array([2.7, 3.5, 6.1])), [0.0, 4000.0, 0.0],
                               atol=1e-9)
    slope = np.diff(tr.sample(np.array([0.1, 0.2]))) / 0.1
    np.testing.assert_allclose(slope, [8000.0], rtol=1e-12)


def test_ramp_negative_amplitude_goes_down():
    tr = tj.ramp(-500, 1000)
    np.testing.assert_allclose(tr.sample(np.array([0.25, 0.5, 0.75])), [-250, -500, -250],
                               atol=1e-9)


def test_sine_closed_form():
    tr = tj.sine(100, 2.0, 3.0)
    t = np.linspace(0, 2.99, 301)
    np.testing.assert_allclose(tr.sample(t), 100 * np.sin(2 * np.pi * 2.0 * t), atol=1e-9)
    np.testing.assert_allclose(tr.frequency_hz(t), np.full_like(t, 2.0), rtol=0)


@pytest.mark.parametrize("log", [False, True])
def test_sweep_instantaneous_frequency_start_end(log):
    tr = tj.sweep(100, 0.1, 10.0, 60.0, log=log)
    f = tr.frequency_hz(np.array([0.0, 30.0, 60.0, 90.0]))
    mid = 1.0 if log else 5.05  # geometric vs arithmetic mean of 0.1 and 10 Hz
    np.testing.assert_allclose(f, [0.1, mid, 10.0, 10.0], rtol=1e-12)


@pytest.mark.parametrize("log", [False, True])
def test_sweep_phase_derivative_is_frequency(log):
    tr = tj.sweep(1.0, 0.5, 20.0, 30.0, log=log)
    t = np.linspace(0.01, 29.9, 400)
    h = 1e-5
    f_num = (tr._phase(t + h) - tr._phase(t - h)) / (2 * np.pi * 2 * h)
    np.testing.assert_allclose(f_num, tr.frequency_hz(t), rtol=1e-6)


@pytest.mark.parametrize(("log", "method"), [(False, "linear"), (True, "logarithmic")])
def test_sweep_matches_scipy_chirp(log, method):
    tr = tj.sweep(50.0, 0.1, 10.0, 20.0, log=log)
    t = np.arange(0, 20, 0.001)
    ref = 50.0 * chirp(t, 0.1, 20.0, 10.0, method=method, phi=-90)
    np.testing.assert_allclose(tr.sample(t), ref, atol=1e-6)


def test_impulse_and_dwell():
    tr = tj.impulse(200, 0.05, dwell_s=1.0)
    np.testing.assert_allclose(tr.duration_s, 1.05, rtol=1e-15)
    np.testing.assert_allclose(tr.sample(np.array([0.0, 0.049, 0.05, 0.5])), [200, 200, 0, 0])
    d = tj.dwell(2.5)
    np.testing.assert_allclose(d.duration_s, 2.5, rtol=0)
    np.testing.assert_allclose(d.sample(np.linspace(0, 3, 7)), np.zeros(7), atol=0)


def test_sample_is_vectorized_and_keeps_shape():
    tr = tj.sweep(100, 1.0, 5.0, 4.0)
    t = np.linspace(0, 4, 12).reshape(3, 4)
    y = tr.sample(t)
    assert y.shape == (3, 4)
    scalar = np.array([tr.sample(float(x)) for x in t.ravel()]).reshape(3, 4)
    np.testing.assert_allclose(y, scalar, rtol=0, atol=0)
    assert tr.sample(0.3).shape == ()


def test_counts_false_converts_radians():
    np.testing.assert_allclose(tj.step(np.pi, counts=False).amplitude, 8000.0, rtol=1e-15)
    r = tj.ramp(2 * np.pi, np.pi, counts=False)
    np.testing.assert_allclose([r.amplitude, r.rate], [16000.0, 8000.0], rtol=1e-15)
    np.testing.assert_allclose(r.duration_s, 4.0, rtol=1e-15)
    s = tj.sweep(0.1, 1.0, 2.0, 5.0, counts=False)
    np.testing.assert_allclose(s.amplitude, 0.1 * COUNTS_PER_RAD, rtol=1e-15)
    np.testing.assert_allclose(tj.sine(1.0, 1.0, 1.0, counts=False).amplitude,
                               COUNTS_PER_RAD, rtol=1e-15)
    np.testing.assert_allclose(tj.impulse(1.0, 0.1, counts=False).amplitude,
                               COUNTS_PER_RAD, rtol=1e-15)


def test_frozen_and_to_dict_roundtrip():
    tr = tj.ramp(500, 1000, dwell_s=0.2, repetitions=2)
    with pytest.raises(AttributeError):
        tr.amplitude = 3.0
    assert Trajectory(**tr.to_dict()) == tr


def test_plot_returns_same_axes():
    fig, ax = plt.subplots()
    assert tj.sweep(100, 0.1, 10, 10).plot(ax=ax) is ax
    assert len(ax.lines) == 1
    assert ax.get_xlabel() == "Time (s)"
    plt.close(fig)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: tj.step(np.nan), "amplitude=nan must be finite"),
        (lambda: tj.step(np.inf), "amplitude=inf must be finite"),
        (lambda: tj.step(100, dwell_s=-1.0), "dwell_s=-1.0"),
        (lambda: tj.step(100, dwell_s=0.0), "dwell_s=0.0 must be positive"),
        (lambda: tj.step(100, repetitions=0), "repetitions=0 must be >= 1"),
        (lambda: tj.ramp(100, 0.0), "rate=0.0 must be positive"),
        (lambda: tj.ramp(100, -5.0), "rate=-5.0"),
        (lambda: tj.ramp(0.0, 100.0), "zero duration"),
        (lambda: tj.sine(100, 0.0, 1.0), "freq_hz=0.0 must be positive"),
        (lambda: tj.sine(100, 1.0, -2.0), "duration_s=-2.0"),
        (lambda: tj.sweep(100, 1.0, 0.0, 10.0), "f1_hz=0.0 must be positive"),
        (lambda: tj.sweep(100, 1.0, -3.0, 10.0), "f1_hz=-3.0"),
        (lambda: tj.sweep(100, 0.0, 10.0, 10.0, log=True), "f0_hz=0.0 must be positive"),
        (lambda: tj.sweep(100, -1.0, 10.0, 10.0), "f0_hz=-1.0"),
        (lambda: tj.sweep(100, 1.0, 10.0, 0.0), "duration_s=0.0 must be positive"),
        (lambda: tj.impulse(100, 0.0), "width_s=0.0 must be positive"),
        (lambda: tj.dwell(-1.0), "duration_s=-1.0"),
        (lambda: Trajectory("parabola", 1.0), "kind='parabola' must be one of"),
        (lambda: Trajectory("dwell", -1.0), "duration_s=-1.0 must be positive"),
        (lambda: Trajectory("step", 5.0, amplitude=1.0, dwell_s=1.0), "does not match"),
        (lambda: Trajectory("sine", 1.0, amplitude=1.0, f0_hz=1.0, f1_hz=2.0), "f0_hz == f1_hz"),
        (lambda: tj.step(100).frequency_hz(np.zeros(2)), "kind='step' has no frequency"),
        (lambda: tj.step(100).sample(np.array([0.0, np.nan])), "t must be finite"),
    ],
)
def test_bad_input_raises_value_error(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_bad_types_raise_type_error():
    with pytest.raises(TypeError, match="amplitude='1' must be a real number"):
        tj.step("1")
    with pytest.raises(TypeError, match="repetitions=1.5 must be an int"):
        tj.step(1.0, repetitions=1.5)
