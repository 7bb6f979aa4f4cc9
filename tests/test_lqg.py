"""Observer-based control (ndclab.linear.lqg): gains, separation, compensator, replay, margins."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg

from ndclab.linear import lqg, statefb
from ndclab.rig import Imperfections, Rig, StateFeedback, trajectory
from ndclab.rig.ecp205 import manual_plant, plant_matrices

TS = 0.000884
P2 = manual_plant(2)
Q = np.diag([0.0, 0.0, 1.0, 0.0])
LINEAR = Imperfections(coulomb_nm=(0.0, 0.0, 0.0), cogging_nm=0.0, ripple_fraction=0.0)


@pytest.fixture(scope="module")
def design() -> lqg.LqgDesign:
    return lqg.lqg_design(P2, TS)


def test_discretize_is_the_exact_zoh():
    # closed form: [[A, B], [0, 0]] exponential (Van Loan) gives Ad and the held inputs
    A, Bu, Bt = plant_matrices(P2)
    B = np.column_stack([Bu, Bt])
    M = np.zeros((7, 7))
    M[:4, :4], M[:4, 4:] = A, B
    E = scipy.linalg.expm(M * TS)
    sysd = lqg.discretize(P2, TS)
    np.testing.assert_allclose(sysd.A, E[:4, :4], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(sysd.B, E[:4, 4:], rtol=1e-10, atol=1e-12)
    np.testing.assert_array_equal(sysd.C, [[1, 0, 0, 0], [0, 0, 1, 0]])


def test_gains_are_python_controls_and_tend_to_the_continuous_lqr(design):
    sysd = lqg.discretize(P2, TS)
    K, _, _ = control.dlqr(sysd.A, sysd.B[:, :1], Q, 1.0)
    np.testing.assert_allclose(design.K, np.ravel(K), rtol=1e-10)
    # Ts -> 0: the dlqr gain of the sampled cost tends to the continuous one (error O(Ts))
    Kc = statefb.lqr_family(P2, Q, [1.0]).gains[0]
    errs = [np.linalg.norm(lqg.lqg_design(P2, ts).K - Kc) / np.linalg.norm(Kc)
            for ts in (TS, TS / 10)]
    assert errs[1] < errs[0] / 5 and errs[1] < 0.005
    # the Kalman gains: predictor L = A M (control.dlqe returns L)
    np.testing.assert_allclose(design.L, sysd.A @ design.M, rtol=1e-9, atol=1e-12)


def test_separation_principle_for_both_forms():
    for form in ("current", "predictor"):
        d = lqg.lqg_design(P2, TS, form=form, encoders=(1, 2))
        sep = np.sort_complex(np.concatenate([d.controller_poles, d.observer_poles]))
        np.testing.assert_allclose(d.closed_loop_poles(), sep, atol=1e-9)
        assert np.all(np.abs(sep) < 1)


def test_unit_dc_gain_and_compiled_compensator_matches_state_space(design):
    # closed loop of the design model with the compensator: r -> theta2 has DC gain 1
    comp = design.compensator()
    A, B, C = design.plant.A, design.plant.B[:, 0], design.plant.C
    Ac, Bc, Cc, Dc = comp.A, comp.B, comp.C.ravel(), comp.D.ravel()
    Acl = np.block([[A + np.outer(B, Dc[1:] @ C), np.outer(B, Cc)], [Bc[:, 1:] @ C, Ac]])
    Bcl = np.concatenate([B * Dc[0], Bc[:, 0]])
    x_ss = np.linalg.solve(np.eye(8) - Acl, Bcl)
    np.testing.assert_allclose(x_ss[[0, 2]], [1.0, 1.0], rtol=1e-9)
    np.testing.assert_allclose(design.kpf, design.K[0] + design.K[2], rtol=1e-12)
    cc = design.controller().compile(TS, 2)
    np.testing.assert_allclose(cc.Bc[:, :3], Bc, rtol=0, atol=0)
    np.testing.assert_array_equal(cc.Bc[:, 3], 0.0)
    np.testing.assert_array_equal(cc.y_states, [1, 0, 2, 0])


def test_one_encoder_design_reads_only_that_encoder():
    d = lqg.lqg_design(P2, TS, encoders=[2])
    cc = d.controller().compile(TS, 2)
    assert np.all(cc.Bc[:, 1] == 0) and cc.Dc[1] == 0 and np.any(cc.Bc[:, 2] != 0)
    assert d.L.shape == (4, 1)


def test_true_states_and_estimates_on_the_friction_free_rig(design):
    rig = Rig(config=2, imperfections=LINEAR)
    run = rig.run(design.controller(), trajectory.step(500, dwell_s=0.5))
    x = lqg.true_states(rig, run)
    # invariant: the replayed angles round to the logged readings
    np.testing.assert_array_equal(np.floor(x[0::2] + 0.5), run.encoders[:2])
    xh = design.estimates(run)
    # the replayed filter is the compensator: u = kpf r - K xhat reproduces the logged effort
    u = design.kpf * run.reference - design.K @ xh
    np.testing.assert_allclose(u * 10 / 1024, run.control_v, atol=10 / 32768)
    # the filter's disk-2 rate beats the backward difference (rms) by > 30 times
    bd = np.r_[0.0, np.diff(run.enc(2))] / TS
    assert np.sqrt(np.mean((bd - x[3]) ** 2)) > 30 * np.sqrt(np.mean((xh[3] - x[3]) ** 2))


def test_true_states_refuses_a_rig_with_friction_and_a_wrong_run(design):
    rig = Rig(config=2)
    run = rig.run(design.controller(), trajectory.step(100, dwell_s=0.2))
    with pytest.raises(ValueError, match="no Coulomb friction"):
        lqg.true_states(rig, run)
    rig_lin = Rig(config=2, imperfections=LINEAR)
    with pytest.raises(ValueError, match="replayed positions miss"):
        lqg.true_states(rig_lin, run)  # made with friction: the replay cannot match it
    with pytest.raises(ValueError, match="sample_every=1"):
        lqg.true_states(rig_lin, rig_lin.run(design.controller(), trajectory.step(
            100, dwell_s=0.2), sample_every=2))
    with pytest.raises(TypeError, match="must be a Rig"):
        lqg.true_states("rig", run)
    with pytest.raises(TypeError, match="must be a Run"):
        design.estimates("run")


def test_sampled_margins_lqr_versus_lqg(design):
    lqr = StateFeedback(K=design.K.tolist(), kpf=design.kpf)
    m_lqr = lqg.sampled_margins(P2, lqr, TS, 1e-3)
    m_lqg = lqg.sampled_margins(P2, design.controller(), TS, 1e-3)
    # the LQR keeps nearly Kalman's 60 deg (ZOH and lag cost ~5 deg); LQG loses much more
    assert 50 < m_lqr.pm_deg < 60 and m_lqg.pm_deg < m_lqr.pm_deg - 15
    # LTR: process noise at the plant input raises the LQG margin towards the LQR's
    m_ltr = lqg.sampled_margins(P2, lqg.lqg_design(P2, TS, torque_std_nm=1.0).controller(),
                                TS, 1e-3)
    assert m_lqg.pm_deg < m_ltr.pm_deg < m_lqr.pm_deg
    with pytest.raises(ValueError, match="Nyquist"):
        lqg.sampled_margins(P2, lqr, TS, f_hz=(0.1, 1000.0))
    with pytest.raises(ValueError, match="n_freq"):
        lqg.sampled_margins(P2, lqr, TS, n_freq=3)


def test_plot_draws_both_pole_sets(design):
    import matplotlib

    matplotlib.use("Agg")
    ax = design.plot()
    assert len(ax.lines) == 2 and len(ax.lines[1].get_xdata()) == 4


@pytest.mark.parametrize("kwargs, err, match", [
    ({"Q": np.eye(3)}, ValueError, "Q must be"),
    ({"Q": -np.eye(4)}, ValueError, "Q must be"),
    ({"r": 0.0}, ValueError, "r=0.0"),
    ({"torque_std_nm": -1.0}, ValueError, "torque_std_nm"),
    ({"meas_var": 0.0}, ValueError, "meas_var"),
    ({"encoders": (3,)}, ValueError, "encoders"),
    ({"encoders": (1, 1)}, ValueError, "encoders"),
    ({"encoders": ()}, TypeError, "encoders"),
    ({"noise_disks": (1.0,)}, TypeError, "noise_disks"),
    ({"form": "smoother"}, ValueError, "form='smoother'"),
])
def test_bad_design_inputs(kwargs, err, match):
    with pytest.raises(err, match=match):
        lqg.lqg_design(P2, TS, **kwargs)


def test_bad_inputs_elsewhere(design):
    with pytest.raises(TypeError, match="params"):
        lqg.lqg_design("P2", TS)
    with pytest.raises(ValueError, match="Ts"):
        lqg.discretize(P2, -1.0)
    with pytest.raises(ValueError, match="differs from the design"):
        design.controller().compile(2 * TS, 2)
    with pytest.raises(ValueError, match="n_disks"):
        design.controller().compile(TS, 3)


def test_strong_and_two_disk_process_noise():
    # regression: a large torque_std_nm once made python-control's symmetry check fail
    for sigma in (1.0, 7.0, 12.0):
        d = lqg.lqg_design(P2, TS, torque_std_nm=sigma)
        assert np.all(np.abs(d.observer_poles) < 1)
    # noise on disk 2 too speeds up the slow (disk-2) observer pair
    slow = [np.min(np.abs(np.log(lqg.lqg_design(P2, TS, noise_disks=nd).observer_poles)))
            for nd in ((1,), (1, 2))]
    assert slow[1] > 1.5 * slow[0]
