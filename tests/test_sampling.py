"""Tests for ndclab.linear.sampling: sampling lag, Ts limits, sampled-loop stability (§6.8i)."""

import math
import warnings

import control
import numpy as np
import pytest

from ndclab.linear.analysis import loop_margins, state_feedback_open_loop
from ndclab.linear.design import pd_gains
from ndclab.linear.sampling import (
    control_torque_quantization_step,
    sampled_loop_radius,
    sampled_open_loop,
    sampling_phase_lag_deg,
    ts_max,
)
from ndclab.rig import Rig, UnstableDesignWarning
from ndclab.rig.controllers import PID, StateFeedback
from ndclab.rig.ecp205 import KE, manual_plant

P1, P2 = manual_plant(1), manual_plant(2)
K_67 = [0.717, 0.0294, 0.283, 0.0847]  # ECP manual §6.7i, Eq. 6.7-1i


def test_sampling_phase_lag_closed_form():
    f, Ts = np.array([1.0, 10.0, 50.0]), 0.002
    np.testing.assert_allclose(sampling_phase_lag_deg(f, Ts), np.degrees(2 * np.pi * f * Ts / 2),
                               rtol=1e-15)
    np.testing.assert_allclose(sampling_phase_lag_deg(f, Ts, compute_delay=True),
                               3 * sampling_phase_lag_deg(f, Ts), rtol=1e-15)
    # §6.8i: sampling at 10 x crossover costs 36 deg as a pure delay (= 2 x the ZOH lag)
    np.testing.assert_allclose(2 * sampling_phase_lag_deg(1.0, 0.1), 36.0, rtol=1e-12)
    with pytest.raises(ValueError, match="Ts"):
        sampling_phase_lag_deg(1.0, 0.0)
    with pytest.raises(ValueError, match="f_hz"):
        sampling_phase_lag_deg(-1.0, 0.01)


def test_ts_max_manual():
    # ECP manual Eq. 6.8-1i: Ts_max = PM/wc = 51 ms (2 Hz system). The manual prints 12 ms
    # for the 10 Hz system, but 1.33 rad / 129 rad/s = 10.3 ms.
    np.testing.assert_allclose(ts_max(76.0, 26.0), 0.051, rtol=0.01)
    np.testing.assert_allclose(ts_max(76.0, 129.0), 0.0103, rtol=0.01)
    with pytest.raises(ValueError, match="pm_deg"):
        ts_max(0.0, 1.0)
    with pytest.raises(ValueError, match="wc_rad_s"):
        ts_max(45.0, -1.0)


def test_sampled_pd_instability_manual():
    # ECP manual §6.8i: PD systems at 2 Hz and 10 Hz become unstable near Ts = 60 ms and 10 ms
    # (experiment). Ideal sampled model (ZOH, no computation delay): 57.9 ms and 11.2 ms.
    for wn_hz, stable, unstable in ((2.0, 0.057, 0.059), (10.0, 0.0110, 0.0115)):
        pd = pd_gains(wn_hz, zeta=1.0, J=P1.J1, khw=P1.khw).to_controller()
        assert sampled_loop_radius(P1, pd, stable) < 1.0
        assert sampled_loop_radius(P1, pd, unstable) > 1.0
    with pytest.raises(ValueError, match="Ts"):
        sampled_loop_radius(P1, pd, -1.0)


def test_control_torque_quantization_step():
    kd, Ts = 0.016, 0.000884
    # one count through kd/Ts, in N·m: (kd/Ts) khw/ke
    np.testing.assert_allclose(control_torque_quantization_step(kd, Ts),
                               kd / Ts * P1.khw / KE, rtol=0.001)
    np.testing.assert_allclose(control_torque_quantization_step(kd, 2 * Ts, counts=2),
                               control_torque_quantization_step(kd, Ts), rtol=1e-15)
    with pytest.raises(ValueError, match="kd"):
        control_torque_quantization_step(-1.0, Ts)
    with pytest.raises(ValueError, match="Ts"):
        control_torque_quantization_step(kd, 0.0)


def test_sampled_open_loop_invariants():
    sf = StateFeedback(K=K_67)
    for Ts in (0.000884, 0.02):
        L = sampled_open_loop(P2, sf, Ts)
        # closing the loop gives the sampled closed loop of the rig: same spectral radius
        rho = np.max(np.abs(control.feedback(L, 1).poles()))
        np.testing.assert_allclose(rho, sampled_loop_radius(P2, sf, Ts), rtol=1e-9)
    # low frequency: the sampled loop matches the continuous one (ZOH + backward difference
    # differ by O(w Ts)); at 0.1 Hz and Ts = 0.884 ms that is < 0.1 %
    w = np.array([2 * np.pi * 0.1])
    Ld = sampled_open_loop(P2, sf, 0.000884)
    Lc = state_feedback_open_loop(P2, K_67)
    np.testing.assert_allclose(np.asarray(Ld(np.exp(1j * w * 0.000884))).ravel(),
                               np.asarray(Lc(1j * w)).ravel(), rtol=1e-3)
    # margins: sampling only removes phase; a 1 ms lag removes about w_c * 1 ms more
    grid = 2 * np.pi * np.logspace(-1, 2, 3000)
    pm_c = loop_margins(Lc).pm_deg
    pm_d = loop_margins(control.frd(Ld, grid)).pm_deg
    pm_lag = loop_margins(control.frd(sampled_open_loop(P2, sf, 0.000884, 1e-3), grid))
    assert pm_lag.pm_deg < pm_d < pm_c
    wc = 2 * math.pi * pm_lag.gain_crossover_hz
    np.testing.assert_allclose(pm_d - pm_lag.pm_deg, math.degrees(math.atan(wc * 1e-3)),
                               rtol=0.1)


def test_sampled_loop_radius_with_amplifier_lag_matches_the_open_loop():
    # Closing sampling.sampled_open_loop (lag included) must give the same spectral radius.
    p1, pd = manual_plant(1), PID(kp=0.0989, kd=0.0157, derivative="return")
    for Ts in (0.01, 0.05, 0.06):
        L = sampled_open_loop(p1, pd, Ts, amp_lag_s=1e-3)
        ref = np.max(np.abs(control.feedback(L, 1).poles()))
        np.testing.assert_allclose(sampled_loop_radius(p1, pd, Ts, amp_lag_s=1e-3), ref,
                                   rtol=1e-8)
    assert sampled_loop_radius(p1, pd, 0.057, amp_lag_s=1e-3) > sampled_loop_radius(p1, pd, 0.057)
    with pytest.raises(ValueError, match="amp_lag_s=-1"):
        sampled_loop_radius(p1, pd, 0.01, amp_lag_s=-1)


def test_rig_stability_check_uses_the_same_sampled_loop():
    """Rig.check_stability warns exactly when sampled_loop_radius > 1 (one ZOH model)."""
    pd = pd_gains(2.0, zeta=1.0, J=P1.J1, khw=P1.khw).to_controller()
    rhos = [sampled_loop_radius(P1, pd, m * 0.000884) for m in (64, 66)]
    assert rhos[0] < 1 < rhos[1]  # both branches below are exercised
    for servo_multiple in (64, 66):  # 56.6 ms and 58.3 ms, around the 57.9 ms limit
        rig = Rig(config=1, servo_multiple=servo_multiple)
        rho = sampled_loop_radius(P1, pd, rig.Ts_control)
        with warnings.catch_warnings():
            warnings.simplefilter("error", UnstableDesignWarning)
            if rho < 1:
                assert rig.check_stability(pd)
            else:
                with pytest.raises(UnstableDesignWarning, match=f"{rho:.6g}"):
                    rig.check_stability(pd)


def test_sampled_open_loop_errors():
    sf = StateFeedback(K=K_67)
    with pytest.raises(ValueError, match="Ts"):
        sampled_open_loop(P2, sf, 0.0)
    with pytest.raises(ValueError, match="amp_lag_s"):
        sampled_open_loop(P2, sf, 0.001, amp_lag_s=-1.0)
    with pytest.raises(TypeError, match="PlantParams"):
        sampled_open_loop("p", sf, 0.001)
