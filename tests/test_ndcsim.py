"""Tests for nonlinear.ndcsim: the sampled NDC loop, its python-control reference, limit cycles."""

import control as ct
import matplotlib.pyplot as plt
import numpy as np
import pytest

from ndclab.nonlinear import architectures as ndc
from ndclab.nonlinear import limitcycle, ndcref, ndcsim
from ndclab.nonlinear import ndcdesign as nd
from ndclab.nonlinear.architectures import U3NDC, U1Path
from ndclab.obrien2019 import paper

s = ct.tf("s")
LIMS4 = [0.014, 0.012, 0.005, 0.003]
FS = 5000.0


def _hz(f):
    return 2 * np.pi * f


def _scaled(arch, factor):
    """Same linear parts, limits x factor (factor large: every nonlinearity stays linear)."""
    u3 = U3NDC(arch.u3.TNDC3, arch.u3.B3 * factor)
    return ndc.PLRQC(arch.C, u3, tuple(U1Path(p.N, p.limit * factor) for p in arch.paths))


@pytest.mark.parametrize("name, d_rms", [("gd", 0.3), ("q", 0.3), ("q", 0.004)])
def test_matches_python_control_nlsys(ndc_loop, name, d_rms):
    """numba loop == python-control input_output_response of the same sampled loop."""
    d = d_rms * np.random.default_rng(3).standard_normal(1200)
    r = ndcsim.simulate(ndc_loop[name], ndc_loop["P"], d=d)
    y_ref, u_ref = ndcref.reference_simulation(ndc_loop[name], ndc_loop["P"], d)
    if d_rms > 0.1:  # the saturations are really exercised
        assert np.max(np.abs(r.u)) > 0.2
        assert np.max(np.abs(r.b[-1])) == pytest.approx(0.2)
    np.testing.assert_allclose(r.y, y_ref, rtol=0, atol=1e-9 * max(1, np.abs(y_ref).max()))
    np.testing.assert_allclose(r.u, u_ref, rtol=0, atol=1e-9 * max(1, np.abs(u_ref).max()))


def _discrete_closed_loop(arch, P, gains, Ts):
    """python-control LTI d -> u: u = -C P (k0 u + d) - sum k_i N_i u - (1 - k3) T3 u."""
    Cd = ct.c2d(arch.C, Ts, "tustin")
    Pd = ct.c2d(P, Ts, "zoh")
    T3d = ct.c2d(arch.u3.TNDC3, Ts, "tustin")
    k = np.asarray(gains, float)
    X = (1 - k[-1]) * T3d + k[0] * (Cd * Pd)
    for ki, p in zip(k[1:-1], arch.paths, strict=True):
        X = X + ki * ct.c2d(p.N, Ts, "tustin")
    return -(ct.feedback(ct.ss([], [], [], [[1.0]], Ts), X) * (Cd * Pd))


@pytest.mark.parametrize("gains", [[1.0] * 6, [0.33, 0.999, 0.95, 0.9, 0.84, 0.999],
                                   [0.7, 0.2, 0.0, 1.0, 0.5, 0.3]])
def test_linear_case_matches_lti_forced_response(ndc_loop, gains):
    arch = _scaled(ndc_loop["q"], 1e4)
    d = 0.01 * np.random.default_rng(5).standard_normal(3000)
    r = ndcsim.simulate(arch, ndc_loop["P"], d=d, gains=gains)
    H = _discrete_closed_loop(arch, ndc_loop["P"], gains, 1 / FS)
    ref = ct.forced_response(H, np.arange(d.size) / FS, d).outputs
    assert np.abs(r.u).max() < 0.03 * 1e4 * min(LIMS4)  # nothing saturates
    np.testing.assert_allclose(r.u, ref, rtol=0, atol=1e-9 * np.abs(ref).max())


def test_sampled_loop_matches_teq_closed_loop(ndc_loop):
    """At a high sample rate the sampled loop under diag(k) tends to Teq's closed loop."""
    arch, P = ndc_loop["q"], ndc_loop["P"]
    k = np.array([0.33, 0.999, 0.95, 0.9, 0.84, 0.999])
    fs = 100_000.0
    H = _discrete_closed_loop(arch, P, k, 1 / fs)
    w = _hz(np.array([0.5, 2.0, 5.0, 10.0, 20.0]))
    F = np.asarray(arch.teq(P)(1j * w))
    T3 = np.asarray(arch.u3.TNDC3(1j * w))
    CP = np.asarray((arch.C * P)(1j * w))
    H_teq = -(CP / (1 + T3)) / (1 + np.einsum("jw,j->w", F[0], k))
    np.testing.assert_allclose(np.asarray(H(np.exp(1j * w / fs))), H_teq, rtol=5e-3)


def test_deterministic_with_seed(ndc_loop):
    a = ndcsim.simulate(ndc_loop["q"], ndc_loop["P"], duration_s=0.5, d_rms=0.01, rng=7)
    b = ndcsim.simulate(ndc_loop["q"], ndc_loop["P"], duration_s=0.5, d_rms=0.01,
                        rng=np.random.default_rng(7))
    c = ndcsim.simulate(ndc_loop["q"], ndc_loop["P"], duration_s=0.5, d_rms=0.01, rng=8)
    np.testing.assert_array_equal(a.y, b.y)
    np.testing.assert_array_equal(a.b, b.b)
    assert np.abs(a.y - c.y).max() > 0


def test_unstable_run_is_flagged_not_nan(ndc_loop):
    lin = ndc.LinearLoop(ndc_loop["C"] * 40.0, limits_u1=(0.005,), B3=1e3)
    r = ndcsim.simulate(lin, ndc_loop["P"], duration_s=1.0, d_rms=0.01, rng=0, blowup=1e3)
    assert r.diverged and 0 < r.diverged_at < r.y.size
    assert np.all(np.isfinite(r.y)) and np.all(np.isfinite(r.u))
    assert r.limit_cycle() is None
    ok = ndcsim.simulate(ndc_loop["q"], ndc_loop["P"], duration_s=1.0, d_rms=0.01, rng=0)
    assert not ok.diverged and ok.diverged_at == -1


def test_ill_posed_algebraic_loop_raises(ndc_loop):
    bad = ndc.GDNDC(ndc_loop["C"], ndc_loop["gd"].u3, U1Path(ct.ss([], [], [], [[-2.0]]), 0.005))
    with pytest.raises(ValueError, match="ill-posed"):
        ndcsim.simulate(bad, ndc_loop["P"], duration_s=0.1)


def _t(n=40000):
    return np.arange(n) / FS


def test_limit_cycle_detector_sine_plus_noise():
    rng = np.random.default_rng(11)
    y = 0.02 * np.sin(_hz(47.3) * _t() + 0.4) + 0.004 * rng.standard_normal(_t().size)
    lc = limitcycle.detect_limit_cycle(y, FS)
    assert lc is not None
    np.testing.assert_allclose(lc.frequency_hz, 47.3, atol=0.3)
    np.testing.assert_allclose(lc.amplitude, 0.02, rtol=0.05)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_limit_cycle_detector_no_false_positive(seed):
    rng = np.random.default_rng(seed)
    assert limitcycle.detect_limit_cycle(rng.standard_normal(40000), FS) is None
    # a decaying oscillation is not sustained
    t = _t()
    y = np.exp(-t / 1.5) * np.sin(_hz(30) * t) + 1e-4 * rng.standard_normal(t.size)
    assert limitcycle.detect_limit_cycle(y, FS) is None
    # a lowpass-filtered (coloured) noise is not a line either
    from scipy.signal import butter, lfilter

    b, a = butter(2, [40 / (FS / 2), 80 / (FS / 2)], btype="band")
    assert limitcycle.detect_limit_cycle(lfilter(b, a, rng.standard_normal(t.size)), FS) is None


def test_limit_cycle_detector_errors():
    with pytest.raises(ValueError, match="record too short"):
        limitcycle.detect_limit_cycle(np.zeros(1000), FS)
    with pytest.raises(ValueError, match="fs=-1"):
        limitcycle.detect_limit_cycle(np.zeros(40000), -1)
    with pytest.raises(ValueError, match="1-d"):
        limitcycle.detect_limit_cycle(np.zeros((2, 40000)), FS)
    with pytest.raises(ValueError, match="min_concentration"):
        limitcycle.detect_limit_cycle(np.zeros(40000), FS, min_concentration=2)


def test_spectrum_of_white_disturbance_and_plot(ndc_loop):
    r = ndcsim.simulate(ndc_loop["q"], ndc_loop["P"], duration_s=4.0, d_rms=0.01, rng=2)
    f, p = r.spectrum("d")
    # one-sided PSD of white noise: sigma^2 / (fs / 2)
    np.testing.assert_allclose(np.mean(p[1:-1]), 0.01**2 / (FS / 2), rtol=0.05)
    fig, ax = plt.subplots()
    assert r.plot_spectrum(ax=ax) is ax
    assert r.plot(ax=ax) is ax
    plt.close(fig)
    with pytest.raises(ValueError, match="signal='z'"):
        r.spectrum("z")


def test_simulate_batch_pairs_disturbances(ndc_loop):
    archs = {"GD": ndc_loop["gd"], "PLRQC": ndc_loop["q"]}
    out = ndcsim.simulate_batch(archs, ndc_loop["P"], levels=(0.001, 0.01), rng=4, duration_s=0.2)
    assert set(out) == {("GD", 0.001), ("PLRQC", 0.001), ("GD", 0.01), ("PLRQC", 0.01)}
    np.testing.assert_array_equal(out[("GD", 0.01)].d, out[("PLRQC", 0.01)].d)
    np.testing.assert_allclose(np.std(out[("GD", 0.01)].d), 0.01, rtol=0.1)


def test_simulate_errors(ndc_loop):
    q, P = ndc_loop["q"], ndc_loop["P"]
    with pytest.raises(ValueError, match="fs=0"):
        ndcsim.simulate(q, P, fs=0)
    with pytest.raises(ValueError, match="duration_s=-1"):
        ndcsim.simulate(q, P, duration_s=-1)
    with pytest.raises(ValueError, match="gains has shape"):
        ndcsim.simulate(q, P, duration_s=0.1, gains=[1, 1])
    with pytest.raises(ValueError, match="d_rms=-1"):
        ndcsim.simulate(q, P, duration_s=0.1, d_rms=-1)
    with pytest.raises(ValueError, match="strictly proper"):
        ndcsim.simulate(q, ct.ss(P) + 1, duration_s=0.1)
    with pytest.raises(ValueError, match="must be finite"):
        ndcsim.simulate(q, P, d=np.array([0.0, np.nan]))


# ----------------------------------------------------------------------------- surrogate
def test_surrogate_mechanism_limit_cycles():
    """Nonlinear mechanism: the linear Nyquist-stable loop limit-cycles at Level 0 (U1) and
    Level 4 (saturation); the GDNDC (U1 + U3 NDC) does not (paper §6.4: "The controller
    oscillates in saturation (U3) and in response to low disturbance power (U1)")."""
    from ndclab.obrien2019 import voicecoil

    P = voicecoil.surrogate_plant()
    C = paper.nyquist_stable_controller(P)
    gd = nd.design_gdndc(P, C, paper.surrogate_cas(P))
    archs = {"linear": ndc.LinearLoop(C), "GDNDC": gd}
    out = ndcsim.simulate_batch(archs, voicecoil.Mechanism(),
                              levels=voicecoil.disturbance_levels((0, 4)),
                                rng=1, duration_s=8.0)
    for lev in (0, 4):
        assert out[("linear", lev)].limit_cycle() is not None, lev
        assert not out[("GDNDC", lev)].diverged
    assert out[("GDNDC", 0)].limit_cycle() is None
    assert 12 < out[("linear", 0)].limit_cycle().frequency_hz < 20
    # Level 4: the actuator limit is reached; the linear ndc_loop winds up, the U3 NDC does not
    assert np.abs(out[("GDNDC", 4)].u).max() > 0.2
    u_lin, u_gd = np.abs(out[("linear", 4)].u).max(), np.abs(out[("GDNDC", 4)].u).max()
    assert u_lin > 2.0 and u_lin > 4 * u_gd


def test_spectral_feedback_db_matches_one_plus_loop_gain():
    """Linear plant, static gain k: the measured feedback is |1 + k P(jw)| in dB (closed form),
    within the Welch estimate scatter (20 s, 1 Hz bins: +-0.5 dB on a 40-bin band mean) and
    the sampled loop's one-sample delay (< 0.2 dB below 40 Hz at 5 kHz)."""
    tfs = ct.tf("s")
    Pl = ct.ss(200 / (tfs + 20))
    r = ndcsim.simulate(ndc.LinearLoop(4.0), Pl, duration_s=20.0, d_rms=0.01, rng=3)
    f, fb = ndcsim.spectral_feedback_db(r, Pl)
    k = (f >= 1) & (f <= 40)
    ref = 20 * np.log10(np.abs(1 + 4.0 * np.asarray(Pl(2j * np.pi * f[k])).ravel()))
    np.testing.assert_allclose(np.mean(fb[k] - ref), 0.0, atol=0.5)
    np.testing.assert_allclose(fb[k], ref, atol=3.0)  # single bins: chi^2 scatter
    with pytest.raises(TypeError, match="result must be a Result"):
        ndcsim.spectral_feedback_db("x", Pl)
    quiet = ndcsim.simulate(ndc.LinearLoop(4.0), Pl, duration_s=1.0, d_rms=0.0)
    with pytest.raises(ValueError, match="nonzero disturbance"):
        ndcsim.spectral_feedback_db(quiet, Pl)


# ----------------------------------------------------------------------------- bank forms
def _surrogate_plrqc():
    from ndclab.obrien2019 import voicecoil

    P = voicecoil.surrogate_plant()
    C = paper.nyquist_stable_controller(P)
    CAS = paper.surrogate_cas(P)
    models = [g * P for g in (0.8, 0.6, 0.45)]
    return nd.design_plrqc(P, C, models, LIMS4, quiescent=CAS, u3=nd.design_u3ndc(P, C, CAS))


def test_sparse_realization_balances_interconnected_tndc3():
    """TNDC3 = (C - CAS) P / (1 + CAS P) of the surrogate has badly scaled states: unbalanced,
    its eigenvector matrix has cond > 1e6 (the old Schur fallback); balanced, the real modal
    form is used, and it has the same frequency response.  Tolerance: TNDC3 enters the loop
    only through 1 + TNDC3 and the sum at u, so the error is measured against 1 + |TNDC3|;
    1e-6 is the size of c2d's own error here (7e-7 against the exact bilinear substitution
    into the continuous formula, at 9 Hz); measured 3e-8."""
    from ndclab.nonlinear.lti import sparse_realization

    T3 = ct.c2d(_surrogate_plrqc().u3.TNDC3, 1 / FS, "tustin")
    A, B, C = np.asarray(T3.A), np.asarray(T3.B)[:, 0], np.asarray(T3.C)[0]
    assert np.linalg.cond(np.linalg.eig(A)[1]) > 1e6
    Ar, Br, Cr = sparse_realization(A, B, C)
    rows, cols = np.nonzero(Ar)
    assert np.max(np.abs(rows - cols)) <= 1  # 1x1 / 2x2 blocks
    z = np.exp(2j * np.pi * np.array([0.5, 5, 16, 40, 200, 850]) / FS)
    I = np.eye(A.shape[0])
    g0 = np.array([C @ np.linalg.solve(zi * I - A, B) for zi in z])
    g1 = np.array([Cr @ np.linalg.solve(zi * I - Ar, Br) for zi in z])
    assert np.all(np.abs(g1 - g0) <= 1e-6 * (1 + np.abs(g0)))


def test_fast_modal_bank_matches_reference_on_surrogate():
    """Surrogate PLRQC (TNDC3 28 states): every block modal, the tridiagonal kernel path; it
    equals python-control's loop built from plain Tustin realisations (bench: 1e-9)."""
    from ndclab.obrien2019 import voicecoil

    q = _surrogate_plrqc()
    bank = ndcsim.discretize_bank(q, FS)
    assert bank.banded and bank.n.tolist() == [7, 0, 0, 0, 4, 28]
    lin = voicecoil.Mechanism(friction_n=0.0)
    d = 0.002 * np.random.default_rng(1).standard_normal(800)
    r = ndcsim.simulate(q, lin, d=d)
    y, u = ndcref.reference_simulation(q, lin, d, FS)
    assert np.abs(r.u).max() < min(LIMS4)  # linear case
    np.testing.assert_allclose(r.y, y, rtol=0, atol=1e-9 * np.abs(y).max())
    np.testing.assert_allclose(r.u, u, rtol=0, atol=1e-9 * np.abs(u).max())


def test_schur_fallback_bank_matches_reference():
    """A triple pole (defective A, no modal form) takes the general sparse (Schur) path."""
    Cd = ct.ss(3.0 / (s / _hz(30) + 1) ** 3)
    lin = ndc.LinearLoop(Cd, limits_u1=(0.005,), B3=0.05)
    bank = ndcsim.discretize_bank(lin, FS)
    assert not bank.banded
    P = ct.ss(200 / (s + 20))
    d = 0.5 * np.random.default_rng(2).standard_normal(1500)
    r = ndcsim.simulate(lin, P, d=d)
    assert np.abs(r.u).max() > 0.05  # B3 reached
    y, u = ndcref.reference_simulation(lin, P, d, FS)
    np.testing.assert_allclose(r.y, y, rtol=0, atol=1e-9 * np.abs(y).max())
    np.testing.assert_allclose(r.u, u, rtol=0, atol=1e-9 * np.abs(u).max())


def test_algebraic_loop_solve_inverts_h(ndc_loop):
    """solve_u(v) is the exact inverse of the increasing piecewise-linear h, on every segment
    and beyond the outer breakpoints."""
    from ndclab.nonlinear import _ndc_kernel as K

    k = np.array([1.0, 0.9, 0.7, 1.0, 0.5, 0.8])
    bank = ndcsim.discretize_bank(ndc_loop["q"], FS, k)
    assert np.all(np.diff(bank.h_at_breakpoints) > 0)
    u = np.linspace(-0.05, 0.05, 2001)
    v = ndcsim._h(u, bank.D, bank.limits, k)
    got = np.array([K.solve_u(vi, bank.breakpoints, bank.h_at_breakpoints, bank.outer_slope)
                    for vi in v])
    np.testing.assert_allclose(got, u, rtol=0, atol=1e-14)


def test_cached_mechanism_loop_knows_the_mechanism_kernel_source():
    # run_mech inlines the mechanism step but numba's cache keys on _ndc_kernel.py only: the
    # hash recorded there must be that of mechanism_kernel.py, so an edit of the kernel forces
    # an edit (and a recompilation) of the cached loop
    import hashlib
    from pathlib import Path

    from ndclab.nonlinear import _ndc_kernel, mechanism_kernel

    digest = hashlib.sha256(Path(mechanism_kernel.__file__).read_bytes()).hexdigest()[:16]
    assert _ndc_kernel.MECHANISM_KERNEL_SHA256 == digest, (
        "mechanism_kernel.py changed: set MECHANISM_KERNEL_SHA256 in _ndc_kernel.py to "
        f"{digest!r} so that the cached run_mech is recompiled")
