"""The §6.1i identification procedure run end to end on one virtual unit.

Lab 01 walks a student through the steps; this module runs the same steps at once, so that
tests and the calibration table can check that the procedure recovers the unit it is run on
(:func:`identify_unit`), and so that other code need not copy the lab.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ndclab.linear.freedecay import FreeResponse, free_response
from ndclab.linear.ident import (
    DiskParams,
    KhwEstimate,
    SpinDown,
    jck_from_free_oscillation,
    khw_from_acceleration,
    spin_down,
)
from ndclab.rig.apparatus import Rig
from ndclab.rig.controllers import OpenLoop
from ndclab.rig.ecp205 import PlantParams, brass_weight_inertia
from ndclab.rig.hardware import Imperfections
from ndclab.rig.trajectory import dwell, step
from ndclab.validate import flag, integer, nonnegative, positive, real

__all__ = ["UnitIdentification", "disk_free_oscillation", "identify_unit", "plants_from_parts"]

#: Four brass weights at 9 cm, the known inertia of the §6.1i disk tests (kg·m²).
_JW = brass_weight_inertia(4, 0.09)


def disk_free_oscillation(rig3: Rig, disk: int, loaded: bool, *,
                          deflection_counts: float = 1000.0, duration_s: float = 6.0,
                          n_cycles: int = 5) -> FreeResponse:
    """§6.1i steps 5-9: deflect one disk of Plant #3 (middle disk clamped), let go, analyse.

    Parameters
    ----------
    rig3 : Rig
        A Plant #3 rig (``config=3``).
    disk : int
        1 (lower) or 3 (upper).
    loaded : bool
        Mount the four brass weights at 9 cm on `disk` first.
    deflection_counts : float
        Initial deflection (counts).
    duration_s : float
        Record length (s).
    n_cycles : int
        Cycles used by `free_response` for the frequency and the decrement.

    Returns
    -------
    FreeResponse
        Natural frequency and damping ratio of the test.

    Examples
    --------
    >>> fr = disk_free_oscillation(Rig(config=3), 1, loaded=False)
    >>> round(fr.omega_n)  # §6.1i: about 34 rad/s
    34
    """
    if not isinstance(rig3, Rig):
        raise TypeError(f"rig3={rig3!r} must be a Rig with config=3")
    if rig3.config != 3:
        raise ValueError(f"rig3={rig3!r} must be a Rig with config=3")
    if integer(disk, "disk") not in (1, 3):
        raise ValueError(f"disk={disk!r} must be 1 (lower) or 3 (upper)")
    flag(loaded, "loaded")
    real(deflection_counts, "deflection_counts")
    positive(duration_s, "duration_s")
    if n_cycles is not None:  # None: free_response's least-squares decrement
        integer(n_cycles, "n_cycles", 1)
    if loaded:
        rig3 = dataclasses.replace(rig3, weights=((disk, 4, 0.09),))
    start = [0.0, 0.0, 0.0]
    start[disk - 1] = float(deflection_counts)
    run = rig3.run(OpenLoop(), dwell(duration_s), initial_counts=start, clamp=(2,),
                   sample_every=2)
    return free_response(run.t, run.enc(disk), n_cycles=n_cycles)


@dataclass(frozen=True)
class UnitIdentification:
    """What the §6.1i procedure found on one unit.

    Attributes
    ----------
    unit : int or None
        The unit identified.
    tests : dict
        ``{(disk, loaded): FreeResponse}`` for disks 1 and 3, without and with weights.
    lower, upper : DiskParams
        J, c, k of the lower and the upper disk (Eq. 6.1-1i of the manual's procedure).
    khw : KhwEstimate
        Hardware gain from the open-loop 1 V acceleration of Plant #1.
    spin : SpinDown
        Plant #1 spin-down (c* in 1/s).
    plants : dict of int to PlantParams
        Plants #1-#3 assembled from the identified parts as Lab 01 does: Plant #1 the lower
        disk with two weights (damping from the spin-down's viscous c*), Plant #2 both disks
        with two weights each on the two shafts in series, Plant #3 the unloaded disks
        (middle = upper).
    """

    unit: int | None
    tests: dict
    lower: DiskParams
    upper: DiskParams
    khw: KhwEstimate
    spin: SpinDown
    plants: dict


def plants_from_parts(*, J_d1: float, c_d1: float, k_d1: float, J_d2: float, c_d2: float,
                      k_d2: float, khw: float, c_star: float) -> dict[int, PlantParams]:
    """Assemble Plants #1-#3 from identified disks as §6.1i does (Lab 01's last step).

    Plant #1: the lower disk with two weights at 9 cm, damping ``c_star J`` from the
    spin-down. Plant #2: both disks with two weights each (J = J_d + J_w/2) on the shafts in
    series. Plant #3: the unloaded disks, the middle one equal to the upper (§6.1i).

    Parameters
    ----------
    J_d1, c_d1, k_d1, J_d2, c_d2, k_d2 : float
        Inertia (kg·m²), damping (N·m·s/rad) and stiffness (N·m/rad) of the lower (1) and
        upper (2) disk.
    khw : float
        Hardware gain.
    c_star : float
        Rigid-body damping c/J of Plant #1 (1/s).

    Returns
    -------
    dict of int to PlantParams
        ``{1: ..., 2: ..., 3: ...}``.

    Examples
    --------
    >>> p = plants_from_parts(J_d1=0.0024, c_d1=0.007, k_d1=2.8, J_d2=0.0019, c_d2=0.001,
    ...                       k_d2=2.7, khw=17.4, c_star=0.65)
    >>> round(p[2].J1, 5), round(p[2].k1, 4)  # §6.1i answer B: 0.0108, 1.37
    (0.01081, 1.3745)
    """
    for name, value in (("J_d1", J_d1), ("k_d1", k_d1), ("J_d2", J_d2), ("k_d2", k_d2),
                        ("khw", khw)):
        positive(value, name)
    for name, value in (("c_d1", c_d1), ("c_d2", c_d2), ("c_star", c_star)):
        nonnegative(value, name)
    J_p1 = J_d1 + _JW / 2
    return {
        1: PlantParams(config=1, J1=J_p1, c1=c_star * J_p1, khw=khw),
        2: PlantParams(config=2, J1=J_p1, J2=J_d2 + _JW / 2, c1=c_d1, c2=c_d2,
                       k1=k_d1 * k_d2 / (k_d1 + k_d2), khw=khw),
        3: PlantParams(config=3, J1=J_d1, J2=J_d2, J3=J_d2, c1=c_d1, c2=c_d2, c3=c_d2,
                       k1=k_d1, k2=k_d2, khw=khw),
    }


def identify_unit(unit: int | None = None, *,
                  imperfections: Imperfections | None = None) -> UnitIdentification:
    """Run the §6.1i procedure of Lab 01 on unit `unit` and assemble its Plants #1-#3.

    Parameters
    ----------
    unit : int or None
        The apparatus (None: the manual's).
    imperfections : Imperfections, optional
        The rig's imperfections (default: all of them on).

    Returns
    -------
    UnitIdentification
        The tests, the disks' J/c/k, khw, the spin-down and the identified plants.

    Examples
    --------
    >>> ident = identify_unit()
    >>> round(ident.lower.J, 4), round(ident.upper.k, 1)  # §6.1i: 0.0024, 2.7
    (0.0024, 2.7)
    """
    kw = {} if imperfections is None else {"imperfections": imperfections}
    rig3 = Rig(config=3, unit=unit, **kw)
    rig1 = Rig(config=1, unit=unit, **kw)
    tests = {(d, w): disk_free_oscillation(rig3, d, w) for d in (1, 3) for w in (False, True)}
    lower = jck_from_free_oscillation(tests[1, False], tests[1, True], _JW)
    upper = jck_from_free_oscillation(tests[3, False], tests[3, True], _JW)
    accel = rig1.run(OpenLoop(), step(1.0, dwell_s=1.0), duration_s=0.8)
    J_p1 = lower.J + _JW / 2
    khw = khw_from_acceleration(accel.t, accel.enc(1), accel.control_v, J_p1,
                                fit_damping=True)
    spin_run = rig1.run(OpenLoop(), step(1.0, dwell_s=0.3), duration_s=3.0, sample_every=2)
    coast = spin_run.t > 0.32
    spin = spin_down(spin_run.t[coast], np.gradient(spin_run.enc(1), spin_run.t)[coast])
    plants = plants_from_parts(J_d1=lower.J, c_d1=lower.c, k_d1=lower.k, J_d2=upper.J,
                               c_d2=upper.c, k_d2=upper.k, khw=khw.khw, c_star=spin.c_star)
    return UnitIdentification(unit=unit, tests=tests, lower=lower, upper=upper, khw=khw,
                              spin=spin, plants=plants)
