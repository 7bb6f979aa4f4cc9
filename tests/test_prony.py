"""Prony's method (measure.prony_poles) and the slowest modes of a pole set."""

from __future__ import annotations

import control
import numpy as np
import pytest

from ndclab.linear.measure import prony_poles, slowest_modes


def test_recovers_the_poles_of_a_noiseless_third_order_response():
    # invariant: a noiseless free response of a 3rd-order system is exactly a 3-term
    # recursion, so Prony returns its poles to rounding
    sys = control.ss(control.tf([1.0], np.poly([-2.0, -1.5 + 12j, -1.5 - 12j]).real))
    t = np.arange(0, 3, 0.005)
    x = control.initial_response(sys, t, X0=[1.0, -0.5, 2.0]).outputs
    got = np.sort_complex(prony_poles(x, 0.005, order=3))
    np.testing.assert_allclose(got, np.sort_complex([-2.0, -1.5 - 12j, -1.5 + 12j]),
                               rtol=1e-6)


def test_slowest_modes_of_a_pair_and_a_real_pole():
    # closed form: s = -3 +- 4j has |s| = 5 rad/s, zeta = 3/5
    modes = slowest_modes([-40.0, -3 - 4j, -3 + 4j, -1.0], n=3)
    np.testing.assert_allclose(modes, [(1 / (2 * np.pi), 1.0), (5 / (2 * np.pi), 0.6),
                                       (40 / (2 * np.pi), 1.0)], rtol=1e-12)
    assert len(slowest_modes([-1.0], n=2)) == 1


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"x": np.ones(6), "h": 0.01, "order": 3}, "more than 6 samples"),
    ({"x": np.r_[np.ones(20), np.nan], "h": 0.01}, "finite"),
    ({"x": np.ones(20), "h": 0.0}, "h=0.0"),
    ({"x": np.ones(20), "h": 0.01, "order": 0}, "order=0"),
    ({"x": np.ones((4, 20)), "h": 0.01}, "shape"),
])
def test_prony_refuses_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        prony_poles(**kwargs)


def test_slowest_modes_refuses_bad_n():
    with pytest.raises(ValueError, match="n=0"):
        slowest_modes([-1.0], n=0)
