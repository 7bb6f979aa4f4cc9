"""Tests for ndclab.linear.digital: ZOH plant, z-plane pole placement, Ts sweeps (§6.11i 2)."""

import control
import matplotlib
import numpy as np
import pytest

from ndclab.linear.design import pd_gains
from ndclab.linear.digital import (
    DigitalDesign,
    discrete_pole_placement,
    indicial_response,
    plot_z_plane,
    s_to_z,
    sampled_loop_poles,
    ts_sweep,
    zoh_tf,
)
from ndclab.linear.sampling import sampled_loop_radius
from ndclab.rig import Rig
from ndclab.rig.controllers import PID, GeneralForm, OpenLoop
from ndclab.rig.ecp205 import KC, KS, manual_plant
from ndclab.rig.trajectory import step

matplotlib.use("Agg")

P1, P2 = manual_plant(1), manual_plant(2)
WN = 2 * np.pi * 4.0  # Lab 15's specification: 4 Hz, zeta = 0.7
SPEC = WN * np.array([-0.7 + 0.7141428j, -0.7 - 0.7141428j])
TS_C = 40 * 0.000884  # Lab 15's coarse period


def _coeffs(G):
    return [np.ravel(p[0][0]) for p in control.tfdata(G)]


def test_s_to_z_closed_form_and_errors():
    np.testing.assert_allclose(s_to_z([-10.0, -2.0 + 3.0j], 0.1),
                               [np.exp(-1.0), np.exp(-0.2) * np.exp(0.3j)], rtol=1e-15)
    with pytest.raises(ValueError, match="Ts"):
        s_to_z([-1.0], 0.0)
    with pytest.raises(TypeError, match="Ts"):
        s_to_z([-1.0], "0.1")


def test_zoh_tf_plant1_closed_form():
    # ZOH of K/(s (s + a)), K = khw/J, a = c/J (a standard table entry):
    # (K/a^2) [(aT - 1 + e) z + (1 - e - aT e)] / ((z - 1)(z - e)), e = exp(-aT)
    K, a, T = P1.khw / P1.J1, P1.c1 / P1.J1, 0.02
    e = np.exp(-a * T)
    num, den = _coeffs(zoh_tf(P1, T))
    np.testing.assert_allclose(num, K / a**2 * np.array([a * T - 1 + e, 1 - e - a * T * e]),
                               rtol=1e-8)
    np.testing.assert_allclose(den, [1.0, -(1 + e), e], rtol=1e-12)
    # a python-control system gives the same; an encoder of Plant #2 selects its output
    sys1 = control.tf([P1.khw], [P1.J1, P1.c1, 0.0])
    np.testing.assert_allclose(_coeffs(zoh_tf(sys1, T))[0], num, rtol=1e-8)
    G2 = zoh_tf(P2, T, encoder=2)
    assert G2.dt == T and _coeffs(G2)[1].size == 5  # 4 states
    np.testing.assert_allclose(control.dcgain(G2 * control.tf([1, -1], [1], T)),
                               control.dcgain(zoh_tf(P2, T, encoder=1)
                                              * control.tf([1, -1], [1], T)), rtol=1e-6)


def test_zoh_tf_errors():
    with pytest.raises(ValueError, match="encoder"):
        zoh_tf(P1, 0.01, encoder=2)
    with pytest.raises(TypeError, match="encoder"):
        zoh_tf(P1, 0.01, encoder=1.0)
    with pytest.raises(TypeError, match="plant"):
        zoh_tf([1.0, 2.0], 0.01)
    with pytest.raises(ValueError, match="continuous"):
        zoh_tf(control.tf([1.0], [1.0, -0.5], 0.01), 0.01)
    with pytest.raises(ValueError, match="SISO"):
        zoh_tf(control.ss(np.eye(2), np.eye(2), np.eye(2), np.zeros((2, 2))), 0.01)
    with pytest.raises(ValueError, match="strictly proper"):
        zoh_tf(control.tf([1.0, 0.0], [1.0, 1.0]), 0.01)
    with pytest.raises(ValueError, match="Ts"):
        zoh_tf(P1, -0.01)


def test_pole_placement_places_the_poles_plant1():
    d = discrete_pole_placement(P1, TS_C, poles_s=SPEC)
    assert isinstance(d, DigitalDesign) and len(d.R) == 2 and len(d.S) == 2 and d.R[0] == 1
    a, b = _coeffs(d.plant)[1], np.concatenate([[0.0], _coeffs(d.plant)[0]])
    char = np.convolve(a, d.R) + np.convolve(b, d.S)  # both of length 4
    # A R + B S = Am Ao: roots exp(s Ts) and 0 (invariant of the Diophantine equation)
    want = np.sort_complex([0.0, *np.exp(SPEC * TS_C)])
    np.testing.assert_allclose(np.sort_complex(np.roots(char)), want, atol=1e-10)
    np.testing.assert_allclose(np.sort_complex(d.poles_z), want, atol=1e-12)
    # the rig's own compiled controller around the ZOH plant has the same poles
    np.testing.assert_allclose(sampled_loop_poles(P1, d.controller(), TS_C), want, atol=1e-9)
    # reference response t0 B / Am: unit DC gain, Ao cancelled
    cl = d.closed_loop()
    np.testing.assert_allclose(control.dcgain(cl), 1.0, rtol=1e-10)
    np.testing.assert_allclose(np.sort_complex(cl.poles()), np.sort_complex(np.exp(SPEC * TS_C)),
                               atol=1e-9)
    # the same poles given in the z-plane give the same controller
    dz = discrete_pole_placement(P1, TS_C, poles_z=np.exp(SPEC * TS_C))
    np.testing.assert_allclose(dz.R + dz.S + dz.T, d.R + d.S + d.T, rtol=1e-12)
    assert d.controller().Ts == TS_C


def test_pole_placement_plant2_extra_poles():
    # a 4th-order plant: 7 poles, 4 given, 3 at extra_z; T = t0 (1 - 0.2 z^-1)^3
    poles = np.array([*SPEC, -40.0, -50.0])
    d = discrete_pole_placement(P2, 0.01, poles_s=poles, extra_z=0.2, encoder=2)
    assert len(d.R) == len(d.S) == 4 and d.controller().encoder == 2
    want = np.sort_complex([*np.exp(poles * 0.01), 0.2, 0.2, 0.2])
    np.testing.assert_allclose(np.sort_complex(d.poles_z), want, atol=1e-12)
    # a triple pole is sensitive (error ~ eps^(1/3)); the others are not
    got = sampled_loop_poles(P2, d.controller(), 0.01)
    np.testing.assert_allclose(np.sort(np.abs(got))[-4:], np.sort(np.abs(want))[-4:], atol=1e-6)
    np.testing.assert_allclose(d.T, d.T[0] * np.poly([0.2, 0.2, 0.2]), rtol=1e-12)
    np.testing.assert_allclose(control.dcgain(d.closed_loop()), 1.0, rtol=1e-8)


def test_pole_placement_errors():
    with pytest.raises(ValueError, match="exactly one"):
        discrete_pole_placement(P1, 0.01)
    with pytest.raises(ValueError, match="exactly one"):
        discrete_pole_placement(P1, 0.01, poles_s=SPEC, poles_z=[0.5])
    with pytest.raises(ValueError, match="negative real"):
        discrete_pole_placement(P1, 0.01, poles_s=[1.0])
    with pytest.raises(ValueError, match="unit circle"):
        discrete_pole_placement(P1, 0.01, poles_z=[1.2])
    with pytest.raises(ValueError, match="conjugate"):
        discrete_pole_placement(P1, 0.01, poles_z=[0.5 + 0.1j])
    with pytest.raises(ValueError, match="1 to 3"):
        discrete_pole_placement(P1, 0.01, poles_z=[0.1, 0.2, 0.3, 0.4])
    with pytest.raises(ValueError, match="extra_z"):
        discrete_pole_placement(P1, 0.01, poles_z=[0.5], extra_z=1.0)
    with pytest.raises(TypeError, match="extra_z"):
        discrete_pole_placement(P1, 0.01, poles_z=[0.5], extra_z=True)
    with pytest.raises(ValueError, match="z = 1"):  # a plant that blocks DC: s / (s+1)^2
        discrete_pole_placement(control.tf([1.0, 0.0], [1.0, 2.0, 1.0]), 0.01, poles_z=[0.5])
    with pytest.raises(ValueError, match="share a factor"):  # (s+1)/((s+1)(s+2))
        discrete_pole_placement(control.tf([1.0, 1.0], [1.0, 3.0, 2.0]), 0.01, poles_z=[0.5])


def test_sampled_loop_poles_radius_invariant():
    pd = pd_gains(4.0, zeta=0.7, J=P1.J1, khw=P1.khw).to_controller(derivative="return")
    for Ts, lag in ((0.005, 0.0), (0.03, 0.0), (0.035, 1e-3)):
        p = sampled_loop_poles(P1, pd, Ts, amp_lag_s=lag)
        np.testing.assert_allclose(np.max(np.abs(p)), sampled_loop_radius(P1, pd, Ts,
                                                                          amp_lag_s=lag),
                                   rtol=1e-9)
    with pytest.raises(ValueError, match="Ts"):
        sampled_loop_poles(P1, pd, 0.0)


def test_indicial_response_closed_form_and_rig():
    # u/r = t0 / (1 + r1 z^-1): u_k = A t0 (1 - (-r1)^(k+1)) / (1 + r1)
    d = discrete_pole_placement(P1, TS_C, poles_s=SPEC)
    ff = GeneralForm(R=d.R, S=[0.0], T=d.T, Ts=TS_C)
    resp = indicial_response(ff, 12, amplitude=200.0)
    k, r1, t0 = np.arange(12), d.R[1], d.T[0]
    np.testing.assert_allclose(resp.u, 200 * t0 * (1 - (-r1) ** (k + 1)) / (1 + r1), rtol=1e-12)
    np.testing.assert_allclose(resp.t, TS_C * k, rtol=1e-12)
    np.testing.assert_allclose(resp.volts, resp.u * KS * KC, rtol=1e-15)
    # the rig logs the same effort, rounded to its 16-bit DAC: within half a code
    rig = Rig(config=1, servo_multiple=40)
    run = rig.run(ff, step(200.0, dwell_s=0.5), duration_s=0.42,
                  sample_every=40)
    np.testing.assert_allclose(run.control_v, resp.volts, rtol=0, atol=0.5 * 10 / 32768 + 1e-12)


def test_indicial_response_errors():
    g = GeneralForm(R=[1.0], S=[0.0], T=[1.0], Ts=0.01)
    with pytest.raises(TypeError, match="GeneralForm"):
        indicial_response(PID(kp=1.0), 3)
    with pytest.raises(ValueError, match="Ts=None"):
        indicial_response(GeneralForm(R=[1.0], S=[0.0], T=[1.0]), 3)
    with pytest.raises(TypeError, match="n_samples"):
        indicial_response(g, 3.0)
    with pytest.raises(ValueError, match="n_samples"):
        indicial_response(g, 0)
    with pytest.raises(ValueError, match="amplitude"):
        indicial_response(g, 3, amplitude=np.inf)


def test_ts_sweep_stable_unstable_and_designed_per_period():
    pd = pd_gains(4.0, zeta=0.7, J=P1.J1, khw=P1.khw).to_controller(derivative="return")
    rig = Rig(config=1)
    sw = ts_sweep(rig, pd, [1, 20, 34, 40], amplitude=500.0, dwell_s=3.0)
    np.testing.assert_allclose(sw.Ts, rig.Ts * np.array([1, 20, 34, 40]), rtol=1e-15)
    # the sampled loop with the rig's lag: radius 0.986 at 34, 1.090 at 40 (Lab 15); at 34 the
    # ringing is still over 20 counts but decays (last second about half the one before)
    assert sw.unstable().tolist() == [False, False, False, True]
    assert sw.late_pp_counts[2] > 20 and sw.late_pp_counts[2] < 0.8 * sw.prev_pp_counts[2]
    assert len(sw.runs) == 4 and not sw.aborted.any() and sw.abort_limit == ("",) * 4
    # overshoot read from the run itself
    y = sw.runs[1].enc(1)
    np.testing.assert_allclose(sw.overshoot_pct[1], 100 * (y.max() - 500) / 500, rtol=1e-12)
    seen = []

    def design(Ts):
        seen.append(Ts)
        return discrete_pole_placement(P1, Ts, poles_s=SPEC).controller()

    sd = ts_sweep(rig, design, [40], amplitude=500.0, dwell_s=3.0)
    np.testing.assert_allclose(seen, [40 * rig.Ts], rtol=1e-15)
    assert not sd.unstable().any() and 3 < sd.overshoot_pct[0] < 7


def test_ts_sweep_reports_an_abort():
    # 5 V open loop spins the disk up past the 20 rev/s speed limit: an abort, never NaN
    sw = ts_sweep(Rig(config=1), OpenLoop(volts=True), [1], amplitude=5.0, dwell_s=3.0)
    assert sw.aborted.tolist() == [True] and sw.abort_limit == ("speed",)
    assert sw.unstable().tolist() == [True] and np.all(np.isfinite(sw.overshoot_pct))


def test_ts_sweep_errors():
    rig, pd = Rig(config=1), PID(kp=0.1)
    with pytest.raises(TypeError, match="rig"):
        ts_sweep("rig", pd, [1])
    with pytest.raises(TypeError, match="design"):
        ts_sweep(rig, 3.0, [1])
    with pytest.raises(ValueError, match="multiples"):
        ts_sweep(rig, pd, [])
    with pytest.raises(ValueError, match="multiples"):
        ts_sweep(rig, pd, [0, 1])
    with pytest.raises(ValueError, match="amplitude"):
        ts_sweep(rig, pd, [1], amplitude=-5.0)
    with pytest.raises(ValueError, match="dwell_s"):
        ts_sweep(rig, pd, [1], dwell_s=2.0)


def test_plots_draw_on_the_given_axes():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    d = discrete_pole_placement(P1, TS_C, poles_s=SPEC)
    assert d.plot(ax=ax) is ax
    plot_z_plane([0.9], ax=ax, label="more", marker="o")
    labels = [line.get_label() for line in ax.lines]
    assert labels.count("unit circle") == 1 and "more" in labels
    np.testing.assert_allclose(np.hypot(*ax.lines[0].get_data()), 1.0, rtol=1e-12)
    resp = indicial_response(GeneralForm(R=[1.0], S=[0.0], T=[1.0], Ts=0.01), 3)
    assert resp.plot(ax=ax) is ax
    sw = ts_sweep(Rig(config=1), PID(kp=0.0989, kd=0.0157, derivative="return"), [1, 70],
                  amplitude=200.0, dwell_s=4.0)
    fig2, ax2 = plt.subplots()
    assert sw.plot(ax=ax2, label="PD") is ax2
    assert [line.get_label() for line in ax2.lines] == ["PD", "unstable (oscillation or abort)"]
    plt.close(fig)
    plt.close(fig2)
