"""Tests of obrien2019.voicecoil and its kernel: P(s) properties, Fig. 7 shapes, domains, levels.

The reference shapes are those the text of O'Brien & O'Brien (2019) §6.3-6.5 states (Table 1
and the Fig. 7 data are not available): tolerances on identified moduli are set against the
estimator's own random error (Bendat & Piersol eq. 9.90, ``FrfEstimate.relative_std``).
"""

from dataclasses import replace

import control
import numpy as np
import pytest

from ndclab.nonlinear import mechanism_kernel as mk
from ndclab.obrien2019 import identification as ident
from ndclab.obrien2019 import voicecoil as vc
from ndclab.obrien2019.paper import nyquist_stable_controller

TWO_PI = 2 * np.pi
FS = 5000.0


def mag_db(sys, f):
    return 20 * np.log10(np.abs(np.asarray(sys(1j * TWO_PI * np.asarray(f))).ravel()))


def slope_db_per_oct(sys, f1, f2):
    return float(np.diff(mag_db(sys, [f1, f2]))[0] / np.log2(f2 / f1))


# ----------------------------------------------------------------------------- P(s)
@pytest.fixture(scope="module")
def P():
    return vc.surrogate_plant()


def test_plant_is_stable_strictly_proper_siso(P):
    assert isinstance(P, control.StateSpace)
    assert (P.ninputs, P.noutputs) == (1, 1)
    np.testing.assert_allclose(P.D, 0.0, atol=0)
    assert np.max(P.poles().real) < 0


def test_first_order_slope_over_control_band(P):
    # §6.5: "the slope is roughly first order" (-6.02 dB/oct) over the control band
    for f1, f2 in [(2.0, 5.0), (5.0, 20.0), (10.0, 40.0)]:
        np.testing.assert_allclose(slope_db_per_oct(P, f1, f2), -6.02, atol=1.5)


def test_helical_spring_zero_pole_pair_near_80hz(P):
    f = np.linspace(60.0, 100.0, 801)
    m = mag_db(P, f) - mag_db(control.series(vc.Mechanism()._mass(), vc.Mechanism().rest_of_plant()
                                             ), f)
    np.testing.assert_allclose(m, 0.0, atol=1e-9)  # P is the mechanism's linear model
    zp = [z for z in P.zeros() if 60 < abs(z) / TWO_PI < 100]
    pp = [p for p in P.poles() if 60 < abs(p) / TWO_PI < 100 and abs(p.imag) > 0]
    assert len(zp) == 2 and len(pp) == 2
    fz, fp = abs(zp[0]) / TWO_PI, abs(pp[0]) / TWO_PI
    assert 70 < fz < fp < 90                     # "the zero-pole combination at 80 Hz"


def test_third_order_rolloff_starting_50_to_100hz(P):
    # the two real poles of the roll-off (60 Hz mechanical, 100 Hz sensor) lie in 50-100 Hz
    # (the 85 Hz spring poles are cancelled by their zeros); above them the slope is close to
    # the third-order -18 dB/oct until the 380 Hz mode (a second-order loop would give -12)
    assert -18.5 < slope_db_per_oct(P, 110.0, 160.0) < -15.0
    np.testing.assert_allclose(slope_db_per_oct(P, 10.0, 20.0), -6.02, atol=1.0)
    real_poles = sorted(abs(p) / TWO_PI for p in P.poles() if abs(p.imag) < 1e-9)
    assert sum(50 <= f <= 100 * (1 + 1e-9) for f in real_poles) == 2  # the 100 Hz pole, to rounding


def test_lightly_damped_high_frequency_modes(P):
    hf = [p for p in P.poles() if abs(p) / TWO_PI > 250 and p.imag > 0]
    assert len(hf) == 2
    for p in hf:
        assert -p.real / abs(p) < 0.05
        assert 300 < abs(p) / TWO_PI < 1000


# ----------------------------------------------------------------------------- kernel
def test_friction_free_kernel_matches_zoh_of_P(P):
    mech = replace(vc.Mechanism(), friction_n=0.0, breakaway_n=0.0)
    rng = np.random.default_rng(3)
    u = 0.05 * rng.standard_normal(4000)
    y = vc.simulate_open_loop(mech, u, FS)
    Pd = control.c2d(P, 1 / FS, "zoh")
    yref = control.forced_response(Pd, U=u).outputs
    # semi-implicit Euler at h = 50 us on the 60 Hz / 0.5 Hz mechanics: O(h w) = 2 % errors
    err = np.std(y - np.asarray(yref).ravel()) / np.std(yref)
    assert err < 0.03


def test_saturation_is_exactly_0p2_volt():
    mech = vc.Mechanism()
    np.testing.assert_allclose(mech.u_limit_v, 0.2, rtol=0)
    u_big = np.full(2000, 7.0)
    y_big = vc.simulate_open_loop(mech, u_big, FS)
    y_lim = vc.simulate_open_loop(mech, np.full(2000, 0.2), FS)
    np.testing.assert_allclose(y_big, y_lim, rtol=0, atol=0)
    y_neg = vc.simulate_open_loop(mech, -u_big, FS)
    np.testing.assert_allclose(y_neg, -y_lim, rtol=0, atol=1e-15)
    y_below = vc.simulate_open_loop(mech, np.full(2000, 0.19), FS)
    assert np.max(np.abs(y_below)) < np.max(np.abs(y_lim))


def test_kernel_conventions_pure_step_and_determinism():
    mech = vc.Mechanism()
    dt = 1 / FS
    p = mech.params_array(dt)
    x0 = mech.initial_state()
    x0[1] = 1e-3
    x_copy = x0.copy()
    xn, yn = mk.mech_step(x0, 0.05, p, dt)
    np.testing.assert_allclose(x0, x_copy, rtol=0, atol=0)            # pure
    x1 = x0.copy()
    y1 = mk.mech_step_inplace(x1, 0.05, p, dt)
    np.testing.assert_allclose(x1, xn, rtol=0, atol=0)
    np.testing.assert_allclose(y1, yn, rtol=0, atol=0)
    np.testing.assert_allclose(mk.mech_output(x1, p), y1, rtol=0, atol=0)
    assert mk.state_size(p) == x0.size
    u = 0.1 * np.random.default_rng(0).standard_normal(3000)
    ya, xa = mk.mech_run(mech.initial_state(), u, p, dt)
    yb, xb = mk.mech_run(mech.initial_state(), u, p, dt)
    np.testing.assert_array_equal(ya, yb)
    np.testing.assert_allclose(ya[0], 0.0, atol=0)                    # y[k] before u[k]
    with pytest.raises(ValueError, match="dt"):
        mk.mech_step(x0, 0.0, p, 2 * dt)


def test_friction_force_bounded_and_finite_for_wild_inputs():
    mech = replace(vc.Mechanism(), u_limit_v=np.inf)
    dt = 1 / FS
    p = mech.params_array(dt)
    u = 50.0 * np.random.default_rng(1).standard_normal(5000)
    y, x = mk.mech_run(mech.initial_state(), u, p, dt)
    assert np.all(np.isfinite(y))
    # |sigma0 z| <= max g(v) = Fs: check along a run by stepping
    x = mech.initial_state()
    zmax = 0.0
    for uk in u[:2000]:
        mk.mech_step_inplace(x, uk, p, dt)
        zmax = max(zmax, abs(mech.presliding_n_per_m * x[2]))
    assert zmax <= mech.breakaway_n * (1 + 1e-12)


# ----------------------------------------------------------------------------- Fig. 7
@pytest.fixture(scope="module")
def fig7():
    mech = vc.Mechanism()
    rng = np.random.default_rng(2019)
    return {r: ident.identify_at_rms(mech, r, rng=rng) for r in (0.01, 0.05, 0.1, 0.2, 0.4, 0.6)}


def band(est, lo, hi, P=None):
    """Mean dB modulus over [lo, hi] (minus P if given) and its standard error (dB)."""
    k = (est.freq_hz >= lo) & (est.freq_hz <= hi)
    m = 20 * np.log10(np.abs(est.H[k]))
    if P is not None:
        m = m - mag_db(P, est.freq_hz[k])
    se = 8.686 * np.sqrt(np.mean(est.relative_std()[k] ** 2) / k.sum())
    return float(np.mean(m)), float(se)


def test_mid_range_matches_P(fig7, P):
    # 0.4-0.6 Vrms: "within a few dB of each other", "very nearly linear": within 1.5 dB of P
    for r in (0.4, 0.6):
        for lo, hi in [(4, 8), (16, 24), (35, 45), (70, 90), (150, 250)]:
            d, se = band(fig7[r], lo, hi, P)
            assert 3 * se < 0.75
            assert abs(d) < 1.5, (r, lo, d)
    d4, _ = band(fig7[0.4], 16, 24)
    d6, _ = band(fig7[0.6], 16, 24)
    assert abs(d4 - d6) < 1.0


def test_low_mid_inputs_are_a_gain_shift(fig7, P):
    # 0.05-0.20 Vrms: reduced modulus below 200 Hz, roughly a gain shift with the same slope
    prev = 0.0
    for r in (0.2, 0.1, 0.05):
        ds = [band(fig7[r], lo, hi, P) for lo, hi in [(4, 8), (10, 14), (18, 24)]]
        shift = np.mean([d for d, _ in ds])
        assert -8.0 < shift < -0.8 and shift < prev      # a few dB, growing as rms falls
        spread = max(d for d, _ in ds) - min(d for d, _ in ds)
        assert spread < 1.5                              # same slope, 4-24 Hz
        assert max(se for _, se in ds) < 0.3
        prev = shift
    d_hi, _ = band(fig7[0.1], 300, 600, P)
    assert abs(d_hi) < 1.0                              # converge above 200 Hz


def test_quiet_input_is_zero_slope_and_low(fig7, P):
    est = fig7[0.01]
    k = (est.freq_hz >= 10) & (est.freq_hz <= 50)
    m = 20 * np.log10(np.abs(est.H[k]))
    slope = np.polyfit(np.log2(est.freq_hz[k]), m, 1)[0]
    slope_P = np.polyfit(np.log2(est.freq_hz[k]), mag_db(P, est.freq_hz[k]), 1)[0]
    assert abs(slope) < 2.5 and slope_P < -6.0
    d01, se = band(est, 16, 24, P)
    d1, _ = band(fig7[0.1], 16, 24, P)
    d5, _ = band(fig7[0.6], 16, 24, P)
    assert d01 < d1 - 8.0 < d5 - 8.0 and 3 * se < 1.0
    # pre-sliding: close to the linear model with the friction spring, over 10-50 Hz
    d_pre, _ = band(est, 10, 50, vc.Mechanism().presliding_plant())
    assert abs(d_pre) < 6.0


def test_choose_eps1_reproduces_default():
    e = ident.choose_eps1(vc.Mechanism(), rng=0)
    np.testing.assert_allclose(e, vc.DEFAULT_EPS1_V, rtol=0.15)
    assert vc.DEFAULT_EPS1_V < 0.2
    np.testing.assert_allclose(vc.InputDomains().eps1, vc.DEFAULT_EPS1_V, rtol=0)


def test_diminishing_models_are_ordered():
    dm = ident.fit_diminishing_models(vc.Mechanism(), rng=5, duration_s=4.0)
    assert len(dm.models) == 4
    mags = [mag_db(Pi, [2.0, 10.0, 40.0]) for Pi in dm.models]
    for a, b in zip(mags[:-1], mags[1:], strict=True):
        assert np.all(a > b)                 # |P1| > |P2| > |P3| > |P4| over the control band
    assert all(g < 0 for g in dm.gain_db)
    assert dm.residual_db[0] < 1.0
    with pytest.raises(ValueError, match="decreasing"):
        ident.fit_diminishing_models(vc.Mechanism(), rng=0, rms_v=(0.05, 0.1))


# ----------------------------------------------------------------------------- domains, levels
def test_input_domains_classify():
    d = vc.InputDomains(0.05, 0.2)
    np.testing.assert_array_equal(d.classify([0.0, 0.05, 0.0501, -0.2, 0.2001, -3.0]),
                                  [1, 1, 2, 2, 3, 3])
    np.testing.assert_allclose(d.fractions([0.0, 0.1, 0.3, 0.4]), [0.25, 0.25, 0.5], rtol=0)
    with pytest.raises(ValueError, match="eps1"):
        vc.InputDomains(0.3, 0.2)
    with pytest.raises(ValueError, match="act"):
        vc.InputDomains(0.01, -1.0)


def test_disturbance_levels_generate_the_stated_domains(P):
    # §6.1, through the linear loop of P and the §6.4 C(s) at 5 kHz: u = -T/(1+T) d
    C = nyquist_stable_controller(P)
    Pd, Cd = control.c2d(P, 1 / FS, "zoh"), control.c2d(C, 1 / FS, "tustin")
    Gud = -control.feedback(Pd * Cd, 1)
    dom = vc.InputDomains()
    rng = np.random.default_rng(7)
    frac = {}
    for lev in range(5):
        d = vc.disturbance(lev, 20000, FS, rng)
        u = np.asarray(control.forced_response(Gud, U=d).outputs).ravel()[2000:]
        frac[lev] = dom.fractions(u)
    assert frac[0][0] > 0.999 and frac[1][0] > 0.99         # U1
    assert frac[2][0] > 0.5 and frac[2][1] > 0.1            # U1 and U2
    assert frac[3][1] > 0.5                                 # principally U2
    assert frac[4][2] > 0.15                                # frequently beyond +-0.2 V
    assert np.all(np.diff(vc.DISTURBANCE_LEVELS_VRMS) > 0)


def test_disturbance_scaling_and_errors():
    np.testing.assert_allclose(vc.disturbance_rms(3, fs=20000.0), 0.6, rtol=1e-12)
    d1 = vc.disturbance(1, 100, FS, 4)
    d2 = vc.disturbance(1, 100, FS, np.random.default_rng(4))
    np.testing.assert_array_equal(d1, d2)
    with pytest.raises(ValueError, match="level=5"):
        vc.disturbance_rms(5)
    with pytest.raises(TypeError, match="level"):
        vc.disturbance_rms(1.0)
    with pytest.raises(ValueError, match="n=-1"):
        vc.disturbance(1, -1, FS, 0)
    with pytest.raises(TypeError, match="rng"):
        vc.disturbance(1, 10, FS, None)


@pytest.mark.parametrize("kwargs, match", [
    (dict(rms_v=0.0), "rms_v=0.0"),
    (dict(rms_v=-0.1), "rms_v=-0.1"),
    (dict(rms_v=0.1, fs=-1.0), "fs=-1.0"),
    (dict(rms_v=0.1, duration_s=0.0), "duration_s=0.0"),
])
def test_identify_rejects_bad_values(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ident.identify_at_rms(vc.Mechanism(), rng=0, **kwargs)


def test_mechanism_validation():
    with pytest.raises(ValueError, match="mass_kg=-1"):
        vc.Mechanism(mass_kg=-1.0)
    with pytest.raises(ValueError, match="friction_n=-0.1"):
        vc.Mechanism(friction_n=-0.1)
    with pytest.raises(ValueError, match="breakaway_n"):
        vc.Mechanism(friction_n=0.1, breakaway_n=0.05)
    with pytest.raises(ValueError, match="dt"):
        vc.Mechanism().params_array(0.0)
    with pytest.raises(ValueError, match="one-dimensional"):
        vc.simulate_open_loop(vc.Mechanism(), np.zeros((2, 3)), FS)
    with pytest.raises(TypeError, match="Mechanism"):
        vc.simulate_open_loop(vc.surrogate_plant(), np.zeros(3), FS)


# ----------------------------------------------------------------------------- modulus_shape
def _exact_estimate(sys, f, coherence=0.99, n_avg=10.0):
    from ndclab.linear.frf import FrfEstimate

    H = np.asarray(sys(1j * TWO_PI * f)).ravel()
    return FrfEstimate(f, H, np.full(f.shape, coherence), n_avg)


def test_modulus_shape_closed_forms():
    f = np.arange(0.0, 1001.0, 2.0)
    s = control.tf("s")
    ref = 100.0 / (s / (TWO_PI * 0.5) + 1)            # first order from 0.5 Hz
    est = _exact_estimate(ref * 0.5, f)               # -6.02 dB gain shift, same shape
    sh = ident.modulus_shape(est, ref)
    np.testing.assert_allclose(sh.deficit_db, 20 * np.log10(2.0), atol=1e-9)   # exact
    np.testing.assert_allclose(sh.hf_deficit_db, 20 * np.log10(2.0), atol=1e-9)
    # first order well above its pole: -20 log10(2) dB/oct, within the (0.5/10)^2 bend
    np.testing.assert_allclose(sh.slope_db_per_oct, -6.0206, atol=0.02)
    # Bendat & Piersol 9.90 at coherence 0.99, 10 averages, over the 5 bins of 16-24 Hz
    se_bin = 20 / np.log(10) * np.sqrt(0.01 / (2 * 10 * 0.99))
    np.testing.assert_allclose(sh.deficit_se_db, se_bin / np.sqrt(5), rtol=1e-12)
    # an FrfEstimate reference on the same grid gives the same numbers
    sh2 = ident.modulus_shape(est, _exact_estimate(ref, f))
    np.testing.assert_allclose(sh2.deficit_db, sh.deficit_db, rtol=1e-12)
    flat = ident.modulus_shape(_exact_estimate(control.tf([3.0], [1.0]), f), ref)
    np.testing.assert_allclose(flat.slope_db_per_oct, 0.0, atol=1e-9)


def test_modulus_shape_errors():
    f = np.arange(0.0, 1001.0, 2.0)
    est = _exact_estimate(control.tf([1.0], [1.0, 1.0]), f)
    with pytest.raises(TypeError, match="est must be an FrfEstimate"):
        ident.modulus_shape(np.ones(3), vc.surrogate_plant())
    with pytest.raises(TypeError, match="reference must be"):
        ident.modulus_shape(est, 3.0)
    with pytest.raises(ValueError, match="frequency grid"):
        ident.modulus_shape(est, _exact_estimate(control.tf([1.0], [1.0]), f[:-1]))
    with pytest.raises(ValueError, match="fewer than two"):
        ident.modulus_shape(est, vc.surrogate_plant(), deficit_band=(16.5, 17.5))
    with pytest.raises(ValueError, match="slope_band"):
        ident.modulus_shape(est, vc.surrogate_plant(), slope_band=(50.0, 10.0))
