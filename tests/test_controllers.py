"""Tests for ndclab.rig.controllers: the compiled arrays implement the ECP control laws."""

import control
import numpy as np
import pytest
import scipy.signal

from ndclab.rig.controllers import (
    PID,
    Callback,
    GeneralForm,
    OpenLoop,
    StateFeedback,
    general_form_from_continuous,
)
from ndclab.rig.ecp205 import KC, KS

TS = 0.000884


def _drive(cc, v):
    """Run a compiled controller over inputs v (n, 4); return u (n,)."""
    x = cc.initial_state(np.zeros(3))
    u = np.empty(v.shape[0])
    for k, vk in enumerate(v):
        u[k] = cc.Cc @ x + cc.Dc @ vk
        x = cc.Ac @ x + cc.Bc @ vk
    return u


def _signals(n=50, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, 4)) * 100.0


@pytest.mark.parametrize("derivative", ["forward", "return"])
def test_pid_discrete_law(derivative):
    # §6.2i: the discrete PID uses kd/Ts and ki*Ts.
    kp, ki, kd = 0.1, 3.0, 0.004
    v = _signals()
    u = _drive(PID(kp, ki, kd, derivative=derivative, encoder=2).compile(TS), v)
    r, y = v[:, 0], v[:, 2]
    e = r - y
    integ = ki * TS * np.cumsum(e)
    diff_of = e if derivative == "forward" else -y
    d = kd / TS * np.diff(np.concatenate([[0.0], diff_of]))
    np.testing.assert_allclose(u, kp * e + integ + d, rtol=1e-12, atol=1e-9)


def test_general_form_difference_equation():
    R, S, T = [1.0, -1.2, 0.35], [0.5, -0.4, 0.05], [0.15]
    v = _signals()
    u = _drive(GeneralForm(R, S, T).compile(TS), v)
    Tp = np.pad(T, (0, 2))
    ref = scipy.signal.lfilter(Tp, R, v[:, 0]) - scipy.signal.lfilter(S, R, v[:, 1])
    np.testing.assert_allclose(u, ref, rtol=1e-10, atol=1e-9)


def test_general_form_from_continuous_matches_c2d_tustin():
    # A.3i: [Sd, Rd] = c2dm(S, R, ts, 'tustin'); compare with python-control's c2d
    S, R, T = [2.0, 3.0], [1.0, 40.0, 500.0], [7.0]
    Ts = 0.002
    g = general_form_from_continuous(S, R, T, Ts)
    w = np.logspace(-1, 2.5, 20)
    for num, P in ((g.S, S), (g.T, T)):
        ref = control.c2d(control.tf(P, R), Ts, method="tustin")
        ours = control.tf(num, g.R, Ts)
        np.testing.assert_allclose(
            np.asarray(ours.frequency_response(w).complex).ravel(),
            np.asarray(ref.frequency_response(w).complex).ravel(),
            rtol=1e-9,
        )


def test_state_feedback_law():
    # u = kpf r - K [y1, (y1 - y1prev)/Ts, y2, (y2 - y2prev)/Ts]   (§6.7i)
    K = np.array([0.717, 0.0294, 0.283, 0.0847])  # ECP manual §6.7i LQR gain
    v = _signals()
    u = _drive(StateFeedback(K, kpf=1.0).compile(TS, n_disks=2), v)
    y = v[:, 1:3]
    rate = np.diff(np.vstack([np.zeros((1, 2)), y]), axis=0) / TS
    x = np.column_stack([y[:, 0], rate[:, 0], y[:, 1], rate[:, 1]])
    np.testing.assert_allclose(u, v[:, 0] - x @ K, rtol=1e-12, atol=1e-8)


def test_initial_state_starts_backward_difference_at_rest():
    cc = StateFeedback([0.5, 0.01], kpf=0.5).compile(TS, n_disks=1)
    u = cc.Cc @ cc.initial_state(np.array([200.0, 0, 0])) + cc.Dc @ [200.0, 200.0, 0, 0]
    np.testing.assert_allclose(u, 0.0, atol=1e-12)


def test_open_loop_volts():
    cc = OpenLoop(volts=True).compile(TS)
    np.testing.assert_allclose(cc.Dc[0] * KS * KC, 1.0, rtol=1e-15)
    assert cc.open_loop


def test_controller_validation():
    with pytest.raises(ValueError, match="order 8"):
        GeneralForm(R=np.ones(9), S=[1.0], T=[1.0])
    with pytest.raises(ValueError, match=r"R\[0\]"):
        GeneralForm(R=[0.0, 1.0], S=[1.0], T=[1.0])
    with pytest.raises(ValueError, match="Ts"):
        PID(0.1, Ts=0.0)
    with pytest.raises(ValueError, match="Ts"):
        PID(0.1, Ts=0.001).compile(0.002)
    with pytest.raises(ValueError, match="derivative"):
        PID(0.1, derivative="sideways")
    with pytest.raises(ValueError, match="encoder"):
        PID(0.1, encoder=4)
    with pytest.raises(TypeError, match="kp"):
        PID("0.1")
    with pytest.raises(ValueError, match="K has length 3"):
        StateFeedback([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="n_disks=2"):
        StateFeedback([1.0, 2.0]).compile(TS, n_disks=2)
    with pytest.raises(TypeError, match="fn"):
        Callback(42)
    with pytest.raises(ValueError, match="method"):
        general_form_from_continuous([1.0], [1.0, 1.0], [1.0], 0.001, method="zoh")
    with pytest.raises(ValueError, match="proper"):
        general_form_from_continuous([1.0, 0.0, 0.0], [1.0, 1.0], [1.0], 0.001)
    with pytest.raises(ValueError, match="Ts"):
        general_form_from_continuous([1.0], [1.0, 1.0], [1.0], -1.0)
