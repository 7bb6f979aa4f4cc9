"""Tests for ndclab.linear.freedecay and .ident: free response, J/c/k, khw, modal, spin-down."""

import control
import numpy as np
import pytest

from ndclab.linear import freedecay, ident

# ECP manual §6.1i, 4 brass weights at 9 cm: Jw = 0.016825 kg·m² (exact for nominal values).
JW = 0.016825


def damped(t, wn, zeta, amp=1.0, phase=0.0):
    wd = wn * np.sqrt(1 - zeta**2)
    return amp * np.exp(-zeta * wn * t) * np.cos(wd * t + phase)


def oscillator_free_response(J, c, k, t, theta0_counts):
    """Free response of J θ'' + c θ' + k θ = 0 from θ(0) = theta0 via python-control."""
    sys = control.ss([[0, 1], [-k / J, -c / J]], [[0], [1]], [[1, 0]], [[0]])
    return np.squeeze(control.initial_response(sys, T=t, X0=[theta0_counts, 0.0]).outputs)


def ls_slope_bound(d, eps):
    """Worst-case change of the least-squares slope of ln d vs index for |Δ ln d_i| <= eps_i."""
    i = np.arange(d.size)
    c = (i - i.mean()) / np.sum((i - i.mean()) ** 2)
    return float(np.sum(np.abs(c) * eps))


def test_log_decrement_closed_form():
    peaks = 3.0 * np.exp(-0.07 * np.arange(6))
    np.testing.assert_allclose(freedecay.log_decrement(peaks, 5), 0.07, rtol=1e-12)
    np.testing.assert_allclose(freedecay.log_decrement(peaks, 1), 0.07, rtol=1e-12)


@pytest.mark.parametrize("n_cycles", [None, 4])
def test_free_response_noise_free(n_cycles):
    t = np.arange(0, 10, 1e-3)
    wn, zeta = 38.0, 0.01
    fr = freedecay.free_response(t, 700.0 + damped(t, wn, zeta, 500.0, 0.7), n_cycles=n_cycles)
    np.testing.assert_allclose(fr.omega_d, wn * np.sqrt(1 - zeta**2), rtol=1e-6)
    # rtol 1e-6 resolves ζ²/2 = 5e-5 (ζ = δ/2π instead of δ/sqrt(4π² + δ²)) and ωn vs ωd.
    np.testing.assert_allclose(fr.omega_n, wn, rtol=1e-6)
    np.testing.assert_allclose(fr.zeta, zeta, rtol=1e-6)
    np.testing.assert_allclose(fr.log_dec, 2 * np.pi * zeta / np.sqrt(1 - zeta**2), rtol=1e-6)
    assert np.all(np.diff(fr.peak_times) > 0)
    np.testing.assert_allclose(np.mean(fr.y), 0.0, atol=1e-9)


def test_free_response_quantized_within_derived_bound():
    # Counts: rounding moves each sample by <= q/2; a parabolic vertex through quantized
    # samples moves by <= q/8 more, and sampling a peak costs <= A (ωd dt)²/8. A half-cycle
    # height d_i then errs by <= 2 (q/2 + q/8) + 2 A (ωd dt)²/8, i.e. |Δ ln d_i| <= that / d_i.
    # δ = -2 x (LS slope of ln d), and dζ/dδ <= 1/(2π), which gives the bound below.
    t = np.arange(0, 6, 1e-3)
    wn, zeta, amp, q = 34.0, 0.04, 400.0, 1.0
    y = np.round(damped(t, wn, zeta, amp, 0.3))
    fr = freedecay.free_response(t, y)
    exact = freedecay.free_response(t, damped(t, wn, zeta, amp, 0.3))
    d = np.abs(np.diff(exact.peak_values))
    eps_d = 2 * (q / 2 + q / 8) + 2 * amp * (wn * 1e-3) ** 2 / 8
    bound = 2 * ls_slope_bound(d, eps_d / (d - eps_d)) / (2 * np.pi)
    assert fr.peak_values.size == exact.peak_values.size
    assert abs(fr.zeta - zeta) <= bound
    assert bound < 0.05 * zeta  # the bound is informative, not vacuous
    np.testing.assert_allclose(fr.omega_n, wn, rtol=1e-3)


def test_free_response_linear_drift_within_derived_bound():
    # A drift r (counts/s) shifts consecutive extrema apart by ±r π/ωd alternately.
    t = np.arange(0, 8, 1e-3)
    wn, zeta, amp, r = 12.0, 0.01, 300.0, 3.0
    fr = freedecay.free_response(t, damped(t, wn, zeta, amp) + r * t)
    d = np.abs(np.diff(freedecay.free_response(t, damped(t, wn, zeta, amp)).peak_values))
    eps_d = r * np.pi / (wn * np.sqrt(1 - zeta**2)) * 1.01
    bound = 2 * ls_slope_bound(d, eps_d / (d - eps_d)) / (2 * np.pi)
    assert abs(fr.zeta - zeta) <= bound
    assert bound < 0.2 * zeta


def test_free_response_plot_returns_axes():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.arange(0, 3, 1e-3)
    fr = freedecay.free_response(t, damped(t, 20.0, 0.05))
    fig, ax = plt.subplots()
    assert fr.plot(ax) is ax
    plt.close(fig)


def test_jck_round_trip_from_python_control_responses():
    J, k, c = 0.0019, 2.8, 0.0015
    t = np.arange(0, 8, 1e-3)
    unloaded = freedecay.free_response(t, oscillator_free_response(J, c, k, t, 800.0))
    loaded = freedecay.free_response(t, oscillator_free_response(J + JW, c, k, t, 800.0))
    p = ident.jck_from_free_oscillation(unloaded, loaded, JW)
    np.testing.assert_allclose(p.J, J, rtol=1e-5)
    np.testing.assert_allclose(p.J_loaded, J + JW, rtol=1e-6)
    np.testing.assert_allclose(p.k, k, rtol=1e-5)
    np.testing.assert_allclose(p.c, c, rtol=1e-4)
    np.testing.assert_allclose(p.c_loaded, c, rtol=1e-4)
    assert len(p.assumptions) >= 3


def test_jck_manual_values():
    # ECP §6.1i "reasonable values" (OCR reconstructed): upper disk ωn = 38, ωn,w = 12,
    # ζ = 0.01; lower disk ωn = 34, ωn,w = 12, ζ = 0.04 (rad/s). Expected results printed:
    # Jd2 = 0.0019, Jd1 = 0.0024 kg·m², c2 = 0.001, c1 = 0.007 N·m·s/rad (one digit),
    # Plant #2: J1 = 0.0108, J2 = 0.0103, k1 = 1.37 N·m/rad.
    t = np.arange(0, 8, 1e-3)

    def disk(wn, wnw, zeta):
        return ident.jck_from_free_oscillation(freedecay.free_response(t, damped(t, wn, zeta)),
                                               freedecay.free_response(t, damped(t, wnw, zeta)), JW)

    upper, lower = disk(38.0, 12.0, 0.01), disk(34.0, 12.0, 0.04)
    np.testing.assert_allclose(upper.J, 0.0019, atol=0.00005)
    np.testing.assert_allclose(lower.J, 0.0024, atol=0.00005)
    np.testing.assert_allclose(upper.c, 0.001, atol=0.0005)
    np.testing.assert_allclose(lower.c, 0.007, atol=0.0005)
    p2 = ident.two_disk_params(lower, upper, JW / 2)
    np.testing.assert_allclose([p2.J1, p2.J2], [0.0108, 0.0103], atol=0.00005)
    np.testing.assert_allclose(p2.k1, 1.37, rtol=0.01)
    np.testing.assert_allclose([p2.c1, p2.c2], [lower.c, upper.c], rtol=1e-15)
    # Series springs: 1/k1 = 1/k_lower + 1/k_upper.
    np.testing.assert_allclose(1 / p2.k1, 1 / lower.k + 1 / upper.k, rtol=1e-12)


def test_khw_round_trip_exact_and_delayed_step():
    gain = 0.70 * 16000 / (2 * np.pi)  # §A.1i: ka kt kp ke ≈ 1782.5 (manual: ≈ 1780)
    khw = 10 / 32768 * gain * 32  # ≈ 17.41 (manual: 17.4)
    J = 0.0108
    t = np.arange(0, 0.5, 1e-3)
    u = np.where(t >= 0.1, 0.2, 0.0)  # 0.2 V step at 0.1 s, plus an initial drift
    accel = gain * 0.2 / J
    y = 5.0 + 40.0 * t + 0.5 * accel * np.clip(t - 0.1, 0, None) ** 2
    est = ident.khw_from_acceleration(t, y, u, J)
    # Trapezoid double integral of a step is exact except in the step's sample interval.
    np.testing.assert_allclose(est.gain_per_volt, gain, rtol=1e-3)
    np.testing.assert_allclose(est.khw, khw, rtol=1e-3)
    np.testing.assert_allclose(est.khw, 17.4, rtol=0.005)
    eff = ident.khw_from_acceleration(t, y, u / (32 * 10 / 32768), J, u_units="effort")
    np.testing.assert_allclose(eff.khw, est.khw, rtol=1e-12)


def test_khw_with_viscous_damping():
    # θ'' = g u - c* θ' from rest: θ = (g u/c*) (t - (1 - exp(-c* t))/c*). Plant #1 of A.1i
    # has c* = 0.948 1/s, which biases the plain parabola by ~c* t/3 over 0.45 s (~14 %).
    gain, J, u0, cs = 1782.5, 0.0109, 0.5, 0.948
    t = np.arange(0, 0.45, 1e-3)
    y = 100.0 + gain * u0 / J / cs * (t - (1 - np.exp(-cs * t)) / cs)
    plain = ident.khw_from_acceleration(t, y, u0, J)
    damped_fit = ident.khw_from_acceleration(t, y, u0, J, fit_damping=True)
    assert plain.gain_per_volt < 0.9 * gain
    np.testing.assert_allclose(damped_fit.gain_per_volt, gain, rtol=1e-5)
    np.testing.assert_allclose(damped_fit.c_star, cs, rtol=1e-4)
    np.testing.assert_allclose([damped_fit.theta0, damped_fit.omega0], [100.0, 0.0], atol=0.05)
    assert plain.c_star == 0.0


def test_khw_quantized_counts_within_regression_error():
    gain, J, u0 = 1782.5, 0.02, 0.5
    t = np.arange(0, 0.3, 1e-3)
    y = np.round(0.5 * gain * u0 / J * t**2)
    est = ident.khw_from_acceleration(t, y, u0, J)
    # Rounding noise: uniform, var q²/12; LS variance of the t²/2 coefficient is
    # σ² [(AᵀA)^-1]_33; allow 5 sigma.
    A = np.column_stack([np.ones_like(t), t, t**2 / 2])
    sd_accel = np.sqrt(1 / 12 * np.linalg.inv(A.T @ A)[2, 2])
    assert abs(est.accel * u0 - gain * u0 / J) <= 5 * sd_accel
    assert est.residual_rms <= 0.5


def test_modal_free_decay_two_modes():
    # §6.1i alternative method; Plant #3 modal values of A.1i: ωp1 = 35.2, ζ = 0.03;
    # ωp2 = 63.9, ζ = 0.012 (rad/s).
    t = np.arange(0, 20, 2e-3)
    y = 200 * damped(t, 35.18, 0.03) + 100 * damped(t, 63.9, 0.012, phase=1.0)
    est = freedecay.modal_free_decay(t, np.round(y), [(4.0, 7.5), (8.5, 12.0)])
    np.testing.assert_allclose(est.omega_n, [35.18, 63.9], rtol=1e-3)
    np.testing.assert_allclose(est.zeta, [0.03, 0.012], rtol=0.02)
    assert len(est.modes) == 2


def test_spin_down_viscous_plus_coulomb():
    t = np.arange(0, 4, 1e-3)
    c, a, w0 = 0.9, 3.0, 40.0
    w = (w0 + a / c) * np.exp(-c * t) - a / c
    sd = ident.spin_down(t, -w)  # works in either direction
    np.testing.assert_allclose(sd.c_star, c, rtol=1e-4)
    np.testing.assert_allclose(sd.coulomb_decel, a, rtol=1e-4)
    # Lumped high-speed value: between c* and c* + a/ω over the window.
    assert c < sd.c_star_high_speed < c + a / np.min(w[t <= 1.0])


def test_errors():
    t = np.arange(0, 1, 1e-3)
    with pytest.raises(ValueError, match="too few peaks"):
        freedecay.free_response(t, t**2)
    with pytest.raises(ValueError, match="equal length"):
        freedecay.free_response(t, t[:-1])
    with pytest.raises(ValueError, match="n_cycles="):
        freedecay.free_response(t, np.cos(50 * t), n_cycles=0)
    with pytest.raises(ValueError, match="n_cycles="):
        freedecay.free_response(t, damped(t, 50.0, 0.01), n_cycles=50)
    with pytest.raises(ValueError, match="min_fraction="):
        freedecay.free_response(t, np.cos(50 * t), min_fraction=1.5)
    with pytest.raises(ValueError, match="strictly increasing"):
        freedecay.free_response(t[::-1], np.cos(50 * t))
    with pytest.raises(ValueError, match="n="):
        freedecay.log_decrement([1.0, 0.5], 2)
    fr_fast = freedecay.free_response(t, damped(t, 50.0, 0.01))
    fr_slow = freedecay.free_response(t, damped(t, 30.0, 0.01))
    with pytest.raises(ValueError, match="J_added="):
        ident.jck_from_free_oscillation(fr_fast, fr_slow, 0.0)
    with pytest.raises(ValueError, match="slower"):
        ident.jck_from_free_oscillation(fr_slow, fr_fast, JW)
    with pytest.raises(TypeError, match="test_loaded"):
        ident.jck_from_free_oscillation(fr_fast, 3.0, JW)
    with pytest.raises(ValueError, match="J="):
        ident.khw_from_acceleration(t, t**2, 1.0, -1.0)
    with pytest.raises(ValueError, match="u must be"):
        ident.khw_from_acceleration(t, t**2, np.ones(5), 1.0)
    with pytest.raises(ValueError, match="identically zero"):
        ident.khw_from_acceleration(t, t**2, 0.0, 1.0)
    with pytest.raises(ValueError, match="u_units="):
        ident.khw_from_acceleration(t, t**2, 1.0, 1.0, u_units="A")
    with pytest.raises(ValueError, match="bands_hz"):
        freedecay.modal_free_decay(t, np.cos(50 * t), [1.0, 2.0])
    with pytest.raises(ValueError, match="each band"):
        freedecay.modal_free_decay(t, np.cos(50 * t), [(2.0, 1.0)])
    with pytest.raises(ValueError, match="trim_s="):
        freedecay.modal_free_decay(t, np.cos(50 * t), [(5.0, 10.0)], trim_s=0.6)
    with pytest.raises(ValueError, match="omega\\[0\\]"):
        ident.spin_down(t, np.zeros_like(t))
    with pytest.raises(ValueError, match="samples before"):
        ident.spin_down(t, np.exp(-1000 * t))
    disk = ident.jck_from_free_oscillation(fr_fast, fr_slow, JW)
    with pytest.raises(ValueError, match="J_added_each="):
        ident.two_disk_params(disk, disk, -1.0)
    with pytest.raises(TypeError, match="upper"):
        ident.two_disk_params(disk, fr_fast, 0.0)
