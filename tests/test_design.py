"""Tests for linear.design (PD, disturbance TFs, notch A.2i) and linear.statefb (A.3i, A.4i)."""

import control
import numpy as np
import pytest

from ndclab.linear.analysis import loop_margins
from ndclab.linear.design import (
    ControlLaw,
    disturbance_tfs,
    lead_lag,
    pd_gains,
    pd_natural_frequency,
    rate_feedback_notch,
)
from ndclab.linear.sampling import sampled_loop_radius
from ndclab.linear.statefb import lqr_family, pole_placement, sylvester_matrix
from ndclab.rig.controllers import PID, StateFeedback
from ndclab.rig.ecp205 import manual_plant, plant_matrices

TS = 0.000884
P1, P2 = manual_plant(1), manual_plant(2)
Q_67 = np.diag([0.0, 0.0, 1.0, 0.0])  # §6.7i: theta2 weighted only (reproduces Eq. 6.7-1i)


# ---------------------------------------------------------------- PD (§6.2i)
@pytest.mark.parametrize("wn_hz, zeta", [(0.5, 0.0), (2.0, 0.2), (2.0, 1.0), (10.0, 2.0)])
def test_pd_round_trip(wn_hz, zeta):
    g = pd_gains(wn_hz, zeta=zeta, J=0.0109, khw=17.4)
    wn, z = pd_natural_frequency(g.kp, g.kd, 0.0109, 17.4)
    np.testing.assert_allclose([wn, z], [2 * np.pi * wn_hz, zeta], rtol=1e-12, atol=1e-15)
    # the closed loop J s^2 + khw (kd s + kp) has exactly these roots
    roots = np.roots([0.0109, 17.4 * g.kd, 17.4 * g.kp])
    np.testing.assert_allclose(np.prod(roots).real, (2 * np.pi * wn_hz) ** 2, rtol=1e-9)
    np.testing.assert_allclose(-np.sum(roots).real, 2 * zeta * 2 * np.pi * wn_hz, atol=1e-9)


def test_pd_spring_damper_equivalence():
    g = pd_gains(wn=10.0, zeta=0.5, J=0.01, khw=17.4)
    np.testing.assert_allclose([g.spring, g.damper], [17.4 * g.kp, 17.4 * g.kd], rtol=1e-15)
    # mechanical form: wn^2 = k/J, 2 zeta wn = c/J
    np.testing.assert_allclose([g.spring / 0.01, g.damper / 0.01], [100.0, 10.0], rtol=1e-12)
    assert isinstance(g.to_controller(), PID)


def test_pd_gains_manual_step_11():
    # ECP manual §6.2i Step 11 (wn = 2 Hz, zeta = 0.2, 1, 2): kp = 0.10, kd = 0.003, 0.016,
    # 0.03. Reproduced with J = 0.0109 (A.1i Plant #1) and khw = 17.4; the manual rounds.
    kd = [pd_gains(2.0, zeta=z, J=P1.J1, khw=P1.khw).kd for z in (0.2, 1.0, 2.0)]
    kp = pd_gains(2.0, zeta=1.0, J=P1.J1, khw=P1.khw).kp
    np.testing.assert_allclose(kp, 0.10, rtol=0.02)
    np.testing.assert_allclose(kd, [0.003, 0.016, 0.03], rtol=0.06)


def test_pd_errors():
    with pytest.raises(ValueError, match="exactly one"):
        pd_gains(2.0, J=0.01, wn=3.0)
    with pytest.raises(ValueError, match="exactly one"):
        pd_gains(J=0.01)
    with pytest.raises(ValueError, match="J=None"):
        pd_gains(2.0)
    with pytest.raises(ValueError, match="zeta"):
        pd_gains(2.0, zeta=-1.0, J=0.01)
    with pytest.raises(ValueError, match="wn_hz"):
        pd_gains(-2.0, J=0.01)
    with pytest.raises(TypeError, match="J="):
        pd_gains(2.0, J="x")
    with pytest.raises(ValueError, match="kp"):
        pd_natural_frequency(0.0, 0.01, 0.01)
    with pytest.raises(ValueError, match="kd"):
        pd_natural_frequency(0.1, -0.01, 0.01)


# ---------------------------------------------------------------- disturbance (§6.3i)
def test_disturbance_tfs_pid_closed_form():
    kp, ki, kd = 0.10, 1.6, 0.016  # §6.3i controller "b"
    C = control.tf([kd, kp, ki], [1.0, 0.0])
    d = disturbance_tfs(P1, C)
    s = 1j * np.array([0.3, 3.0, 30.0])
    J, khw = P1.J1, P1.khw
    expect = s / (J * s**3 + khw * (kd * s**2 + kp * s + ki))  # Eq. 6.3-3i
    np.testing.assert_allclose(d.closed_loop(s), expect, rtol=1e-9)
    np.testing.assert_allclose(abs(d.closed_loop(1e-9j)), 0.0, atol=1e-8)  # integral action
    # §6.3i: open loop 1600 (0.016 s + 0.10) / s^2 for controller "a" (khw/J = 1596)
    La = disturbance_tfs(P1, control.tf([kd, kp], [1.0])).open_loop
    np.testing.assert_allclose(La(1j) * (1j) ** 2 / (kd * 1j + kp), 1600.0, rtol=0.01)


def test_lead_lag_closed_form():
    F = lead_lag(2.0, 1.0, 10.0)
    w = 2 * np.pi * np.array([0.1, 1.0, 10.0])
    expect = 2.0 * (1j * w / (2 * np.pi) + 1) / (1j * w / (2 * np.pi * 10) + 1)
    np.testing.assert_allclose(F(1j * w), expect, rtol=1e-12)
    # PD + lead/lag: DC disturbance gain unchanged x 1/gain, more attenuation above the zero
    base = disturbance_tfs(P1, control.tf([0.016, 0.1], [1]))
    withf = disturbance_tfs(P1, control.tf([0.016, 0.1], [1]) * lead_lag(1.0, 0.5, 5.0))
    np.testing.assert_allclose(abs(withf.closed_loop(0j)), abs(base.closed_loop(0j)), rtol=1e-9)
    assert abs(withf.closed_loop(2j * np.pi * 2)) < abs(base.closed_loop(2j * np.pi * 2))


def test_disturbance_errors():
    with pytest.raises(ValueError, match="pole_hz"):
        lead_lag(1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="gain"):
        lead_lag(np.inf, 1.0, 2.0)
    with pytest.raises(TypeError, match="SISO"):
        disturbance_tfs(P1, 0.1)
    with pytest.raises(TypeError, match="PlantParams"):
        disturbance_tfs("plant", control.tf([1], [1]))


# ---------------------------------------------------------------- notch (§6.5i, A.2i)
def test_notch_structure():
    d = rate_feedback_notch(P2)
    # the notch zeros are roots of the rate-feedback loop D* = D + Kv s khw N1
    np.testing.assert_allclose(np.polyval(d.D_star, d.lightly_damped), 0.0, atol=1e-6 * 4e5)
    np.testing.assert_allclose(np.sort_complex(np.roots(d.Nn)), np.sort_complex(d.lightly_damped),
                               rtol=1e-9)
    np.testing.assert_allclose(d.Nn[-1] / d.Dn[-1], 1.0, rtol=1e-12)  # unit DC gain
    poles = np.concatenate([2 * np.pi * f / np.sqrt(2) * np.array([-1 - 1j, -1 + 1j])
                            for f in (10.0, 40.0)])
    np.testing.assert_allclose(np.sort_complex(np.roots(d.Dn)), np.sort_complex(poles), rtol=1e-9)
    # Kv = 0.01 is near the most damped point of the root locus (§6.5i Fig. 6.5-1i)
    z = [-rate_feedback_notch(P2, Kv=k).lightly_damped[0].real
         / abs(rate_feedback_notch(P2, Kv=k).lightly_damped[0]) for k in (0.005, 0.01, 0.02)]
    assert z[1] > z[0] and z[1] > z[2]


def test_notch_manual_values():
    # ECP manual §6.5i answer A: Nn = 1,333,000 ((s + 2.91)^2 + 13.3^2),
    # Dn = ((s + 44.4)^2 + 44.4^2)((s + 177.7)^2 + 177.7^2). The frequency-based plant of
    # Eq. 6.1-3i reproduces them (the J, c, k model gives -2.79 +- 13.8j).
    m = rate_feedback_notch(P2, model="modal")
    np.testing.assert_allclose(m.lightly_damped[0], -2.91 + 13.3j, atol=0.03)
    np.testing.assert_allclose(m.Nn[0], 1.333e6, rtol=0.01)
    jck = rate_feedback_notch(P2)
    np.testing.assert_allclose(jck.lightly_damped[0], -2.79 + 13.82j, atol=0.01)
    # §6.5i answer B: PM ~ 60 deg, GM ~ 20 dB for kp = 0.06, kd = 0.001
    for d in (m, jck):
        mg = loop_margins(d.open_loop())
        np.testing.assert_allclose(mg.pm_deg, 60.0, atol=4.0)
        np.testing.assert_allclose(mg.gm_db, 20.0, atol=2.5)


def test_notch_rig_controller_stable():
    law = rate_feedback_notch(P2).law()
    assert sampled_loop_radius(P2, law, TS) < 1.0
    assert sampled_loop_radius(P2, law, TS, delay=True) < 1.0


def test_notch_errors():
    with pytest.raises(ValueError, match="config"):
        rate_feedback_notch(P1)
    with pytest.raises(ValueError, match="Kv"):
        rate_feedback_notch(P2, Kv=0.0)
    with pytest.raises(ValueError, match="model"):
        rate_feedback_notch(P2, model="fem")
    with pytest.raises(ValueError, match="notch_hz"):
        rate_feedback_notch(P2, notch_hz=(10.0, -1.0))


# ---------------------------------------------------------------- pole placement (§6.6i)
def test_sylvester_matrix_explicit():
    M = sylvester_matrix([1.0, 2.0, 3.0], [5.0], 1)
    expect = np.array([[1, 0, 0, 0], [2, 1, 0, 0], [3, 2, 5, 0], [0, 3, 0, 5]], float)
    np.testing.assert_array_equal(M, expect)


@pytest.mark.parametrize("pattern, angles", [("135/180/225", (135, 180, 225)),
                                             ("butterworth", (120, 180, 240))])
def test_pole_placement_diophantine(pattern, angles):
    d = pole_placement(P2, pattern=pattern)
    lhs = np.polyadd(np.polymul(d.R, d.Dstr), np.polymul(d.S, d.Nstr))
    np.testing.assert_allclose(lhs, d.desired, rtol=1e-12)
    wc = 2 * np.pi * 2.5
    p = wc * np.exp(1j * np.radians(angles))
    np.testing.assert_allclose(np.sort_complex(d.reduced_loop().poles()), np.sort_complex(p),
                               rtol=1e-9)
    np.testing.assert_allclose(d.reduced_loop()(0j), 1.0, rtol=1e-12)  # kpf: unit DC gain
    np.testing.assert_allclose(d.full_loop()(0j), 1.0, rtol=1e-9)
    assert np.all(d.full_loop().poles().real < 0)


def test_pole_placement_manual_values():
    # ECP manual §6.6i answer A: kp = 25 (OCR; 2.5 fits), kd = 0.056, r0 = 37.67107,
    # s1 = 3.492598, s0 = -7.968143, kpf = 29.70. Ours use the A.3i formulas with J1 = 0.0108
    # and the mechanical Nstr = k1/J2, Dstr = [1, c2/J2, k1/J2]; the manual's R, S fit a
    # reduced plant Dstr ~ [1, 0.25, 130.5] (identified), hence the differences.
    d = pole_placement(P2)
    np.testing.assert_allclose(d.inner.kp, 2.5, rtol=0.03)
    np.testing.assert_allclose(d.R, [1.0, 37.67107], rtol=0.005)
    np.testing.assert_allclose(d.S[0], 3.492598, rtol=0.015)
    np.testing.assert_allclose(d.S[1], -7.968143, rtol=0.10)
    np.testing.assert_allclose(d.kpf, 29.70, rtol=0.02)
    # §6.6i answer B: phase margin ~70 deg for both full and reduced order
    for L in (d.full_open_loop(), d.reduced_open_loop()):
        np.testing.assert_allclose(loop_margins(L).pm_deg, 70.0, atol=3.0)


def test_pole_placement_compare_with_reduced_loop():
    d = pole_placement(P2)
    w = 2 * np.pi * np.array([0.1, 0.5, 1.0, 2.0])
    # Fig. 6.6-2i: full and reduced closed loops essentially identical through the bandwidth
    np.testing.assert_allclose(np.abs(d.full_loop()(1j * w)), np.abs(d.reduced_loop()(1j * w)),
                               rtol=0.05)


def test_pole_placement_rig_law():
    d = pole_placement(P2)
    assert sampled_loop_radius(P2, d.law(), TS) < 1.0
    # the rig law's closed loop equals full_loop()
    from ndclab.linear.analysis import closed_loop_response

    w = np.array([1.0, 10.0, 50.0])
    np.testing.assert_allclose(closed_loop_response(P2, d.law(), w, 2), d.full_loop()(1j * w),
                               rtol=1e-8)


def test_pole_placement_errors():
    with pytest.raises(ValueError, match="config"):
        pole_placement(P1)
    with pytest.raises(ValueError, match="pattern"):
        pole_placement(P2, pattern="bessel")
    with pytest.raises(ValueError, match="outer_wc_hz"):
        pole_placement(P2, outer_wc_hz=0.0)


# ---------------------------------------------------------------- LQR (§6.7i, A.4i)
R_VALUES = [100, 10, 1, 0.1, 0.01, 0.001]


def test_lqr_manual_gain():
    # ECP manual §6.7i, Eq. 6.7-1i (r = 1): K = [0.717 0.0294 0.283 0.0847], with Q weighting
    # theta2 only (Q = C'C, C = [0 0 1 0]) on the numerical plant (Eq. 6.1-4i, A.1i).
    fam = lqr_family(P2, Q_67, R_VALUES)
    np.testing.assert_allclose(fam.gains[2], [0.717, 0.0294, 0.283, 0.0847], atol=6e-4)


def test_lqr_invariants():
    fam = lqr_family(P2, Q_67, R_VALUES)
    A, Bu, _ = plant_matrices(P2)
    for K, p in zip(fam.gains, fam.poles_hz, strict=True):
        np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(A - np.outer(Bu, K))),
                                   np.sort_complex(2 * np.pi * p), rtol=1e-9)
        assert np.all(p.real < 0)
    # Q = C'C: the return-difference equality at DC gives sum of position gains = 1/sqrt(r)
    np.testing.assert_allclose(fam.prefilter, 1 / np.sqrt(R_VALUES), rtol=1e-6)
    sf = fam.to_controller(2)
    assert isinstance(sf, StateFeedback)
    np.testing.assert_allclose(sf.kpf, 1.0, rtol=1e-6)
    # the ControlLaw form of u = kpf r - K x compiles to the same sampled loop
    np.testing.assert_allclose(sampled_loop_radius(P2, fam.law(2), TS),
                               sampled_loop_radius(P2, sf, TS), rtol=1e-12)


def test_lqr_plot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    fam = lqr_family(P2, Q_67, R_VALUES)
    assert fam.plot(ax=ax) is ax
    assert len(ax.lines) == len(R_VALUES)
    plt.close(fig)


def test_lqr_errors():
    with pytest.raises(ValueError, match="shape"):
        lqr_family(P2, np.eye(2), [1.0])
    with pytest.raises(ValueError, match="semidefinite"):
        lqr_family(P2, -np.eye(4), [1.0])
    with pytest.raises(ValueError, match="r_values"):
        lqr_family(P2, Q_67, [0.0])


# ---------------------------------------------------------------- ControlLaw as a rig controller
def test_control_law_pd_equals_ecp_pid():
    kp, kd = 0.1, 0.016
    law = ControlLaw.from_tfs(control.tf([kd, kp], [1]), [control.tf([kd, kp], [1])])
    a = law.compile(TS, 1).to_ss(TS)
    b = PID(kp=kp, kd=kd).compile(TS, 1).to_ss(TS)
    z = np.exp(1j * 2 * np.pi * np.array([1.0, 30.0, 200.0]) * TS)
    np.testing.assert_allclose(a(z)[0, :2], b(z)[0, :2], rtol=1e-10)


def test_control_law_tustin_channel():
    lag = control.tf([10.0], [1.0, 10.0])
    law = ControlLaw.from_tfs(lag, [0.0])
    got = law.compile(0.01, 1).to_ss(0.01)
    ref = control.c2d(lag, 0.01, method="tustin")
    z = np.exp(1j * np.array([0.01, 0.3, 2.0]))
    np.testing.assert_allclose(got(z)[0, 0], ref(z), rtol=1e-10)


def test_control_law_errors():
    law = ControlLaw.from_tfs(1.0, [control.tf([1.0, 0.0, 0.0], [1.0])])
    with pytest.raises(ValueError, match="improper"):
        law.compile(TS, 1)
    with pytest.raises(ValueError, match="n_disks"):
        ControlLaw.from_tfs(1.0, [1.0]).compile(TS, 2)
    with pytest.raises(ValueError, match="Ts"):
        ControlLaw.from_tfs(1.0, [1.0]).compile(0.0, 1)
