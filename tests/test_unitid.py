"""The §6.1i procedure on the virtual units: one truth per unit, recovered by identification."""

import numpy as np
import pytest

from ndclab.linear.unitid import disk_free_oscillation, identify_unit
from ndclab.rig import Rig
from ndclab.rig.ecp205 import manual_plant


@pytest.fixture(scope="module")
def nominal():
    return identify_unit()


def _rounds_to(value: float, printed: float, step: float) -> bool:
    """True if `value` rounded at the printed decimal place `step` gives `printed`."""
    return abs(value - printed) <= step / 2


def test_procedure_recovers_the_manuals_printed_disks(nominal):
    """§6.1i printed results: wn 34/12 (lower), 38/12 (upper), zeta 0.04/0.01; answers J_d1
    0.0024, J_d2 0.0019, k_d1 2.8, k_d2 2.7 (within 2 %), c_d1 0.007, c_d2 0.001 (at the one
    significant digit printed)."""
    t = nominal.tests
    for key, printed in (((1, False), 34), ((1, True), 12), ((3, False), 38), ((3, True), 12)):
        assert _rounds_to(t[key].omega_n, printed, 1.0), (key, t[key].omega_n)
    assert _rounds_to(t[1, False].zeta, 0.04, 0.01) and _rounds_to(t[3, False].zeta, 0.01, 0.01)
    lo, up = nominal.lower, nominal.upper
    np.testing.assert_allclose([lo.J, up.J, lo.k, up.k], [0.0024, 0.0019, 2.8, 2.7], rtol=0.02)
    assert _rounds_to(lo.c, 0.007, 0.001) and _rounds_to(up.c, 0.001, 0.001), (lo.c, up.c)


def test_identified_plants_are_the_plants_the_labs_design_from(nominal):
    """The labs' design models (the manual's Plants #1-#3) equal what the procedure
    identifies on the nominal unit within 1 % in J, k and khw."""
    for config in (1, 2, 3):
        got, man = nominal.plants[config], manual_plant(config)
        for name in ("J1", "J2", "J3", "k1", "k2", "khw"):
            np.testing.assert_allclose(getattr(got, name), getattr(man, name), rtol=0.01,
                                       err_msg=f"Plant #{config} {name}")
    for config in (2, 3):  # damping at the printed precision
        got, man = nominal.plants[config], manual_plant(config)
        assert _rounds_to(got.c1, man.c1, 0.001) and _rounds_to(got.c2, man.c2, 0.001)


@pytest.mark.parametrize("unit", [3, 7, 2026])
def test_procedure_recovers_every_units_own_parts(unit):
    """On any unit the identified J and k are within 1 % of that unit's assembled plants
    (except the middle disk of Plant #3, which §6.1i assumes equal to the upper one and a
    unit's draw does not); the decrement's c is the viscous c plus the Coulomb friction's
    equivalent (1.0-1.4 x)."""
    found = identify_unit(unit)
    for config in (1, 2, 3):
        true = Rig(config=config, unit=unit).params
        got = found.plants[config]
        for name in ("J1", "J2", "J3", "k1", "k2"):
            if (config, name) == (3, "J2"):
                continue
            np.testing.assert_allclose(getattr(got, name), getattr(true, name), rtol=0.01,
                                       err_msg=f"unit {unit} Plant #{config} {name}")
        np.testing.assert_allclose(got.khw, true.khw, rtol=0.02)
    true3 = Rig(config=3, unit=unit).params
    assert 1.0 < found.lower.c / true3.c1 < 1.4 and 1.0 < found.upper.c / true3.c3 < 1.4


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="rig3="):
        disk_free_oscillation(Rig(config=2), 1, False)
    with pytest.raises(ValueError, match="disk=2"):
        disk_free_oscillation(Rig(config=3), 2, False)
    with pytest.raises(TypeError, match="loaded="):
        disk_free_oscillation(Rig(config=3), 1, "yes")
