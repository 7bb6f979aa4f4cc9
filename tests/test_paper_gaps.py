"""ndclab.nonlinear.ndccompare and ndclab.course.ndcfigures: the paper's gaps in Labs 13-14."""

from __future__ import annotations

import control as ct
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from ndclab.course.ndcfigures import ndc_block_diagram  # noqa: E402
from ndclab.nonlinear import descfcn, ndcdesign, ndcsim  # noqa: E402
from ndclab.nonlinear.architectures import LinearLoop  # noqa: E402
from ndclab.nonlinear.ndccompare import (  # noqa: E402
    RunMetrics,
    U3Only,
    burst_threshold,
    channel_loop,
    metrics_table,
    run_metrics,
)
from ndclab.obrien2019 import paper, voicecoil  # noqa: E402

s = ct.tf("s")
W = 2 * np.pi * np.logspace(0, 2.5, 60)


def _fr(sys, w=W):
    return np.asarray(sys(1j * w)).ravel()


@pytest.fixture(scope="module")
def surrogate():
    P = voicecoil.surrogate_plant()
    C = paper.nyquist_stable_controller(P)
    CAS = paper.surrogate_cas(P)
    u3 = ndcdesign.design_u3ndc(P, C, CAS, B3=0.2)
    return P, C, CAS, u3


# ------------------------------------------------------------------------- channel_loop
def test_channel_loop_closed_forms_on_a_toy_loop():
    # closed form: P = 1/(s+1), C = 10, CAS = 1 -> N11 = 9, TNDC3 = 9/(s+2)
    P = 1 / (s + 1)
    gd = ndcdesign.design_gdndc(P, 10.0, 1.0)
    np.testing.assert_allclose(_fr(channel_loop(gd, P, [0])), _fr(P), rtol=1e-9)  # C P/(1+9)
    np.testing.assert_allclose(_fr(channel_loop(gd, P, [0], gains=[1, 0, 1])), _fr(10 * P),
                               rtol=1e-9)  # B11 saturated: C P
    # B11 at half gain: C P / (1 + 4.5)
    np.testing.assert_allclose(_fr(channel_loop(gd, P, [0], gains=[1, 0.5, 1])),
                               _fr(10 * P / 5.5), rtol=1e-9)
    # eq. (10): A = B3 = sat with the U3 NDC alone is (C P - TNDC3)/(1 + TNDC3) = CAS P
    uo = U3Only(gd.C, gd.u3)
    np.testing.assert_allclose(_fr(channel_loop(uo, P, [0, 2])), _fr(P), rtol=1e-9)
    # B11 alone sees N11 / (1 + N11 ... ) with A = B3 = 1: r_B11 / (1 + r_A + r_B3)
    r = np.array([_fr(10 * P), 9 * np.ones(W.size), -_fr(gd.u3.TNDC3)])
    expect = r[1] / (1 + _fr(gd.u3.TNDC3) + r[0] + r[2])
    np.testing.assert_allclose(_fr(channel_loop(gd, P, [1])), expect, rtol=1e-9)


def test_channel_loop_on_the_surrogate(surrogate):
    P, C, CAS, u3 = surrogate
    uo = U3Only(C, u3)
    # the design identity of eq. (10): TAS = CAS P; realization precision of the 72-state
    # loop is ~1e-6 relative over 1-300 Hz (measured 9e-7)
    np.testing.assert_allclose(_fr(channel_loop(uo, P, [0, 2])), _fr(CAS * P), rtol=1e-5)
    # B3 linear and no U1 path: the actuator sees C P exactly (structurally, 16 states)
    G = channel_loop(uo, P, [0])
    assert G.nstates == (C * P).nstates
    np.testing.assert_allclose(_fr(G), _fr(C * P), rtol=1e-6)


def test_channel_loop_does_not_modify_gains_and_validates():
    P = 1 / (s + 1)
    gd = ndcdesign.design_gdndc(P, 10.0, 1.0)
    g = np.array([1.0, 0.5, 1.0])
    channel_loop(gd, P, [0, 1], gains=g)
    np.testing.assert_array_equal(g, [1.0, 0.5, 1.0])
    with pytest.raises(ValueError, match="channels"):
        channel_loop(gd, P, [3])
    with pytest.raises(ValueError, match="channels"):
        channel_loop(gd, P, [0, 0])
    with pytest.raises(ValueError, match="gains"):
        channel_loop(gd, P, [0], gains=[1, 1])
    with pytest.raises(TypeError, match="Architecture"):
        channel_loop("gd", P, [0])


def test_u3only_teq_row(surrogate):
    P, C, CAS, u3 = surrogate
    uo = U3Only(C, u3, limits_u1=(0.014, 0.003))
    T = uo.teq(P)
    assert T.noutputs == T.ninputs == 4 and uo.kind == "U3 NDC only"
    F = np.asarray(T(2j * np.pi * 16.0))
    den = 1 + complex(np.asarray(u3.TNDC3(2j * np.pi * 16.0)).ravel()[0])
    cp = complex(np.asarray((C * P)(2j * np.pi * 16.0)).ravel()[0])
    np.testing.assert_allclose(F[0], [cp / den, 0, 0, -(den - 1) / den], rtol=1e-6, atol=1e-12)
    with pytest.raises(ValueError, match="decreasing"):
        U3Only(C, u3, limits_u1=(0.003, 0.014))


# -------------------------------------------------------------------------- run metrics
def test_run_metrics_closed_form_and_fractions():
    P = 100 / (s + 100)
    r = ndcsim.simulate(LinearLoop(3.0, B3=0.2), P, duration_s=8.0, d_rms=0.01, rng=3)
    m = run_metrics(r, P, functional_hz=(1, 5), regen_hz=(20, 40), eps1=0.01, limit=0.05)
    # closed form: |1 + T| = 4 at low frequency -> 12.04 dB; 1 dB for the Welch scatter
    np.testing.assert_allclose(m.feedback_db, 20 * np.log10(4), atol=1.0)
    np.testing.assert_allclose(m.frac_u1, np.mean(np.abs(r.u) <= 0.01), rtol=1e-12)
    np.testing.assert_allclose(m.frac_saturated, np.mean(np.abs(r.u) > 0.05), rtol=1e-12)
    np.testing.assert_allclose([m.y_rms, m.u_rms], [r.y.std(), r.u.std()], rtol=1e-12)
    assert 20 <= m.peak_hz <= 40 and m.limit_cycle_checked and np.isnan(m.limit_cycle_hz)
    short = run_metrics(ndcsim.simulate(LinearLoop(3.0), P, duration_s=2.0, d_rms=0.01, rng=3),
                        P)
    assert not short.limit_cycle_checked and np.isnan(short.limit_cycle_hz)
    text = metrics_table({("lin", 1): m, ("short", 2): short})
    assert "none" in text.splitlines()[2] and "not checked" in text.splitlines()[3]
    assert max(len(line) for line in text.splitlines()) <= 88


def test_run_metrics_validates():
    P = 100 / (s + 100)
    r = ndcsim.simulate(LinearLoop(3.0), P, duration_s=2.0, d_rms=0.01, rng=1)
    with pytest.raises(ValueError, match="functional_hz"):
        run_metrics(r, P, functional_hz=(10, 1))
    with pytest.raises(ValueError, match="eps1"):
        run_metrics(r, P, eps1=0.3)
    with pytest.raises(TypeError, match="Result"):
        run_metrics("r", P)
    with pytest.raises(TypeError, match="RunMetrics"):
        metrics_table({("x", 0): 1.0})


def test_metrics_table_reports_a_limit_cycle():
    m = RunMetrics("x", 1e-3, 0.01, 20.0, -1.0, 80.0, 1.0, 0.0, 16.9, True, False)
    assert metrics_table({("GI", 3): m}).splitlines()[2].endswith("16.9 Hz")


# ---------------------------------------------------------------------- burst threshold
def test_burst_threshold_brackets_the_describing_function(surrogate):
    P, C, CAS, u3 = surrogate
    lin = LinearLoop(C, B3=0.2)
    df = descfcn.predict_limit_cycles(C * P, ct.saturation_nonlinearity(0.2),
                                      np.logspace(np.log10(0.21), np.log10(50.0), 80),
                                      omega=2 * np.pi * np.logspace(-1, 3, 2000))
    f_small = df.frequencies[np.argmin(df.amplitudes)] / (2 * np.pi)
    bt = burst_threshold(lin, P, f_small, n_iter=10)
    # invariants: the bracket narrows by (100)^(2^-10); rest below, escape above
    assert bt.d_rest < bt.d_escape <= bt.d_rest * 100 ** (2.0**-10) * (1 + 1e-12)
    # the escaping run ends in the DF's stable limit cycle: first-harmonic balance of a
    # saturation at 24.7 V, 9.51 Hz; 2 % (one harmonic, the filter hypothesis holds well here)
    np.testing.assert_allclose(bt.u_final, df.amplitudes.max(), rtol=0.02)
    np.testing.assert_allclose(bt.f_final_hz, df.frequencies[np.argmax(df.amplitudes)]
                               / (2 * np.pi), rtol=0.01)
    # the simulated threshold (u amplitude) lies within 15 % of the DF's unstable cycle
    np.testing.assert_allclose(0.5 * (bt.u_rest + bt.u_escape), df.amplitudes.min(), rtol=0.15)


def test_burst_threshold_validates():
    lin = LinearLoop(2.0, B3=0.2)
    P = 50 / (s + 50) ** 2
    with pytest.raises(ValueError, match="largest burst"):
        burst_threshold(lin, P, 5.0, bracket=(0.01, 0.1), n_iter=1)
    with pytest.raises(ValueError, match="bracket"):
        burst_threshold(lin, P, 5.0, bracket=(0.1, 0.01))
    with pytest.raises(ValueError, match="f_hz"):
        burst_threshold(lin, P, -1.0)
    with pytest.raises(ValueError, match="burst_s"):
        burst_threshold(lin, P, 5.0, burst_s=1.5, duration_s=2.0)


# ------------------------------------------------------------------------------ diagrams
def test_ndc_block_diagram_draws_one_row_per_path():
    fig, ax = plt.subplots()
    paths = [(r"$B_{11}(u)$", r"$N_{11}(s)$"), (r"$B_{12}(u)$", r"$N_{12}(s)$")]
    assert ndc_block_diagram(paths, ax=ax, title="Fig. 3") is ax
    texts = {t.get_text() for t in ax.texts}
    assert {r"$N_{11}(s)$", r"$N_{12}(s)$", r"$T_{NDC3}(s)$", r"$A(u)$"} <= texts
    assert ax.get_title() == "Fig. 3"
    plt.close(fig)
    with pytest.raises(ValueError, match="paths"):
        ndc_block_diagram([])
    with pytest.raises(ValueError, match="row_gap"):
        ndc_block_diagram(paths, row_gap=0.0)
