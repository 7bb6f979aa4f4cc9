"""ECP Model 205 torsional plant: hardware gain, physical parameters and python-control models."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ndclab.rig._checks import one_to_three
from ndclab.rig.units import COUNTS_PER_REV
from ndclab.validate import real_array

if TYPE_CHECKING:
    import control

__all__ = [
    "KC",
    "KAKTKP",
    "KE",
    "KS",
    "KHW_MANUAL",
    "WEIGHT_MASS_KG",
    "WEIGHT_RADIUS_M",
    "khw_nominal",
    "PlantParams",
    "UnitHardware",
    "NOMINAL_UNIT",
    "DISK_PARTS",
    "brass_weight_inertia",
    "mount_weights",
    "normalize_weights",
    "manual_plant",
    "plant_matrices",
    "plant_ss",
    "plant_tf_modal",
]

# Appendix A.1i, "Plant Model Builder": kc=10/32768; kaktkp=0.70; ke=16000/2/pi; ks=32;
# khw=kc*kaktkp*ke*ks.
KC = 10.0 / 32768.0  #: DAC gain (V per DAC count).
KAKTKP = 0.70  #: amplifier x torque constant x pulley ratio (N·m/V).
KE = COUNTS_PER_REV / (2.0 * math.pi)  #: encoder gain (counts/rad).
KS = 32.0  #: controller software gain (DAC counts per unit of control effort).
#: §6.1i: "khw = 17.4 (This value may vary significantly from system-to-system)"; the manual's
#: value, used by its plant models (``khw_nominal()`` is the A.1i gain chain, 17.41).
KHW_MANUAL = 17.4

WEIGHT_MASS_KG = 0.5  #: one brass weight (ECP manual: 500 g).
WEIGHT_RADIUS_M = 0.025  #: radius of one brass weight (5.0 cm diameter).

def khw_nominal() -> float:
    """Nominal hardware gain ``khw = kc * kaktkp * ke * ks`` (N·m·counts/rad per unit effort).

    Returns
    -------
    float
        The A.1i gain chain, about 17.41 (the manual's models use `KHW_MANUAL` = 17.4).

    Examples
    --------
    >>> round(khw_nominal(), 2)
    17.41
    """
    return KC * KAKTKP * KE * KS


@dataclass(frozen=True)
class PlantParams:
    """Physical parameters of one Model 205 configuration (SI, angles in rad, gain in counts).

    Attributes
    ----------
    config : int
        Plant number of Fig. 6.1-2i: 1 (one disk), 2 (disks 1 and 2), 3 (disks 1, 2, 3).
    J1, J2, J3 : float
        Disk inertias (kg·m²); the disks a configuration lacks must be 0.
    c1, c2, c3 : float
        Viscous friction coefficients (N·m·s/rad), >= 0.
    k1, k2 : float
        Torsional stiffness between disks 1-2 and 2-3 (N·m/rad); absent springs are 0.
    khw : float
        Hardware gain, so that the rigid body is ``theta_counts / u = khw / (J s^2)``.
    """

    config: int
    J1: float
    J2: float = 0.0
    J3: float = 0.0
    c1: float = 0.0
    c2: float = 0.0
    c3: float = 0.0
    k1: float = 0.0
    k2: float = 0.0
    khw: float = KHW_MANUAL

    def __post_init__(self) -> None:
        if isinstance(self.config, bool) or not isinstance(self.config, int | np.integer):
            raise TypeError(f"config={self.config!r} must be an int")
        if self.config not in (1, 2, 3):
            raise ValueError(f"config={self.config!r} must be 1, 2 or 3")
        names = ("J1", "J2", "J3", "c1", "c2", "c3", "k1", "k2", "khw")
        for name in names:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
                raise TypeError(f"{name}={value!r} must be a real number")
            if not math.isfinite(value) or value < 0:
                raise ValueError(f"{name}={value!r} must be finite and non-negative")
            object.__setattr__(self, name, float(value))
        n = self.config
        present = {"J1": 1, "J2": 2, "J3": 3, "k1": 2, "k2": 3, "khw": 1}
        for name, needs in present.items():
            if n >= needs and not getattr(self, name) > 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be positive for {n=}")
        absent = {"J2": 2, "J3": 3, "c2": 2, "c3": 3, "k1": 2, "k2": 3}
        for name, needs in absent.items():
            if n < needs and getattr(self, name) != 0.0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be 0 for config={n}")

    @property
    def n_disks(self) -> int:
        """Number of disks (equal to `config`)."""
        return int(self.config)

    @property
    def inertias(self) -> np.ndarray:
        """``[J1, J2, J3]`` (kg·m², zeros for absent disks)."""
        return np.array([self.J1, self.J2, self.J3])

    def with_weights(self, disk: int, n: int, radius_m: float) -> PlantParams:
        """Return these parameters with `n` more brass weights on `disk` at `radius_m` (§6.1i).

        §6.1i step 5. The weights' inertia `brass_weight_inertia` is added to ``J<disk>``.

        Parameters
        ----------
        disk : int
            Disk (1..`n_disks`) that carries the weights.
        n : int
            Number of weights added, >= 0.
        radius_m : float
            Distance (m) of the weights' centres from the shaft axis, >= 0.

        Returns
        -------
        PlantParams
            A copy with the larger inertia; the other parameters are unchanged.

        Examples
        --------
        >>> p = manual_plant(3).with_weights(1, 4, 0.09)
        >>> round(p.J1 - manual_plant(3).J1, 6)  # brass_weight_inertia(4, 0.09)
        0.016825
        """
        if isinstance(disk, bool) or not isinstance(disk, int | np.integer):
            raise TypeError(f"disk={disk!r} must be an int")
        if not 1 <= disk <= self.n_disks:
            raise ValueError(f"disk={disk!r} must be 1..{self.n_disks} for config={self.config}")
        key = f"J{int(disk)}"
        return replace(self, **{key: getattr(self, key) + brass_weight_inertia(n, radius_m)})


def brass_weight_inertia(n: int, radius_m: float) -> float:
    """Inertia (kg·m²) of `n` brass weights with centres at `radius_m` from the shaft axis.

    Each weight is a 500 g cylinder of 5.0 cm diameter: ``m R^2 + m r^2 / 2``.

    Parameters
    ----------
    n : int
        Number of weights, >= 0.
    radius_m : float
        Distance ``R`` (m) of their centres from the shaft axis, >= 0.

    Returns
    -------
    float
        The inertia (kg·m²).

    Examples
    --------
    >>> round(brass_weight_inertia(4, 0.09), 6)  # §6.1i: J_w = 0.016825 (exact)
    0.016825
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer):
        raise TypeError(f"n={n!r} must be an int")
    if n < 0:
        raise ValueError(f"{n=} must be non-negative")
    if isinstance(radius_m, bool) or not isinstance(radius_m, int | float | np.floating):
        raise TypeError(f"radius_m={radius_m!r} must be a real number")
    if not (math.isfinite(radius_m) and radius_m >= 0):
        raise ValueError(f"{radius_m=} must be finite and non-negative")
    m, r = WEIGHT_MASS_KG, WEIGHT_RADIUS_M
    return float(n * (m * radius_m**2 + 0.5 * m * r**2))


def manual_plant(config: int = 2, inertia: str = "nominal") -> PlantParams:
    """Return the manual's parameter set for Plant #`config` (§6.1i, Eq. 6.1-1i ... 6.1-6i, A.1i).

    `inertia` changes the payload as in §6.9i: ``"half"`` moves the two weights of the upper
    loaded disk (J2 for Plant #2, J1 for Plant #1) to 5.7 cm, ``"double"`` adds a pair at
    9.0 cm (9 % short of 2x). Plant #3 has no weights, so only ``"nominal"`` is allowed.

    Parameters
    ----------
    config : int
        Plant number of Fig. 6.1-2i: 1, 2 or 3.
    inertia : str
        ``"nominal"``, ``"half"`` or ``"double"`` payload (the last two for Plants #1, #2).

    Returns
    -------
    PlantParams
        The parameters, with ``khw = KHW_MANUAL``.

    Examples
    --------
    >>> p = manual_plant(2)
    >>> (p.J1, p.J2, p.k1)
    (0.0108, 0.0103, 1.37)
    >>> round(manual_plant(2, "double").J2 / p.J2, 2)
    1.82
    """
    one_to_three(config, "config")
    if inertia not in ("nominal", "half", "double"):
        raise ValueError(f"inertia={inertia!r} must be 'nominal', 'half' or 'double'")
    khw = KHW_MANUAL
    if config == 1:
        # §6.1i: the lower disk with two weights at 9 cm, J = J_d1 + J_w/2 = 0.0108 and
        # c = c_d1 = 0.007 (c* = 0.65 1/s). The manual's other Plant #1 numbers disagree with
        # these and with each other: A.1i "J=.0109; cstr=.948", Eq. 6.1-1i "s+.83".
        params = {"J1": 0.0108, "c1": 0.007}
    elif config == 2:
        # §6.1i answer B: J1 = 0.0108, J2 = 0.0103, c1 = 0.007, c2 = 0.001, k1 = 1.37.
        params = {"J1": 0.0108, "J2": 0.0103, "c1": 0.007, "c2": 0.001, "k1": 1.37}
    elif config == 3:
        # §6.1i answer A: the unloaded disks J_d1 = 0.0024, J_d2 = 0.0019 (the middle disk
        # "assumed to be the same" as the upper), c_d1 = 0.007, c_d2 = 0.001, k_d1 = 2.8,
        # k_d2 = 2.7. The state matrix of Eq. 6.1-6i prints the same numbers: -1167 = k1/J1,
        # -2.9 = c1/J1, 1474 = k1/J2. (Its input entry 6960 = 17.4/0.0025 and the modal
        # model Eq. 6.1-5i, 35.2 and 63.9 rad/s, come from another measurement of the unit.)
        params = {
            "J1": 0.0024,
            "J2": 0.0019,
            "J3": 0.0019,
            "c1": 0.007,
            "c2": 0.001,
            "c3": 0.001,
            "k1": 2.8,
            "k2": 2.7,
        }
    else:
        raise ValueError(f"config={config!r} must be 1, 2 or 3")
    if inertia != "nominal":
        if config == 3:
            raise ValueError(f"inertia={inertia!r} is only defined for config 1 and 2")
        key = "J1" if config == 1 else "J2"
        params[key] += _payload_change(inertia)
    return PlantParams(config=config, khw=khw, **params)


def _payload_change(inertia: str) -> float:
    """§6.9i: inertia added to the top loaded disk, whose two weights sit at 9 cm nominally.

    ``"half"`` moves them to 5.7 cm, ``"double"`` adds a second pair at 9 cm.
    """
    pair_9cm = brass_weight_inertia(2, 0.09)
    if inertia == "half":
        return brass_weight_inertia(2, 0.057) - pair_9cm
    return pair_9cm if inertia == "double" else 0.0


#: Physical disks of one apparatus used by each configuration (Fig. 6.1-2i): part 0 = lower
#: (driven) disk, 1 = middle, 2 = upper. Plant #2 is the lower and the upper disk, coupled by
#: both shafts in series (middle disk removed).
DISK_PARTS = {1: (0,), 2: (0, 2), 3: (0, 1, 2)}

#: Brass weights of each configuration as (part, n, radius_m): Plant #1 carries two weights at
#: 9 cm on the lower disk, Plant #2 two at 9 cm on the lower and two on the upper disk
#: (§6.1i answer B: J = J_d + J_w/2), Plant #3 none.
_PAYLOAD = {1: ((0, 2, 0.09),), 2: ((0, 2, 0.09), (2, 2, 0.09)), 3: ()}


@dataclass(frozen=True)
class UnitHardware:
    """The physical parts of one Model 205 apparatus, from which Plants #1-#3 are assembled.

    One truth per unit: every configuration of the virtual rig is built from these parts
    (disks, shafts, the brass weights of `brass_weight_inertia` and the drive), so the
    §6.1i identification of the disks predicts the assembled plants. `NOMINAL_UNIT` is the
    manual's apparatus; ``Rig(unit=n)`` draws a spread around it. Coulomb friction is not
    here: it is an imperfection (``Imperfections.coulomb_nm``) that can be switched off.

    Attributes
    ----------
    J_disk : tuple of float
        Inertias (kg·m²) of the unloaded lower, middle and upper disks (the lower includes
        the drive train). Nominal: §6.1i J_d1 = 0.0024, J_d2 = 0.0019 (middle = upper).
    c_disk : tuple of float
        Viscous friction (N·m·s/rad) of the three disks' bearings. Nominal §6.1i c_d1 =
        0.007, c_d2 = 0.001 (middle = upper); with the small Coulomb friction of
        `Imperfections` the §6.1i decrements still give the printed values.
    k_shaft : tuple of float
        Stiffness (N·m/rad) of the lower (disk 1-2) and upper (disk 2-3) shaft. Nominal
        §6.1i k_d1 = 2.8, k_d2 = 2.7.
    khw : float
        Hardware gain (§6.1i: 17.4).
    """

    J_disk: tuple[float, float, float] = (0.0024, 0.0019, 0.0019)
    c_disk: tuple[float, float, float] = (0.007, 0.001, 0.001)
    k_shaft: tuple[float, float] = (2.8, 2.7)
    khw: float = KHW_MANUAL

    def __post_init__(self) -> None:
        for name, size in (("J_disk", 3), ("c_disk", 3), ("k_shaft", 2)):
            values = getattr(self, name)
            arr = real_array(values, name)
            if arr.shape != (size,):
                raise ValueError(f"{name}={values!r} must have {size} values")
            if not np.all(np.isfinite(arr)) or np.any(arr < 0):
                raise ValueError(f"{name}={values!r} must be finite and non-negative")
            if name != "c_disk" and not np.all(arr > 0):
                raise ValueError(f"{name}={values!r} must be positive")
            object.__setattr__(self, name, tuple(float(x) for x in arr))
        if isinstance(self.khw, bool) or not isinstance(self.khw, int | float | np.floating):
            raise TypeError(f"khw={self.khw!r} must be a real number")
        if not (math.isfinite(self.khw) and self.khw > 0):
            raise ValueError(f"khw={self.khw!r} must be positive and finite")
        object.__setattr__(self, "khw", float(self.khw))

    def plant(self, config: int, inertia: str = "nominal") -> PlantParams:
        """Assemble Plant #`config` of Fig. 6.1-2i from these parts.

        Plant #1: the lower disk with two weights at 9 cm. Plant #2: the lower and the upper
        disk, each with two weights at 9 cm, on the two shafts in series. Plant #3: the
        three unloaded disks. `inertia` changes the payload as in §6.9i (see `manual_plant`).

        Parameters
        ----------
        config : int
            Plant number 1, 2 or 3.
        inertia : str
            ``"nominal"``, ``"half"`` or ``"double"`` (the last two for Plants #1, #2).

        Returns
        -------
        PlantParams
            The assembled plant (viscous damping of the disks' bearings).

        Examples
        --------
        >>> p = NOMINAL_UNIT.plant(2)
        >>> round(p.J1, 5), round(p.J2, 5), round(p.k1, 4)
        (0.01081, 0.01031, 1.3745)
        """
        config = one_to_three(config, "config")
        if inertia not in ("nominal", "half", "double"):
            raise ValueError(f"inertia={inertia!r} must be 'nominal', 'half' or 'double'")
        if inertia != "nominal" and config == 3:
            raise ValueError(f"inertia={inertia!r} is only defined for config 1 and 2")
        parts = DISK_PARTS[config]
        J = {part: self.J_disk[part] for part in parts}
        for part, n, radius in _PAYLOAD[config]:
            J[part] += brass_weight_inertia(n, radius)
        J[parts[-1]] += _payload_change(inertia)  # the weights of the top loaded disk
        lo, up = self.k_shaft
        names = {}
        for i, part in enumerate(parts):
            names[f"J{i + 1}"] = J[part]
            names[f"c{i + 1}"] = self.c_disk[part]
        if config == 2:
            names["k1"] = lo * up / (lo + up)
        elif config == 3:
            names["k1"], names["k2"] = lo, up
        return PlantParams(config=config, khw=self.khw, **names)


#: The manual's apparatus (§6.1i): the parts of `UnitHardware` at their default values.
NOMINAL_UNIT = UnitHardware()


def normalize_weights(weights: Iterable) -> tuple[tuple[int, int, float], ...]:
    """Validate extra brass weights as a tuple of ``(disk, n, radius_m)`` triples.

    Parameters
    ----------
    weights : sequence of (disk, n, radius_m)
        E.g. ``((1, 4, 0.09),)``: four weights at 9 cm on disk 1.

    Returns
    -------
    tuple of tuple
        The triples as tuples (the values are checked by `PlantParams.with_weights`).

    Raises
    ------
    TypeError, ValueError
        If `weights` is not a sequence of triples.
    """
    try:
        if isinstance(weights, str):
            raise TypeError
        items = tuple(tuple(w) for w in weights)
    except TypeError:
        raise TypeError(f"weights={weights!r} must be a sequence of (disk, n, radius_m)") from None
    for w in items:
        if len(w) != 3:
            raise ValueError(f"weights entry {w!r} must be (disk, n, radius_m)")
    return items


def mount_weights(params: PlantParams, weights: Iterable) -> PlantParams:
    """Return `params` with every ``(disk, n, radius_m)`` of `weights` mounted.

    Parameters
    ----------
    params : PlantParams
        The plant.
    weights : sequence of (disk, n, radius_m)
        Brass weights to add (see `normalize_weights`).

    Returns
    -------
    PlantParams
        The plant with the weights' inertia added to their disks.

    Examples
    --------
    >>> round(mount_weights(manual_plant(3), ((1, 4, 0.09),)).J1, 6)  # 0.0024 + 0.016825
    0.019225
    """
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    for w in normalize_weights(weights):
        try:
            params = params.with_weights(*w)
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"weights entry {w!r}: {exc}") from None
    return params


def plant_matrices(params: PlantParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous-time ``A``, ``B_u`` and ``B_torque`` of the A.1i state-space form.

    States are ``[theta1, omega1, theta2, omega2, theta3, omega3]`` (counts, counts/s) for the
    disks present. ``B_u`` (shape ``(n,)``) is the control-effort input (``khw/J1`` into
    omega1); ``B_torque`` (shape ``(n, n_disks)``) maps a torque in N·m on disk i to
    counts/s² (``KE/J_i``).

    Parameters
    ----------
    params : PlantParams
        The physical parameters; ``n = 2 * params.n_disks`` states.

    Returns
    -------
    A : numpy.ndarray
        State matrix, shape ``(n, n)``.
    B_u : numpy.ndarray
        Control-effort input, shape ``(n,)``.
    B_torque : numpy.ndarray
        Torque inputs (N·m on each disk), shape ``(n, n_disks)``.

    Examples
    --------
    >>> A, Bu, Bt = plant_matrices(manual_plant(2))
    >>> np.round(A[1], 3).tolist()  # Eq. 6.1-4i, second row
    [-126.852, -0.648, 126.852, 0.0]
    """
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    n = params.n_disks
    J = params.inertias[:n]
    c = np.array([params.c1, params.c2, params.c3])[:n]
    k = np.array([params.k1, params.k2])[: n - 1]
    # Stiffness matrix of the chain disk1 - k1 - disk2 - k2 - disk3.
    K = np.zeros((n, n))
    for i, ki in enumerate(k):
        K[i, i] += ki
        K[i + 1, i + 1] += ki
        K[i, i + 1] -= ki
        K[i + 1, i] -= ki
    A = np.zeros((2 * n, 2 * n))
    for i in range(n):
        A[2 * i, 2 * i + 1] = 1.0
        A[2 * i + 1, 0::2] = -K[i] / J[i]
        A[2 * i + 1, 2 * i + 1] = -c[i] / J[i]
    A[A == 0.0] = 0.0  # no negative zeros
    Bu = np.zeros(2 * n)
    Bu[1] = params.khw / J[0]
    Bt = np.zeros((2 * n, n))
    for i in range(n):
        Bt[2 * i + 1, i] = KE / J[i]
    return A, Bu, Bt


def plant_ss(params: PlantParams) -> control.StateSpace:
    """State-space model (A.1i form) from control effort `u` to every disk position (counts).

    Parameters
    ----------
    params : PlantParams
        The physical parameters.

    Returns
    -------
    control.StateSpace
        Continuous-time model with input ``"u"``, outputs ``"theta1"``... (counts) and states
        ``theta1, omega1, ...`` as in `plant_matrices`.

    Examples
    --------
    >>> sys = plant_ss(manual_plant(2))
    >>> sys.nstates, sys.ninputs, sys.noutputs
    (4, 1, 2)
    """
    import control

    A, Bu, _ = plant_matrices(params)
    n = params.n_disks
    C = np.zeros((n, 2 * n))
    for i in range(n):
        C[i, 2 * i] = 1.0
    names = [f"theta{i + 1}" for i in range(n)]
    states = [s for i in range(n) for s in (f"theta{i + 1}", f"omega{i + 1}")]
    return control.ss(
        A, Bu.reshape(-1, 1), C, np.zeros((n, 1)), inputs=["u"], outputs=names, states=states
    )


def _quad(sigma: float, omega: float) -> np.ndarray:
    """Coefficients of ``(s + sigma)^2 + omega^2``."""
    return np.array([1.0, 2.0 * sigma, sigma**2 + omega**2])


def plant_tf_modal(config: int) -> dict[str, control.TransferFunction]:
    """Transfer functions ``theta_i(s)/u(s)`` from the modal numbers of Eq. 6.1-1i ... 6.1-5i.

    Parameters
    ----------
    config : int
        Plant number of Fig. 6.1-2i: 1, 2 or 3.

    Returns
    -------
    dict of str to control.TransferFunction
        ``{"theta1": ..., "theta2": ...}``, one entry per disk of the plant (counts per unit
        of control effort).

    Examples
    --------
    >>> G = plant_tf_modal(2)
    >>> sorted(G)
    ['theta1', 'theta2']
    """
    import control

    one_to_three(config, "config")
    s = np.array([1.0, 0.0])
    if config == 1:
        # Eq. 6.1-1i: theta/u = 1600 / (s (s + .83)).
        return {"theta1": control.tf([1600.0], np.polymul(s, [1.0, 0.83]))}
    if config == 2:
        # Eq. 6.1-3i: khw N1 = 1600 ((s+0.19)^2 + 11.15^2), khw N2 = 200,000,
        # D = s (s+0.69) ((s+0.38)^2 + 15.71^2).
        D = np.polymul(np.polymul(s, [1.0, 0.69]), _quad(0.38, 15.71))
        return {
            "theta1": control.tf(1600.0 * _quad(0.19, 11.15), D),
            "theta2": control.tf([200000.0], D),
        }
    if config == 3:
        # Eq. 6.1-5i: khw N1 = 6960 ((s+0.40)^2 + 23.1^2)((s+0.41)^2 + 60.1^2),
        # khw N2 = 10.4e6 ((s+0.42)^2 + 37.3^2) (OCR "10.4x104"), D = s (s+1.60)
        # ((s+0.85)^2 + 35.2^2)((s+0.58)^2 + 63.9^2). khw N3 is illegible ("1.51x10^10"?):
        # we use 10.4e6 * (0.42^2 + 37.3^2) = 1.447e10, which makes N3 = N2(0) as the J/c/k
        # model requires.
        D = np.polymul(np.polymul(s, [1.0, 1.60]), np.polymul(_quad(0.85, 35.2), _quad(0.58, 63.9)))
        N2 = 10.4e6 * _quad(0.42, 37.3)
        return {
            "theta1": control.tf(6960.0 * np.polymul(_quad(0.40, 23.1), _quad(0.41, 60.1)), D),
            "theta2": control.tf(N2, D),
            "theta3": control.tf([N2[-1]], D),
        }
    raise ValueError(f"config={config!r} must be 1, 2 or 3")
