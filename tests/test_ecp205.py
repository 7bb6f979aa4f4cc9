"""Tests for ndclab.rig.ecp205: parameters, A.1i state-space form, modal transfer functions."""

from dataclasses import replace

import control
import numpy as np
import pytest

from ndclab.rig import ecp205
from ndclab.rig.ecp205 import PlantParams, manual_plant, plant_ss, plant_tf_modal


def test_hardware_gain_matches_manual():
    # §6.1i / A.1i: khw = kc*kaktkp*ke*ks = 17.4
    np.testing.assert_allclose(ecp205.khw_nominal(), 17.4, rtol=2e-3)


def test_brass_weight_inertia_matches_manual():
    # §6.1i answer A: J_w = 0.016825 for 4 weights at 9 cm (incl. own c.g. inertia)
    np.testing.assert_allclose(ecp205.brass_weight_inertia(4, 0.09), 0.016825, rtol=1e-12)
    # §6.1i: J1 = J_d1 + J_w/2 = 0.0108, J2 = J_d2 + J_w/2 = 0.0103
    np.testing.assert_allclose(0.0024 + ecp205.brass_weight_inertia(2, 0.09), 0.0108, atol=1e-4)


def test_inertia_cases():
    nom, half, dbl = (manual_plant(2, i).J2 for i in ("nominal", "half", "double"))
    # §6.9i: "approximately 1/2x ... 2x" and the 2x case "falls short of 2x by 9%"
    np.testing.assert_allclose(dbl / nom, 2 * (1 - 0.09), atol=0.01)
    np.testing.assert_allclose(half / nom, 0.5, atol=0.05)


def test_plant2_state_space_is_A1i_form():
    p = manual_plant(2)
    sys = plant_ss(p)
    k1, J1, J2, c1, c2 = p.k1, p.J1, p.J2, p.c1, p.c2
    A = [
        [0, 1, 0, 0],
        [-k1 / J1, -c1 / J1, k1 / J1, 0],
        [0, 0, 0, 1],
        [k1 / J2, 0, -k1 / J2, -c2 / J2],
    ]
    np.testing.assert_allclose(sys.A, A, rtol=1e-15)
    np.testing.assert_allclose(sys.B.ravel(), [0, p.khw / J1, 0, 0], rtol=1e-15)
    np.testing.assert_allclose(sys.C, [[1, 0, 0, 0], [0, 0, 1, 0]], atol=0)
    # Eq. 6.1-4i prints 126.9, -0.648, 133.0
    np.testing.assert_allclose([-A[1][0], -A[1][1], A[3][0]], [126.9, 0.648, 133.0], atol=0.06)


@pytest.mark.parametrize("config", [1, 2, 3])
def test_rigid_body_gain_identity(config):
    # Without viscous friction every disk follows theta/u = khw / (J_total s^2) at low frequency.
    p = manual_plant(config)
    p0 = replace(p, c1=0.0, c2=0.0, c3=0.0)
    w = 1e-3
    G = control.frequency_response(plant_ss(p0), [w])
    s2G = -(w**2) * np.asarray(G.complex).reshape(-1)
    np.testing.assert_allclose(s2G.real, p.khw / p.inertias.sum(), rtol=1e-5)


def test_plant2_poles_near_manual():
    # §6.1i "Further Question": poles of D(s) at -0.214 +- 16.13j, -0.43 (and 0).
    # With the manual's c1 = 0.007, c2 = 0.001 the J/c/k model gives -0.183 +- 16.12j and
    # -0.379: the printed poles imply a slightly larger c2; tolerance 0.06 rad/s.
    poles = np.linalg.eigvals(plant_ss(manual_plant(2)).A)
    cplx = poles[np.abs(poles.imag) > 1].imag
    np.testing.assert_allclose(np.sort(cplx), [-16.13, 16.13], atol=0.05)
    np.testing.assert_allclose(poles[np.abs(poles.imag) > 1].real, -0.214, atol=0.04)
    real = np.sort(poles[np.abs(poles.imag) <= 1].real)
    np.testing.assert_allclose(real, [-0.43, 0.0], atol=0.06)


def _upper(roots):
    """Sorted imaginary parts of the roots in the upper half plane (oscillatory ones)."""
    roots = np.asarray(roots)
    return np.sort(roots.imag[roots.imag > 1.0])


@pytest.mark.parametrize("config", [2, 3])
def test_jck_model_agrees_with_modal_model(config):
    # The manual: "slight differences between the corresponding model values" of the J/c/k
    # and the modal models. Resonances within 3 %, collocated zeros within 4 %.
    ss = plant_ss(manual_plant(config))
    modal = plant_tf_modal(config)
    w_ss = _upper(np.linalg.eigvals(ss.A))
    w_modal = _upper(modal["theta1"].poles())
    assert w_ss.size == config - 1
    np.testing.assert_allclose(w_ss, w_modal, rtol=0.03)
    z_ss = _upper(control.ss2tf(ss[0, 0]).zeros())
    z_modal = _upper(modal["theta1"].zeros())
    np.testing.assert_allclose(z_ss, z_modal, rtol=0.04)
    # high-frequency gain khw/J1 (leading numerator coefficient of theta1)
    lead = modal["theta1"].num[0][0][0]
    np.testing.assert_allclose(lead, ss.B[1, 0], rtol=0.05)


def test_modal_plant1_and_keys():
    G = plant_tf_modal(1)["theta1"]
    np.testing.assert_allclose(np.sort(G.poles().real), [-0.83, 0.0], atol=1e-12)
    assert sorted(plant_tf_modal(3)) == ["theta1", "theta2", "theta3"]


def test_plant3_rigid_gains_consistent():
    G = plant_tf_modal(3)
    # every output has the same rigid-body residue within the modal fit's spread (8 %)
    res = [float(np.real(g.num[0][0][-1])) for g in G.values()]
    np.testing.assert_allclose(res, res[-1], rtol=0.08)


def test_params_validation():
    with pytest.raises(ValueError, match="J1"):
        PlantParams(config=1, J1=-0.01)
    with pytest.raises(ValueError, match="J2"):
        PlantParams(config=1, J1=0.01, J2=0.01)
    with pytest.raises(ValueError, match="k1"):
        PlantParams(config=2, J1=0.01, J2=0.01)
    with pytest.raises(ValueError, match="config"):
        PlantParams(config=4, J1=0.01)
    with pytest.raises(TypeError, match="config"):
        PlantParams(config=True, J1=0.01)
    with pytest.raises(TypeError, match="c1"):
        PlantParams(config=1, J1=0.01, c1="x")
    with pytest.raises(ValueError, match="khw"):
        PlantParams(config=1, J1=0.01, khw=float("nan"))


def test_manual_plant_validation():
    with pytest.raises(ValueError, match="inertia"):
        manual_plant(2, "triple")
    with pytest.raises(ValueError, match="inertia"):
        manual_plant(3, "half")
    with pytest.raises(ValueError, match="config"):
        manual_plant(5)
    with pytest.raises(ValueError, match="config"):
        plant_tf_modal(0)
    with pytest.raises(TypeError, match="params"):
        ecp205.plant_matrices("plant")
    with pytest.raises(ValueError, match="n="):
        ecp205.brass_weight_inertia(-1, 0.09)
