"""Modes of the disk chain (ndclab.linear.modes): closed forms, invariants, python-control."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ndclab.linear.modes import (
    antiresonances,
    chain_from_modes,
    chain_matrices,
    mode_shapes,
    operating_shape,
    response_shape,
)
from ndclab.rig.ecp205 import manual_plant, plant_matrices, plant_ss

P2, P3 = manual_plant(2), manual_plant(3)


def test_chain_matrices_rebuild_the_state_matrix():
    # A of A.1i: omega_i' = -(K theta)_i / J_i - c_i omega_i / J_i (exact).
    for p in (manual_plant(1), P2, P3):
        J, C, K = chain_matrices(p)
        A, _, _ = plant_matrices(p)
        n = p.n_disks
        np.testing.assert_allclose(A[1::2, 0::2], -np.linalg.solve(J, K), rtol=1e-15)
        np.testing.assert_allclose(A[1::2, 1::2], -np.linalg.solve(J, C), rtol=1e-15)
        np.testing.assert_allclose(K @ np.ones(n), 0.0, atol=1e-15)  # free-free chain


def test_two_disk_mode_closed_form():
    # Plant #2: w^2 = k1 (J1 + J2)/(J1 J2), shape theta2/theta1 = -J1/J2 (zero momentum).
    m = mode_shapes(P2)
    np.testing.assert_allclose(m.omega, [0.0, np.sqrt(P2.k1 * (P2.J1 + P2.J2) / (P2.J1 * P2.J2))],
                               rtol=1e-12)
    np.testing.assert_allclose(m.shapes[:, 1], [1.0, -P2.J1 / P2.J2], rtol=1e-12)
    np.testing.assert_allclose(m.shapes[:, 0], [1.0, 1.0], rtol=1e-12)
    np.testing.assert_allclose(m.freq_hz, m.omega / (2 * np.pi), rtol=1e-15)


def test_modes_solve_the_eigenproblem_and_are_J_orthogonal():
    J, _, K = chain_matrices(P3)
    m = mode_shapes(P3)
    for w, v in zip(m.omega, m.shapes.T, strict=True):
        np.testing.assert_allclose(K @ v, w**2 * J @ v, atol=1e-10)
    G = m.shapes.T @ J @ m.shapes
    np.testing.assert_allclose(G - np.diag(np.diag(G)), 0.0, atol=1e-14)
    np.testing.assert_allclose(m.shapes[0], 1.0, rtol=1e-15)
    assert np.all(np.diff(m.omega) > 0) and m.omega[0] == 0.0


def test_undamped_modes_match_python_control_poles():
    # Damped poles of the state matrix: |p| within 0.1 % of the undamped frequencies (zeta <
    # 0.03), and exactly equal with the damping removed.
    p = plant_ss(P3).poles()
    osc = np.sort(np.abs(p[p.imag > 0]))
    np.testing.assert_allclose(osc, mode_shapes(P3).omega[1:], rtol=1e-3)
    undamped = dataclasses.replace(P3, c1=0.0, c2=0.0, c3=0.0)
    p0 = np.sort(np.abs(plant_ss(undamped).poles()))  # 0, 0 (double) and +-j w_r
    np.testing.assert_allclose(p0[2::2], mode_shapes(P3).omega[1:], rtol=1e-9)
    np.testing.assert_allclose(p0[:2], 0.0, atol=1e-5)


def test_antiresonances_closed_forms_and_interlacing():
    # Plant #2: zero of theta1/u at sqrt(k1/J2); Plant #3: theta2/u at sqrt(k2/J3).
    np.testing.assert_allclose(antiresonances(P2).omega, [np.sqrt(P2.k1 / P2.J2)], rtol=1e-12)
    np.testing.assert_allclose(antiresonances(P3, output=2).omega, [np.sqrt(P3.k2 / P3.J3)],
                               rtol=1e-12)
    assert antiresonances(P3, output=3).omega.size == 0
    z, m = antiresonances(P3), mode_shapes(P3)
    assert m.omega[0] < z.omega[0] < m.omega[1] < z.omega[1] < m.omega[2]
    # the python-control zeros of the undamped theta1/u
    undamped = dataclasses.replace(P3, c1=0.0, c2=0.0, c3=0.0)
    zz = plant_ss(undamped)[0, 0].zeros()
    np.testing.assert_allclose(np.sort(np.abs(zz[zz.imag > 0])), z.omega, rtol=1e-9)
    # the shape: output disk exactly still, the rest the forced undamped response
    J, _, K = chain_matrices(P3)
    for w, x in zip(z.omega, z.shapes.T, strict=True):
        assert x[0] == 0.0 and np.max(x) == 1.0
        f = np.linalg.solve(K - w**2 * J, [1.0, 0.0, 0.0])
        np.testing.assert_allclose(x, f / f[np.argmax(np.abs(f))], atol=1e-9)


def test_response_shape_is_the_plant_frequency_response():
    G = plant_ss(P3)
    for w in (5.0, 30.0, 80.0):
        np.testing.assert_allclose(response_shape(P3, w), G(1j * w).ravel(), rtol=1e-9)


def test_operating_shape_recovers_amplitudes_phases_and_reference():
    t = np.arange(0.0, 3.0, 1e-3)
    wt = 2 * np.pi * 4.0 * t
    Y = np.vstack([2 * np.sin(wt), -5 * np.sin(wt) + 7.0, np.sin(wt + np.pi / 2)])
    ods = operating_shape(t, Y, 4.0, window_s=1.0)
    assert ods.reference == 2  # the largest amplitude
    np.testing.assert_allclose(ods.amplitudes, [2, 5, 1], rtol=1e-9)
    np.testing.assert_allclose(np.exp(1j * np.radians(ods.phase_deg)), [-1, 1, -1j], atol=1e-9)
    np.testing.assert_allclose(ods.shape[:2], [-0.4, 1.0], rtol=1e-9)
    ods1 = operating_shape(t, Y, 4.0, reference=1)
    np.testing.assert_allclose(ods1.ratios, [1, -2.5, 0.5j], atol=1e-9)
    # window_s keeps whole periods at the end: 1 s = 4 periods
    assert ods.fits[0].rms_residual < 1e-9


def test_chain_from_modes_inverts_mode_shapes():
    # Exact modes of any chain give back its J and k (least squares: exact).
    p = dataclasses.replace(P3, J2=0.004, k2=1.9)
    m = mode_shapes(p)
    est = chain_from_modes(m.omega[1:], 3.0 * m.shapes[:, 1:], J1=p.J1)  # any scaling
    np.testing.assert_allclose(est.J, p.inertias, rtol=1e-9)
    np.testing.assert_allclose(est.k, [p.k1, p.k2], rtol=1e-9)
    m2 = mode_shapes(P2)
    est2 = chain_from_modes(m2.omega[1:], m2.shapes[:, 1:], J1=P2.J1)
    np.testing.assert_allclose([*est2.J, *est2.k], [P2.J1, P2.J2, P2.k1], rtol=1e-9)


def test_errors():
    with pytest.raises(TypeError, match="params"):
        chain_matrices("plant")
    with pytest.raises(ValueError, match="output=4"):
        antiresonances(P3, output=4)
    with pytest.raises(TypeError, match="output"):
        antiresonances(P3, output=1.0)
    with pytest.raises(ValueError, match="omega"):
        response_shape(P3, -1.0)
    t = np.arange(0.0, 1.0, 1e-3)
    with pytest.raises(ValueError, match="encoders must have shape"):
        operating_shape(t, np.zeros((3, 10)), 5.0)
    with pytest.raises(ValueError, match="shorter than one period"):
        operating_shape(t, np.ones((2, t.size)), 5.0, window_s=0.1)
    with pytest.raises(ValueError, match="reference=3"):
        operating_shape(t, np.sin(t)[None, :].repeat(2, 0), 5.0, reference=3)
    with pytest.raises(ValueError, match="does not move"):
        operating_shape(t, np.zeros((2, t.size)), 5.0, reference=1)
    with pytest.raises(ValueError, match="freq_hz"):
        operating_shape(t, np.zeros((2, t.size)), 0.0)
    m = mode_shapes(P3)
    with pytest.raises(ValueError, match="cannot fix"):
        chain_from_modes(m.omega[1:2], m.shapes[:, 1:2], J1=P3.J1)
    with pytest.raises(ValueError, match="shapes must have shape"):
        chain_from_modes(m.omega[1:], m.shapes, J1=P3.J1)
    with pytest.raises(ValueError, match="positive"):
        chain_from_modes([-1.0, 2.0], m.shapes[:, 1:], J1=P3.J1)
    with pytest.raises(ValueError, match="J1"):
        chain_from_modes(m.omega[1:], m.shapes[:, 1:], J1=0.0)
    with pytest.raises(ValueError, match="degenerate"):
        chain_from_modes([1.0, 2.0], np.array([[1.0, 1.0], [0.0, 0.0], [1.0, 1.0]]), J1=1.0)


def test_plots_draw_labelled_lines():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    mode_shapes(P3).plot(ax=ax)
    assert len(ax.lines) == 3  # two elastic modes and the zero line
    assert ax.get_xlabel() == "disk"
    t = np.arange(0.0, 1.0, 1e-3)
    operating_shape(t, np.vstack([np.sin(10 * np.pi * t)] * 3), 5.0).plot(ax=ax)
    assert len(ax.lines) == 4
    plt.close(fig)
