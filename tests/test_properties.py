"""Property tests (hypothesis, default 100 examples each; issue #15).

Each property is checked against an oracle that does not share the code under test: the
unquantized run of the same open loop, python-control's simulation of the same sampled
loop, the same criterion on the permuted channels, the Hurwitz limit from the roots of
Im G(jw) = 0, and the closed form of the saturation's describing function.
"""

from __future__ import annotations

import dataclasses
import warnings

import control as ct
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from ndclab.nonlinear.absstab import circle_criterion_mimo
from ndclab.nonlinear.descfcn import saturation_df
from ndclab.nonlinear.popov import popov_criterion
from ndclab.rig import Imperfections, Rig, closed_loop, simulate_python_control
from ndclab.rig.controllers import PID, OpenLoop
from ndclab.rig.ecp205 import KC, KS
from ndclab.rig.hardware import UnstableDesignWarning
from ndclab.rig.trajectory import sine, step

# derandomized: the same 100 examples every run, and no example database in the work tree
PROPERTY = settings(deadline=None, derandomize=True, database=None)


def reals(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


# --- the rig ------------------------------------------------------------------------------------

rigs = st.builds(lambda config, unit: (config, unit), st.integers(1, 3),
                 st.one_of(st.none(), st.integers(0, 10_000)))


@PROPERTY
@given(rig=rigs, volts=reals(-2.0, 2.0), freq=reals(0.5, 20.0), n=st.integers(20, 300),
       x0=st.lists(reals(-1000.0, 1000.0), min_size=3, max_size=3), use_sine=st.booleans())
def test_encoder_quantization_error_is_at_most_half_a_count(rig, volts, freq, n, x0, use_sine):
    # open loop, so the drive does not depend on the readings and the disks move exactly as
    # in the unquantized run: the readings differ from the true positions by the rounding only
    config, unit = rig
    ideal = Imperfections.ideal()
    quantized = dataclasses.replace(ideal, encoder_quantization=True)
    traj = sine(volts, freq, 1.0) if use_sine else step(volts, dwell_s=1.0)
    kw = dict(duration_s=n * 0.000884, initial_counts=x0[:config])
    runs = [Rig(config=config, unit=unit, imperfections=imp).run(OpenLoop(), traj, **kw)
            for imp in (ideal, quantized)]
    assume(not any(r.aborted for r in runs))
    true, read = runs[0].encoders[:config], runs[1].encoders[:config]
    np.testing.assert_array_equal(read, np.round(read))
    assert np.max(np.abs(read - true)) <= 0.5


def _spectral_radius(loop: ct.StateSpace, ki: float) -> float:
    lam = np.linalg.eigvals(loop.A)
    if ki == 0.0:  # the PID's error sum is a state with eigenvalue 1 that nothing reads
        lam = np.delete(lam, np.argmin(np.abs(lam - 1.0)))
    return float(np.max(np.abs(lam)))


@PROPERTY
@given(rig=rigs, kp=reals(0.005, 0.3), ki=st.one_of(st.just(0.0), reals(0.01, 3.0)),
       kd=reals(0.0, 0.02), derivative=st.sampled_from(["forward", "return"]),
       encoder=st.integers(1, 3), amplitude=reals(-2000.0, 2000.0), n=st.integers(20, 400))
def test_ideal_rig_equals_python_control(rig, kp, ki, kd, derivative, encoder, amplitude, n):
    # PD and PID on any encoder the plant has (feedback from disk 2 or 3 is often unstable:
    # those draws are filtered by the spectral radius of the unit's own sampled loop)
    config, unit = rig
    encoder = min(encoder, config)
    r = Rig(config=config, unit=unit, imperfections=Imperfections.ideal())
    c = PID(kp, ki, kd, derivative=derivative, encoder=encoder)
    assume(_spectral_radius(closed_loop(r, c), ki) < 1.0)
    traj = step(amplitude, dwell_s=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnstableDesignWarning)  # nominal model; the unit's is
        run = r.run(c, traj, duration_s=n * r.Ts)              # stable (checked above)
    assume(not run.aborted)
    ref = simulate_python_control(r, c, traj, duration_s=n * r.Ts, method="forced_response")
    scale = max(1.0, float(np.max(np.abs(ref[:config]))))
    np.testing.assert_allclose(run.encoders[:config], ref[:config], rtol=0, atol=1e-9 * scale)
    u_scale = max(1.0, float(np.max(np.abs(ref[config]))))
    np.testing.assert_allclose(run.control_v, ref[config] * KS * KC, rtol=0,
                               atol=1e-9 * u_scale * KS * KC)


# --- the circle criterion -----------------------------------------------------------------------


@st.composite
def stable_mimo(draw: st.DrawFn, m: int) -> ct.StateSpace:
    """A strictly proper, Hurwitz m x m system of 2-4 states, real and complex poles."""
    n = draw(st.integers(2, 4))
    A = np.zeros((n, n))
    i = 0
    while i < n:
        sigma = draw(reals(0.2, 5.0))
        if i + 1 < n and draw(st.booleans()):
            w = draw(reals(0.5, 10.0))
            A[i:i + 2, i:i + 2] = [[-sigma, w], [-w, -sigma]]
            i += 2
        else:
            A[i, i] = -sigma
            i += 1
    B = np.array(draw(st.lists(reals(-2.0, 2.0), min_size=n * m, max_size=n * m))).reshape(n, m)
    C = np.array(draw(st.lists(reals(-2.0, 2.0), min_size=n * m, max_size=n * m))).reshape(m, n)
    return ct.ss(A, B, C, np.zeros((m, m)))


def _sector(draw: st.DrawFn, m: int) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array(draw(st.lists(reals(-0.5, 1.0), min_size=m, max_size=m)))
    width = np.array(draw(st.lists(reals(0.05, 4.0), min_size=m, max_size=m)))
    return lo, lo + width


def _clear(res) -> bool:
    """The result is not at its own tolerance: lambda_min and the loci are away from 0 and -1."""
    return abs(res.min_eig_value) > 1e-6 and float(np.min(np.abs(res.loci + 1.0))) > 1e-6


@PROPERTY
@given(data=st.data(), m=st.integers(2, 3))
def test_circle_criterion_is_invariant_under_a_permutation_of_the_channels(data, m):
    G = data.draw(stable_mimo(m))
    lo, hi = _sector(data.draw, m)
    perm = data.draw(st.permutations(range(m)))
    P = np.eye(m)[list(perm)]
    Gp = ct.ss(G.A, G.B @ P.T, P @ G.C, np.zeros((m, m)))
    res = circle_criterion_mimo(G, np.diag(lo), np.diag(hi))
    resp = circle_criterion_mimo(Gp, np.diag(lo[list(perm)]), np.diag(hi[list(perm)]))
    assume(_clear(res))
    assert resp.passed == res.passed
    assert resp.min_eig_value == pytest.approx(res.min_eig_value, rel=1e-6, abs=1e-9)
    assert resp.n_unstable == res.n_unstable


# Monotone in the sector: a sector that passes makes every sub-sector pass only for the
# sub-sectors below, not for any: the identity multiplier of Z = (I + Kmax G)(I + Kmin G)^-1
# is not rescaled per channel (see the counterexample test after them). Why these hold: with
# K = Kmax - Kmin, (a) [Kmin, Kmin + d K] gives Z' + Z'^H = 2(1 - d) I + d (Z + Z^H) > 0, the
# same shrink towards Kmax follows from Z^-1 (also SPR), and [Kmin + a K, Kmin + b K] is the
# two shrinks in turn; (b) with centre Kc and radius R, Z is SPR iff |R G (I + Kc G)^-1| < 1
# (Cayley transform), and a smaller diagonal radius D R, |D| <= 1, keeps it below 1. In both,
# M' = G (I + Kmin' G)^-1 is stable because Kmin' is a linear gain in the passing sector.


@PROPERTY
@given(data=st.data(), m=st.integers(1, 3), a=reals(0.0, 0.9), b=reals(0.05, 1.0))
def test_circle_criterion_is_monotone_in_a_scaled_sub_sector(data, m, a, b):
    G = data.draw(stable_mimo(m))
    lo, hi = _sector(data.draw, m)
    res = circle_criterion_mimo(G, np.diag(lo), np.diag(hi))
    assume(res.passed and _clear(res))
    if m == 1:  # one channel: any sub-sector (its disk lies inside the wider one's)
        a, b = data.draw(reals(0.0, 0.9)), data.draw(reals(0.05, 1.0))
    lo2 = lo + a * (hi - lo)
    hi2 = lo2 + b * (hi - lo2)
    narrow = circle_criterion_mimo(G, np.diag(lo2), np.diag(hi2))
    assert narrow.passed, (lo, hi, lo2, hi2, narrow.reasons)


@PROPERTY
@given(data=st.data(), m=st.integers(1, 3))
def test_circle_criterion_is_monotone_in_a_concentric_sub_sector(data, m):
    G = data.draw(stable_mimo(m))
    lo, hi = _sector(data.draw, m)
    res = circle_criterion_mimo(G, np.diag(lo), np.diag(hi))
    assume(res.passed and _clear(res))
    shrink = np.array(data.draw(st.lists(reals(0.05, 1.0), min_size=m, max_size=m)))
    centre, radius = (lo + hi) / 2, shrink * (hi - lo) / 2
    narrow = circle_criterion_mimo(G, np.diag(centre - radius), np.diag(centre + radius))
    assert narrow.passed, (lo, hi, shrink, narrow.reasons)


def test_circle_criterion_is_not_monotone_in_every_sub_sector():
    # hypothesis' shrunk counterexample of "passes for [Kmin, Kmax] => passes for any narrower
    # sector": G = [[2, 0], [2, 0]] / (s + 1), [0, 2 I] passes, [0, diag(0.1, 2)] fails. By
    # hand, at w = 0 (Kmin = 0, so Z = I + Kmax G(0)): Z + Z^T = [[10, 4], [4, 2]], lambda_min
    # = 6 - sqrt(32) = 0.343; narrower, [[2.4, 4], [4, 2]], lambda_min = 2.2 - sqrt(16.04) =
    # -1.805. The loop is absolutely stable in both (u2 drives nothing; u1 sees 2/(s + 1) in a
    # sector of [0, 2]): the criterion, not the library, is conservative on the narrower one.
    G = ct.ss(-np.eye(2), np.diag([2.0, 0.0]), [[1.0, 0.0], [1.0, 0.0]], np.zeros((2, 2)))
    wide = circle_criterion_mimo(G, np.zeros((2, 2)), 2 * np.eye(2))
    narrow = circle_criterion_mimo(G, np.zeros((2, 2)), np.diag([0.1, 2.0]))
    assert wide.passed and wide.min_eig_value == pytest.approx(6 - np.sqrt(32), rel=1e-9)
    assert not narrow.passed
    assert narrow.min_eig_value == pytest.approx(2.2 - np.sqrt(16.04), rel=1e-9)
    assert narrow.omega_min_eig == pytest.approx(0.0, abs=1e-6)


# --- Popov and the describing function ----------------------------------------------------------


def hurwitz_limit(num: np.ndarray, den: np.ndarray) -> float:
    """Smallest k > 0 with a root of den + k num on the imaginary axis (inf if none).

    The loop 1 + k G, G = num/den Hurwitz and strictly proper, first loses stability where
    G(jw) = -1/k is real and negative: at the real roots w >= 0 of Im[num(jw) den(-jw)] = 0.
    """
    den_m = den * (-1.0) ** np.arange(len(den) - 1, -1, -1)  # den(-s)
    p = np.polymul(num, den_m)  # coefficients of s^deg ... s^0
    deg = len(p) - 1
    im = np.array([p[deg - k] * [0, 1, 0, -1][k % 4] for k in range(deg, -1, -1)])
    im = np.trim_zeros(im, "f")
    roots = np.roots(im) if len(im) > 1 else np.zeros(0)
    w = np.concatenate([[0.0], roots[np.abs(roots.imag) < 1e-7 * (1 + np.abs(roots))].real])
    g = np.polyval(num, 1j * w[w >= 0]) / np.polyval(den, 1j * w[w >= 0])
    neg = g.real[(g.real < 0) & (np.abs(g.imag) <= 1e-6 * np.abs(g))]
    return float(np.min(-1.0 / neg)) if neg.size else np.inf


@st.composite
def hurwitz_siso(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray]:
    """A lightly to well damped mode, one or two real poles, an optional (NMP) zero."""
    wn, zeta = draw(reals(0.5, 20.0)), draw(reals(0.001, 0.7))
    den = np.polymul([1.0, 2 * zeta * wn, wn * wn], [1.0, draw(reals(0.1, 10.0))])
    if draw(st.booleans()):
        den = np.polymul(den, [1.0, draw(reals(0.1, 10.0))])
    num = np.array([draw(reals(0.1, 10.0))])
    if draw(st.booleans()):  # a zero at -z, |z| >= 0.05 (one at the origin makes k_h ~ 1/z)
        num = np.polymul(num, [1.0, draw(st.sampled_from([-1.0, 1.0])) * draw(reals(0.05, 5.0))])
    return num, den


@PROPERTY
@given(plant=hurwitz_siso())
def test_popov_k_max_is_at_most_the_hurwitz_limit(plant):
    num, den = plant
    k_h = hurwitz_limit(num, den)
    if np.isfinite(k_h):  # the oracle itself: stable just below k_h, unstable just above
        assert np.all(np.roots(np.polyadd(den, 0.999 * k_h * num)).real < 0)
        assert np.any(np.roots(np.polyadd(den, 1.001 * k_h * num)).real > 0)
    res = popov_criterion(ct.tf(num, den), 1.0)
    assert res.k_max <= k_h * (1 + 1e-9), (num.tolist(), den.tolist(), res.k_max, k_h)


@PROPERTY
@given(limit=reals(1e-3, 1e3), slope=reals(1e-3, 1e3),
       amplitudes=st.lists(reals(1e-6, 1e6), min_size=2, max_size=50))
def test_saturation_df_is_in_0_1_and_non_increasing(limit, slope, amplitudes):
    A = np.sort(np.array(amplitudes))
    N = saturation_df(A, limit, slope=slope) / slope
    assert np.all((N >= 0) & (N <= 1))
    assert np.all(np.diff(N) <= 0), (limit, slope, A[np.argmax(np.diff(N))])


def test_saturation_df_never_exceeds_its_slope():
    # found by the property above (limit=1, slope=0.007, A=1): k (2/pi) (pi/2) rounded to
    # k + 1 ulp, above the closed form's N(A) = k for A <= limit/k; now exactly k
    for k in (0.007, 7.0, 0.3, 1.0):  # the first two were k + 1 ulp
        d = 1.0 / k  # the breakpoint
        np.testing.assert_array_equal(saturation_df([1e-3 * d, 0.5 * d, d], 1.0, slope=k), k)
        assert saturation_df(1.0001 * d, 1.0, slope=k) < k


def test_popov_near_a_lightly_damped_crossover_stays_below_the_hurwitz_limit():
    # found by the Popov property: G = 0.125 / (s^3 + 0.5395 s^2 + 390.08225 s + 195.03125),
    # Hurwitz limit by Routh k_h = (0.5395 x 390.08225 - 195.03125) / 0.125 = 123.344991.
    # The phase crossover w = sqrt(390.08225) came from the transfer-function coefficients of
    # the minimal realization (spurious 1e-13 s^2 and s terms), 2e-11 off, where w Im G(jw)
    # is already -3e-9: k_max was 1.5e-9 above k_h and k = k_h (1 + 1e-10) passed
    G = ct.tf([0.125], [1.0, 0.5395, 390.08225, 195.03125])
    k_h = (0.5395 * 390.08225 - 195.03125) / 0.125
    assert popov_criterion(G, 1.0).k_max <= k_h * (1 + 1e-12)
    assert not popov_criterion(G, k_h * (1 + 1e-10)).passed
    assert popov_criterion(G, k_h * (1 - 1e-9)).passed
