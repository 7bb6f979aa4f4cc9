"""Tests for ndclab.rig.feedforward (reference feedforward) and the cycloid trajectory (Lab 17)."""

import control
import numpy as np
import pytest

from ndclab.rig import Feedforward, Rig, trajectory
from ndclab.rig.controllers import PID, Callback, GeneralForm, OpenLoop
from ndclab.rig.hardware import Imperfections
from ndclab.rig.trajectory import Trajectory, cycloid, ramp
from ndclab.rig.zoh import loop_radius

TS = 0.001
PURE = OpenLoop(volts=False, gain=0.0)  # u = 0 r: only the feedforward acts


def _iterate(cc, r):
    """u[k] of a CompiledController driven by r (encoders at 0), by its own recursion."""
    xc, out = np.zeros(cc.Ac.shape[0]), []
    for rk in r:
        v = np.array([rk, 0.0, 0.0, 0.0])
        out.append(cc.Cc @ xc + cc.Dc @ v)
        xc = cc.Ac @ xc + cc.Bc @ v
    return np.array(out)


def test_pure_feedforward_matches_hand_computed_differences():
    kvf, kaf = 0.3, 2e-4
    r = np.array([0.0, 1.0, 4.0, 9.0, 16.0, 16.0, 16.0])  # k^2, then rest
    # by hand: r' = (r[k] - r[k-1]) / Ts and r'' = (r[k] - 2 r[k-1] + r[k-2]) / Ts^2, r = 0
    # before k = 0: first differences 0 1 3 5 7 0 0, second differences 0 1 2 2 2 -7 0
    d1 = np.array([0, 1, 3, 5, 7, 0, 0]) / TS
    d2 = np.array([0, 1, 2, 2, 2, -7, 0]) / TS**2
    cc = Feedforward(PURE, kvf=kvf, kaf=kaf).compile(TS, 1)
    np.testing.assert_allclose(_iterate(cc, r), kvf * d1 + kaf * d2, rtol=1e-12)
    # python-control on the same arrays (input r only): same sequence
    sys = cc.to_ss(TS)[0, 0]
    resp = control.forced_response(sys, T=np.arange(r.size) * TS, U=r)
    np.testing.assert_allclose(resp.outputs, kvf * d1 + kaf * d2, rtol=1e-9)
    assert cc.open_loop  # an open-loop base stays open loop


def test_zero_gains_leave_the_base_unchanged():
    base = PID(kp=0.1, kd=0.016, derivative="return")
    a, b = base.compile(TS, 1), Feedforward(base).compile(TS, 1)
    for name in ("Ac", "Bc", "Cc", "Dc", "y_states"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    rig = Rig(config=1)
    move = cycloid(1000, 0.5, dwell_s=0.3)
    ra, rb = rig.run(base, move), rig.run(Feedforward(base, kvf=0.0, kaf=0.0), move)
    np.testing.assert_array_equal(ra.encoders, rb.encoders)
    np.testing.assert_array_equal(ra.control_v, rb.control_v)


def test_feedforward_adds_the_gains_on_r_only():
    base = GeneralForm(R=[1.0, -0.5], S=[0.2, -0.1], T=[0.1])
    a, b = base.compile(TS, 1), Feedforward(base, kvf=0.01, kaf=1e-5).compile(TS, 1)
    np.testing.assert_allclose(b.Dc[1:], a.Dc[1:], rtol=0, atol=0)  # encoder gains unchanged
    np.testing.assert_allclose(b.Dc[0] - a.Dc[0], 0.01 / TS + 1e-5 / TS**2, rtol=1e-12)
    assert np.all(b.Bc[a.Ac.shape[0]:, 1:] == 0)  # the difference states never see y


def test_stability_is_that_of_the_base():
    # The difference states are driven by r only: two extra poles at z = 0 outside the loop.
    p = Rig(config=1).params
    for base in (PID(kp=0.1, kd=0.016, derivative="return"), PID(kp=1.0, kd=0.003)):
        rho = loop_radius(p, base.compile(TS, 1), TS, False)
        rho_ff = loop_radius(p, Feedforward(base, kvf=0.02, kaf=6e-4).compile(TS, 1), TS, False)
        np.testing.assert_allclose(rho_ff, rho, rtol=1e-9)


def test_ideal_open_loop_feedforward_moves_the_rigid_body_to_the_end_point():
    # J th'' + c th' = khw u with u = (J/khw) r'' + (c/khw) r' (differences): the sums of the
    # differences give khw sum(u) Ts = c D exactly, so once the speed has decayed the disk
    # rests at D (invariant of the linear ZOH loop, whatever the lag of the differences).
    rig = Rig(config=1, imperfections=Imperfections.ideal())
    p = rig.params
    D, T = 1000.0, 1.0
    ff = Feedforward(PURE, kvf=p.c1 / p.khw, kaf=p.J1 / p.khw)
    run = rig.run(ff, cycloid(D, T, dwell_s=12.0), duration_s=T + 12.0)
    np.testing.assert_allclose(run.enc(1)[-1], D, atol=0.05)  # exp(-12 c/J) of a few counts
    # during the move the feedforward lags by about 1.5 Ts (difference + ZOH): at the peak
    # speed 2 D / T that is 3 counts; 0.5 % of D bounds it with margin
    moving = run.t < T
    assert np.max(np.abs(run.reference[moving] - run.enc(1)[moving])) < 0.005 * D


def test_feedforward_removes_most_of_the_tracking_error():
    rig = Rig(config=1)
    p = rig.params
    base = PID(kp=0.1, kd=0.016, derivative="return")
    laws = [base, Feedforward(base, kvf=0.016 + p.c1 / p.khw, kaf=p.J1 / p.khw)]
    runs = rig.run_batch(laws, cycloid(4000, 0.5, dwell_s=0.5))
    peak = [np.max(np.abs(r.reference - r.enc(1))) for r in runs]
    # return path alone lags by about kd v / kp = 0.016 x 16000 / 0.1 = 2560 counts at the
    # peak speed (the loop's dynamics keep it below); with the ideal feedforward only the
    # lag of the differences, friction and cogging remain: over 50 times less
    assert 1500 < peak[0] < 2560 and peak[1] < peak[0] / 50


def test_callback_runs_the_same_law_and_restarts_at_t0():
    rig = Rig(config=1)
    base = PID(kp=0.1, kd=0.016, derivative="return")
    ff = Feedforward(base, kvf=0.0164, kaf=6.2e-4)
    move = cycloid(500, 0.3, dwell_s=0.2)
    ref = rig.run(ff, move)
    law = ff.callback(rig.Ts_control, 1)
    assert isinstance(law, Callback)
    first, second = rig.run(law, move), rig.run(law, move)
    np.testing.assert_allclose(first.enc(1), ref.enc(1), atol=1e-9)
    np.testing.assert_allclose(second.control_v, first.control_v, atol=0)


def test_coulomb_term_follows_the_sign_of_the_reference_rate():
    law = Feedforward(PURE, kf=1.5).callback(TS, 1)
    r = [0.0, 0.0, 2.0, 3.0, 3.0, 1.0]
    u = [law.fn(k * TS, rk, np.zeros(3)) for k, rk in enumerate(r)]
    np.testing.assert_allclose(u, [0, 0, 1.5, 1.5, 0, -1.5], atol=0)


@pytest.mark.parametrize(
    ("call", "exc", "match"),
    [
        (lambda: Feedforward("pid"), TypeError, "base='pid' must be a Controller"),
        (lambda: Feedforward(Callback(lambda t, r, y: 0.0)), TypeError, "must be a Controller"),
        (lambda: Feedforward(PURE, kvf="1"), TypeError, "kvf='1' must be a real number"),
        (lambda: Feedforward(PURE, kaf=True), TypeError, "kaf=True must be a real number"),
        (lambda: Feedforward(PURE, kaf=np.nan), ValueError, "kaf=nan must be finite"),
        (lambda: Feedforward(PURE, kf=np.inf), ValueError, "kf=inf must be finite"),
        (lambda: Feedforward(PURE, kf=0.2).compile(TS, 1), ValueError,
         r"kf=0.2: the Coulomb feedforward"),
        (lambda: Feedforward(PID(kp=0.1, encoder=2), kvf=0.1).compile(TS, 1), ValueError,
         "reads encoder 2"),
        (lambda: Feedforward(PURE, kvf=0.1).compile(-1.0, 1), ValueError, "Ts=-1.0"),
    ],
)
def test_bad_input_raises(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


# --- the cycloid trajectory ------------------------------------------------------------


def test_cycloid_closed_form_and_ramp_timing():
    D, T, d = 2000.0, 0.8, 0.3
    tr = cycloid(D, T, dwell_s=d, repetitions=2)
    same = ramp(D, D / T, dwell_s=d, repetitions=2)
    np.testing.assert_allclose(tr.duration_s, same.duration_s, rtol=1e-15)  # (2T + 2d) n
    s = np.linspace(0, 0.999, 200)
    np.testing.assert_allclose(tr.sample(s * T), D * (s - np.sin(2 * np.pi * s) / (2 * np.pi)),
                               rtol=1e-12, atol=1e-9)
    t_back = T + d + s * T  # the move back, and the second repetition
    np.testing.assert_allclose(tr.sample(t_back), D * (1 - s + np.sin(2 * np.pi * s) / (2 * np.pi)),
                               rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(tr.sample(t_back + tr.duration_s / 2), tr.sample(t_back),
                               atol=1e-9)
    np.testing.assert_allclose(tr.sample([T, T + d - 1e-9, 2 * T + d, tr.duration_s]),
                               [D, D, 0.0, 0.0], atol=1e-6)


def test_cycloid_speed_and_acceleration_peaks():
    # closed forms: peak speed 2 D / T at mid-move, peak acceleration 2 pi D / T^2 at T/4
    D, T, h = 4000.0, 0.5, 1e-4
    tr = cycloid(D, T, dwell_s=0.5)
    t = np.arange(h, T, h)
    y = tr.sample(t)
    v = np.gradient(y, h)
    a = np.diff(y, 2) / h**2
    np.testing.assert_allclose(v.max(), 2 * D / T, rtol=1e-6)
    np.testing.assert_allclose(a.max(), 2 * np.pi * D / T**2, rtol=1e-5)
    # the whole acceleration is (2 pi D / T^2) sin(2 pi t / T): 0 at both ends of the move
    np.testing.assert_allclose(a, 2 * np.pi * D / T**2 * np.sin(2 * np.pi * t[1:-1] / T),
                               rtol=0, atol=1e-4 * a.max())


def test_cycloid_sign_radians_and_roundtrip():
    down = cycloid(-500, 0.2)
    np.testing.assert_allclose(down.sample([0.1, 0.2, 0.3]), [-250, -500, -250], atol=1e-9)
    rad = cycloid(np.pi, 1.0, counts=False)
    np.testing.assert_allclose([rad.amplitude, rad.rate], [8000.0, 8000.0], rtol=1e-15)
    assert Trajectory(**rad.to_dict()) == rad
    assert trajectory.KINDS[-1] == "cycloid"


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: cycloid(0.0, 1.0), "amplitude=0.0 must be non-zero"),
        (lambda: cycloid(100, 0.0), "move_s=0.0 must be positive"),
        (lambda: cycloid(100, 1.0, dwell_s=-1.0), "dwell_s=-1.0"),
        (lambda: cycloid(100, 1.0, repetitions=0), "repetitions=0 must be >= 1"),
        (lambda: Trajectory("cycloid", 2.0, amplitude=0.0, rate=1.0, dwell_s=1.0),
         "must be non-zero for a cycloid"),
        (lambda: Trajectory("cycloid", 2.0, amplitude=100.0), "rate=0.0 must be positive"),
        (lambda: Trajectory("cycloid", 5.0, amplitude=100.0, rate=100.0), "does not match"),
    ],
)
def test_cycloid_bad_input(call, match):
    with pytest.raises(ValueError, match=match):
        call()
