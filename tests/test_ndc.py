"""Tests for ndclab.nonlinear.architectures: NDC architectures, designers, Teq(s) and sectors."""

import control as ct
import numpy as np
import pytest

from ndclab.nonlinear import architectures as ndc
from ndclab.nonlinear import lti
from ndclab.nonlinear import ndcdesign as nd
from ndclab.nonlinear.architectures import U3NDC, U1Path
from ndclab.obrien2019 import paper

s = ct.tf("s")
W = np.logspace(-1, 4, 60)  # rad/s
LIMS4 = [0.014, 0.012, 0.005, 0.003]  # paper §6.7


def _hz(f):
    return 2 * np.pi * f


def fr(sys, w=W):
    return np.asarray(sys(1j * w))


def test_loop_fixture_is_stable(ndc_loop):
    assert np.all(ct.feedback(ndc_loop["C"] * ndc_loop["P"]).poles().real < 0)


@pytest.mark.parametrize("name, m", [("gd", 1), ("gi", 1), ("plr", 4), ("q", 4)])
def test_teq_identical_rows_rank_one(ndc_loop, name, m):
    T = ndc_loop[name].teq(ndc_loop["P"])
    assert (T.noutputs, T.ninputs) == (m + 2, m + 2)
    F = fr(T)  # (m+2, m+2, n_w)
    np.testing.assert_allclose(F - F[:1], 0, atol=1e-12 * np.abs(F).max())
    sv = np.linalg.svd(np.moveaxis(F, -1, 0), compute_uv=False)
    assert np.all(sv[:, 1] <= 1e-9 * sv[:, 0])


@pytest.mark.parametrize("name", ["gd", "plr", "q"])
def test_teq_row_matches_formula(ndc_loop, name):
    arch, P = ndc_loop[name], ndc_loop["P"]
    T3 = fr(arch.u3.TNDC3)
    ref = [fr(arch.C * P)] + [fr(p.N) for p in arch.paths] + [-T3]
    F = fr(arch.teq(P))
    for j, r in enumerate(ref):
        # 1e-6: the interconnected realisation (poles 1 Hz .. 850 Hz) loses about 7 digits on
        # the smallest entries (4e-7 seen with one BLAS build, 1e-8 with another)
        np.testing.assert_allclose(F[0, j], r / (1 + T3), rtol=1e-6, atol=1e-12)


def test_teq_realisation_is_minimal(ndc_loop):
    """Stable Teq: every Hankel singular value is well above round-off, so no state is spare."""
    import scipy.linalg as sla

    T = ndc_loop["gd"].teq(ndc_loop["P"])
    assert np.all(T.poles().real < 0)
    Wc = sla.solve_continuous_lyapunov(T.A, -T.B @ T.B.T)
    Wo = sla.solve_continuous_lyapunov(T.A.T, -T.C.T @ T.C)
    hsv = np.sqrt(np.abs(np.linalg.eigvals(Wc @ Wo)))
    assert hsv.min() > 1e-9 * hsv.max()
    assert lti.minimal_realization(T).nstates == T.nstates


@pytest.mark.parametrize("gains", [[1, 1, 1, 1, 1, 1], [0.3, 0.9, 0.5, 0.0, 1.0, 0.7]])
def test_teq_closed_loop_under_diag_k(ndc_loop, gains):
    """d -> u of the loop with psi = diag(k) u, from Teq, equals the block-diagram algebra."""
    arch, P = ndc_loop["q"], ndc_loop["P"]
    k = np.asarray(gains, float)
    F = fr(arch.teq(P))
    r_k = np.einsum("jw,j->w", F[0], k)
    T3 = fr(arch.u3.TNDC3)
    H_teq = -(fr(arch.C * P) / (1 + T3)) / (1 + r_k)
    den = 1 + (1 - k[-1]) * T3 + k[0] * fr(arch.C * P)
    den = den + sum(ki * fr(p.N) for ki, p in zip(k[1:-1], arch.paths, strict=True))
    np.testing.assert_allclose(H_teq, -fr(arch.C * P) / den, rtol=1e-8)


def test_equality_condition_12(ndc_loop):
    """PLR: 1 + sum_{i<=j} N1i = Pj/P on the grid (exact realisation)."""
    plr, P = ndc_loop["plr"], ndc_loop["P"]
    for j, Pj in enumerate(ndc_loop["models"], 1):
        lhs = 1 + sum(fr(p.N) for p in plr.paths[:j])
        np.testing.assert_allclose(lhs, fr(Pj) / fr(P), rtol=1e-6)
        # regime j: paths <= j linear, the rest saturated -> C Pj/(1 + sum) = C P
        g = [1.0] + [1.0] * j + [0.0] * (plr.m - j) + [1.0]
        np.testing.assert_allclose(fr(plr.loop_transmission(Pj, g)), fr(ndc_loop["C"] * P),
                                   rtol=1e-6)


def test_gdndc_gives_cas_p_in_u1_and_cp_in_u2(ndc_loop):
    gd, P = ndc_loop["gd"], ndc_loop["P"]
    np.testing.assert_allclose(fr(gd.loop_transmission(P, [1, 1, 1])), fr(ndc_loop["CAS"] * P),
                               rtol=1e-8)
    np.testing.assert_allclose(fr(gd.loop_transmission(P, [1, 0, 1])), fr(ndc_loop["C"] * P),
                               rtol=1e-8)


def test_u3ndc_makes_saturated_loop_tas(ndc_loop):
    """With A = B3 = sat, (C P - TNDC3)/(1 + TNDC3) = CAS P (§4.1.2)."""
    T3, CP = fr(ndc_loop["gd"].u3.TNDC3), fr(ndc_loop["C"] * ndc_loop["P"])
    np.testing.assert_allclose((CP - T3) / (1 + T3), fr(ndc_loop["CAS"] * ndc_loop["P"]), rtol=1e-8)


def test_gindc_and_plrqc_quiescent_regime(ndc_loop):
    gi, q, P, C = ndc_loop["gi"], ndc_loop["q"], ndc_loop["P"], ndc_loop["C"]
    P1 = ndc_loop["models"][0]
    np.testing.assert_allclose(fr(gi.loop_transmission(P1, [1, 1, 1])), fr(C * P), rtol=1e-7)
    # PLRQC, very low U1: all paths linear -> CQ P with the nominal P
    np.testing.assert_allclose(fr(q.loop_transmission(P, [1] * 6)), fr(ndc_loop["CAS"] * P),
                               rtol=1e-7)
    P3 = ndc_loop["models"][2]
    np.testing.assert_allclose(fr(q.loop_transmission(P3, [1, 1, 1, 1, 0, 1])), fr(C * P),
                               rtol=1e-7)


def test_linear_loop_teq(ndc_loop):
    lin = ndc.LinearLoop(ndc_loop["C"], limits_u1=tuple(LIMS4))
    F = fr(lin.teq(ndc_loop["P"]))
    assert F.shape[:2] == (6, 6)
    np.testing.assert_allclose(F[3, 0], fr(ndc_loop["C"] * ndc_loop["P"]), rtol=1e-8)
    np.testing.assert_allclose(F[:, 1:], 0, atol=1e-14)


def test_paper_sectors_and_finite_domains():
    # paper §6.6.1: Sector 1, domain 0.0055/0.9 = 0.0061 (about 3 % of +-0.2 V)
    s1 = paper.paper_sector(1)
    np.testing.assert_allclose(np.diag(s1.Kmin), [0, 0.9, 0.9999])
    np.testing.assert_allclose(np.diag(s1.Kmax), [0.33, 1, 1])
    np.testing.assert_allclose(s1.finite_domain([0.0055, 0.2]), 0.0055 / 0.9, rtol=1e-12)
    np.testing.assert_allclose(s1.finite_domain([0.0055, 0.2]) / 0.2, 0.03, atol=0.001)
    # §6.6.2: Sector 2 covers the actuator range 0.0055/0.0275 = 0.2
    s2 = paper.paper_sector(2)
    np.testing.assert_allclose(np.diag(s2.Kmax), 1.0)
    np.testing.assert_allclose(s2.finite_domain([0.0055, 0.2]), 0.2, rtol=1e-9)
    # §6.7.1: Sector 3, domain 0.003/0.84 = 0.00357 (about 2 %)
    s3 = paper.paper_sector(3)
    np.testing.assert_allclose(np.diag(s3.Kmin), [0, 0.999, 0.95, 0.9, 0.84, 0.999])
    d3 = s3.finite_domain(LIMS4 + [0.2])
    np.testing.assert_allclose(d3, 0.003 / 0.84, rtol=1e-12)
    np.testing.assert_allclose(d3 / 0.2, 0.018, atol=0.001)


def test_sector_for_domain(ndc_loop):
    sec = ndc_loop["gd"].sector_for_domain(0.0055 / 0.9, actuator=(0.0, 0.33))
    np.testing.assert_allclose(np.diag(sec.Kmin), [0, 0.9, 0.9999], rtol=1e-9)
    np.testing.assert_allclose(np.diag(sec.Kmax), [0.33, 1, 1])
    sec2 = ndc_loop["gd"].sector_for_domain(0.2, actuator=(0.5, 1.0))
    np.testing.assert_allclose(np.diag(sec2.Kmin), [0.5, 0.0275, 0.9999], rtol=1e-9)


def test_siso_ratio_reflects_rhp_and_rolls_off():
    R = lti.siso_ratio(1 / (s + 1), (1 - s / 10) / (s + 1) ** 2)  # pole at s = +10 reflected
    assert np.all(R.poles().real < 0)
    np.testing.assert_allclose(np.abs(fr(R)), np.abs(fr(ct.ss((s + 1) / (1 - s / 10)))),
                               rtol=1e-8)
    R2 = lti.siso_ratio(1 / (s + 1), 1 / (s + 1) ** 2, roll_off_hz=1000)  # s + 1, improper
    np.testing.assert_allclose(fr(R2, np.array([1.0])), (1 + 1j) / (1 + 1j / _hz(1000)), rtol=1e-9)
    assert R2.nstates == 1


def test_describe(ndc_loop):
    txt = ndc_loop["q"].describe()
    assert txt.startswith("PLRQC: m = 4")
    assert "B14 limit 0.003" in txt


def test_error_paths(ndc_loop):
    P, C, CAS, models = ndc_loop["P"], ndc_loop["C"], ndc_loop["CAS"], ndc_loop["models"]
    u3 = ndc_loop["gd"].u3
    with pytest.raises(ValueError, match="strictly decreasing"):
        nd.design_plr(P, C, models, [0.012, 0.014, 0.005, 0.003])
    with pytest.raises(ValueError, match="limits"):
        nd.design_plr(P, C, models[:3], LIMS4)
    with pytest.raises(ValueError, match="m-1 models"):
        nd.design_plrqc(P, C, models, LIMS4, quiescent=CAS)
    with pytest.raises(ValueError, match="limits=.*must be positive"):
        nd.design_plr(P, C, models[:2], [0.01, -0.002])
    with pytest.raises(ValueError, match="limit=-0.1 must be positive"):
        U1Path(C, -0.1)
    with pytest.raises(ValueError, match="B3=0 must be positive"):
        U3NDC(C, 0)
    with pytest.raises(ValueError, match="below the actuator limit"):
        ndc.PLR(C, u3, (U1Path(C, 0.3),))
    with pytest.raises(ValueError, match="SISO"):
        nd.design_gdndc(P, ct.ss(np.eye(2) * -1, np.eye(2), np.eye(2), 0), CAS)
    with pytest.raises(TypeError, match="StateSpace"):
        U1Path("N", 0.1)
    with pytest.raises(ValueError, match="gains has shape"):
        ndc_loop["gd"].loop_transmission(P, [1, 1])
    with pytest.raises(ValueError, match="number=4"):
        paper.paper_sector(4)
    with pytest.raises(ValueError, match="positive definite"):
        ndc.Sector(np.eye(2), np.eye(2))
    with pytest.raises(ValueError, match="u_max=0"):
        ndc_loop["gd"].sector_for_domain(0)
    with pytest.raises(ValueError, match="roll_off_hz"):
        lti.siso_ratio(P, P, roll_off_hz=-1)
    with pytest.raises(ValueError, match="continuous-time"):
        ndc.U1Path(ct.c2d(P, 0.001), 0.01)


# ----------------------------------------------------------------------------- surrogate
@pytest.fixture(scope="module")
def surrogate():
    from ndclab.obrien2019 import voicecoil

    P = voicecoil.surrogate_plant()
    C = paper.nyquist_stable_controller(P)
    CAS = paper.surrogate_cas(P)
    gd = nd.design_gdndc(P, C, CAS)
    # U1 models: gain shifts of P, as voicecoil.DiminishingModels fits them (§6.5)
    models = [g * P for g in (0.8, 0.6, 0.45)]
    q = nd.design_plrqc(P, C, models, LIMS4, quiescent=CAS, u3=gd.u3)
    return dict(P=P, C=C, gd=gd, q=q)


def _circle(arch, P, number):
    from ndclab.nonlinear.absstab import circle_criterion_mimo

    sec = paper.paper_sector(number)
    return circle_criterion_mimo(arch.teq(P), sec.Kmin, sec.Kmax)


def test_surrogate_gdndc_sector1_passes_and_linear_loop_fails(surrogate):
    P = surrogate["P"]
    r = _circle(surrogate["gd"], P, 1)
    assert r.passed and r.m_stable and r.min_eig_value > 0.5
    lin = _circle(ndc.LinearLoop(surrogate["C"], limits_u1=(0.0055,)), P, 1)
    assert not lin.passed and lin.min_eig_value < -10


def test_surrogate_plrqc_sector3_passes_and_linear_loop_fails(surrogate):
    P = surrogate["P"]
    r = _circle(surrogate["q"], P, 3)
    assert r.passed and r.m_stable and r.min_eig_value > 0.1
    lin = _circle(ndc.LinearLoop(surrogate["C"], limits_u1=tuple(LIMS4)), P, 3)
    assert not lin.passed and lin.min_eig_value < -10


def test_surrogate_linear_loop_fails_sector2(surrogate):
    lin = _circle(ndc.LinearLoop(surrogate["C"], limits_u1=(0.0055,)), surrogate["P"], 2)
    assert not lin.passed


def test_surrogate_gdndc_sector2(surrogate):
    """§6.6.2: the GDNDC is absolutely stable for A in [0.5, 1], B11 in [0.0275, 1]."""
    r = _circle(surrogate["gd"], surrogate["P"], 2)
    assert r.passed and r.m_stable and r.min_eig_value > 0.2


def test_surrogate_sector2_needs_the_18hz_cas_pair(surrogate):
    """With the CAS pole pair cancelling the 15 Hz zeros of C exactly, N11 leads C P by about
    68 deg at the lower -180 deg crossing and Sector 2 fails there (near 16 Hz)."""
    from ndclab.obrien2019.paper import NscDesign

    P, C, d = surrogate["P"], surrogate["C"], NscDesign()
    cas = paper.surrogate_cas(P, pair_hz=d.zeros_a_hz, pair_zeta=d.zeta_za)
    r = _circle(nd.design_gdndc(P, C, cas), P, 2)
    assert not r.passed and r.min_eig_value < -5
    np.testing.assert_allclose(r.omega_min_eig / (2 * np.pi), 16.0, atol=1.0)
    assert _circle(nd.design_gdndc(P, C, cas), P, 1).passed  # Sector 1 does not see it


def test_surrogate_cas_errors(surrogate):
    with pytest.raises(ValueError, match="pair_hz=-1 must be positive"):
        paper.surrogate_cas(surrogate["P"], pair_hz=-1)
    with pytest.raises(ValueError, match="pair_zeta=1.5 must be in"):
        paper.surrogate_cas(surrogate["P"], pair_zeta=1.5)
    with pytest.raises(ValueError, match="pole_hz=0 must be positive"):
        paper.surrogate_cas(surrogate["P"], pole_hz=0)
