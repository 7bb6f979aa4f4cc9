"""Tests of ndclab.linear.phase: the phase of a sine response read from its time shift."""

import numpy as np
import pytest

from ndclab.linear.phase import PhaseShift, phase_from_time_shift
from ndclab.rig import Rig, trajectory
from ndclab.rig.controllers import PID


@pytest.mark.parametrize("lag_deg", [0.0, 10.0, 90.0, 170.0, 250.0])
@pytest.mark.parametrize("freq_hz", [0.5, 3.0])
def test_known_shift_of_a_sampled_sine(lag_deg, freq_hz):
    # Closed form: y(t) = a sin(w t - lag) lags r by dt = lag / (360 f); linear interpolation
    # of a sine sampled at 1 ms errs by < (w Ts)^2 / 8 rad of phase: 0.05 deg here.
    t = np.arange(0.0, 8.0, 1e-3)
    r = 500 * np.sin(2 * np.pi * freq_hz * t) + 30.0
    y = 200 * np.sin(2 * np.pi * freq_hz * t - np.radians(lag_deg)) - 12.0
    p = phase_from_time_shift(t, r, y, freq_hz)
    assert isinstance(p, PhaseShift)
    np.testing.assert_allclose(p.phase_deg, -lag_deg, atol=0.05)
    np.testing.assert_allclose(p.dt_s, lag_deg / (360 * freq_hz), atol=0.05 / (360 * freq_hz))
    assert p.t_ref_s <= p.t_out_s < p.t_ref_s + 1 / freq_hz
    np.testing.assert_allclose([p.ref_level, p.out_level], [30.0, -12.0], atol=0.5)
    assert p.t_out_s > t[-1] - 2 / freq_hz  # the steady state at the end of the record


def test_reads_the_end_of_the_record_not_the_transient():
    # A decaying transient at the start shifts the early crossings; the last cycles are clean.
    t = np.arange(0.0, 6.0, 5e-4)
    r = np.sin(2 * np.pi * 2.0 * t)
    y = 0.5 * np.sin(2 * np.pi * 2.0 * t - np.pi / 4) + 3.0 * np.exp(-4.0 * t)
    np.testing.assert_allclose(phase_from_time_shift(t, r, y, 2.0).phase_deg, -45.0, atol=0.2)


def test_rig_phase_agrees_with_a_sine_fit():
    # Invariant: on a rig record the time-shift phase and the least-squares phase of the last
    # 5 s agree; friction distorts the waveform slightly (about 0.2 deg here): 1 deg.
    from ndclab.linear.measure import sine_fit

    run = Rig(config=1, servo_multiple=5).run(PID(kp=0.1, kd=0.016, derivative="return"),
                                              trajectory.sine(500, 1.0, 15.0))
    p = phase_from_time_shift(run.t, run.reference, run.enc(1), 1.0)
    late = run.t > 10.0
    fit = [sine_fit(run.t[late], s[late], 1.0) for s in (run.reference, run.enc(1))]
    np.testing.assert_allclose(p.phase_deg, np.degrees(fit[1].phase_rad - fit[0].phase_rad),
                               atol=1.0)


def test_errors_name_the_problem():
    t = np.arange(0.0, 2.0, 1e-3)
    r = np.sin(2 * np.pi * 2.0 * t)
    with pytest.raises(ValueError, match="freq_hz"):
        phase_from_time_shift(t, r, r, -1.0)
    with pytest.raises(TypeError, match="freq_hz"):
        phase_from_time_shift(t, r, r, "2")
    with pytest.raises(ValueError, match="cycles"):
        phase_from_time_shift(t, r, r, 2.0, cycles=0)
    with pytest.raises(TypeError, match="cycles"):
        phase_from_time_shift(t, r, r, 2.0, cycles=1.5)
    with pytest.raises(ValueError, match="periods"):
        phase_from_time_shift(t, r, r, 0.6)
    with pytest.raises(ValueError, match="cross"):
        phase_from_time_shift(t, r, np.zeros_like(t), 2.0)
    with pytest.raises(ValueError, match="equal length"):
        phase_from_time_shift(t, r, r[:-1], 2.0)
