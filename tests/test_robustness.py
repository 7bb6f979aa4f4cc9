"""Robustness of state feedback (ndclab.linear.robustness): closed forms and cross-checks."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ndclab.linear.analysis import closed_loop_poles, loop_margins, state_feedback_open_loop
from ndclab.linear.robustness import parameter_sweep, unit_spread
from ndclab.rig.apparatus import Rig
from ndclab.rig.ecp205 import manual_plant

P1, P2 = manual_plant(1), manual_plant(2)
K07 = [0.717, 0.0294, 0.283, 0.0847]  # ECP manual §6.7i, Eq. 6.7-1i


def test_pd_on_one_disk_loses_stability_where_the_damping_vanishes():
    # Plant #1 under u = -(kp theta + kd omega): J s^2 + (c + khw kd) s + khw kp = 0. With a
    # negative kd the damping c + khw kd crosses 0 at khw = -c/kd: the khw limit in closed form.
    kp, kd = 0.1, -0.0002
    sw = parameter_sweep(P1, [kp, kd], "khw", np.geomspace(0.1, 10, 21))
    np.testing.assert_allclose(sw.limits, [-P1.c1 / kd / P1.khw], rtol=1e-6)
    assert sw.stable[0] and not sw.stable[-1]
    # the largest real part is -(c + khw kd)/(2J) while the poles are complex
    x = sw.factors[0]
    np.testing.assert_allclose(sw.max_real[0], -(P1.c1 + x * P1.khw * kd) / (2 * P1.J1),
                               rtol=1e-9)


def test_sweep_matches_closed_loop_poles_of_analysis():
    f = np.geomspace(0.2, 5, 9)
    for name in ("khw", "J1", "J2", "k1", "c1"):
        sw = parameter_sweep(P2, K07, name, f)
        ref = [closed_loop_poles(dataclasses.replace(P2, **{name: x * getattr(P2, name)}),
                                 K07).real.max() for x in f]
        np.testing.assert_allclose(sw.max_real, ref, rtol=1e-6, atol=1e-9)


def test_lqr_limits_agree_with_the_margins_and_lab_09():
    # §6.7i answer B: the loop tolerates a gain reduction of ~9.7 dB (python-control's GM at
    # the second -180 deg crossing); the khw limit is the same number as a factor. Lab 09:
    # unstable for J2 below ~0.43 of nominal. Poles just inside/outside each limit.
    sw = parameter_sweep(P2, K07, "khw", np.geomspace(0.1, 10, 25))
    m = loop_margins(state_feedback_open_loop(P2, K07))
    np.testing.assert_allclose(20 * np.log10(sw.limits[0]), m.all_gm_db[-1], atol=0.02)
    for name in ("khw", "J1", "J2", "k1"):
        sw = parameter_sweep(P2, K07, name, np.geomspace(0.1, 10, 25))
        assert len(sw.limits) == 1, name
        lim = sw.limits[0]
        signs = [closed_loop_poles(dataclasses.replace(P2, **{name: x * getattr(P2, name)}),
                                   K07).real.max() for x in (lim * 0.999, lim * 1.001)]
        assert signs[0] * signs[1] < 0, name
    np.testing.assert_allclose(parameter_sweep(P2, K07, "J2", [0.3, 0.6]).limits, [0.433],
                               atol=0.002)


def test_unit_spread_is_the_rig_units_and_the_sweeps():
    s = unit_spread(K07, [0, 5, 11])
    for u, p, poles, low in zip(s.units, s.params, s.poles, s.gain_low, strict=True):
        assert p == Rig(config=2, unit=u).params
        np.testing.assert_allclose(np.sort_complex(poles),
                                   np.sort_complex(closed_loop_poles(p, K07)), rtol=1e-8)
        np.testing.assert_allclose(low, parameter_sweep(p, K07, "khw", [0.1, 0.9]).limits[0],
                                   rtol=1e-6)
    np.testing.assert_allclose(s.max_real_hz, s.poles.real.max(axis=1) / (2 * np.pi))
    assert np.all(np.isinf(s.gain_high))  # an LQR loop tolerates any gain increase
    np.testing.assert_allclose(s.pm_deg, [loop_margins(state_feedback_open_loop(p, K07)).pm_deg
                                          for p in s.params])


def test_errors():
    with pytest.raises(ValueError, match="name='kx'"):
        parameter_sweep(P2, K07, "kx", [0.5, 2])
    with pytest.raises(ValueError, match="J3=0"):
        parameter_sweep(P2, K07, "J3", [0.5, 2])
    with pytest.raises(ValueError, match="at least 2 positive"):
        parameter_sweep(P2, K07, "J1", [1.0])
    with pytest.raises(ValueError, match="at least 2 positive"):
        parameter_sweep(P2, K07, "J1", [-1.0, 2.0])
    with pytest.raises(ValueError, match="strictly increasing"):
        parameter_sweep(P2, K07, "J1", [2.0, 1.0])
    with pytest.raises(ValueError, match="4 finite state-feedback gains"):
        parameter_sweep(P2, [1.0, 2.0], "J1", [0.5, 2])
    with pytest.raises(TypeError, match="params"):
        parameter_sweep("P2", K07, "J1", [0.5, 2])
    with pytest.raises(ValueError, match="must not be empty"):
        unit_spread(K07, [])
    with pytest.raises(ValueError, match="non-negative"):
        unit_spread(K07, [-1])
    with pytest.raises(ValueError, match="4 finite state-feedback gains"):
        unit_spread([np.nan, 0, 0, 0], [1])


def test_plots():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    sw = parameter_sweep(P2, K07, "khw", np.geomspace(0.1, 10, 11))
    sw.plot(ax=ax)
    assert ax.get_xscale() == "log" and "khw" in ax.get_xlabel()
    assert len(ax.lines) == 3  # curve, one limit, the zero line
    ax2 = unit_spread(K07, [0, 1]).plot(label="LQR")
    assert ax2.get_xlabel() == "Real (Hz)" and len(ax2.lines[0].get_xdata()) == 8
    plt.close("all")
