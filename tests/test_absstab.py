"""Tests for nonlinear.absstab, .charloci and .stabplots (independent cases)."""

import control as ct
import matplotlib
import numpy as np
import pytest
from scipy.optimize import brentq

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ndclab.nonlinear import stabplots  # noqa: E402
from ndclab.nonlinear.absstab import (  # noqa: E402
    GridResolutionWarning,
    circle_criterion,
    circle_criterion_mimo,
    finite_domain,
    sector_from_saturation,
)
from ndclab.nonlinear.charloci import (  # noqa: E402
    characteristic_loci,
    count_encirclements,
    minimal_realization,
    track_loci,
)
from ndclab.nonlinear.descfcn import (  # noqa: E402
    DeadZoneNonlinearity,
    deadzone_df,
    predict_limit_cycles,
    relay_hysteresis_df,
    saturation_df,
)
from ndclab.nonlinear.popov import popov_criterion  # noqa: E402

# G3 = 1/(s+1)^3.  G3(jw) = [(1 - 3u) + j w (u - 3)] / (1 + u)^3 with u = w^2.
#  * Routh on (s+1)^3 + k = s^3 + 3s^2 + 3s + 1 + k: stable iff 9 > 1 + k, i.e. 0 < k < 8
#    (crossing -1/8 at w = sqrt(3)).
#  * Re G3 = (1 - 3u)/(1 + u)^3, d/du = -6 (1 - u)/(1 + u)^4 = 0 at u = 1: min Re G3 = -1/4
#    at w = 1, so the circle criterion for the sector [0, k] passes iff 1/k > 1/4, k < 4,
#    and lambda_min(Z + Z^H) = 2 (1 + k Re G3) has its minimum 2 (1 - k/4) at w = 1.
#  * Popov with q = 1: 1/8 + X - Y = (u - 3)^2 / (8 (1 + u)^2) >= 0 (X = Re G3, Y = w Im G3),
#    tangent at u = 3, so the Popov sector is [0, 8): the whole Hurwitz sector.
G3 = ct.tf([1], [1, 3, 3, 1])


def _popov_q_interval_bruteforce(k):
    """Feasible q of (1+u)^3/k + 1 - 3u - q(u^2 - 3u) > 0 on a dense grid of u = w^2."""
    u = np.concatenate([np.linspace(0, 10, 200001), np.logspace(1, 6, 2000)])
    a = (1 + u) ** 3 / k + 1 - 3 * u  # times (1 + u)^3, the condition a - q c > 0
    c = u * u - 3 * u
    lo = np.max(a[c < 0] / c[c < 0])  # c < 0: q > a/c
    hi = np.min(a[c > 0] / c[c > 0])  # c > 0: q < a/c
    return max(lo, 0.0), hi


# ----------------------------------------------------------------------------- SISO circle
@pytest.mark.parametrize("k, expected", [(3.9, True), (4.1, False), (2.0, True), (6.0, False)])
def test_circle_sector_0_k_closed_form(k, expected):
    r = circle_criterion(G3, 0.0, k)
    assert r.passed is expected
    assert r.mimo.passed is expected
    np.testing.assert_allclose(r.margin, 1 / k - 1 / 4, atol=1e-9)
    np.testing.assert_allclose(r.mimo.min_eig_value, 2 * (1 - k / 4), atol=1e-9)
    np.testing.assert_allclose(r.mimo.omega_min_eig, 1.0, rtol=1e-4)


def test_circle_conservative_where_linear_loop_is_stable():
    # k = 6 < 8: the linear loop with gain 6 is stable (Routh), the circle criterion for [0, 6]
    # fails (it needs k < 4): the criterion is only sufficient, and conservative here.
    lin = circle_criterion_mimo(G3, [[6.0]], [[6.5]])
    assert lin.m_stable and lin.m_stable_eig
    assert not circle_criterion(G3, 0.0, 6.0).passed
    assert popov_criterion(G3, 6.0).passed  # Popov recovers it


@pytest.mark.parametrize("k1, k2", [(7.9, 8.1), (8.1, 9.0)])
def test_linear_gain_past_routh_bound_fails(k1, k2):
    r = circle_criterion_mimo(G3, [[k1]], [[k2]])
    assert not r.passed
    if k1 > 8:  # M = G/(1 + k1 G) has 2 RHP poles: loci encircle -1 twice clockwise
        assert not r.m_stable and r.m_stable_eig is False
        assert r.n_encirclements == -2 == r.n_encirclements_det
    assert not circle_criterion(G3, k1, k2).passed


@pytest.mark.parametrize("k1, k2", [(1.0, 3.0), (1.0, 7.0), (-0.5, 1.0), (-3.0, -1.0),
                                    (-0.1, 0.0), (-1.1, 0.0), (0.5, 2.5), (-2.0, 3.0)])
def test_siso_geometry_agrees_with_mimo(k1, k2):
    r = circle_criterion(G3, k1, k2)
    assert r.passed == r.mimo.passed


def test_siso_k1_negative_disc_closed_form():
    # k2 = 0 after the flip: -G3 in [0, 0.1] needs Re(-G3) > -10, i.e. Re G3 < 10: margin 9
    r = circle_criterion(G3, -0.1, 0.0)
    assert r.passed and r.case == "k1=0"
    np.testing.assert_allclose(r.margin, 9.0, atol=1e-9)


def test_unstable_open_loop_counted():
    # G = 1/(s-1): Nyquist curve is the circle |G + 1/2| = 1/2, travelled once anticlockwise.
    # Sector [2, 3]: D(2, 3) has centre -5/12, radius 1/12, so clearance 1/2 - 1/12 - 1/12 = 1/3.
    # Z = (1 + 3G)/(1 + 2G) = (s + 2)/(s + 1): Re Z(jw) = (2 + w^2)/(1 + w^2) > 1, inf -> 1.
    G = ct.tf([1], [1, -1])
    r = circle_criterion(G, 2.0, 3.0)
    assert r.passed and r.n_unstable == 1 and r.n_encirclements == 1
    np.testing.assert_allclose(r.margin, 1 / 3, atol=1e-9)
    m = r.mimo
    assert m.passed and m.n_encirclements == 1 == m.n_encirclements_det
    np.testing.assert_allclose(m.min_eig_value, 2.0, atol=1e-4)
    np.testing.assert_allclose(np.sort(m.closed_loop_poles.real), [-1.0], atol=1e-12)
    # sector [0.5, 3]: M = 1/(s - 0.5) is unstable
    bad = circle_criterion_mimo(G, [[0.5]], [[3.0]])
    assert not bad.passed and not bad.m_stable and bad.m_stable_eig is False
    assert circle_criterion_mimo(G, [[2.0]], [[3.0]], n_unstable=1).passed


def test_integrator_indentation():
    # G = 1/(s(s+1)), sector [0.5, 2]: M = 1/(s^2 + s + 0.5) stable, P0 = 0 (pole at 0 indented).
    # Re Z(jw) = (u^2 - 1.5u + 1)/(u^2 + 0.25), minimum at u^2 - u - 1/4 = 0, u = (1+sqrt2)/2.
    G = ct.tf([1], [1, 1, 0])
    r = circle_criterion_mimo(G, [[0.5]], [[2.0]])
    u = (1 + np.sqrt(2)) / 2
    assert r.passed and r.n_unstable == 0 and r.n_encirclements == 0
    np.testing.assert_allclose(r.min_eig_value, 2 * (u * u - 1.5 * u + 1) / (u * u + 0.25),
                               rtol=1e-9)
    np.testing.assert_allclose(r.omega_min_eig, np.sqrt(u), rtol=1e-4)
    assert circle_criterion(G, 0.5, 2.0).passed
    # double integrator 1/(s^2 (s+1)): s^3 + s^2 + k has 2 RHP roots for every k > 0
    r2 = circle_criterion_mimo(ct.tf([1], [1, 1, 0, 0]), [[0.5]], [[1.0]])
    assert not r2.m_stable and r2.m_stable_eig is False
    assert r2.n_encirclements == -2 == r2.n_encirclements_det


@pytest.mark.parametrize("k, stable", [(0.49, False), (0.53, True), (5.0, True)])
def test_conditionally_stable_triple_integrator(k, stable):
    # G = 100 (s+1)^2 / (s^3 (s+100)): closed loop s^4 + 100 s^3 + 100k s^2 + 200k s + 100k.
    # Routh: rows (1, 100k, 100k), (100, 200k), (98k, 100k), (200k - 10000/98): stable iff
    # k > 50/98 = 0.5102 (a Nyquist-stable loop: too little gain is unstable).  The triple pole
    # at 0 comes out of eig spread by ~1e-5; it must be grouped, indented and not counted.
    G = ct.tf([100, 200, 100], [1, 100, 0, 0, 0])
    r = circle_criterion_mimo(G, [[k]], [[1.01 * k]])
    assert r.n_unstable == 0
    assert r.m_stable is stable and r.m_stable_eig is stable
    assert r.n_encirclements == (0 if stable else -2) == r.n_encirclements_det


# ----------------------------------------------------------------------------- MIMO
def _diag_ss(*tfs):
    out = ct.ss(tfs[0])
    for g in tfs[1:]:
        out = out.append(ct.ss(g))
    return out


@pytest.mark.parametrize("k2b, expected", [(1.2, True), (3.0, False)])
def test_diagonal_mimo_equals_per_channel(k2b, expected):
    # g2 = 2/(s^2 + s + 1): Re g2 = 2(1 - u)/(u^2 - u + 1), derivative zero at u^2 - 2u = 0,
    # so min Re g2 = -2/3 at w = sqrt(2) and channel 2 alone passes [0, k] iff k < 3/2.
    g2 = ct.tf([2], [1, 1, 1])
    G = _diag_ss(G3, g2)
    r = circle_criterion_mimo(G, np.diag([0.5, 0.0]), np.diag([3.0, k2b]))
    r1 = circle_criterion_mimo(G3, [[0.5]], [[3.0]])
    r2 = circle_criterion_mimo(g2, [[0.0]], [[k2b]])
    assert r.passed is expected is (r1.passed and r2.passed)
    np.testing.assert_allclose(r2.min_eig_value, 2 * (1 - 2 * k2b / 3), atol=1e-9)
    np.testing.assert_allclose(r.min_eig_value, min(r1.min_eig_value, r2.min_eig_value),
                               rtol=1e-6)
    assert r.n_encirclements == r1.n_encirclements + r2.n_encirclements


def test_permutation_invariance():
    rng = np.random.default_rng(7)
    A = rng.normal(size=(5, 5)) - 2.5 * np.eye(5)
    G = ct.ss(A, rng.normal(size=(5, 3)), rng.normal(size=(3, 5)), 0)
    Kmin, Kmax = np.diag([0.1, 0.2, 0.0]), np.diag([0.3, 0.5, 0.4])
    P = np.eye(3)[[2, 0, 1]]
    Gp = ct.ss(G.A, G.B @ P.T, P @ G.C, P @ G.D @ P.T)
    r = circle_criterion_mimo(G, Kmin, Kmax)
    rp = circle_criterion_mimo(Gp, P @ Kmin @ P.T, P @ Kmax @ P.T)
    assert r.passed == rp.passed and r.n_encirclements == rp.n_encirclements
    np.testing.assert_allclose(rp.min_eig_value, r.min_eig_value, rtol=1e-8)
    np.testing.assert_allclose(np.sort_complex(rp.closed_loop_poles),
                               np.sort_complex(r.closed_loop_poles), atol=1e-9)


def test_nyquist_agrees_with_closed_loop_eigenvalues_random():
    rng = np.random.default_rng(2)
    n_stable = 0
    for trial in range(30):
        n, m = int(rng.integers(1, 6)), int(rng.integers(1, 4))
        A = rng.normal(size=(n, n)) - rng.uniform(0, 2.5) * np.eye(n)
        D = 0.3 * rng.normal(size=(m, m)) if trial % 3 == 0 else np.zeros((m, m))
        G = ct.ss(A, rng.normal(size=(n, m)), rng.normal(size=(m, n)), D)
        Kmin = 0.5 * rng.normal(size=(m, m))
        r = circle_criterion_mimo(G, Kmin, Kmin + np.diag(rng.uniform(0.1, 1, m)))
        assert r.m_stable == r.m_stable_eig, trial
        assert r.n_encirclements == r.n_encirclements_det, trial
        n_stable += r.m_stable
    assert 5 < n_stable < 25  # both outcomes exercised


def test_identical_rows_teq_like_paper_sector1():
    # paper §5: Teq has identical rows; sector 1 of §6.6.1, Kmin1 = diag{0, 0.9, 0.9999},
    # Kmax1 = diag{0.33, 1, 1}.  Made-up row t(s); the Smith-McMillan degree is that of t.
    s = ct.tf("s")
    row = [50 / ((s + 1) * (s + 10)), -0.5 * (s + 2) / (s + 5), 0.2 / (s + 3)]
    num = [[r.num[0][0] for r in row] for _ in range(3)]
    den = [[r.den[0][0] for r in row] for _ in range(3)]
    T = ct.tf(num, den)
    assert minimal_realization(T).nstates == 4
    r = circle_criterion_mimo(T, np.diag([0, 0.9, 0.9999]), np.diag([0.33, 1, 1]))
    assert r.passed and r.m_stable_eig
    small = np.sort(np.abs(r.loci).max(axis=1))[:2]  # rank one: two loci are ~0
    np.testing.assert_allclose(small, 0.0, atol=1e-9)


def test_frd_input_matches_statespace():
    w = np.logspace(-3, 3, 3000)
    for k, expected in [(3.9, True), (4.1, False)]:
        r = circle_criterion_mimo(ct.frd(G3, w), [[0.0]], [[k]], n_unstable=0)
        assert r.passed is expected and r.m_stable_eig is None
        np.testing.assert_allclose(r.min_eig_value, 2 * (1 - k / 4), atol=1e-4)
    r = circle_criterion_mimo(ct.frd(ct.tf([1], [1, -1]), w), [[2.0]], [[3.0]], n_unstable=1)
    assert r.passed and r.n_encirclements == 1


# ----------------------------------------------------------------------------- Popov
def test_popov_third_order_hand_bound():
    r = popov_criterion(G3, 6.0)
    assert r.passed
    np.testing.assert_allclose(r.k_max, 8.0, rtol=1e-4)
    np.testing.assert_allclose(r.q_k_max, 1.0, rtol=2e-2)
    lo, hi = _popov_q_interval_bruteforce(6.0)
    np.testing.assert_allclose([r.q_min, r.q_max], [lo, hi], rtol=2e-3)
    assert r.q_min < r.q < r.q_max
    assert not popov_criterion(G3, 8.5).passed


# ----------------------------------------------------------------------------- loci
def test_characteristic_loci_tracks_branches():
    # G = V diag(g1, g2) V^-1: the loci are g1(jw) and g2(jw), whatever eig's ordering.
    g1, g2 = ct.tf([1], [1, 1]), ct.tf([3], [1, 0.5, 4])
    V = np.array([[1.0, 2.0], [-1.0, 1.0]])
    Gd = _diag_ss(g1, g2)
    G = ct.ss(Gd.A, Gd.B @ np.linalg.inv(V), V @ Gd.C, 0)
    w = np.logspace(-2, 2, 800)
    _, L = characteristic_loci(G, w)
    ref = np.vstack([ct.frequency_response(g, w).complex.ravel() for g in (g1, g2)])
    err = min(np.abs(L - ref).max(), np.abs(L - ref[::-1]).max())
    assert L.shape == (2, w.size) and err < 1e-9


def test_track_recovers_shuffled_branches():
    rng = np.random.default_rng(3)
    t = np.linspace(0, 1, 300)
    branches = np.stack([np.exp(2j * np.pi * t), 0.5 * np.exp(-2j * np.pi * t), 2 + t], axis=1)
    shuffled = np.array([row[rng.permutation(3)] for row in branches])
    shuffled[0] = branches[0]
    np.testing.assert_allclose(track_loci(shuffled), branches, atol=1e-15)


def test_minimal_realization_drops_hidden_modes():
    # unstable mode 2 uncontrollable, unstable mode 3 unobservable: the transfer function is
    # 1/(s+1), so P0 = 0 and the circle criterion treats M as a transfer matrix.
    A = np.diag([-1.0, 2.0, 3.0])
    G = ct.ss(A, [[1.0], [0.0], [1.0]], [[1.0, 1.0, 0.0]], 0)
    S = minimal_realization(G)
    np.testing.assert_allclose(S.poles(), [-1.0], atol=1e-12)
    assert circle_criterion_mimo(G, [[0.0]], [[1.0]]).passed
    # identical columns (T = t(s) 1^T, realized element by element) need the observability step
    s = ct.tf("s")
    row = [1 / (s + 1), 2 / (s + 2), (s + 4) / (s * s + s + 3)]
    T = ct.tf([[r.num[0][0]] * 3 for r in row], [[r.den[0][0]] * 3 for r in row])
    assert minimal_realization(T).nstates == 4


def test_count_encirclements():
    t = np.linspace(0, 2 * np.pi, 400)
    z = 0.5 + np.exp(1j * t)
    assert count_encirclements(z, 0.0) == 1
    assert count_encirclements(np.conj(z), 0.0) == -1
    assert count_encirclements(0.5 + np.exp(2j * t), 0.0) == 2
    assert count_encirclements(z, -3.0) == 0
    with pytest.raises(ValueError, match="not closed"):
        count_encirclements(np.exp(1j * t[:200]), 0.0)
    with pytest.raises(ValueError, match="passes through"):
        count_encirclements(np.array([0.0, 1.0, 1j, 0.0]), 0.0)


# ----------------------------------------------------------------------------- describing fns
def test_saturation_df_closed_form_vs_python_control():
    F = ct.saturation_nonlinearity(0.7)
    A = np.array([0.3, 0.7, 1.0, 2.0, 10.0])
    ours = saturation_df(A, 0.7)
    np.testing.assert_allclose(ours, [F.describing_function(a) for a in A], rtol=1e-12)
    numeric = ct.describing_function(lambda x: np.clip(x, -0.7, 0.7), A, num_points=2000)
    np.testing.assert_allclose(ours, np.real(numeric), rtol=2e-3)
    np.testing.assert_allclose(saturation_df(2.0, 1.0),
                               (2 / np.pi) * (np.pi / 6 + np.sqrt(3) / 4), rtol=1e-14)


def test_deadzone_and_relay_df():
    F = DeadZoneNonlinearity(0.5)
    A = np.array([0.6, 1.0, 3.0])
    numeric = ct.describing_function(lambda x: F(x), A, num_points=4000)
    np.testing.assert_allclose(deadzone_df(A, 0.5), np.real(numeric), atol=2e-3)
    R = ct.relay_hysteresis_nonlinearity(2.0, 0.4)
    np.testing.assert_allclose(relay_hysteresis_df(A, 2.0, 0.4),
                               [R.describing_function(a) for a in A], rtol=1e-12)


def test_limit_cycle_saturation_and_deadzone():
    # 8/(s^3 + 2s^2 + 2s + 1) crosses the negative real axis at w = sqrt(2), value -8/3, so a
    # limit cycle sits where N(A) = 3/8.
    G = ct.tf([8], [1, 2, 2, 1])
    a_sat = brentq(lambda a: saturation_df(a, 1.0) - 3 / 8, 1.0, 50.0)
    r = predict_limit_cycles(G, ct.saturation_nonlinearity(1.0), np.linspace(1, 6, 60))
    np.testing.assert_allclose(r.amplitudes, [a_sat], rtol=1e-3)
    np.testing.assert_allclose(r.frequencies, [np.sqrt(2)], rtol=1e-3)
    a_dz = brentq(lambda a: deadzone_df(a, 0.5) - 3 / 8, 0.51, 50.0)
    r = predict_limit_cycles(G, DeadZoneNonlinearity(0.5), np.linspace(0.55, 3, 60))
    np.testing.assert_allclose(r.amplitudes, [a_dz], rtol=1e-3)
    # relay +-b with hysteresis c: -1/N(A) = -(pi/4b)(sqrt(A^2 - c^2) + j c), so the cycle is
    # at Im G(jw) = -pi c/(4b) with A = hypot(4b(-Re G)/pi, c).
    Gr, b, c = ct.tf([1], [1, 3, 2, 0]), 1.0, 0.1
    w_r = brentq(lambda w: complex(Gr(1j * w)).imag + np.pi * c / (4 * b), 0.1, 10.0)
    a_r = np.hypot(4 * b * -complex(Gr(1j * w_r)).real / np.pi, c)
    r = predict_limit_cycles(Gr, ct.relay_hysteresis_nonlinearity(b, c), np.linspace(0.11, 2, 80))
    np.testing.assert_allclose([r.amplitudes[0], r.frequencies[0]], [a_r, w_r], rtol=1e-4)
    none = predict_limit_cycles(ct.tf([2], [1, 2, 2, 1]), ct.saturation_nonlinearity(1.0),
                                np.linspace(1, 6, 30))
    assert none.amplitudes.size == 0


# ----------------------------------------------------------------------------- finite domain
def test_finite_domain_paper_arithmetic():
    # paper §6.6.1: 0.0055/0.9 = 0.0061, "approximately 3 percent" of 0.2 V;
    # §6.7.1: 0.003/0.84 = 0.00357, "approximately 2 percent".
    r = finite_domain([0.0055], [0.9])
    np.testing.assert_allclose(r.domain, 0.0061, atol=5e-5)
    np.testing.assert_allclose(r.ratio, 0.03, atol=0.005)
    # sector 3: B11..B14 limits 0.014, 0.012, 0.005, 0.003 with Kmin 0.999, 0.95, 0.9, 0.84
    r3 = finite_domain([0.014, 0.012, 0.005, 0.003], [0.999, 0.95, 0.9, 0.84])
    np.testing.assert_allclose(r3.domain, 0.00357, atol=5e-6)
    np.testing.assert_allclose(r3.ratio, 0.02, atol=0.003)
    np.testing.assert_allclose(r3.domains, np.array([0.014, 0.012, 0.005, 0.003])
                               / np.array([0.999, 0.95, 0.9, 0.84]), rtol=1e-14)
    # §6.6.2: B11 subsumed by [0.0275, 1] over [-0.2, 0.2]
    np.testing.assert_allclose(sector_from_saturation(0.0055, 0.2), 0.0275, rtol=1e-12)
    np.testing.assert_allclose(sector_from_saturation(0.0055, r.domain), 0.9, rtol=1e-12)
    np.testing.assert_allclose(sector_from_saturation(0.3, 0.2), 1.0, rtol=1e-12)


# ----------------------------------------------------------------------------- bad input
def test_bad_inputs():
    G2 = _diag_ss(G3, G3)
    with pytest.raises(ValueError, match="positive definite"):
        circle_criterion_mimo(G3, [[2.0]], [[1.0]])
    with pytest.raises(ValueError, match="symmetric"):
        circle_criterion_mimo(G2, np.zeros((2, 2)), [[1.0, 0.5], [0.0, 1.0]])
    with pytest.raises(ValueError, match="square"):
        circle_criterion_mimo(ct.ss(-np.eye(2), np.ones((2, 1)), np.eye(2), 0), 0, 1)
    with pytest.raises(ValueError, match=r"Kmin.shape=\(1, 1\) must be \(2, 2\)"):
        circle_criterion_mimo(G2, [[0.0]], np.eye(2))
    with pytest.raises(ValueError, match=r"Kmax.shape"):
        circle_criterion_mimo(G2, np.zeros((2, 2)), np.eye(3))
    w = np.logspace(-2, 2, 100)
    with pytest.raises(ValueError, match="n_unstable is required"):
        circle_criterion_mimo(ct.frd(ct.tf([1], [1, -1]), w), [[2.0]], [[3.0]])
    with pytest.raises(ValueError, match="n_unstable=0 disagrees"):
        circle_criterion_mimo(ct.tf([1], [1, -1]), [[2.0]], [[3.0]], n_unstable=0)
    with pytest.raises(ValueError, match="n_unstable=-1"):
        circle_criterion_mimo(G3, [[0.0]], [[1.0]], n_unstable=-1)
    with pytest.raises(ValueError, match="omega must be"):
        circle_criterion_mimo(G3, [[0.0]], [[1.0]], omega=[3.0, 1.0])
    with pytest.raises(TypeError, match="G must be"):
        circle_criterion_mimo(np.eye(2), np.zeros((2, 2)), np.eye(2))
    with pytest.raises(ValueError, match="k1 < k2"):
        circle_criterion(G3, 2.0, 1.0)
    with pytest.raises(ValueError, match="SISO"):
        circle_criterion(G2, 0.0, 1.0)
    with pytest.raises(ValueError, match="Hurwitz"):
        popov_criterion(ct.tf([1], [1, 1, 0]), 1.0)
    with pytest.raises(ValueError, match="k=-1.0 must be positive"):
        popov_criterion(G3, -1.0)
    with pytest.raises(ValueError, match="must be 1-D of equal length"):
        finite_domain([0.1, 0.2], [0.9])
    with pytest.raises(ValueError, match="sector_lower_bounds"):
        finite_domain([0.1], [1.5])
    with pytest.raises(ValueError, match="domain=0.0 must be positive"):
        sector_from_saturation(0.1, 0.0)
    with pytest.raises(ValueError, match="amplitudes"):
        predict_limit_cycles(G3, ct.saturation_nonlinearity(1), [2.0, 1.0])
    with pytest.raises(ValueError, match="exceed the hysteresis"):
        relay_hysteresis_df(0.1, 1.0, 0.4)
    with pytest.raises(ValueError, match="must be continuous time"):
        circle_criterion_mimo(ct.tf([1], [1, 0.5], 0.1), [[0.0]], [[1.0]])


# ----------------------------------------------------------------------------- plots
def test_plots_draw_on_given_axes():
    fig, axs = plt.subplots(2, 2)
    r = circle_criterion_mimo(G3, [[1.0]], [[2.0]])
    assert r.plot(ax=axs[0, 0]) is axs[0, 0] and len(axs[0, 0].lines) >= 3
    assert r.plot_min_eig(ax=axs[0, 1]) is axs[0, 1]
    assert circle_criterion(G3, 1.0, 2.0).plot(ax=axs[1, 0]) is axs[1, 0]
    assert len(axs[1, 0].patches) == 1
    assert popov_criterion(G3, 6.0).plot(ax=axs[1, 1]) is axs[1, 1]
    assert stabplots.plot_circle(circle_criterion(G3, 0.0, 2.0), ax=axs[1, 0]) is axs[1, 0]
    plt.close(fig)


def _hurwitz_limit(G):
    """The largest k with 1 + k' G stable for all k' in [0, k]: bisection on closed-loop poles
    (an oracle independent of the frequency response)."""
    num = np.squeeze(G.num[0][0])
    den = np.squeeze(G.den[0][0])

    def stable(k):  # roots of den + k num
        return bool(np.all(np.roots(np.polyadd(den, k * num)).real < 0))

    lo, hi = 0.0, 1.0
    while stable(hi):
        lo, hi = hi, 2 * hi
        if hi > 1e9:
            return np.inf
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


def test_popov_never_passes_beyond_the_hurwitz_limit_lightly_damped():
    # Routh on s^3 + 1.002 s^2 + 1.002 s + 1 + k: stable iff 1.002^2 > 1 + k, k < 0.004004.
    # A 4000-point log grid steps over the resonance at 1 rad/s (half-power width 0.001).
    G = ct.tf([1], [1, 0.002, 1]) * ct.tf([1], [1, 1])
    assert not popov_criterion(G, 1.01 * 0.004004).passed
    assert popov_criterion(G, 0.99 * 0.004004).passed
    assert popov_criterion(G, 0.5).k_max <= 0.004004 * (1 + 1e-9)


def test_popov_supremum_is_not_exceeded():
    # 1/(s+1)^3: the Popov sector is [0, 8) (the Hurwitz limit, at the phase crossover
    # w = sqrt 3, where Re G = -1/8 and the Popov line's slope does not matter).
    G = ct.tf([1], [1, 3, 3, 1])
    r = popov_criterion(G, 8.00004)
    assert not r.passed and r.k_max <= 8.0 * (1 + 1e-12)


def test_popov_k_max_is_below_the_hurwitz_limit_on_random_plants():
    rng = np.random.default_rng(15)
    for _ in range(30):
        n = int(rng.integers(3, 6))
        poles = []
        while len(poles) < n:
            if n - len(poles) >= 2 and rng.random() < 0.5:
                wn, z = 10 ** rng.uniform(-1, 1), 10 ** rng.uniform(-3, -0.3)
                poles += [complex(-z * wn, wn * np.sqrt(1 - z * z)),
                          complex(-z * wn, -wn * np.sqrt(1 - z * z))]
            else:
                poles.append(-(10 ** rng.uniform(-1, 1)))
        den = np.real(np.poly(poles))
        G = ct.tf([den[-1]], den)  # unit DC gain
        k_h = _hurwitz_limit(G)
        r = popov_criterion(G, 1.0)
        assert r.k_max <= k_h * (1 + 1e-6), (poles, r.k_max, k_h)
        if np.isfinite(k_h):
            assert not popov_criterion(G, 1.001 * k_h).passed


def test_siso_circle_agrees_with_its_multivariable_cross_check_on_a_slow_rhp_pole():
    """Issue #15 item 4: G = 1e4/((s + 1e4)(s - 5e-6)) has one RHP pole; the axis tolerance
    relative to the largest pole (1e-9 x 1e4 = 1e-5) called it an imaginary-axis pole, so the
    SISO test passed the sector [1e-7, 2e-7] while its multivariable cross-check failed."""
    G = ct.tf([1e4], np.polymul([1, 1e4], [1, -5e-6]))
    r = circle_criterion(G, 1e-7, 2e-7)
    assert r.n_unstable == 1 and r.mimo.n_unstable == 1
    assert r.passed == r.mimo.passed


def test_frd_grid_that_misses_a_resonance_warns():
    # Oracle: G = 1/(s^2 + 2 zeta s + 1), zeta = 0.001, in the sector [0, K]: Z = 1 + K G and
    # min Re G(jw) = -1/(4 zeta (1 - zeta)) near w = 1 + zeta, so K = 1.05 x 4 zeta (1 - zeta)
    # gives min 2 Re Z = 2 (1 - 1.05) = -0.1 (the state-space path finds it). A 3000-point
    # grid over four decades (0.31 % spacing) straddles the 0.2 %-wide resonance: its data jump
    # by more than their size between two points, and the FRD result must say so.
    import warnings

    zeta = 0.001
    G = ct.tf([1], [1, 2 * zeta, 1])
    K = 1.05 * 4 * zeta * (1 - zeta)
    exact = circle_criterion_mimo(G, [[0.0]], [[K]])
    assert not exact.passed and exact.min_eig_value == pytest.approx(-0.1, abs=0.005)
    coarse = ct.frd(G, np.logspace(-2, 2, 3000))
    with pytest.warns(GridResolutionWarning, match="does not resolve"):
        circle_criterion_mimo(coarse, [[0.0]], [[K]], n_unstable=0)
    w_fine = np.sort(np.concatenate([np.logspace(-2, 2, 3000), np.linspace(0.99, 1.01, 4001)]))
    with warnings.catch_warnings():
        warnings.simplefilter("error", GridResolutionWarning)
        fine = circle_criterion_mimo(ct.frd(G, w_fine), [[0.0]], [[K]], n_unstable=0)
    assert not fine.passed and fine.min_eig_value == pytest.approx(-0.1, abs=0.005)
