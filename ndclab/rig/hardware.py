"""The hardware of one Model 205 unit: imperfections, safety limits, disturbances, unit spread."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ndclab.rig._checks import one_to_three
from ndclab.rig.ecp205 import DISK_PARTS, KAKTKP, NOMINAL_UNIT, UnitHardware
from ndclab.rig.trajectory import Trajectory
from ndclab.validate import real, real_array

__all__ = [
    "DISTURBANCE_NM_PER_V",
    "UNIT_TOLERANCES",
    "Imperfections",
    "SafetyLimits",
    "Disturbance",
    "UnstableDesignWarning",
    "draw_unit",
    "plant_coulomb",
]

#: Torque of the optional disturbance drive per volt (N·m/V). The manual gives no value; we
#: assume the same amplifier/motor constant as the main drive (``KAKTKP = 0.70``).
DISTURBANCE_NM_PER_V = 0.70

#: Spread of an individual apparatus (``Rig(unit=seed)``): half-widths of uniform draws for
#: khw (§6.1i: "may vary significantly from system-to-system"), viscous and Coulomb friction,
#: and standard deviations (relative) of normal draws for the disks' own inertias (not the
#: brass weights) and the two shafts; drawn once per unit, shared by Plants #1-#3.
UNIT_TOLERANCES = {"khw": 0.15, "c": 0.30, "coulomb": 0.30, "J": 0.02, "k": 0.03}


class UnstableDesignWarning(UserWarning):
    """The sampled closed loop with the nominal linear plant model is unstable."""


@dataclass(frozen=True)
class Imperfections:
    """Non-ideal effects of the real apparatus; every one can be switched off.

    Attributes
    ----------
    dac_saturation : bool
        Clip the DAC at ±10 V (|u| <= 1024 effort units). Default True.
    dac_quantization : bool
        16-bit DAC: effort is rounded to 1/32 (10/32768 V). Default True.
    encoder_quantization : bool
        Encoders read whole counts (rounding, error <= 0.5 count). Default True.
    coulomb_nm : tuple of float
        Coulomb (kinetic) friction torque on disks 1, 2, 3 (N·m). Default (0.001, 0.002,
        0.002): an assumption (§6.1i calls the damping "largely Coulomb" but gives no value),
        bounded by the manual's data: with the printed viscous c_d1 = 0.007 and c_d2 =
        0.001, more Coulomb friction would push the §6.1i decrements of the unloaded disks
        above the printed ζ_d1 = 0.04 and c_d1 = 0.007 (0.005 N·m on the lower disk gives
        c_d1 = 0.0085).
    breakaway_ratio : float
        Static (breakaway) over Coulomb friction, >= 1. Default 1.2. A stuck disk stays stuck
        while the torque that would move it is below breakaway (no chatter).
    cogging_nm : float
        Position-periodic cogging torque amplitude on disk 1 (N·m). Default 0.002.
    ripple_fraction : float
        Commutation torque ripple as a fraction of the drive torque magnitude, with the
        cogging period and phase. Default 0.02.
    cogging_cycles_per_rev : float
        Cogging/ripple periods per revolution of disk 1. Default 36.
    amp_lag_s : float
        Time constant of a first-order lag between DAC and torque (amplifier, sensor and
        processing lags lumped), s. Default 1e-3, chosen with §6.8i: the critically damped
        2 Hz and 10 Hz PD loops on Plant #1 then lose stability at Ts = 56.6 ms and 10.6 ms
        (manual: "about 60 ms", "about 10 ms"; 58.3 and 11.5 ms without the lag). This is
        also the calibration hook for §6.5i (measured gain margin ~6 dB below analysis):
        for the A.2i PD + notch design (``ndclab.linear.design.rate_feedback_notch``: Kv = 0.01,
        kp = 0.06, kd = 0.001) the continuous GM is 21.5 dB lag-free and 21.1 dB with 1 ms;
        a 6 dB loss would need a ~22 ms lag, which contradicts §6.8i, so this lag alone does
        not reproduce the §6.5i gap.
    computation_delay : bool
        Apply the control effort one sample late. Default False.
    drive_torque_limit_nm : float or None
        Largest torque the drive delivers (an amplifier current limit), N·m; commands beyond
        it give this torque. Default 3.5 = 5 V x ``KAKTKP``, calibrated on §6.9i: "the
        system remains stable for inputs that result in control effort within the linear
        DAC range of ± 5 V". With the manual's designs it then predicts the §6.9i LQR sweep
        limit at 1/2 J2 (100 counts) and Fig. 6.8-3i's limit cycle within one 500-count
        increment (4500 for 4000 counts), not the saturated 16,000-count step of §6.8i Ans.
        B (the calibration page, ``ndclab.course.calibration``). None: the linear A.1i gain
        chain up to the DAC's ±10 V (10 V x ``KAKTKP`` = 7 N·m).
    drive_no_load_speed_rad_s : float or None
        Back-EMF of the drive (needs `drive_torque_limit_nm`): the torque it can deliver in
        the direction of disk 1's motion falls linearly with the speed, from the limit at
        rest to zero at this speed of disk 1 (rad/s); braking torque keeps the full limit
        (the amplifier's supply voltage, not its current limit, runs out at speed). Default
        None: no speed dependence.
    """

    dac_saturation: bool = True
    dac_quantization: bool = True
    encoder_quantization: bool = True
    coulomb_nm: tuple[float, float, float] = (0.001, 0.002, 0.002)
    breakaway_ratio: float = 1.2
    cogging_nm: float = 0.002
    ripple_fraction: float = 0.02
    cogging_cycles_per_rev: float = 36.0
    amp_lag_s: float = 1e-3
    computation_delay: bool = False
    drive_torque_limit_nm: float | None = 5.0 * KAKTKP  # 3.5 N m: §6.9i, "± 5 V"
    drive_no_load_speed_rad_s: float | None = None

    def __post_init__(self) -> None:
        for name in ("dac_saturation", "dac_quantization", "encoder_quantization",
                     "computation_delay"):
            value = getattr(self, name)
            if not isinstance(value, bool | np.bool_):
                raise TypeError(f"{name}={value!r} must be True or False")
            object.__setattr__(self, name, bool(value))
        try:
            c3 = np.broadcast_to(real_array(self.coulomb_nm, "coulomb_nm"), (3,))
        except ValueError:
            raise ValueError(f"coulomb_nm={self.coulomb_nm!r} must be one or 3 values") from None
        c = tuple(float(x) for x in c3)
        object.__setattr__(self, "coulomb_nm", c)
        for name in ("breakaway_ratio", "cogging_nm", "ripple_fraction", "amp_lag_s",
                     "cogging_cycles_per_rev"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
                raise TypeError(f"{name}={value!r} must be a real number")
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name}={value!r} must be finite and non-negative")
            object.__setattr__(self, name, float(value))
        if not all(math.isfinite(x) and x >= 0 for x in c):
            raise ValueError(f"coulomb_nm={c!r} must be finite and non-negative")
        if self.breakaway_ratio < 1.0:
            raise ValueError(f"breakaway_ratio={self.breakaway_ratio!r} must be >= 1")
        for name in ("drive_torque_limit_nm", "drive_no_load_speed_rad_s"):
            value = getattr(self, name)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
                raise TypeError(f"{name}={value!r} must be a real number or None")
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}={value!r} must be positive and finite")
            object.__setattr__(self, name, float(value))
        w0 = self.drive_no_load_speed_rad_s
        if w0 is not None and self.drive_torque_limit_nm is None:
            raise ValueError(f"drive_no_load_speed_rad_s={w0!r} needs drive_torque_limit_nm")

    @classmethod
    def ideal(cls) -> Imperfections:
        """Everything off: the linear sampled-data loop (ZOH plant, exact arithmetic).

        Returns
        -------
        Imperfections
            All effects off (no friction, cogging, lag, quantization or saturation, no drive
            torque limit or back-EMF).

        Examples
        --------
        >>> Imperfections.ideal().dac_saturation
        False
        """
        return cls(dac_saturation=False, dac_quantization=False, encoder_quantization=False,
                   coulomb_nm=(0.0, 0.0, 0.0), breakaway_ratio=1.0, cogging_nm=0.0,
                   ripple_fraction=0.0, amp_lag_s=0.0, computation_delay=False,
                   drive_torque_limit_nm=None, drive_no_load_speed_rad_s=None)


@dataclass(frozen=True)
class SafetyLimits:
    """Software limits; exceeding one aborts the run like the Executive's "Abort Control".

    Attributes
    ----------
    max_saturation_s : float or None
        Longest continuous DAC saturation (s). Default 1.0. None disables.
    max_speed_counts_s : float or None
        Highest disk speed (counts/s). Default 320,000 (20 rev/s). None disables.
    max_deflection_counts : float or None
        Largest shaft twist between neighbouring disks (counts). Default 3000 (67.5°).
    """

    max_saturation_s: float | None = 1.0
    max_speed_counts_s: float | None = 320000.0
    max_deflection_counts: float | None = 3000.0

    def __post_init__(self) -> None:
        for f in ("max_saturation_s", "max_speed_counts_s", "max_deflection_counts"):
            v = getattr(self, f)
            if v is not None and not real(v, f) > 0:
                raise ValueError(f"{f}={v!r} must be positive or None")


@dataclass(frozen=True)
class Disturbance:
    """Disturbance drive input (volts into the disturbance amplifier) on one disk (§6.10i).

    ``v(t) = volts + amplitude_v sin(2 pi freq_hz t + phase_rad)`` for a time sinusoid, or
    with ``cycles_per_rev > 0`` the position-dependent ``amplitude_v sin(2 pi cycles_per_rev
    theta_disk / 16000 + phase_rad)``; plus an optional `trajectory` sampled in volts. The
    torque is ``DISTURBANCE_NM_PER_V * v``.

    Attributes
    ----------
    disk : int
        Disk that receives the torque (1..3).
    volts, amplitude_v, freq_hz, cycles_per_rev, phase_rad : float
        See above.
    trajectory : Trajectory or None
        Extra time profile (its sample values are volts).
    """

    disk: int = 2
    volts: float = 0.0
    amplitude_v: float = 0.0
    freq_hz: float = 0.0
    cycles_per_rev: float = 0.0
    phase_rad: float = 0.0
    trajectory: Trajectory | None = None

    def __post_init__(self) -> None:
        one_to_three(self.disk, "disk")
        for f in ("volts", "amplitude_v", "freq_hz", "cycles_per_rev", "phase_rad"):
            real(getattr(self, f), f)
        if self.trajectory is not None and not isinstance(self.trajectory, Trajectory):
            raise TypeError(f"trajectory={self.trajectory!r} must be a Trajectory or None")


def draw_unit(unit: int | None) -> tuple[UnitHardware, np.ndarray]:
    """One individual apparatus: its physical parts, drawn once from the seed `unit`.

    The spread (`UNIT_TOLERANCES`) acts on the parts, so every configuration of one unit is
    the same hardware: the disks' own inertias (not the brass weights), their bearings'
    viscous and Coulomb friction, the two shafts and the drive gain.

    Parameters
    ----------
    unit : int or None
        Seed of the apparatus; None for the manual's apparatus (`NOMINAL_UNIT`, unit
        Coulomb factors).

    Returns
    -------
    hardware : UnitHardware
        The drawn parts; ``hardware.plant(config)`` assembles Plant #`config`.
    coulomb_factor : numpy.ndarray
        Factors, shape ``(3,)``, on the nominal Coulomb friction of the lower, middle and
        upper disk.

    Examples
    --------
    >>> hw, f = draw_unit(7)
    >>> bool(0.85 <= hw.khw / NOMINAL_UNIT.khw <= 1.15), f.shape
    (True, (3,))
    """
    if unit is None:
        return NOMINAL_UNIT, np.ones(3)
    if isinstance(unit, bool) or not isinstance(unit, int | np.integer):
        raise TypeError(f"unit={unit!r} must be an int or None")
    if unit < 0:
        raise ValueError(f"unit={unit!r} must be a non-negative int (or None)")
    rng = np.random.default_rng(unit)
    tol = UNIT_TOLERANCES
    nom = NOMINAL_UNIT
    f_khw = 1.0 + tol["khw"] * rng.uniform(-1.0, 1.0)
    f_J = 1.0 + tol["J"] * np.clip(rng.standard_normal(3), -3, 3)
    f_c = 1.0 + tol["c"] * rng.uniform(-1.0, 1.0, 3)
    f_k = 1.0 + tol["k"] * np.clip(rng.standard_normal(2), -3, 3)
    f_fc = 1.0 + tol["coulomb"] * rng.uniform(-1.0, 1.0, 3)
    hw = UnitHardware(J_disk=tuple(np.multiply(nom.J_disk, f_J)),
                      c_disk=tuple(np.multiply(nom.c_disk, f_c)),
                      k_shaft=tuple(np.multiply(nom.k_shaft, f_k)), khw=nom.khw * f_khw)
    return hw, f_fc


def plant_coulomb(config: int, coulomb_nm: ArrayLike, factor: ArrayLike) -> np.ndarray:
    """Coulomb friction on the disks of Plant #`config`: the nominal values times the unit's.

    Parameters
    ----------
    config : int
        Plant number 1, 2 or 3.
    coulomb_nm : array_like, shape (3,)
        Nominal Coulomb torque on disks 1, 2, 3 of the configuration (N·m).
    factor : array_like, shape (3,)
        The unit's factors on the lower, middle and upper disk (from `draw_unit`).

    Returns
    -------
    numpy.ndarray
        Shape ``(3,)``: the torques on the configuration's disks, 0 for the disks it lacks.
    """
    parts = DISK_PARTS[one_to_three(config, "config")]
    for name, value in (("coulomb_nm", coulomb_nm), ("factor", factor)):
        arr = real_array(value, name)
        if arr.shape != (3,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise ValueError(f"{name}={value!r} must be 3 finite non-negative values")
    fc = np.zeros(3)
    for i, part in enumerate(parts):
        fc[i] = float(np.asarray(coulomb_nm, dtype=float)[i]) * float(np.asarray(factor)[part])
    return fc
