"""Tests of ndclab.nonlinear.descfcn.GainTableNonlinearity."""

import control as ct
import numpy as np
import pytest

from ndclab.nonlinear.descfcn import (
    DeadZoneNonlinearity,
    GainTableNonlinearity,
    predict_limit_cycles,
)


def test_gain_table_interpolates_in_log_amplitude():
    F = GainTableNonlinearity([0.01, 0.1, 1.0], [0.1, 0.5, 1.0])
    # geometric mean of 0.01 and 0.1 is halfway in log A: (0.1 + 0.5) / 2
    np.testing.assert_allclose(F.describing_function(np.sqrt(1e-3)), 0.3, rtol=1e-12)
    np.testing.assert_allclose(F.describing_function(0.1), 0.5, rtol=1e-12)
    # held constant outside the table
    np.testing.assert_allclose([F.describing_function(1e-6), F.describing_function(10.0)],
                               [0.1, 1.0], rtol=0)
    np.testing.assert_allclose(F(-0.1), -0.05, rtol=1e-12)


def test_gain_table_used_by_python_control():
    F = GainTableNonlinearity([0.01, 1.0], [0.2, 1.0])
    A = np.array([0.01, 0.1, 1.0])
    np.testing.assert_allclose(ct.describing_function(F, A), [0.2, 0.6, 1.0], rtol=1e-12)


def test_gain_table_limit_cycle_closed_form():
    # G = 8/(s+1)^3... crosses the negative real axis at w = sqrt(3) with |G| = 1
    # for 8/((s+1)^3): |G(j sqrt3)| = 8/8 = 1, so N(A) = 1 there; a table rising from 0.5 to 2
    # (linear in log A between 0.1 and 10) reaches 1 at log A = log(0.1) + (1-0.5)/1.5 log(100).
    G = ct.tf([8.0], [1.0, 3.0, 3.0, 1.0])
    F = GainTableNonlinearity([0.1, 10.0], [0.5, 2.0])
    r = predict_limit_cycles(G, F, np.geomspace(0.1, 10.0, 60))
    A_ref = np.exp(np.log(0.1) + (0.5 / 1.5) * np.log(100.0))
    np.testing.assert_allclose(r.frequencies, [np.sqrt(3.0)], rtol=1e-4)
    np.testing.assert_allclose(r.amplitudes, [A_ref], rtol=1e-3)


def test_gain_table_complex_gains():
    # gain 0.1 at 90 deg and 1 at 0 deg: halfway in log A gives (0.1j + 1) / 2
    F = GainTableNonlinearity([0.01, 1.0], [0.1j, 1.0])
    np.testing.assert_allclose(F.describing_function(0.1), 0.5 + 0.05j, rtol=1e-12)
    np.testing.assert_allclose(ct.describing_function(F, [0.01, 1.0]), [0.1j, 1.0], rtol=1e-12)
    # N(A) = m(A) exp(j 30 deg), m from 1 to 5 linear in log A over 0.1..10, with
    # G = 8/(s+1)^3: arg G = -210 deg at w = tan(70 deg), where m = 1/|G| = (1+w^2)^1.5/8.
    phi = np.exp(1j * np.pi / 6)
    F2 = GainTableNonlinearity([0.1, 10.0], [1.0 * phi, 5.0 * phi])
    r = predict_limit_cycles(ct.tf([8.0], [1.0, 3.0, 3.0, 1.0]), F2, np.geomspace(0.1, 10.0, 80))
    w_ref = np.tan(np.radians(70.0))
    m_ref = (1 + w_ref**2) ** 1.5 / 8.0
    A_ref = np.exp(np.log(0.1) + (m_ref - 1.0) / 4.0 * np.log(100.0))
    np.testing.assert_allclose(r.frequencies, [w_ref], rtol=1e-4)
    np.testing.assert_allclose(r.amplitudes, [A_ref], rtol=1e-3)


@pytest.mark.parametrize("amps, gains, match", [
    ([0.1], [1.0], "amplitudes"),
    ([0.1, 0.05], [1.0, 1.0], "amplitudes"),
    ([0.0, 0.1], [1.0, 1.0], "amplitudes"),
    ([0.1, 1.0], [1.0], "gains"),
    ([0.1, 1.0], [1.0, -1.0], "gains"),
    ([0.1, 1.0], [1.0, np.nan], "gains"),
    ([0.1, 1.0], ["a", "b"], "gains"),
])
def test_gain_table_rejects_bad_tables(amps, gains, match):
    with pytest.raises(ValueError, match=match):
        GainTableNonlinearity(amps, gains)


def test_gain_table_rejects_negative_amplitude():
    with pytest.raises(ValueError, match="A="):
        GainTableNonlinearity([0.1, 1.0], [0.5, 1.0]).describing_function(-1.0)


def test_dead_zone_amplitudes_inside_the_zone_predict_nothing_quickly():
    """Issue #15 item 8: amplitudes below the dead zone's width gave 19,168 NaN of 19,169
    points after 163 s. Inside the zone N(A) = 0: no limit cycle, and an answer at once."""
    import time
    import warnings

    G = ct.tf([8], [1, 2, 2, 1])
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = predict_limit_cycles(G, DeadZoneNonlinearity(1.0), np.linspace(0.1, 0.9, 40))
    assert r.amplitudes.size == 0 and r.response is None
    assert time.perf_counter() - t0 < 5.0
    # amplitudes across the zone: only those outside it are analysed
    r2 = predict_limit_cycles(G, DeadZoneNonlinearity(0.5), np.linspace(0.1, 6.0, 60))
    assert np.all(r2.amplitudes > 0.5)


def _df_by_quadrature(f, A, n=20000):
    """First-harmonic gain of y = f(x) for x = A sin(theta): (1/(pi A)) int f sin d(theta)."""
    th = (np.arange(n) + 0.5) * (2 * np.pi / n)
    return float(np.sum(f(A * np.sin(th)) * np.sin(th)) * (2 * np.pi / n) / (np.pi * A))


def test_describing_functions_of_any_slope_match_quadrature():
    """Issue #15 item 12: saturation and dead zone of any slope, and Coulomb friction, against
    the first-harmonic integral computed numerically (midpoint rule, 20,000 points)."""
    from ndclab.nonlinear.descfcn import coulomb_df, deadzone_df, saturation_df

    k, a, d, F = 2.5, 1.5, 0.7, 0.4
    for A in (0.3, 1.0, 2.5, 10.0):
        sat = _df_by_quadrature(lambda x: np.clip(k * x, -a, a), A)
        dz = _df_by_quadrature(lambda x: k * np.sign(x) * np.maximum(np.abs(x) - d, 0), A)
        cou = _df_by_quadrature(lambda x: F * np.sign(x), A)
        np.testing.assert_allclose(saturation_df(A, a, slope=k), sat, rtol=1e-6)
        np.testing.assert_allclose(deadzone_df(A, d, slope=k), dz, rtol=1e-6, atol=1e-12)
        np.testing.assert_allclose(coulomb_df(A, F), cou, rtol=1e-6)
    with pytest.raises(ValueError, match="slope=-1"):
        saturation_df(1.0, 1.0, slope=-1.0)
    with pytest.raises(ValueError, match="force=0"):
        coulomb_df(1.0, 0.0)
    with pytest.raises(ValueError, match="amplitude="):
        coulomb_df([1.0, np.nan], 1.0)
