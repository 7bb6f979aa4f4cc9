"""Tests of nonlinear.loopshape: builders against closed forms, the §6.4 C(s) loop properties."""

import control
import matplotlib
import numpy as np
import pytest

from ndclab.nonlinear import loopfactors as lf
from ndclab.nonlinear import loopshape as ls
from ndclab.obrien2019 import paper
from ndclab.obrien2019.voicecoil import surrogate_plant

matplotlib.use("Agg")

TWO_PI = 2 * np.pi


def H(sys, f_hz):
    return complex(np.asarray(sys(1j * TWO_PI * f_hz)).ravel()[0])


# ----------------------------------------------------------------------------- builders
@pytest.mark.parametrize("f, zeta", [(10.0, 0.1), (200.0, 0.6), (7.0, 0.7)])
def test_complex_poles_closed_form(f, zeta):
    G = lf.complex_poles(f, zeta)
    # at w: (jw/w)^2 + 2 zeta j + 1 = 2 zeta j  ->  |G| = 1/(2 zeta), phase -90 deg
    np.testing.assert_allclose(abs(H(G, f)), 1 / (2 * zeta), rtol=1e-12)
    np.testing.assert_allclose(np.angle(H(G, f), deg=True), -90.0, atol=1e-9)
    np.testing.assert_allclose(abs(H(G, 1e-6)), 1.0, rtol=1e-9)
    wn = np.abs(G.poles())
    np.testing.assert_allclose(wn, TWO_PI * f, rtol=1e-9)
    np.testing.assert_allclose(-G.poles().real / wn, zeta, rtol=1e-9)


def test_complex_zeros_and_real_factors_closed_form():
    np.testing.assert_allclose(abs(H(lf.complex_zeros(60.0, 0.25), 60.0)), 0.5, rtol=1e-12)
    np.testing.assert_allclose(abs(H(lf.real_pole(10.0), 10.0)), 2**-0.5, rtol=1e-12)
    np.testing.assert_allclose(np.angle(H(lf.real_pole(10.0), 10.0), deg=True), -45, atol=1e-9)
    np.testing.assert_allclose(abs(H(lf.real_zero(4.0), 4.0)), 2**0.5, rtol=1e-12)
    np.testing.assert_allclose(lf.real_zero(4.0).zeros(), [-TWO_PI * 4.0], rtol=1e-12)


@pytest.mark.parametrize("octaves", [1.0, 2.0, 3.0])
def test_lead_closed_form(octaves):
    L = lf.lead(100.0, octaves)
    r = 2 ** (octaves / 2)
    np.testing.assert_allclose(L.zeros(), [-TWO_PI * 100 / r], rtol=1e-12)
    np.testing.assert_allclose(L.poles(), [-TWO_PI * 100 * r], rtol=1e-12)
    a = 2**octaves
    np.testing.assert_allclose(np.angle(H(L, 100.0)), np.arcsin((a - 1) / (a + 1)), rtol=1e-9)
    np.testing.assert_allclose(abs(H(L, 100.0)), r, rtol=1e-9)  # unity DC, sqrt(a) at centre
    np.testing.assert_allclose(abs(H(L, 1e-6)), 1.0, rtol=1e-9)
    # phase is largest at the centre
    ph = [np.angle(H(L, f)) for f in (80.0, 100.0, 125.0)]
    assert ph[1] > ph[0] and ph[1] > ph[2]


def test_zpk_hz_and_cascade_match_the_polynomial_product():
    zeros, poles = [4.0, (15.0, 0.11)], [(7.0, 0.7), (10.0, 0.11), 100.0]
    S = lf.zpk_hz(zeros, poles, gain=3.0)
    prod = 3.0 * lf.real_zero(4.0) * lf.complex_zeros(15.0, 0.11)
    prod = prod * lf.complex_poles(7.0, 0.7) * lf.complex_poles(10.0, 0.11) * lf.real_pole(100.0)
    f = np.logspace(-1, 3, 50)
    np.testing.assert_allclose(np.asarray(S(1j * TWO_PI * f)), np.asarray(prod(1j * TWO_PI * f)),
                               rtol=1e-9)
    assert S.nstates == 5
    np.testing.assert_allclose(float(S.dcgain()), 3.0, rtol=1e-12)
    np.testing.assert_allclose(np.sort(np.abs(S.poles())) / TWO_PI, [7, 7, 10, 10, 100],
                               rtol=1e-9)


def test_cascade_improper_and_type_errors():
    with pytest.raises(ValueError, match="improper"):
        lf.cascade(lf.real_zero(1.0), lf.real_zero(2.0), lf.real_pole(3.0))
    with pytest.raises(ValueError, match="factors"):
        lf.cascade()
    with pytest.raises(TypeError, match="factor 0"):
        lf.cascade(control.ss(-1, 1, 1, 0))
    with pytest.raises(ValueError, match="order > 2"):
        lf.cascade(control.tf([1.0], [1.0, 3.0, 3.0, 1.0]))


@pytest.mark.parametrize("builder, args, match", [
    (lf.real_zero, (-1.0,), "f_hz=-1.0"),
    (lf.real_pole, (0.0,), "f_hz=0.0"),
    (lf.complex_poles, (-5.0, 0.1), "f_hz=-5.0"),
    (lf.complex_poles, (5.0, 0.0), "zeta=0.0"),
    (lf.complex_zeros, (5.0, -0.2), "zeta=-0.2"),
    (lf.lead, (100.0, 0.0), "octaves=0.0"),
    (lf.lead, (-100.0, 2.0), "f_center_hz=-100.0"),
])
def test_builders_reject_bad_values(builder, args, match):
    with pytest.raises(ValueError, match=match):
        builder(*args)


# ----------------------------------------------------------------------------- measurements
def test_measurements_closed_forms():
    K = control.tf([99.0], [1.0])
    np.testing.assert_allclose(ls.feedback_db(K, 3.0), 40.0, rtol=1e-12)
    np.testing.assert_allclose(ls.min_feedback_db(K, (1.0, 10.0)), 40.0, rtol=1e-12)
    integ = control.tf([TWO_PI * 40.0], [1.0, 0.0])
    np.testing.assert_allclose(ls.crossover_hz(integ), 40.0, rtol=1e-9)
    # 4/(s+1)^3: -180 deg at w = sqrt(3) where |T| = 1/2 -> closed loop unstable at k = 2
    T3 = control.tf([4.0], [1.0, 3.0, 3.0, 1.0])
    gm = ls.gain_margins(T3)
    np.testing.assert_allclose(gm.upper_factor, 2.0, rtol=1e-6)
    np.testing.assert_allclose(gm.upper_db, 20 * np.log10(2.0), rtol=1e-6)
    assert gm.lower_factor == 0.0 and gm.lower_db == -np.inf
    assert ls.worst_positive_feedback_db(T3) >= -20 * np.log10(0.5) - 1e-9
    lag = control.tf([100.0], [1.0 / (TWO_PI * 10.0), 1.0])
    np.testing.assert_allclose(ls.functional_bandwidth_hz(lag, 3.0), 10.0, rtol=0.01)


def test_measurement_errors():
    with pytest.raises(ValueError, match="f_band"):
        ls.min_feedback_db(control.tf([1.0], [1.0]), (10.0, 1.0))
    with pytest.raises(ValueError, match="f_hz"):
        ls.feedback_db(control.tf([1.0], [1.0]), -1.0)
    with pytest.raises(ValueError, match="0 dB"):
        ls.crossover_hz(control.tf([0.1], [1.0, 1.0]))
    with pytest.raises(ValueError, match="tol_db"):
        ls.functional_bandwidth_hz(control.tf([100.0], [1.0, 1.0]), tol_db=0.0)
    with pytest.raises(ValueError, match="unstable"):
        ls.gain_margins(control.tf([10.0], [1.0, 3.0, 3.0, 1.0]))
    with pytest.raises(TypeError, match="LTI"):
        ls.crossover_hz(np.ones(3))


# ----------------------------------------------------------------------------- §6.4 loop
@pytest.fixture(scope="module")
def loop():
    P = surrogate_plant()
    C = paper.nyquist_stable_controller(P)
    return P, C, control.series(C, P)


@pytest.fixture(scope="module")
def report(loop):
    """``loop_report`` of the §6.4 loop, computed once for the tests that read or plot it."""
    return ls.loop_report(loop[2])


def test_controller_structure(loop):
    _, C, _ = loop
    assert C.nstates == 7
    # §6.4: pole pairs at 7, 10, 200 Hz and the lead pole at 200 Hz
    np.testing.assert_allclose(np.sort(np.abs(C.poles())) / TWO_PI,
                               [7, 7, 10, 10, 200, 200, 200], rtol=1e-6)
    # zero at 4 Hz, zero pairs at 15 and 60 Hz, lead zero at 50 Hz
    np.testing.assert_allclose(np.sort(np.abs(C.zeros())) / TWO_PI, [4, 15, 15, 50, 60, 60],
                               rtol=1e-6)


def test_loop_targets_of_section_6_4(loop, report):
    _, _, T = loop
    rep = report
    assert rep.min_feedback_db >= 38.0                     # "approximately 38 dB below 10 Hz"
    np.testing.assert_allclose(rep.crossover_hz, 40.0, rtol=0.05)  # "approximately 40 Hz"
    assert rep.worst_positive_feedback_db <= 6.0           # "never exceeds 6 dB"
    assert ls.min_feedback_db(T, (0.1, 2000.0)) >= -6.0
    np.testing.assert_allclose(rep.functional_bandwidth_hz, 10.0, rtol=0.2)
    ns = rep.nyquist
    assert ns.ok and ns.open_loop_stable and ns.closed_loop_stable
    assert ns.steepest_db_per_oct < -12.0
    lo, hi = ns.steep_band_hz
    assert 0 < lo < hi < rep.crossover_hz


def test_conditional_stability(loop):
    _, _, T = loop
    poles = control.feedback(T, 1).poles()
    assert np.max(poles.real) < 0
    assert np.max(control.feedback(0.33 * T, 1).poles().real) > 0   # Sector 1 bound [0, 0.33]
    gm = ls.gain_margins(T)
    assert 0.33 < gm.lower_factor < 1.0
    assert gm.upper_factor > 10 ** (6 / 20)
    assert np.max(control.feedback(0.99 * gm.lower_factor * T, 1).poles().real) > 0
    assert np.max(control.feedback(1.01 * gm.lower_factor * T, 1).poles().real) < 0


def test_high_frequency_modes_gain_stabilised(loop):
    _, _, T = loop
    f = np.linspace(300.0, 1200.0, 2000)
    mag = 20 * np.log10(np.abs(np.asarray(T(1j * TWO_PI * f)).ravel()))
    assert mag.max() < -10.0


def test_controller_errors(loop):
    P = loop[0]
    with pytest.raises(TypeError, match="design"):
        paper.nyquist_stable_controller(P, design={"zeta_a": 0.5})
    with pytest.raises(ValueError, match="zeta"):
        paper.nyquist_stable_controller(P, design=paper.NscDesign(zeta_b=0.0))
    with pytest.raises(ValueError, match="SISO"):
        paper.nyquist_stable_controller(control.ss(-np.eye(2), np.eye(2), np.eye(2), 0))


def test_plot_nichols_uses_given_axes(loop, report):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    out = ls.plot_nichols(loop[2], ax=ax)
    assert out is ax and len(ax.lines) >= 3
    out2 = report.plot_nichols(ax=ax)
    assert out2 is ax
    plt.close(fig)
    with pytest.raises(ValueError, match="m_db"):
        ls.plot_nichols(loop[2], m_db=0.0)
