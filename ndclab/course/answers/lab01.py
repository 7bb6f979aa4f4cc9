"""Reference answers of Lab 01 (plant identification, §6.1i), computed for any unit.

Exercises 1.2 (khw) and 1.3 (Plant #2) are graded by ``ndl.check.identified_parameters``;
the others are registered here. The references are the unit's true parameters
(``Rig(config=..., unit=unit).params``); the tolerances cover what the lab's procedure
honestly returns on every unit (checked over units None, 0-39).
"""

from __future__ import annotations

import numpy as np

from ndclab.course.answers import answer, factor, rel
from ndclab.rig import Rig
from ndclab.rig.ecp205 import KHW_MANUAL

__all__: list[str] = []


# The disk tests return J and k within 0.6 % of the unit's parts (the frequencies are exact up
# to Coulomb friction and cogging; a student working from the printed 2-decimal frequencies
# adds < 0.2 %): 3 %. The decrement's c is the viscous c plus the equivalent damping of the
# Coulomb friction, 1.09-1.29 x the viscous value on every unit (also from the loaded test):
# pass within [c / 1.5, 2 c]; forgetting the factor 2 of c = 2 zeta wn J (0.6 x) fails.
@answer("1.1", J_d1=rel(0.03), c_d1=factor(1.5, 2.0), k_d1=rel(0.03),
        J_d2=rel(0.03), c_d2=factor(1.5, 2.0), k_d2=rel(0.03),
        hint="Eq. (1.3): J = Jw wn_w^2 / (wn^2 - wn_w^2) with the rad/s frequencies of "
             "the tests without (wn) and with (wn_w) the four weights; k = J wn^2; "
             "c = 2 zeta wn J from the unloaded test.")
def _disks(unit: int | None) -> dict[str, float]:
    p = Rig(config=3, unit=unit).params  # the unloaded lower (1), middle and upper (3) disks
    return {"J_d1": p.J1, "c_d1": p.c1, "k_d1": p.k1,
            "J_d2": p.J3, "c_d2": p.c3, "k_d2": p.k2}


def _plant2_modes(unit: int | None) -> tuple[float, float, float]:
    p = Rig(config=2, unit=unit).params
    cubic = np.roots([p.J1 * p.J2, p.c1 * p.J2 + p.c2 * p.J1,
                      p.k1 * (p.J1 + p.J2) + p.c1 * p.c2, p.k1 * (p.c1 + p.c2)])
    wp = float(np.abs(cubic[np.argmax(np.abs(cubic.imag))]))
    return wp, float(np.sqrt(p.k1 / p.J2)), p.khw / p.J1


# The identified Plant #2 has J1, J2 within 1.1 % and k1 1.5 % low (the series springs of the
# disk tests against the unit's Plant #2), so wp and wz come out 1.1-1.3 % low on every unit:
# 3 %. khw / J1 carries khw's Coulomb bias (1.2-1.8 % low) too, 1.4-2.0 % low: 4 %.
@answer("1.4", wp=rel(0.03), wz=rel(0.03), gain1=rel(0.04),
        hint="Build your Plant #2 (ecp205.PlantParams(config=2, ...), ecp205.plant_ss): wp is "
             "|p| of the lightly damped poles of D(s), wz = |z| of the roots of N1(s) "
             "(sqrt(k1/J2)), gain1 = khw/J1; all in rad/s or 1/s^2.")
def _plant2_poles_zeros(unit: int | None) -> dict[str, float]:
    wp, wz, gain1 = _plant2_modes(unit)
    return {"wp": wp, "wz": wz, "gain1": gain1}


# The spin-down fit separates viscous and Coulomb friction: c* within 0.1 % of the unit's
# c1/J1. The manual's single-number high-speed value lumps the Coulomb part in and is
# 2-6 % higher on every unit: both pass within 8 %.
@answer("1.5", c_star=rel(0.08),
        hint="fit the coast-down of the velocity (ident.spin_down, or -(dω/dt)/ω at high "
             "speed); c* is in 1/s, not N m s/rad.")
def _c_star(unit: int | None) -> dict[str, float]:
    p = Rig(config=1, unit=unit).params
    return {"c_star": p.c1 / p.J1}


# The identified khw is 1.2-1.8 % below the unit's (Coulomb friction in the acceleration
# test): 3 % on the gain ratio and on its square root.
@answer("1.6", loop_gain_ratio=rel(0.03), wn_ratio=rel(0.03),
        hint="the loop gain is proportional to khw; wn = sqrt(kp khw / J) goes with its "
             "square root. Divide YOUR khw by the manual's 17.4.")
def _khw_ratio(unit: int | None) -> dict[str, float]:
    ratio = Rig(config=1, unit=unit).params.khw / KHW_MANUAL
    return {"loop_gain_ratio": ratio, "wn_ratio": float(np.sqrt(ratio))}
