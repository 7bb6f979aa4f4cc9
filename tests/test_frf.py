"""Tests for ndclab.linear.frf: H1 estimation, sweep FRF, rational fit."""

import control
import numpy as np
import pytest
from scipy import signal

from ndclab.linear.frf import FrfEstimate, antiresonance_hz, estimate_frf, fit_tf, sweep_frf

# ECP manual §6.1i Question B / Appendix A.1i: Plant #2 parameters.
J1, J2, C1, C2, K1, KHW = 0.0108, 0.0103, 0.007, 0.001, 1.37, 17.4


def plant2_polys():
    """Plant #2 (§6.1i): D(s), khw N1(s) (θ1/u), khw N2(s) (θ2/u)."""
    D = np.polymul([1.0, 0.0], [J1 * J2, C1 * J2 + C2 * J1, K1 * (J1 + J2) + C1 * C2,
                                K1 * (C1 + C2)])
    N1 = KHW * np.array([J2, C2, K1])
    N2 = np.array([KHW * K1])
    return D, N1, N2


def second_order_dt(fn, zeta, fs):
    g = control.tf([(2 * np.pi * fn) ** 2], [1, 2 * zeta * 2 * np.pi * fn, (2 * np.pi * fn) ** 2])
    gd = control.c2d(g, 1 / fs, "zoh")
    return (gd, *lfilter_coeffs(gd))


def lfilter_coeffs(gd):
    """(b, a) for scipy.signal.lfilter: pad b on the left so both are in powers of 1/z."""
    b, a = np.ravel(gd.num[0][0]), np.ravel(gd.den[0][0])
    return np.concatenate([np.zeros(a.size - b.size), b]), a


def test_estimate_frf_white_noise_within_statistical_error():
    fs = 200.0
    gd, b, a = second_order_dt(5.0, 0.3, fs)
    rng = np.random.default_rng(1)
    n = 2**14
    u = rng.standard_normal(n)
    sigma_n = 0.1
    y = signal.lfilter(b, a, u) + sigma_n * rng.standard_normal(n)
    est = estimate_frf(u, y, fs, nperseg=1024)
    assert est.n_averages == 31
    H_true = gd(np.exp(2j * np.pi * est.freq_hz / fs))
    # Exact coherence for white u (unit variance) and white output noise.
    g2 = np.abs(H_true) ** 2 / (np.abs(H_true) ** 2 + sigma_n**2)
    band = (g2 > 0.5) & (est.freq_hz > 0)
    assert np.count_nonzero(band) > 50
    # H1 random error of |H| (Bendat & Piersol eq. 9.90): rel. std = sqrt((1-γ²)/(2 n_avg γ²)).
    # Half-overlapping Hann segments are slightly correlated (Welch: variance x ~1.06), so the
    # normalised error z has mean square ~1; every bin within 5 sigma (P ~ 1e-6 per bin).
    z = (np.abs(est.H[band]) / np.abs(H_true[band]) - 1) / est.relative_std()[band]
    assert np.max(np.abs(z)) < 5.0
    assert 0.5 < np.mean(z**2) < 2.0
    # Phase: std ~ the same relative std (radians), also within 5 sigma.
    dphi = np.angle(est.H[band] / H_true[band])
    assert np.max(np.abs(dphi) / est.relative_std()[band]) < 5.0
    # Coherence estimate (Bendat & Piersol eq. 9.73): std ~ sqrt(2) γ (1-γ²)/sqrt(n_avg),
    # bias ~ (1-γ²)²/n_avg, plus window leakage near the resonance, which lowers γ² by about
    # τ/T (impulse-response decay τ = 1/(ζωn) = 0.106 s over segment length T = 5.12 s).
    gam = np.sqrt(g2[band])
    n_avg = est.n_averages
    leak = 1 / (0.3 * 2 * np.pi * 5.0) / (1024 / fs)
    bound = (5 * np.sqrt(2) * gam * (1 - gam**2) / np.sqrt(n_avg) + (1 - gam**2) ** 2 / n_avg
             + leak)
    assert np.all(np.abs(est.coherence[band] - g2[band]) <= bound)


def test_estimate_frf_noise_free_coherence_and_gain():
    fs = 100.0
    rng = np.random.default_rng(2)
    u = rng.standard_normal(4096)
    est = estimate_frf(u, np.vstack([2.0 * u, -0.5 * u]), fs)
    np.testing.assert_allclose(est.H[0], 2.0, rtol=1e-12)
    np.testing.assert_allclose(est.H[1], -0.5, rtol=1e-12)
    np.testing.assert_allclose(est.coherence, 1.0, rtol=1e-9)
    np.testing.assert_allclose(est.relative_std(), 0.0, atol=1e-4)


def test_to_frd_uses_rad_per_s():
    fs = 100.0
    rng = np.random.default_rng(3)
    u = rng.standard_normal(2048)
    est = estimate_frf(u, 3.0 * u, fs, nperseg=256)
    frd = est.to_frd()
    np.testing.assert_allclose(frd.omega, 2 * np.pi * est.freq_hz[1:], rtol=1e-12)
    np.testing.assert_allclose(np.squeeze(frd.frdata), 3.0, rtol=1e-12)
    mimo = estimate_frf(u, np.vstack([u, -2.0 * u]), fs, nperseg=256).to_frd()
    assert (mimo.noutputs, mimo.ninputs) == (2, 1)
    np.testing.assert_allclose(mimo.frdata[1, 0], -2.0, rtol=1e-12)


def sweep_record(gd, b, a, fs, f0, f1, t_sweep, t_tail):
    t = np.arange(0, t_sweep + t_tail, 1 / fs)
    u = np.where(t <= t_sweep, signal.chirp(t, f0, t_sweep, f1, method="logarithmic"), 0.0)
    return t, u, signal.lfilter(b, a, u)


def test_sweep_frf_exact_for_decayed_record():
    # Lightly damped mode like the Model 205 (ζ = 0.02 at 2.5 Hz); quiet tail of 20 s >>
    # 1/(ζωn) = 3.2 s, so the record is one complete input/output pair up to the residue
    # exp(-20/3.2) = 1.9e-3 left at its end.
    fs = 100.0
    gd, b, a = second_order_dt(2.5, 0.02, fs)
    t, u, y = sweep_record(gd, b, a, fs, 0.5, 10.0, 60.0, 20.0)
    est = sweep_frf(t, u, y, 0.8, 8.0)
    H_true = gd(np.exp(2j * np.pi * est.freq_hz / fs))
    np.testing.assert_allclose(est.H, H_true, rtol=2e-3)
    np.testing.assert_allclose(est.coherence, 1.0, rtol=1e-9)  # one record, no smoothing
    # Welch H1 with short segments is biased low at the resonance (the justification).
    h1 = estimate_frf(u, y, fs, nperseg=512)
    k = np.argmin(np.abs(h1.freq_hz - 2.5))
    assert abs(h1.H[k]) < 0.8 * abs(gd(np.exp(2j * np.pi * h1.freq_hz[k] / fs)))


def test_sweep_frf_rigid_body_plant2_with_differentiation():
    # θ1/u of Plant #2 has an integrator: the disk ends displaced, so the position ratio
    # leaks; the velocity rings down (rigid-body time constant (J1+J2)/(c1+c2) = 2.6 s,
    # tail 60 s), so differentiate=True is exact up to the residue left at the end of the
    # record, exp(-0.183 * 60) = 1.7e-5 for the slowest-decaying (resonant) pole.
    fs = 50.0
    D, N1, _ = plant2_polys()
    gd = control.c2d(control.tf(N1, D), 1 / fs, "zoh")
    b, a = lfilter_coeffs(gd)
    t, u, y = sweep_record(gd, b, a, fs, 0.5, 5.0, 120.0, 60.0)
    est = sweep_frf(t, u, y, 1.0, 4.0, differentiate=True)
    H_true = gd(np.exp(2j * np.pi * est.freq_hz / fs))
    np.testing.assert_allclose(est.H, H_true, rtol=1e-4)
    raw = sweep_frf(t, u, y, 1.0, 4.0)
    assert np.median(np.abs(raw.H / H_true - 1)) > 0.01  # why the option exists
    # Anti-resonance of θ1/u: sqrt(k1/J2) ≈ 11.53 rad/s (zeros of J2 s² + c2 s + k1),
    # to a tenth of the bin spacing.
    f_zero = np.abs(np.roots([J2, C2, K1])[0]) / (2 * np.pi)
    df = est.freq_hz[1] - est.freq_hz[0]
    assert abs(antiresonance_hz(est, 1.2, 2.4) - f_zero) < 0.1 * df
    smooth = sweep_frf(t, u, y, 1.0, 4.0, smooth_bins=3, differentiate=True)
    assert smooth.n_averages == 3
    assert np.all((smooth.coherence >= 0) & (smooth.coherence <= 1.0))


@pytest.mark.parametrize("which", ["N1", "N2"])
def test_fit_tf_recovers_plant2_poles(which):
    D, N1, N2 = plant2_polys()
    N, nz = (N1, 2) if which == "N1" else (N2, 0)
    G = control.tf(N, D)
    f = np.logspace(np.log10(0.05), np.log10(20.0), 400)
    fit = fit_tf(f, G(2j * np.pi * f), n_poles=3, n_zeros=nz, n_integrators=1)
    true_p = np.sort_complex(np.roots(D))
    got_p = np.sort_complex(fit.poles)
    nonzero = np.abs(true_p) > 0
    np.testing.assert_allclose(got_p[nonzero], true_p[nonzero], rtol=1e-6)
    np.testing.assert_allclose(got_p[~nonzero], 0.0, atol=0.0)
    if nz:
        np.testing.assert_allclose(np.sort_complex(fit.zeros), np.sort_complex(np.roots(N)),
                                   rtol=1e-6)
    np.testing.assert_allclose(fit.gain, N[0] / D[0], rtol=1e-6)
    np.testing.assert_allclose(fit.poles_hz, fit.poles / (2 * np.pi), rtol=1e-15)
    assert fit.rms_error_db < 1e-6
    np.testing.assert_allclose(fit.tf(2j * np.pi * f), G(2j * np.pi * f), rtol=1e-6)


def test_fit_tf_finds_integrator_without_being_told():
    D, N1, _ = plant2_polys()
    G = control.tf(N1, D)
    f = np.logspace(np.log10(0.05), np.log10(20.0), 400)
    fit = fit_tf(f, G(2j * np.pi * f), n_poles=4, n_zeros=2)
    p = np.sort_complex(fit.poles)
    true_p = np.sort_complex(np.roots(D))
    np.testing.assert_allclose(p, true_p, atol=1e-6 * np.max(np.abs(true_p)))


def test_fit_tf_on_estimated_frf():
    # Pipeline: white noise -> H1 -> continuous rational fit; noise-free output, so only
    # leakage bias and the ZOH half-sample delay (ωT/2 = 0.016 rad at 5 Hz, fs = 1 kHz).
    fs = 1000.0
    gd, b, a = second_order_dt(5.0, 0.3, fs)
    rng = np.random.default_rng(4)
    u = rng.standard_normal(2**16)
    est = estimate_frf(u, signal.lfilter(b, a, u), fs, nperseg=8192)
    band = (est.freq_hz > 0.5) & (est.freq_hz < 20)
    fit = fit_tf(est.freq_hz[band], est.H[band], n_poles=2, n_zeros=0)
    wn = np.abs(fit.poles)
    np.testing.assert_allclose(wn, 2 * np.pi * 5.0, rtol=0.01)
    np.testing.assert_allclose(-fit.poles.real / wn, 0.3, rtol=0.05)


def test_frf_plot_returns_axes():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = np.linspace(0, 10, 11)
    est = FrfEstimate(f, np.ones(11, complex), np.ones(11), 1.0)
    fig, axes = plt.subplots(2, 1)
    assert est.plot(axes) is axes
    plt.close(fig)


def test_errors():
    u = np.zeros(100)
    u[::3] = 1.0
    with pytest.raises(ValueError, match="fs="):
        estimate_frf(u, u, 0.0)
    with pytest.raises(ValueError, match="y must have shape"):
        estimate_frf(u, u[:-1], 10.0)
    with pytest.raises(ValueError, match="u must be one-dimensional"):
        estimate_frf(np.ones((2, 100)), u, 10.0)
    with pytest.raises(ValueError, match="nperseg="):
        estimate_frf(u, u, 10.0, nperseg=200)
    with pytest.raises(ValueError, match="noverlap="):
        estimate_frf(u, u, 10.0, nperseg=32, noverlap=32)
    with pytest.raises(ValueError, match="at least 16"):
        estimate_frf(u[:10], u[:10], 10.0)
    with pytest.raises(ValueError, match="finite"):
        estimate_frf(np.full(100, np.nan), u, 10.0)
    t = np.arange(100) * 0.1
    with pytest.raises(ValueError, match="f0="):
        sweep_frf(t, u, u, 2.0, 1.0)
    with pytest.raises(ValueError, match="t and u"):
        sweep_frf(t[:-1], u, u, 1.0, 2.0)
    with pytest.raises(ValueError, match="uniformly"):
        sweep_frf(t**2, u, u, 1.0, 2.0)
    with pytest.raises(ValueError, match="smooth_bins="):
        sweep_frf(t, u, u, 1.0, 2.0, smooth_bins=2)
    f = np.linspace(1, 10, 20)
    H = 1 / (1j * f + 1)
    with pytest.raises(ValueError, match="n_poles="):
        fit_tf(f, H, 0, 0)
    with pytest.raises(ValueError, match="n_zeros="):
        fit_tf(f, H, 1, 2)
    with pytest.raises(ValueError, match="n_integrators="):
        fit_tf(f, H, 1, 0, n_integrators=-1)
    with pytest.raises(ValueError, match="n_iter="):
        fit_tf(f, H, 1, 0, n_iter=0)
    with pytest.raises(ValueError, match="freq_hz and H"):
        fit_tf(f[:-1], H, 1, 0)
    with pytest.raises(ValueError, match="freq_hz must be positive"):
        fit_tf(f - 5, H, 1, 0)
    with pytest.raises(ValueError, match="H must be finite"):
        fit_tf(f, 0 * H, 1, 0)
    with pytest.raises(ValueError, match="too few"):
        fit_tf(f[:3], H[:3], 4, 3)
    with pytest.raises(ValueError, match="weights"):
        fit_tf(f, H, 1, 0, weights=-np.ones(20))
    with pytest.raises(ValueError, match="at least 3"):
        antiresonance_hz(FrfEstimate(f, H, np.ones(20), 1.0), 1.0, 1.2)


def test_antiresonance_refines_between_bins():
    # |H|² = (1 - (f/fz)²)² + (εf)² has its minimum at f² = fz² (1 - ε² fz²/2); the coarse
    # grid (0.1 Hz) misses it by up to 0.05 Hz; |H|² is exactly quadratic in f², so the
    # parabola in f² recovers it to rounding error.
    fz, eps = 1.8337, 0.01
    f = np.arange(0.5, 3.0, 0.1)
    est = FrfEstimate(f, (1 - (f / fz) ** 2) + 1j * eps * f, np.ones_like(f), 1.0)
    f_min = fz * np.sqrt(1 - eps**2 * fz**2 / 2)
    np.testing.assert_allclose(antiresonance_hz(est, 1.0, 2.5), f_min, rtol=1e-9)


def test_fit_tf_sk_iteration_on_noisy_data():
    # 2 % complex relative noise on a 3-pole, 1-zero response: Levy's one-shot linearised
    # fit (n_iter=1) weights the error by |D| and is poor; the SK iteration removes that
    # weighting, so its relative error drops to the noise level σ sqrt(1 - n_par/(2 n)).
    G = control.tf([2.0, 10.0], [1.0, 0.4, 25.0]) * control.tf([1.0], [1 / 50, 1.0])
    f = np.logspace(-1, 1.5, 200)
    rng = np.random.default_rng(5)
    sigma = 0.02
    noise = sigma * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)) / np.sqrt(2)
    H = G(2j * np.pi * f) * (1 + noise)
    levy = fit_tf(f, H, 3, 1, n_iter=1)
    fit = fit_tf(f, H, 3, 1)
    assert 2 < fit.n_iter < 30  # converged before the cap
    assert levy.rel_rms_error > 5 * sigma
    assert fit.rel_rms_error < 1.1 * sigma
    # The converged fit is no worse than stopping after three iterations.
    assert fit.rel_rms_error <= fit_tf(f, H, 3, 1, n_iter=3).rel_rms_error * (1 + 1e-9)
    true_p = np.sort_complex(G.poles())
    np.testing.assert_allclose(np.sort_complex(fit.poles), true_p, rtol=0.01)


def test_fit_tf_refuses_non_integer_orders_and_infinite_weights():
    f = np.logspace(-1, 1, 50)
    H = control.tf([1.0], [1.0, 1.0])(2j * np.pi * f)
    with pytest.raises(TypeError, match="n_poles=1.5"):
        fit_tf(f, H, n_poles=1.5, n_zeros=0)
    with pytest.raises(TypeError, match="n_zeros=True"):
        fit_tf(f, H, n_poles=1, n_zeros=True)
    w = np.ones_like(f)
    w[3] = np.inf
    with pytest.raises(ValueError, match="weights must be finite"):
        fit_tf(f, H, n_poles=1, n_zeros=0, weights=w)


def test_fit_tf_warns_on_an_unstable_pole_and_can_fit_stable():
    # Data of 2/(s - 1): an exact fit has the pole at +1 rad/s. The stable fit reflects it to
    # -1, where |2/(jw + 1)| = |2/(jw - 1)|: the magnitude fit stays exact (0 dB error).
    f = np.logspace(-2, 1, 60)
    H = control.tf([2.0], [1.0, -1.0])(2j * np.pi * f)
    with pytest.warns(UserWarning, match="right half plane"):
        fit = fit_tf(f, H, n_poles=1, n_zeros=0)
    np.testing.assert_allclose(fit.poles, [1.0], rtol=1e-9)
    sfit = fit_tf(f, H, n_poles=1, n_zeros=0, stable=True)
    np.testing.assert_allclose(sfit.poles, [-1.0], rtol=1e-9)
    assert sfit.rms_error_db < 1e-9
