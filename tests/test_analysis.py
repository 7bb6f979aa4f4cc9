"""Tests for linear.analysis, .disturbance, .measure: margins, stiffness, sine fit (§6.2i-6.10i)."""

import math

import control
import numpy as np
import pytest

from ndclab.linear.analysis import (
    Margins,
    closed_loop_poles,
    closed_loop_response,
    compare_loops,
    inertia_sensitivity,
    loop_margins,
    root_locus_data,
)
from ndclab.linear.design import ControlLaw, pd_gains, rate_feedback_notch
from ndclab.linear.disturbance import static_stiffness
from ndclab.linear.measure import sine_fit
from ndclab.linear.statefb import lqr_family, pole_placement
from ndclab.rig.ecp205 import KE, manual_plant, plant_matrices

P1, P2 = manual_plant(1), manual_plant(2)
K_67 = [0.717, 0.0294, 0.283, 0.0847]  # ECP manual §6.7i, Eq. 6.7-1i


def collocated_pd(kp, kd, ki=0.0):
    num = [kd, kp, ki] if ki else [kd, kp]
    den = [1.0, 0.0] if ki else [1.0]
    C = control.tf(num, den)
    return ControlLaw.from_tfs(C, [C, 0.0])


# ---------------------------------------------------------------- margins
def test_loop_margins_closed_forms():
    m = loop_margins(control.tf([1.0], [1.0, 1.0, 0.0]))  # 1/(s(s+1))
    wc = math.sqrt((math.sqrt(5) - 1) / 2)
    np.testing.assert_allclose(m.pm_deg, 90 - math.degrees(math.atan(wc)), rtol=1e-6)
    np.testing.assert_allclose(m.gain_crossover_hz, wc / (2 * math.pi), rtol=1e-6)
    assert m.gm_db == math.inf
    m3 = loop_margins(control.tf([1.0], [1.0, 3.0, 3.0, 1.0]))  # 1/(s+1)^3: GM = 8 at sqrt 3
    np.testing.assert_allclose(m3.gm_db, 20 * math.log10(8), rtol=1e-6)
    np.testing.assert_allclose(m3.phase_crossover_hz, math.sqrt(3) / (2 * math.pi), rtol=1e-6)


def test_margins_manual_pd_and_lqr():
    # ECP manual §6.8i answer D: PM 76 deg at 26 and 129 rad/s (2 and 10 Hz PD systems)
    for wn_hz, wc in ((2.0, 26.0), (10.0, 129.0)):
        g = pd_gains(wn_hz, zeta=1.0, J=P1.J1, khw=P1.khw)
        m = loop_margins(control.tf(P1.khw * np.array([g.kd, g.kp]), [P1.J1, 0, 0]))
        np.testing.assert_allclose(m.pm_deg, 76.0, atol=0.5)
        np.testing.assert_allclose(2 * math.pi * m.gain_crossover_hz, wc, rtol=0.01)
    # ECP manual §6.7i answer B: GM 10 dB (a gain-reduction margin: the loop must stay above
    # 0 dB at the second -180 deg crossing), PM 55 deg. Ours: -9.7 dB and 60 deg.
    from ndclab.linear.design import plant_tfs

    (N1, N2), D = plant_tfs(P2)
    K = K_67
    L = control.tf(np.polyadd(np.polymul([K[1], K[0]], N1), np.polymul([K[3], K[2]], N2)), D)
    m = loop_margins(L)
    np.testing.assert_allclose(m.gm_db, -10.0, atol=0.5)
    np.testing.assert_allclose(m.pm_deg, 55.0, atol=6.0)


def test_pole_placement_full_order_gain_margin():
    # §6.6i answer B: GM ~16 dB (full order), infinite (reduced). The manual's design (inner
    # zeta 0.71, kd 0.055): 16.3 dB for the full order (2 digits printed: 0.5 dB), plus a DC
    # crossing (L(0) = S(0) Nstr(0)/(R(0) Dstr(0)) < 0) in both.
    d = pole_placement(P2)
    full, red = loop_margins(d.full_open_loop()), loop_margins(d.reduced_open_loop())
    L0 = d.S[-1] / d.R[-1]
    np.testing.assert_allclose(red.all_gm_db, [-20 * math.log10(-L0)], rtol=1e-6)
    np.testing.assert_allclose(max(full.all_gm_db), 16.0, atol=0.5)


def test_margins_errors():
    with pytest.raises(TypeError, match="LTI"):
        loop_margins([1, 2])
    with pytest.raises(ValueError, match="SISO"):
        loop_margins(control.ss(np.eye(2) * -1, np.eye(2), np.eye(2), np.zeros((2, 2))))


def test_compare_loops():
    G = control.tf([1.0], [1.0, 1.0])
    c = compare_loops(G, G * control.tf([1.0], [0.01, 1.0]), [0.1, 1.0, 10.0])
    np.testing.assert_allclose(c.mag_db[0], 20 * np.log10(1 / np.sqrt(1 + c.omega**2)), rtol=1e-9)
    np.testing.assert_allclose(c.phase_deg[0], -np.degrees(np.arctan(c.omega)), rtol=1e-9)
    assert c.mag_db.shape == (2, 3)
    with pytest.raises(ValueError, match="omega"):
        compare_loops(G, G, [-1.0])
    with pytest.raises(TypeError, match="full"):
        compare_loops(G, 3.0, [1.0])


# ---------------------------------------------------------------- closed loop
def test_closed_loop_poles_manual_644():
    # ECP manual §6.4i answer A: kp = 1.0, kd = 0.09 -> {-21, -2.0, -0.05 +- 1.8j} Hz
    p = closed_loop_poles(P2, collocated_pd(1.0, 0.09)) / (2 * np.pi)
    np.testing.assert_allclose(p, [-0.05 - 1.8j, -0.05 + 1.8j, -2.0, -21.0], atol=0.1)
    # invariant: same as eig(A - B K) for state feedback
    A, Bu, _ = plant_matrices(P2)
    eig = np.linalg.eigvals(A - np.outer(Bu, K_67))
    np.testing.assert_allclose(np.sort_complex(closed_loop_poles(P2, K_67)), np.sort_complex(eig),
                               rtol=1e-8)


def test_closed_loop_response_dc():
    # collocated PD: theta1/r -> 1 at DC; LQR with kpf = sum of position gains: theta2/r -> 1
    np.testing.assert_allclose(closed_loop_response(P2, collocated_pd(0.06, 0.015), [1e-6], 1),
                               1.0, rtol=1e-5)
    np.testing.assert_allclose(closed_loop_response(P2, K_67, [1e-6], 2), 1.0, rtol=1e-3)
    with pytest.raises(ValueError, match="output"):
        closed_loop_response(P2, K_67, [1.0], 3)
    with pytest.raises(ValueError, match="length"):
        closed_loop_response(P2, [1.0, 2.0], [1.0], 2)


# ---------------------------------------------------------------- static stiffness
@pytest.mark.parametrize("kp", [0.06, 1.0])
def test_static_stiffness_collocated_closed_form(kp):
    # Eq. 6.4-3i: T/theta1 = kp khw; at theta2 the servo is in series with the spring k
    law = collocated_pd(kp, 0.015)
    K, k = kp * P2.khw, P2.k1
    s1, s2 = static_stiffness(P2, law, 1), static_stiffness(P2, law, 2)
    np.testing.assert_allclose(s1.stiffness, [K, K], rtol=1e-12)
    np.testing.assert_allclose(s2.stiffness, [K, K * k / (K + k)], rtol=1e-12)
    for s in (s1, s2):
        np.testing.assert_allclose(s.numeric, s.stiffness, rtol=1e-4)


def test_static_stiffness_integral_action():
    # §6.4i: with integral action theta1 does not move; the stiffness at theta2 is k
    s = static_stiffness(P2, collocated_pd(1.0, 0.09, ki=1.0), 2)
    assert s.stiffness[0] == np.inf
    np.testing.assert_allclose(s.stiffness[1], P2.k1, rtol=1e-12)


def test_static_stiffness_manual_notch_and_lqr():
    # ECP manual §6.5i Eq. 6.5-4i, 6.5-6i: kp khw = 1.0 N·m/rad (kp = 0.06)
    law = rate_feedback_notch(P2).law()
    np.testing.assert_allclose(static_stiffness(P2, law, 1).stiffness, [1.044, 1.044], rtol=1e-9)
    np.testing.assert_allclose(static_stiffness(P2, law, 2).stiffness[1], 1.0, rtol=0.05)
    # ECP manual §6.7i Eq. 6.7-4i: 17.4 N·m/rad (sum of gains x khw). The manual's -4.9 and
    # 1.3 (Eq. 6.7-5i, -6i) are not reproduced: ours are -6.71 and 1.72, which satisfy the
    # static identity 1/(T/theta1) = 1/(T/theta2) - 1/k1; the manual's pair does not.
    s1, s2 = static_stiffness(P2, K_67, 1), static_stiffness(P2, K_67, 2)
    np.testing.assert_allclose(s1.stiffness, [17.4, 17.4], rtol=0.002)
    np.testing.assert_allclose(s2.stiffness, [-6.71, 1.72], rtol=0.005)
    np.testing.assert_allclose(1 / s2.stiffness[0], 1 / s2.stiffness[1] - 1 / P2.k1, rtol=1e-9)
    np.testing.assert_allclose(s2.numeric, s2.stiffness, rtol=1e-4)


def test_static_stiffness_manual_pole_placement():
    # ECP manual §6.6i Eq. 6.6-7i...9i: 34, 4.4, 1.1 N·m/rad. With the manual's own design
    # (kp = 2.5, r0 = 37.67107, s0 = -7.968143, s1 = 3.492598) the closed form gives 34.3, 4.44
    # and 1.05; our design (kp = 2.45, r0 = 37.83, s0 = -8.686) gives 32.8, 4.03, 1.02.
    d = pole_placement(P2)
    P = control.tf(240.0 * np.array([0.056, 2.5]), [1.0, 240.0])
    R, S = [1.0, 37.67107], [3.492598, -7.968143]
    manual = ControlLaw.from_tfs(P * control.tf([29.70], R), [P, P * control.tf(S, R)])
    for law, expect, rtol in ((manual, [34.0, 4.4, 1.1], 0.05), (d.law(), [32.8, 4.03, 1.02],
                                                                   0.005)):
        s1, s2 = static_stiffness(P2, law, 1), static_stiffness(P2, law, 2)
        np.testing.assert_allclose([s1.stiffness[1], s2.stiffness[0], s2.stiffness[1]], expect,
                                   rtol=rtol)
        np.testing.assert_allclose(s2.numeric, s2.stiffness, rtol=1e-4)


def test_static_stiffness_errors():
    with pytest.raises(ValueError, match="disk"):
        static_stiffness(P2, K_67, 3)
    with pytest.raises(ValueError, match="length"):
        static_stiffness(P2, [1.0, 0.1], 1)
    two_int = ControlLaw.from_tfs(1.0, [control.tf([1.0], [1.0, 0.0])] * 2)
    with pytest.raises(ValueError, match="integrators"):
        static_stiffness(P2, two_int, 1)
    with pytest.raises(TypeError, match="PlantParams"):
        static_stiffness("p", K_67, 1)


# ---------------------------------------------------------------- inertia sensitivity
def test_inertia_sensitivity_rigid_body_closed_form():
    # Eq. 6.2-5i with friction: T = khw C/(J s^2 + c s + khw C),
    # S_J = -J s^2/(J s^2 + c s + khw C)
    kp, kd = 0.1, 0.016
    law = collocated_pd(kp, kd)
    law = ControlLaw(r=law.r, y=law.y[:1])
    w = 2 * np.pi * np.array([0.1, 1.0, 3.0, 10.0])
    S = inertia_sensitivity(P1, law, "J1", omega=w)
    s = 1j * w
    expect = -P1.J1 * s**2 / (P1.J1 * s**2 + P1.c1 * s + P1.khw * (kd * s + kp))
    np.testing.assert_allclose(S.S, expect, rtol=1e-7)


def test_inertia_sensitivity_plant2_limits():
    # high frequency: the closed loop follows the inertia itself (|S_J1| -> 1 at theta1)
    law = collocated_pd(1.0, 0.09)
    S = inertia_sensitivity(P2, law, "J1", omega=[3e3], output=1)
    np.testing.assert_allclose(abs(S.S[0]), 1.0, rtol=0.01)
    d = inertia_sensitivity(P2, pole_placement(P2).law(), "J2")
    assert d.S.shape == (200,)
    with pytest.raises(ValueError, match="which"):
        inertia_sensitivity(P2, law, "J3")
    with pytest.raises(ValueError, match="omega"):
        inertia_sensitivity(P2, law, "J1", omega=[0.0])


def test_root_locus_data_closed_form():
    gains = [0.1, 0.25, 1.0]
    d = root_locus_data(control.tf([1.0], [1.0, 1.0, 0.0]), gains)
    for k, roots in zip(gains, d.loci, strict=True):
        np.testing.assert_allclose(np.sort_complex(roots), np.sort_complex(np.roots([1, 1, k])),
                                   rtol=1e-6, atol=1e-6)
    with pytest.raises(TypeError, match="LTI"):
        root_locus_data(1.0)


def test_lqr_family_sensitivity_runs():
    fam = lqr_family(P2, np.diag([0, 0, 1.0, 0]), [1.0])
    S = inertia_sensitivity(P2, fam.law(0), "J2", omega=[1e-2])
    np.testing.assert_allclose(abs(S.S[0]), 0.0, atol=1e-3)  # DC gain 1 whatever J2 is


def test_lqr_inertia_reduction_limit_manual_69():
    # ECP manual §6.9i: the LQR system (r = 1) "becomes unstable for approximately 20% further
    # inertia reduction" below J2/2 (weights at 5.7 cm). Ours: unstable below 0.434 J2, i.e.
    # 18 % below the half-inertia payload (0.529 J2).
    import dataclasses

    law = lqr_family(P2, np.diag([0, 0, 1.0, 0]), [1.0]).law(0)
    half = manual_plant(2, "half").J2 / P2.J2

    def max_real(factor):
        q = dataclasses.replace(P2, J2=P2.J2 * factor)
        return np.max(closed_loop_poles(q, law).real)

    assert max_real(half) < 0 and max_real(0.85 * half) < 0 and max_real(0.8 * half) > 0


def test_result_plots_draw_on_given_axes():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    d = pole_placement(P2)
    w = 2 * np.pi * np.logspace(-1, 1, 20)
    assert compare_loops(d.reduced_loop(), d.full_loop(), w).plot(ax=ax) is ax
    assert len(ax.lines) == 2
    fig2, ax2 = plt.subplots()
    S = inertia_sensitivity(P2, d.law(), "J1", omega=w)
    assert S.plot(ax=ax2) is ax2
    np.testing.assert_allclose(ax2.lines[0].get_ydata(), 20 * np.log10(np.abs(S.S)), rtol=1e-12)
    plt.close(fig)
    plt.close(fig2)


# ---------------------------------------------------------------- state-feedback loops (§6.7i)
def test_state_feedback_open_loop_equals_polynomial_form():
    # Eq. 6.7-3i: L = khw (N1 (K1 + K2 s) + N2 (K3 + K4 s)) / D, compared on a frequency grid
    from ndclab.linear.analysis import state_feedback_open_loop
    from ndclab.linear.design import plant_tfs

    (N1, N2), D = plant_tfs(P2)
    K = K_67
    num = np.polyadd(np.polymul([K[1], K[0]], N1), np.polymul([K[3], K[2]], N2))
    s = 2j * np.pi * np.logspace(-1, 2, 50)
    L = state_feedback_open_loop(P2, K)
    np.testing.assert_allclose(np.asarray(L(s)).ravel(), np.polyval(num, s) / np.polyval(D, s),
                               rtol=1e-9)
    # 1 + L = det(sI - A + B K) / det(sI - A): its zeros are the closed-loop poles
    A, Bu, _ = plant_matrices(P2)
    cl = np.sort_complex(np.linalg.eigvals(A - np.outer(Bu, K)))
    np.testing.assert_allclose(np.sort_complex(np.roots(np.polyadd(D, num))), cl, rtol=1e-8)


def test_state_feedback_closed_loop_poles_dc_and_frequency_response():
    from ndclab.linear.analysis import state_feedback_closed_loop

    fam = lqr_family(P2, np.diag([0, 0, 1.0, 0]), [10.0, 1.0, 0.1])
    for i in range(3):
        T = state_feedback_closed_loop(P2, fam.gains[i])
        np.testing.assert_allclose(np.sort_complex(T.poles()) / (2 * np.pi),
                                   np.sort_complex(fam.poles_hz[i]), rtol=1e-9)
        # A.4i prefilter (sum of position gains): unit DC gain at both disks
        np.testing.assert_allclose(np.asarray(control.dcgain(T)).ravel(), [1.0, 1.0], rtol=1e-9)
        w = 2 * np.pi * np.array([0.5, 3.0, 20.0])
        for out in (1, 2):
            np.testing.assert_allclose(np.asarray(T(1j * w))[out - 1, 0],
                                       closed_loop_response(P2, fam.gains[i], w, out),
                                       rtol=1e-9)
    T2 = state_feedback_closed_loop(P2, K_67, kpf=2.0)  # DC gain scales with kpf
    np.testing.assert_allclose(np.asarray(control.dcgain(T2)).ravel(), [2.0, 2.0], rtol=1e-9)


def test_state_feedback_loop_errors():
    from ndclab.linear.analysis import state_feedback_closed_loop, state_feedback_open_loop

    with pytest.raises(ValueError, match="state-feedback gains"):
        state_feedback_open_loop(P2, [1.0, 0.1])
    with pytest.raises(ValueError, match="state-feedback gains"):
        state_feedback_closed_loop(P2, [np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="kpf"):
        state_feedback_closed_loop(P2, K_67, kpf=math.inf)
    with pytest.raises(TypeError, match="PlantParams"):
        state_feedback_open_loop("p", K_67)


# ---------------------------------------------------------------- sine fit (§6.3i)
def test_sine_fit_recovers_a_noiseless_sine_on_a_partial_period():
    t = np.arange(0.0, 1.37, 1e-3)  # 2.74 periods: not a whole number
    y = -0.2 + 0.7 * np.sin(2 * np.pi * 2.0 * t - 2.5)  # closed form
    f = sine_fit(t, y, 2.0)
    np.testing.assert_allclose([f.amplitude, f.phase_rad, f.offset], [0.7, -2.5, -0.2],
                               atol=1e-10)
    np.testing.assert_allclose(f.rms_residual, 0.0, atol=1e-10)
    np.testing.assert_allclose(f.phasor, 0.7 * np.exp(-2.5j), atol=1e-10)
    assert f.freq_hz == 2.0


def test_sine_fit_phasor_ratio_is_the_frequency_response():
    # u = sin(wt), y = |G| sin(wt + arg G): the ratio of the phasors is G
    G = 0.25 * np.exp(-1.2j)
    t = np.arange(0.0, 3.0, 5e-4)
    w = 2 * np.pi * 1.5
    u = 3.0 * np.sin(w * t + 0.4)
    y = 3.0 * abs(G) * np.sin(w * t + 0.4 + np.angle(G)) + 5.0
    ratio = sine_fit(t, y, 1.5).phasor / sine_fit(t, u, 1.5).phasor
    np.testing.assert_allclose(ratio, G, atol=1e-10)


def test_sine_fit_ignores_harmonics_on_whole_periods():
    # sin(2wt), cos(3wt) are orthogonal to sin(wt), cos(wt), 1 over whole periods
    t = np.arange(0.0, 2.0, 1e-3)  # 4 periods at 2 Hz
    w = 2 * np.pi * 2.0
    y = np.cos(w * t) + 0.5 * np.sin(2 * w * t) + 0.3 * np.cos(3 * w * t)
    f = sine_fit(t, y, 2.0)
    np.testing.assert_allclose([f.amplitude, f.phase_rad, f.offset], [1.0, np.pi / 2, 0.0],
                               atol=1e-9)
    # residual = the harmonics' rms: sqrt(0.5^2/2 + 0.3^2/2)
    np.testing.assert_allclose(f.rms_residual, np.sqrt((0.25 + 0.09) / 2), rtol=1e-6)


def test_sine_fit_with_noise_is_unbiased():
    rng = np.random.default_rng(205)
    t = np.arange(0.0, 10.0, 1e-3)
    sigma = 0.1
    y = 0.5 * np.sin(2 * np.pi * 0.7 * t + 1.0) + sigma * rng.standard_normal(t.size)
    f = sine_fit(t, y, 0.7)
    # standard error of the amplitude is sigma sqrt(2/n) = 0.0014; 7 sigma
    np.testing.assert_allclose(f.amplitude, 0.5, atol=0.01)
    np.testing.assert_allclose(f.phase_rad, 1.0, atol=0.02)
    np.testing.assert_allclose(f.rms_residual, sigma, rtol=0.03)  # sample std of n = 1e4


def test_sine_fit_errors():
    t = np.linspace(0.0, 1.0, 50)
    with pytest.raises(ValueError, match="equal length"):
        sine_fit(t, t[:-1], 1.0)
    with pytest.raises(ValueError, match="at least 3"):
        sine_fit(t[:2], t[:2], 1.0)
    with pytest.raises(ValueError, match="finite"):
        sine_fit(t, np.where(t > 0.5, np.nan, t), 1.0)
    with pytest.raises(ValueError, match="freq_hz=0.0 must be positive"):
        sine_fit(t, t, 0.0)
    with pytest.raises(ValueError, match="must be positive"):
        sine_fit(t, t, math.inf)
    with pytest.raises(TypeError, match="freq_hz"):
        sine_fit(t, t, "1")
    k = np.arange(10.0)
    with pytest.raises(ValueError, match="cannot resolve"):
        sine_fit(k, k, 0.5)  # sampled at the Nyquist rate: sin(pi k) = 0


# ---------------------------------------------------------------- disturbance closed loop
def test_disturbance_closed_loop_rigid_body_closed_form():
    from ndclab.linear.disturbance import disturbance_closed_loop

    # theta/Td = KE / (J s^2 + (c + khw kd) s + khw kp) counts per N·m for a PD on J1
    kp, kd = 0.1, 0.016
    T = disturbance_closed_loop(P1, ControlLaw.from_tfs(1.0, [control.tf([kd, kp], [1.0])]),
                                disk=1)
    w = np.array([0.3, 3.0, 30.0, 300.0])
    ref = KE / (P1.J1 * (1j * w) ** 2 + (P1.c1 + P1.khw * kd) * 1j * w + P1.khw * kp)
    np.testing.assert_allclose(np.asarray(T(1j * w)).ravel(), ref, rtol=1e-9)


def test_disturbance_closed_loop_matches_frequency_domain_solve():
    from ndclab.linear._loops import eval_coeffs as _eval
    from ndclab.linear._loops import plant_fr as _plant_fr
    from ndclab.linear.disturbance import disturbance_closed_loop

    # independent route: theta = (I + Gu Cy^T)^-1 Gt e_disk at each frequency
    laws = [rate_feedback_notch(P2).law(), pole_placement(P2).law(),
            lqr_family(P2, np.diag([0, 0, 1.0, 0]), [1.0]).law(0)]
    w = 2 * np.pi * np.array([0.1, 0.7, 2.0, 5.0, 20.0])
    s = 1j * w
    Gu, Gt = _plant_fr(P2, s)
    for law in laws:
        cy = np.column_stack([_eval(c, s) for c in law.y])
        for disk in (1, 2):
            T = disturbance_closed_loop(P2, law, disk)
            got = np.asarray(T(s))[:, 0, :]  # (outputs, freq)
            ref = np.array([np.linalg.solve(np.eye(2) + np.outer(Gu[k], cy[k]), Gt[k])[:, disk - 1]
                            for k in range(w.size)]).T
            np.testing.assert_allclose(got, ref, rtol=1e-8)


def test_disturbance_closed_loop_invariants():
    from ndclab.linear.disturbance import disturbance_closed_loop

    # DC gain = KE / static stiffness (closed form of static_stiffness)
    law = pole_placement(P2).law()
    T = disturbance_closed_loop(P2, law, 2)
    np.testing.assert_allclose(KE / control.dcgain(T).ravel(),
                               static_stiffness(P2, law, 2).stiffness, rtol=1e-6)
    # same characteristic polynomial as closed_loop_poles (same non-minimal realization)
    notch = rate_feedback_notch(P2).law()
    p = np.sort_complex(np.linalg.eigvals(disturbance_closed_loop(P2, notch, 2).A))
    np.testing.assert_allclose(p, np.sort_complex(closed_loop_poles(P2, notch)), rtol=1e-6)
    # StateFeedback, plain gains and the LQR ControlLaw give the same system
    fam = lqr_family(P2, np.diag([0, 0, 1.0, 0]), [1.0])
    w = 1j * np.array([1.0, 10.0])
    a = np.asarray(disturbance_closed_loop(P2, fam.to_controller(0), 2)(w))
    b = np.asarray(disturbance_closed_loop(P2, fam.gains[0], 2)(w))
    c = np.asarray(disturbance_closed_loop(P2, fam.law(0), 2)(w))
    np.testing.assert_allclose(a, b, rtol=1e-12)
    np.testing.assert_allclose(a, c, rtol=1e-9)
    assert disturbance_closed_loop(P2, fam.gains[0], 1).output_labels == ["theta1", "theta2"]


def test_disturbance_closed_loop_errors():
    from ndclab.linear.disturbance import disturbance_closed_loop

    with pytest.raises(ValueError, match="disk=3 must be a disk number"):
        disturbance_closed_loop(P2, K_67, 3)
    with pytest.raises(ValueError, match="disk=True must be a disk number"):
        disturbance_closed_loop(P2, K_67, True)
    with pytest.raises(ValueError, match="must have length 4"):
        disturbance_closed_loop(P2, [1.0, 0.1], 2)
    with pytest.raises(TypeError, match="must be a PlantParams"):
        disturbance_closed_loop("plant", K_67, 2)
    improper = ControlLaw.from_tfs(1.0, [control.tf([1.0, 0.0, 0.0], [1.0]), 0.0])
    with pytest.raises(ValueError, match="improper by more than one order"):
        disturbance_closed_loop(P2, improper, 2)


def test_sustained_oscillation():
    from ndclab.linear.measure import sustained_oscillation

    t = np.arange(0, 8, 1e-3)
    grow = 100 * np.exp(0.1 * t) * np.sin(2 * np.pi * 3 * t)
    assert sustained_oscillation(t, grow)
    assert not sustained_oscillation(t, 5 * np.sin(2 * np.pi * 3 * t))  # below min_pp
    assert not sustained_oscillation(t, 100 * np.exp(-0.8 * t) * np.sin(2 * np.pi * 3 * t))
    with pytest.raises(ValueError, match="early_s"):
        sustained_oscillation(t[:2500], grow[:2500])


def test_margins_report_closed_loop_stability():
    # issue #15 item 2: L = 2000 (0.5 s + 1) / (s (s + 0.7)(s^2 + 0.5 s + 260)) gives
    # gm -17.8 dB, pm +74.4 deg while the closed loop has poles at +1.65 +- 16.3j (Routh)
    s = control.tf("s")
    L = 2000 * (0.5 * s + 1) / (s * (s + 0.7) * (s**2 + 0.5 * s + 260))
    m = loop_margins(L)
    assert m.closed_loop_stable is False
    assert np.any(control.feedback(L, 1).poles().real > 1.0)
    assert loop_margins(control.tf([1.0], [1.0, 1.0, 0.0])).closed_loop_stable is True
    assert loop_margins(control.c2d(control.tf([1.0], [1.0, 1.0, 0.0]), 0.1)).closed_loop_stable


def test_delay_margin_uses_every_gain_crossover():
    """A loop with a resonance that crosses |L| = 1 three times: the phase margin's own
    crossover (1 rad/s) would allow PM/wc = 1.12 s of delay, but the crossover at 10 rad/s
    goes unstable first. Oracle: the closed loop with a 12th-order Pade delay is stable at
    0.98 x and unstable at 1.02 x the margin; at the margin L e^(-jw tau) = -1 there."""
    s = control.tf("s")
    L = 1.0 / (s * (s + 2)) * (s**2 + 6 * s + 225) / (s**2 + 0.1 * s + 100)
    m = loop_margins(L)
    assert m.closed_loop_stable and len(m.all_gain_crossovers_hz) == 3
    # the first crossover's PM / wc (what sampling.ts_max gives from the usual margin)
    naive = math.radians(m.all_pm_deg[0]) / (2 * math.pi * m.all_gain_crossovers_hz[0])
    tau = m.delay_margin_s
    assert tau < 0.5 * naive
    for f, ok in ((0.98, True), (1.02, False)):
        num, den = control.pade(f * tau, 12)
        poles = control.feedback(L * control.tf(num, den), 1).poles()
        assert bool(np.all(poles.real < 0)) is ok, f
    w = 2 * math.pi * np.array(m.all_gain_crossovers_hz)
    assert np.min(np.abs(1 + L(1j * w) * np.exp(-1j * w * tau))) < 1e-6


def test_delay_margin_is_zero_for_an_unstable_loop():
    # Issue #15 item 2: gm -17.8 dB, pm +74.4 deg, closed-loop poles at +1.65 +- 16.3j.
    L = control.tf([1000, 2000], np.polymul([1, 0.7, 0], [1, 0.5, 260]))
    m = loop_margins(L)
    assert m.closed_loop_stable is False and m.delay_margin_s == 0.0


def test_margins_split_into_upper_and_lower():
    # a loop stable between two gains: -20 log|L| at its three -180 deg crossings
    m = Margins(-9.3, 55.0, 2.0, 1.0, all_gm_db=(-20.0, -9.3, 28.8, 35.0))
    assert (m.upper_gm_db, m.lower_gm_db) == (28.8, -9.3)
    only_up = Margins(12.0, 60.0, 3.0, 1.0, all_gm_db=(12.0,))
    assert (only_up.upper_gm_db, only_up.lower_gm_db) == (12.0, -math.inf)
    none = Margins(math.inf, 60.0, math.nan, 1.0)
    assert (none.upper_gm_db, none.lower_gm_db) == (math.inf, -math.inf)
