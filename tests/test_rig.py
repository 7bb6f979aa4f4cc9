"""Tests for rig.apparatus: the virtual Model 205 vs closed forms, invariants, python-control."""

import os
import warnings
from dataclasses import replace

import numpy as np
import pytest

from ndclab.rig import (
    DISTURBANCE_NM_PER_V,
    Disturbance,
    Imperfections,
    Rig,
    SafetyLimits,
    UnstableDesignWarning,
    simulate_python_control,
)
from ndclab.rig.controllers import PID, Callback, OpenLoop, StateFeedback
from ndclab.rig.ecp205 import KC, KE, NOMINAL_UNIT, brass_weight_inertia, manual_plant
from ndclab.rig.trajectory import dwell, sine, step

IDEAL = Imperfections.ideal()
K_LQR = [0.717, 0.0294, 0.283, 0.0847]  # ECP manual §6.7i, LQR gain for Plant #2


def _sf():
    return StateFeedback(K_LQR, kpf=K_LQR[0] + K_LQR[2])


@pytest.mark.parametrize(
    ("config", "controller"),
    [(2, _sf()), (1, PID(0.1, 2.0, 0.016)), (2, PID(0.06, 0.0, 0.02, derivative="return"))],
)
def test_ideal_mode_matches_python_control(config, controller):
    rig = Rig(config=config, imperfections=IDEAL)
    traj = step(1000, dwell_s=0.25)
    run = rig.run(controller, traj)
    ref = simulate_python_control(rig, controller, traj)
    n = rig.params.n_disks
    scale = np.max(np.abs(ref[:n]))
    np.testing.assert_allclose(run.encoders[:n], ref[:n], rtol=0, atol=1e-9 * scale)
    u_scale = np.max(np.abs(ref[n]))
    np.testing.assert_allclose(run.control_v, ref[n] * 32 * KC, rtol=0, atol=1e-9 * u_scale)


def test_rigid_body_pd_closed_form():
    # §6.2i: under return-path PD, wn = sqrt(kp khw / J), zeta = kd khw / (2 sqrt(kp khw J)).
    p = replace(manual_plant(1), c1=0.0)
    rig = Rig(config=1, imperfections=IDEAL)
    kp, kd = 0.1, 0.003
    run = rig.run_batch([p], step(1000, dwell_s=1.5), controller=PID(kp, 0, kd, "return"))[0]
    wn = np.sqrt(kp * p.khw / p.J1)
    zeta = kd * p.khw / (2 * np.sqrt(kp * p.khw * p.J1))
    t = run.t[run.t < 1.5]
    wd = wn * np.sqrt(1 - zeta**2)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t))
    # sampling at 0.884 ms (wn Ts = 0.011) shifts the response by about Ts/2
    np.testing.assert_allclose(run.encoders[0, : t.size] / 1000, y, atol=0.012)
    peak = np.max(run.encoders[0, : t.size]) / 1000 - 1
    np.testing.assert_allclose(peak, np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)), atol=0.01)


def test_free_oscillation_frequency_and_decay():
    # §6.1i identification: disk 1 clamped, disk 2 deflected and released:
    # w_d = sqrt(k1/J2 - (c2/2J2)^2), decay rate c2/(2 J2).
    rig = Rig(config=2, imperfections=IDEAL)
    run = rig.run(OpenLoop(), dwell(4.0), initial_counts=(0.0, 500.0), clamp=(1,))
    p = rig.params
    y = run.encoders[1]
    np.testing.assert_allclose(run.encoders[0], 0.0, atol=0)
    up = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    t_up = run.t[up] - y[up] / (y[up + 1] - y[up]) * (run.t[1] - run.t[0])
    wd = 2 * np.pi / np.mean(np.diff(t_up))
    np.testing.assert_allclose(wd, np.sqrt(p.k1 / p.J2 - (p.c2 / (2 * p.J2)) ** 2), rtol=1e-4)
    peaks = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    rate = -np.polyfit(run.t[peaks], np.log(y[peaks]), 1)[0]
    np.testing.assert_allclose(rate, p.c2 / (2 * p.J2), rtol=2e-3)


def test_weights_on_one_disk_lower_its_free_frequency():
    """Rig(weights=...) adds brass_weight_inertia to one disk only, after the unit draw; the
    clamped-neighbour free oscillation then scales as sqrt(J / (J + J_w)) (same k1)."""
    Jw = brass_weight_inertia(4, 0.09)
    bare = Rig(config=2, imperfections=IDEAL, unit=3)
    loaded = Rig(config=2, imperfections=IDEAL, unit=3, weights=((2, 4, 0.09),))
    assert loaded.params == replace(bare.params, J2=bare.params.J2 + Jw)
    assert loaded.params == bare.params.with_weights(2, 4, 0.09)

    def wd(r):
        run = r.run(OpenLoop(), dwell(4.0), initial_counts=(0.0, 500.0), clamp=(1,))
        y = run.encoders[1]
        up = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
        return 2 * np.pi / np.mean(np.diff(run.t[up]))

    p, q = bare.params, loaded.params
    expected = [np.sqrt(x.k1 / x.J2 - (x.c2 / (2 * x.J2)) ** 2) for x in (p, q)]
    np.testing.assert_allclose([wd(bare), wd(loaded)], expected, rtol=2e-3)  # 1-sample jitter
    assert wd(loaded) < 0.7 * wd(bare)
    run = loaded.run(OpenLoop(), dwell(0.01))
    assert run.meta["weights"] == ((2, 4, 0.09),) and run.meta["unit"] == 3


def test_weights_bad_input():
    with pytest.raises(ValueError, match="disk=3 must be 1..2"):
        Rig(config=2, weights=((3, 4, 0.09),))
    with pytest.raises(ValueError, match=r"weights entry \(1, 4\)"):
        Rig(config=2, weights=((1, 4),))
    with pytest.raises(TypeError, match="weights=5"):
        Rig(config=2, weights=5)
    with pytest.raises(ValueError, match="n=-1"):
        Rig(config=2, weights=((1, -1, 0.09),))
    with pytest.raises(TypeError, match="radius_m='x'"):
        Rig(config=2, weights=((1, 2, "x"),))
    with pytest.raises(TypeError, match="disk=1.0"):
        manual_plant(2).with_weights(1.0, 2, 0.05)


def test_energy_decays_with_no_input():
    imp = replace(Imperfections(), encoder_quantization=False, cogging_nm=0.0, amp_lag_s=0.0)
    rig = Rig(config=2, imperfections=imp)
    run = rig.run(OpenLoop(), dwell(6.0), initial_counts=(-300.0, 300.0))
    p, Ts = rig.params, rig.Ts
    th = run.encoders[:2] / KE  # rad
    w = np.gradient(th, Ts, axis=1)
    E = 0.5 * p.J1 * w[0] ** 2 + 0.5 * p.J2 * w[1] ** 2 + 0.5 * p.k1 * (th[0] - th[1]) ** 2
    assert np.all(np.diff(E[1:-1]) <= 1e-3 * E[0])
    assert E[-2] < 0.2 * E[0]


def test_coulomb_friction_stops_disk_without_chatter():
    # friction of its own (not the defaults): 5 mN m on the disk
    imp = replace(Imperfections(), encoder_quantization=False, coulomb_nm=(0.005, 0.002, 0.002))
    rig = Rig(config=1, imperfections=imp)
    run = rig.run(OpenLoop(), step(1.0, dwell_s=0.2), duration_s=8.0)  # 1 V for 0.2 s, coast
    y = run.encoders[0]
    assert y[-1] > 1000
    stopped = np.flatnonzero(np.diff(y) == 0.0)
    assert stopped.size > 1000 and run.t[stopped[0]] < 6.0
    # once at rest it stays exactly at rest (stiction holds; no chatter)
    np.testing.assert_allclose(y[stopped[0]:] - y[-1], 0.0, atol=0)


def test_static_stiffness_pd():
    # §6.2i/§6.5i: static servo stiffness kp khw (N·m/rad); constant disturbance torque on
    # disk 1 gives theta1 = KE T / (kp khw) counts.
    rig = Rig(config=1, imperfections=IDEAL)
    kp, volts = 0.1, 0.1
    run = rig.run(PID(kp, 0.0, 0.016), dwell(6.0), disturbance=Disturbance(disk=1, volts=volts))
    T = DISTURBANCE_NM_PER_V * volts
    np.testing.assert_allclose(run.encoders[0, -1], KE * T / (kp * rig.params.khw), rtol=1e-3)


def test_encoder_quantization_error_at_most_one_count():
    traj = sine(0.5, 2.0, 1.0)  # open loop, 0.5 V at 2 Hz
    base = replace(IDEAL, dac_saturation=True)
    a = Rig(config=2, imperfections=base).run(OpenLoop(), traj)
    b = Rig(config=2, imperfections=replace(base, encoder_quantization=True)).run(OpenLoop(), traj)
    err = np.abs(b.encoders - a.encoders)
    assert np.max(err) <= 0.5 + 1e-9
    np.testing.assert_allclose(b.encoders, np.round(b.encoders), atol=0)
    assert np.max(err) > 0.4  # quantization is really on


def test_dac_saturation_and_quantization():
    # §6.8i: a 16,000 count step saturates the DAC at +-10 V.
    run = Rig(config=1).run(PID(0.5, 0.0, 0.03), step(16000, dwell_s=0.5))
    v = run.control_v
    assert np.max(np.abs(v)) <= 10.0
    np.testing.assert_allclose(np.max(v), 32767 * KC, rtol=1e-12)
    np.testing.assert_allclose(v / KC, np.round(v / KC), atol=1e-6)


def test_destabilizing_controller_aborts_without_nan():
    rig = Rig(config=2)
    with pytest.warns(UnstableDesignWarning):
        run = rig.run(PID(-0.5), step(500, dwell_s=1.0))
    assert run.aborted
    assert run.abort.limit in ("speed", "deflection", "saturation")
    np.testing.assert_allclose(run.t[-1], run.abort.time_s, atol=2 * rig.Ts)
    assert np.all(np.isfinite(run.encoders)) and np.all(np.isfinite(run.control_v))


def test_divergence_without_limits_aborts():
    limits = SafetyLimits(None, None, None)
    rig = Rig(config=1, imperfections=IDEAL, limits=limits)
    with pytest.warns(UnstableDesignWarning):
        run = rig.run(PID(-5.0, 0.0, -1.0), step(100, dwell_s=5.0))
    assert run.abort is not None and run.abort.limit == "divergence"
    assert np.all(np.isfinite(run.encoders)) and np.all(np.abs(run.encoders) < 1e16)


def test_saturation_duration_limit():
    rig = Rig(config=1, limits=SafetyLimits(max_saturation_s=0.2, max_speed_counts_s=None))
    run = rig.run(OpenLoop(), step(10.5, dwell_s=1.0))
    assert run.abort.limit == "saturation"
    np.testing.assert_allclose(run.abort.time_s, 0.2, atol=2 * rig.Ts)


def test_stability_check_sampling_period():
    # §6.8i: the 2 Hz PD system (kp = 0.1, kd = 0.016) goes unstable for Ts of tens of ms.
    pd = PID(0.1, 0.0, 0.016)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert Rig(config=1, servo_multiple=23).check_stability(pd)
    with pytest.warns(UnstableDesignWarning):
        assert not Rig(config=1, servo_multiple=113).check_stability(pd)


def test_batch_equals_single_runs_and_is_deterministic():
    rig = Rig(config=2)
    ctrls = [_sf(), PID(0.3, 0.0, 0.01)]
    traj = step(800, dwell_s=0.3)
    batch = rig.run_batch(ctrls, traj, sample_every=3)
    for c, b in zip(ctrls, batch, strict=True):
        one = rig.run(c, traj, sample_every=3)
        np.testing.assert_array_equal(one.encoders, b.encoders)
        np.testing.assert_array_equal(one.control_v, b.control_v)
    assert batch[0].encoders.shape == (3, -(-rig.run(ctrls[0], traj).n // 3))


def test_callback_equals_pid():
    rig = Rig(config=2)
    traj = step(500, dwell_s=0.1)
    pid = rig.run(PID(0.2), traj, sample_every=2)
    cb = rig.run(Callback(lambda t, r, y: 0.2 * (r - y[0])), traj, sample_every=2)
    np.testing.assert_allclose(cb.encoders, pid.encoders, rtol=0, atol=1e-9)
    np.testing.assert_allclose(cb.control_v, pid.control_v, rtol=0, atol=1e-12)


def test_position_dependent_disturbance():
    # §6.10i: 1 V disturbance at 4 cycles per revolution of disk 2.
    rig = Rig(config=2, imperfections=IDEAL)
    dist = Disturbance(disk=2, amplitude_v=1.0, cycles_per_rev=4.0)
    run = rig.run(_sf(), step(1000, dwell_s=0.5), disturbance=dist)
    assert not run.aborted
    expected = np.sin(2 * np.pi * 4 * run.encoders[1] / 16000)
    np.testing.assert_allclose(run.disturbance_v, expected, atol=1e-12)
    assert np.ptp(run.disturbance_v) > 0.9


def test_units_are_reproducible_and_spread():
    a, b, c = Rig(unit=7), Rig(unit=7), Rig(unit=8)
    assert a.params == b.params and a.params != c.params
    khw = np.array([Rig(unit=u).params.khw for u in range(20)])
    assert np.all(np.abs(khw / 17.4 - 1) <= 0.15) and np.ptp(khw) > 1.0
    assert Rig().hardware is NOMINAL_UNIT and Rig().params == NOMINAL_UNIT.plant(2)


def test_unit_is_one_apparatus_in_every_configuration():
    """One truth per unit: Plants #1-#3 of a unit are assembled from the same drawn parts. The
    lower disk plus two weights is Plant #1 and Plant #2's disk 1, Plant #2's upper disk is
    Plant #3's disk 3 plus two weights, its spring the two shafts of Plant #3 in series, and
    the bearings (viscous and Coulomb) follow the disks."""
    Jw2 = brass_weight_inertia(2, 0.09)
    for u in (None, 3, 7, 11):
        p1, p2, p3 = (Rig(config=c, unit=u) for c in (1, 2, 3))
        assert p1.hardware == p2.hardware == p3.hardware
        a, b, c = p1.params, p2.params, p3.params
        np.testing.assert_allclose([a.J1, b.J1, b.J2], [c.J1 + Jw2, c.J1 + Jw2, c.J3 + Jw2],
                                   rtol=1e-12)
        np.testing.assert_allclose(b.k1, c.k1 * c.k2 / (c.k1 + c.k2), rtol=1e-12)
        assert (a.c1, b.c1, b.c2) == (c.c1, c.c1, c.c3) and a.khw == b.khw == c.khw
        assert p2.coulomb_nm[1] == p3.coulomb_nm[2] and p1.coulomb_nm[0] == p3.coulomb_nm[0]


def test_nominal_unit_is_the_manuals_apparatus():
    """§6.1i answers A-B: the parts are the printed J_d1, J_d2, c_d1, c_d2, k_d1, k_d2; the
    assembled Plants #1 and #2 are the manual's up to its rounding (0.4 %: J = 0.0108 for
    0.0108125, k1 = 1.37 for 2.8 x 2.7 / 5.5 = 1.3745), Plant #3 exactly."""
    for config, tol in ((1, 0.004), (2, 0.004), (3, 1e-12)):
        got, man = NOMINAL_UNIT.plant(config), manual_plant(config)
        for name in ("J1", "J2", "J3", "c1", "c2", "c3", "k1", "k2", "khw"):
            np.testing.assert_allclose(getattr(got, name), getattr(man, name), rtol=tol,
                                       err_msg=f"Plant #{config} {name}")


def test_run_metadata():
    rig = Rig(config=2, servo_multiple=2)
    run = rig.run(_sf(), step(100, dwell_s=0.05), sample_every=4)
    assert run.meta["sample_every"] == 4 and run.meta["config"] == 2
    np.testing.assert_allclose(run.meta["Ts"], 4 * rig.Ts, rtol=1e-15)
    np.testing.assert_allclose(np.diff(run.t), 4 * rig.Ts, rtol=1e-9)


def test_bad_inputs():
    with pytest.raises(ValueError, match="Ts"):
        Rig(Ts=0.0)
    with pytest.raises(ValueError, match="servo_multiple"):
        Rig(servo_multiple=0)
    with pytest.raises(ValueError, match="kind"):
        from ndclab.rig.trajectory import Trajectory

        Trajectory(kind="zigzag", duration_s=1.0)
    rig = Rig(config=2)
    with pytest.raises(TypeError, match="trajectory"):
        rig.run(_sf(), "step")
    with pytest.raises(ValueError, match="initial_counts"):
        rig.run(OpenLoop(), dwell(0.1), initial_counts=(1.0, 2.0, 3.0))
    with pytest.raises(ValueError, match="K has 2 gains"):
        rig.run(StateFeedback([1.0, 0.1]), dwell(0.1))
    with pytest.raises(ValueError, match="disk"):
        rig.run(_sf(), dwell(0.1), disturbance=Disturbance(disk=3))
    with pytest.raises(ValueError, match="clamp"):
        rig.run(OpenLoop(), dwell(0.1), clamp=(3,))
    with pytest.raises(ValueError, match="sample_every"):
        rig.run(_sf(), dwell(0.1), sample_every=0)
    with pytest.raises(ValueError, match="duration_s"):
        rig.run(_sf(), dwell(0.1), duration_s=-1.0)
    with pytest.raises(TypeError, match="controller"):
        rig.run(object(), dwell(0.1))
    with pytest.raises(ValueError, match="coulomb_nm"):
        Imperfections(coulomb_nm=(-1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="max_speed"):
        SafetyLimits(max_speed_counts_s=-1.0)
    with pytest.raises(ValueError, match="config"):
        rig.run_batch([manual_plant(1)], dwell(0.1), controller=_sf())
    with pytest.raises(ValueError, match="ideal"):
        simulate_python_control(rig, _sf(), dwell(0.1))


def test_amplifier_lag_closed_form():
    # rigid disk, torque = khw u (1 - exp(-t/tau)) / KE: theta = (khw u / J)
    # (t^2/2 - tau t + tau^2 (1 - exp(-t/tau)))
    tau, volts = 0.01, 0.5
    p = replace(manual_plant(1), c1=0.0)
    rig = Rig(config=1, imperfections=replace(IDEAL, amp_lag_s=tau))
    run = rig.run_batch([p], step(volts, dwell_s=0.3), controller=OpenLoop())[0]
    t = run.t[run.t < 0.3]
    u = volts / (32 * KC)
    theta = p.khw * u / p.J1 * (t**2 / 2 - tau * t + tau**2 * (1 - np.exp(-t / tau)))
    np.testing.assert_allclose(run.encoders[0, : t.size], theta, rtol=1e-9, atol=1e-9)


def test_drive_torque_limit_closed_form():
    """A current-limited drive: a 5 V open-loop step on the rigid disk accelerates at the
    limit, theta = (T_max KE / J) t^2 / 2 (counts), while the logged effort stays 5 V; below
    the limit the drive is linear (a 0.1 V step is unchanged)."""
    p = replace(manual_plant(1), c1=0.0)
    lim = replace(IDEAL, drive_torque_limit_nm=1.0)
    linear = 0.1 / (32 * KC) * p.khw / KE  # 0.1 V through the gain chain (N m)
    for volts, torque in ((5.0, 1.0), (0.1, linear)):
        run = Rig(config=1, imperfections=lim).run_batch(
            [p], step(volts, dwell_s=0.2), controller=OpenLoop())[0]
        t = run.t[run.t < 0.2]
        np.testing.assert_allclose(run.encoders[0, : t.size], torque * KE / p.J1 * t**2 / 2,
                                   rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(run.control_v[: t.size], volts, rtol=1e-12)
        rig_t = Rig(config=1, imperfections=lim)
        np.testing.assert_allclose(rig_t.drive_torque_nm(run.control_v[: t.size]), torque,
                                   rtol=1e-12)
    with pytest.raises(ValueError, match="drive_torque_limit_nm=-1"):
        Imperfections(drive_torque_limit_nm=-1.0)
    with pytest.raises(TypeError, match="drive_torque_limit_nm=True"):
        Imperfections(drive_torque_limit_nm=True)
    assert Imperfections.ideal().drive_torque_limit_nm is None


def test_computation_delay_shifts_open_loop_response():
    traj = sine(0.5, 3.0, 0.5)
    a = Rig(config=2, imperfections=IDEAL).run(OpenLoop(), traj)
    b = Rig(config=2, imperfections=replace(IDEAL, computation_delay=True)).run(OpenLoop(), traj)
    np.testing.assert_allclose(b.encoders[:, 1:], a.encoders[:, :-1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(b.control_v[1:], a.control_v[:-1], rtol=0, atol=1e-15)


def test_servo_multiple_holds_effort():
    rig = Rig(config=2, servo_multiple=4, imperfections=IDEAL)
    run = rig.run(OpenLoop(), sine(0.5, 3.0, 0.2))
    v = run.control_v[: 4 * (run.n // 4)].reshape(-1, 4)
    np.testing.assert_allclose(v - v[:, :1], 0.0, atol=0)
    assert np.ptp(v[:, 0]) > 0.5


def test_stiction_holds_a_small_twist_exactly():
    # spring torque k1 * 3 counts = 0.0016 N·m is below both breakaway torques (6 and
    # 2.4 mN m with Coulomb 5 and 2 mN m)
    imp = replace(Imperfections(), encoder_quantization=False, cogging_nm=0.0,
                  coulomb_nm=(0.005, 0.002, 0.002))
    run = Rig(config=2, imperfections=imp).run(OpenLoop(), dwell(1.0), initial_counts=(0.0, 3.0))
    np.testing.assert_allclose(run.encoders[:2] - [[0.0], [3.0]], 0.0, atol=0)


def test_callback_returning_nan_aborts_cleanly():
    run = Rig(config=1).run(Callback(lambda t, r, y: float("nan")), dwell(0.1))
    assert run.abort is not None and run.abort.limit == "divergence"
    assert np.all(np.isfinite(run.control_v)) and np.all(np.isfinite(run.encoders))
    # issue #15 item 11: the reason names the callback and its value (not "value 1e+300")
    assert "Callback controller returned nan" in str(run.abort) and "1e+300" not in str(run.abort)
    # item 17: a callback that returns None is named
    with pytest.raises(TypeError, match="Callback controller returned None"):
        Rig(config=1).run(Callback(lambda t, r, y: None), dwell(0.1))


def test_batch_runs_are_bit_identical_to_single_runs_and_read_only():
    # the batch kernel spreads runs over the cores; each run must not depend on that
    rig = Rig(config=1)
    ctrls = [PID(kp=0.1 * f, kd=0.016) for f in (0.5, 1.0, 1.5)]
    batch = rig.run_batch(ctrls, step(500, dwell_s=0.5))
    for c, b in zip(ctrls, batch, strict=True):
        single = rig.run(c, step(500, dwell_s=0.5))
        np.testing.assert_array_equal(b.encoders, single.encoders)
        np.testing.assert_array_equal(b.control_v, single.control_v)
        for arr in (b.t, b.reference, b.encoders, b.control_v, b.disturbance_v):
            assert not arr.flags.writeable


def test_bad_switches_and_encoders_are_refused():
    # ECP issue #15 items 9, 10: a string "False" used to leave saturation on; an encoder the
    # plant does not have ran open loop to 45,655 counts
    with pytest.raises(TypeError, match="dac_saturation='False' must be True or False"):
        Imperfections(dac_saturation="False")
    with pytest.raises(TypeError, match="volts='no' must be True or False"):
        OpenLoop(volts="no")
    with pytest.raises(TypeError, match="Ts=True must be positive"):
        Rig(Ts=True)
    with pytest.raises(ValueError, match="unit=-1 must be a non-negative int"):
        Rig(unit=-1)
    with pytest.raises(TypeError, match="unit='42' must be an int"):
        Rig(unit="42")
    with pytest.raises(ValueError, match="reads encoder 3, but the plant has 2 disk"):
        Rig(config=2).run(PID(kp=0.1, encoder=3), step(100, dwell_s=0.1))
    assert not Rig(config=2).run(PID(kp=0.1, encoder=2), step(100, dwell_s=0.1)).aborted


def test_run_batch_from_threads_under_the_workqueue_layer(tmp_path):
    """Issue #15 item 16: numba's 'workqueue' threading layer aborts the process (exit 134)
    when two threads launch a parallel kernel at once; the rig serialises its batches."""
    import subprocess
    import sys

    script = tmp_path / "threads.py"
    script.write_text(
        "import threading\n"
        "from ndclab.rig import Rig, PID\n"
        "from ndclab.rig.trajectory import step\n"
        "rig = Rig(config=1)\n"
        "ctrls = [PID(kp=0.1 * f, kd=0.016) for f in (0.5, 1.0, 1.5, 2.0)]\n"
        "def work():\n"
        "    for _ in range(5):\n"
        "        rig.run_batch(ctrls, step(500, dwell_s=0.3))\n"
        "ts = [threading.Thread(target=work) for _ in range(4)]\n"
        "[t.start() for t in ts]\n"
        "[t.join() for t in ts]\n"
        "print('done')\n")
    env = {**os.environ, "NUMBA_THREADING_LAYER": "workqueue"}
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         env=env, timeout=300)
    assert out.returncode == 0 and "done" in out.stdout, out.stderr[-2000:]
