"""Surrogate US-R voice-coil plant P(s), its imperfect mechanism, input domains and disturbances.

Surrogate: reconstructed from the text of O'Brien & O'Brien (2019) §6.1-6.5; the paper's
Table 1 (pole-zero-gain model of P) is not available, so every number here is a documented
choice that reproduces the properties the text states, not a printed value.

Units: drive ``u`` in volts at the actuator driver input; sensor signal ``y`` in volts (a
position sensor of ``sensor_v_per_m`` V/m after the sensor electronics).
"""

from __future__ import annotations

import functools
from collections.abc import Iterable
from dataclasses import dataclass, field

import control
import numpy as np
from numpy.typing import ArrayLike

from ndclab import validate
from ndclab.nonlinear import mechanism_kernel as _mk
from ndclab.nonlinear.loopfactors import zpk_hz

__all__ = [
    "as_generator",
    "Mechanism",
    "surrogate_plant",
    "simulate_open_loop",
    "InputDomains",
    "DEFAULT_EPS1_V",
    "DISTURBANCE_LEVELS_VRMS",
    "disturbance_rms", "disturbance_levels",
    "disturbance",
]

_TWO_PI = 2.0 * np.pi
_M = 0.05
_C = _TWO_PI * 60.0 * _M
_K = _C * _TWO_PI * 0.5


@dataclass(frozen=True)
class Mechanism:
    """Surrogate voice-coil mechanism: the nonlinear plant behind P(s).

    Drive -> saturation -> force -> mass + spring with Dahl friction -> position sensor -> rest
    of P (sensor lag, helical spring, modes).

    Surrogate: reconstructed from the text of O'Brien & O'Brien (2019) §6.3-6.5; the paper's
    Table 1 is not available. With ``friction_n = 0`` the mechanism is exactly linear and its
    transfer function is :meth:`linear_plant` (= :func:`surrogate_plant`).

    Choices (all surrogate):

    * mass 0.05 kg; viscous damping c = 2 pi 60 Hz * m (mostly the back-EMF of a voltage-driven
      coil, c = kf^2/R): the mechanical pole c/m at 60 Hz is the first pole of the third-order
      roll-off "starting in the 50-100 Hz interval" (§6.3);
    * spring k = c * 2 pi 0.5 Hz: the other mechanical pole, k/c = 0.5 Hz, so that the response
      is first order (-20 dB/dec) from 0.5 Hz to 60 Hz, the "roughly first-order slope" of
      §6.5, and m, c, k are heavily overdamped (zeta = 5.5);
    * rest of P (unity DC gain): a real pole at 100 Hz (sensor electronics, third pole of the
      roll-off); the helical-spring zero-pole pair, zeros at 75 Hz and poles at 85 Hz,
      zeta 0.15 (§6.5, "the zero-pole combination at 80 Hz"); lightly damped modes at 380 Hz
      (zeta 0.02, zeros at 450 Hz) and 850 Hz (zeta 0.015, zeros at 1 kHz), which the
      controller must gain-stabilise (§6.3);
    * LuGre friction without micro-damping (sigma1 = 0; its viscous term is c): friction
      force sigma0*z, dz/dt = v - sigma0 |v| z / g(v), g(v) = Fc + (Fs - Fc) exp(-(v/vs)^2).
      This is the Dahl model (pre-sliding stiffness sigma0, Coulomb level Fc; the paper's
      reference [20] found Dahl the most suitable friction model for compensation) with a
      Stribeck breakaway level Fs > Fc. Plain Dahl (Fs = Fc) cannot give both shapes of Fig. 7
      at once: tuned for a stuck, nearly zero-slope 0.01 Vrms response it loses ~9 dB at
      0.05 Vrms, tuned for a few dB at 0.05 Vrms the 0.01 Vrms slope stays near -4 dB/oct.
      The breakaway keeps small drives in pre-sliding (spring-like, zero slope up to
      sigma0/c ~ 170 Hz) while sliding motion sees only the small Coulomb level, whose
      equivalent viscous damping ~ Fc/rms(v) gives the "gain shift" at 0.05-0.2 Vrms.
      sigma1 = 0 since micro-damping only adds damping in pre-sliding, which Fig. 7 does not
      show. Fc = 8 mN, Fs = 50 mN, vs = 0.3 mm/s, sigma0 = 20 kN/m were tuned by white-noise
      identification at 5 kHz (8 s records) to: 0.01 Vrms slope -0.8 dB/oct over 10-50 Hz
      (P: -7.8); deficits vs P over 16-24 Hz of 17.6 / 5.4 / 2.3 / 1.1 / 0.5 / 0.3 dB at
      0.01 / 0.05 / 0.1 / 0.2 / 0.4 / 0.6 Vrms; all within 0.4 dB of P over 300-600 Hz;
    * saturation at +-0.2 V (B3, "the limit of the voice coil", §6.6).

    Attributes
    ----------
    mass_kg, damping_ns_per_m, spring_n_per_m : float
        Moving mass (kg), viscous damping incl. back-EMF (N·s/m) and spring stiffness (N/m).
    force_per_volt : float
        Drive-to-force constant (N/V).
    sensor_v_per_m : float
        Position sensor gain (V/m) at DC.
    friction_n : float
        Coulomb (sliding) friction level Fc (N); 0 disables friction.
    breakaway_n : float
        Breakaway (static) friction level Fs >= Fc (N).
    stribeck_m_per_s : float
        Stribeck velocity vs (m/s).
    presliding_n_per_m : float
        Pre-sliding stiffness sigma0 (N/m).
    u_limit_v : float
        Drive saturation (V); ``np.inf`` removes it.
    rest_zeros, rest_poles : tuple of float or (float, float)
        Rest of P as ``loopfactors.zpk_hz`` factors (Hz or (Hz, zeta)), unity DC gain.
    max_substep_s : float
        Largest integration sub-step (s) of the kernel.
    """

    mass_kg: float = _M
    damping_ns_per_m: float = _C
    spring_n_per_m: float = _K
    force_per_volt: float = 1.25
    sensor_v_per_m: float = 1000.0
    friction_n: float = 0.008
    breakaway_n: float = 0.05
    stribeck_m_per_s: float = 3e-4
    presliding_n_per_m: float = 20000.0
    u_limit_v: float = 0.2
    rest_zeros: tuple = field(default=((75.0, 0.15), (450.0, 0.02), (1000.0, 0.02)))
    rest_poles: tuple = field(default=(100.0, (85.0, 0.15), (380.0, 0.02), (850.0, 0.015)))
    max_substep_s: float = 5e-5

    def __post_init__(self):
        for name in ("mass_kg", "damping_ns_per_m", "force_per_volt", "sensor_v_per_m",
                     "u_limit_v", "max_substep_s", "stribeck_m_per_s"):
            validate.real(getattr(self, name), name, ">0", inf_ok=name == "u_limit_v")
        for name in ("spring_n_per_m", "friction_n", "breakaway_n", "presliding_n_per_m"):
            validate.real(getattr(self, name), name, ">=0")
        if self.breakaway_n < self.friction_n:
            raise ValueError(f"breakaway_n={self.breakaway_n!r} must be >= "
                             f"friction_n={self.friction_n!r}")
        for name in ("rest_zeros", "rest_poles"):
            items = getattr(self, name)
            if not isinstance(items, tuple | list):
                raise TypeError(f"{name}={items!r} must be a tuple of f_hz or (f_hz, zeta)")
            for item in items:
                if isinstance(item, tuple) and len(item) != 2:
                    raise ValueError(f"{name} item {item!r} must be f_hz or (f_hz, zeta)")
                for x in item if isinstance(item, tuple) else (item,):
                    validate.real(x, f"{name} item", ">0")

    def rest_of_plant(self) -> control.StateSpace:
        """Return R(s): sensor lag, helical-spring pair and high-frequency modes (unity DC gain).

        Returns
        -------
        control.StateSpace
            SISO model of :attr:`rest_zeros` / :attr:`rest_poles`, sensor volts in and out
            (built once per mechanism).
        """
        return self._rest

    @functools.cached_property
    def _rest(self) -> control.StateSpace:
        # built once per mechanism: every simulation asks for it, a live panel several times
        return zpk_hz(list(self.rest_zeros), list(self.rest_poles), 1.0)

    def _mass(self, extra_stiffness: float = 0.0) -> control.StateSpace:
        m, c = self.mass_kg, self.damping_ns_per_m
        k = self.spring_n_per_m + extra_stiffness
        g = self.force_per_volt * self.sensor_v_per_m
        # states [q, v] scaled by the sensor gain so that the output is volts
        return control.ss([[0.0, 1.0], [-k / m, -c / m]], [[0.0], [g / m]], [[1.0, 0.0]], 0.0)

    def linear_plant(self) -> control.StateSpace:
        """Return the friction-free model drive (V) -> sensor (V): the mid-range (U2) plant P(s).

        Returns
        -------
        control.StateSpace
            Mass, damper and spring in series with :meth:`rest_of_plant`; SISO, strictly
            proper, ``2 + R.nstates`` states.
        """
        return control.series(self._mass(), self.rest_of_plant())

    def presliding_plant(self) -> control.StateSpace:
        """Return the small-signal model, friction replaced by its pre-sliding spring sigma0.

        This is the U1 limit of the mechanism: stuck in pre-sliding, the friction acts as an
        extra spring of stiffness ``presliding_n_per_m``.

        Returns
        -------
        control.StateSpace
            As :meth:`linear_plant`, with spring ``spring_n_per_m + presliding_n_per_m``.
        """
        return control.series(self._mass(self.presliding_n_per_m), self.rest_of_plant())

    def params_array(self, dt: float) -> np.ndarray:
        """Return the plain parameter array for the kernel at sample period `dt` (s).

        The layout is that of :func:`ndclab.nonlinear.mechanism_kernel.pack_params`: the scalar
        parameters, the sub-step count, then R(s) discretised (ZOH) at the sub-step.

        Parameters
        ----------
        dt : float
            Sample period (s), positive; it is split into ``ceil(dt / max_substep_s)``
            integration sub-steps.

        Returns
        -------
        numpy.ndarray
            One-dimensional float array, read by the compiled mechanism kernel.

        Examples
        --------
        >>> p = Mechanism().params_array(2e-4)
        >>> int(p[1]), Mechanism().initial_state().shape
        (4, (10,))
        """
        validate.real(dt, "dt", ">0")
        nsub = max(1, int(np.ceil(dt / self.max_substep_s - 1e-9)))
        Rd = control.c2d(self.rest_of_plant(), dt / nsub, "zoh")
        nr = Rd.nstates
        head = np.array([dt, nsub, self.mass_kg, self.damping_ns_per_m, self.spring_n_per_m,
                         self.force_per_volt, self.sensor_v_per_m, self.friction_n,
                         self.breakaway_n, self.stribeck_m_per_s, self.presliding_n_per_m,
                         self.u_limit_v, nr], float)
        return _mk.pack_params(head, np.asarray(Rd.A), np.asarray(Rd.B)[:, 0],
                               np.asarray(Rd.C)[0], float(np.asarray(Rd.D)[0, 0]))

    def initial_state(self) -> np.ndarray:
        """Return the zero state (at rest, no friction stress): ``[q, v, z, r...]``.

        Returns
        -------
        numpy.ndarray
            Zeros, shape ``(3 + R.nstates,)``: position (V) and velocity (V/s), both scaled
            by the sensor gain, friction state z, then the states of :meth:`rest_of_plant`.
        """
        return np.zeros(3 + self.rest_of_plant().nstates)


def surrogate_plant() -> control.StateSpace:
    """Surrogate plant P(s) of the US-R voice coil: drive (V) -> sensor signal (V).

    Surrogate: reconstructed from the text of O'Brien & O'Brien (2019) §6.3-6.5; the paper's
    Table 1 is not available. P is the friction-free linear model of :class:`Mechanism`
    (9 states): first-order slope from 0.5 Hz to 60 Hz, poles at 60 Hz (mechanical) and
    100 Hz (sensor) for the third-order roll-off, the helical-spring zero-pole pair (zeros
    75 Hz, poles 85 Hz, zeta 0.15), and lightly damped modes at 380 Hz and 850 Hz.

    Returns
    -------
    control.StateSpace
        One input (actuator drive, V), one output (sensor signal, V); strictly proper.

    Examples
    --------
    >>> P = surrogate_plant()
    >>> P.nstates, round(float(abs(P(2j * np.pi * 10.0))), 3)
    (9, 1.039)
    """
    return Mechanism().linear_plant()


def simulate_open_loop(mech: Mechanism, u: ArrayLike, fs: float) -> np.ndarray:
    """Sensor response (V) of `mech` from rest to drive record `u` (V), sampled at `fs` (Hz).

    The drive is held over each period (ZOH); ``y[k]`` is measured before ``u[k]`` is applied.

    Parameters
    ----------
    mech : Mechanism
        The mechanism, started at rest (:meth:`Mechanism.initial_state`).
    u : array_like
        Drive record (V), one-dimensional, finite, shape ``(n_steps,)``.
    fs : float
        Sample rate (Hz), positive.

    Returns
    -------
    numpy.ndarray
        Sensor signal (V), shape ``(n_steps,)``.

    Examples
    --------
    >>> y = simulate_open_loop(Mechanism(friction_n=0.0), np.full(25000, 0.01), 5000.0)
    >>> round(float(y[-1] / 0.01), 2), round(float(surrogate_plant().dcgain()), 2)
    (21.11, 21.11)
    """
    if not isinstance(mech, Mechanism):
        raise TypeError(f"mech must be a Mechanism, got {type(mech).__name__}")
    validate.real(fs, "fs", ">0")
    u = np.ascontiguousarray(validate.array(u, "u"))
    if u.ndim != 1 or u.size == 0:
        raise ValueError(f"u must be one-dimensional and not empty, got shape {u.shape}")
    dt = 1.0 / float(fs)
    y, _ = _mk.mech_run(mech.initial_state(), u, mech.params_array(dt), dt)
    return y


# ----------------------------------------------------------------------------- input domains
#: eps1 (V): ``identification.choose_eps1(Mechanism(), rng=seed)`` gives 0.040-0.041 V for seeds
#: 0-2 (the drive rms at which the modulus over 5-50 Hz recovers to within 6 dB of the 0.5 Vrms
#: one).
#: 20 % of the 0.2 V range; the paper's PLR limits (0.003-0.014 V) all lie inside U1.
DEFAULT_EPS1_V = 0.04

@dataclass(frozen=True)
class InputDomains:
    """Actuator input domains of §3: U1 = {|u| <= eps1}, U2 = {eps1 < |u| <= act}, U3 = {|u| > act}.

    Attributes
    ----------
    eps1 : float
        Width of U1 (V): below it the mechanism imperfections dominate (see
        :func:`ndclab.obrien2019.identification.choose_eps1`).
    act : float
        Actuator limit (V), 0.2 V for the voice coil (B3).
    """

    eps1: float = DEFAULT_EPS1_V
    act: float = 0.2

    def __post_init__(self):
        validate.real(self.act, "act", ">0")
        if not (0.0 < validate.real(self.eps1, "eps1") < self.act):
            raise ValueError(f"eps1={self.eps1!r} must satisfy 0 < eps1 < act={self.act!r}")

    def classify(self, u: ArrayLike) -> np.ndarray:
        """Return the domain index 1, 2 or 3 of each sample of `u` (int8, same shape).

        Parameters
        ----------
        u : array_like
            Actuator input samples (V), finite, any shape.

        Returns
        -------
        numpy.ndarray
            int8 array of the shape of `u`: 1 where ``|u| <= eps1``, 3 where ``|u| > act``,
            2 elsewhere.

        Examples
        --------
        >>> InputDomains(0.05, 0.2).classify([0.01, -0.1, 0.3, 0.05])
        array([1, 2, 3, 1], dtype=int8)
        """
        a = np.abs(validate.array(u, "u"))
        out = np.full(a.shape, 2, dtype=np.int8)
        out[a <= self.eps1] = 1
        out[a > self.act] = 3
        return out

    def fractions(self, u: ArrayLike) -> tuple[float, float, float]:
        """Return the fractions of the samples of `u` in U1, U2, U3.

        Parameters
        ----------
        u : array_like
            Actuator input samples (V), finite, not empty, any shape.

        Returns
        -------
        tuple of float
            Fractions (0-1) of the samples in U1, U2 and U3; they sum to 1.
        """
        c = self.classify(u).ravel()
        if c.size == 0:
            raise ValueError("u must not be empty")
        return tuple(float(np.mean(c == k)) for k in (1, 2, 3))


def as_generator(rng: np.random.Generator | int) -> np.random.Generator:
    """Return `rng` as a numpy Generator (an int is a seed; nothing else is accepted).

    Parameters
    ----------
    rng : numpy.random.Generator or int
        A generator, or a seed.

    Returns
    -------
    numpy.random.Generator
        The generator.
    """
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool):
        if rng < 0:
            raise ValueError(f"rng={rng!r} must be a non-negative seed")
        return np.random.default_rng(int(rng))
    raise TypeError(f"rng must be a numpy Generator or an int seed, got {type(rng).__name__}")


# ----------------------------------------------------------------------------- disturbances
#: Disturbance levels 0-4 of §6.1: rms (V) of the zero-mean Gaussian driver-input signal at
#: fs = 5 kHz (white, independent samples). Surrogate choice: the paper gives no values. They
#: were set through the linear loop of P and the §6.4 C(s) (u = -T/(1+T) d, u_rms = 0.29 d_rms
#: at 5 kHz) so that the *control input* falls where §6.1 says, with eps1 = 0.04 V:
#: Level 0 (u ~ 3 mV) and 1 (u ~ 9 mV) in U1; Level 2 (u ~ 29 mV) in U1 and U2; Level 3
#: (u ~ 87 mV) principally in U2; Level 4 (u ~ 0.2 V) beyond +-0.2 V about a third of the time.
DISTURBANCE_LEVELS_VRMS = (0.01, 0.03, 0.1, 0.3, 0.7)
_FS_REF = 5000.0


def disturbance_rms(level: int, fs: float = _FS_REF) -> float:
    """Driver-input rms (V) of disturbance `level` (0-4) at sample rate `fs`.

    The level fixes the power spectral density, so the rms scales as ``sqrt(fs / 5 kHz)``.

    Parameters
    ----------
    level : int
        Disturbance level 0-4 of §6.1 (see :data:`DISTURBANCE_LEVELS_VRMS`).
    fs : float
        Sample rate (Hz), positive; 5 kHz gives the tabulated rms.

    Returns
    -------
    float
        Standard deviation (V) of the white driver-input disturbance.

    Examples
    --------
    >>> disturbance_rms(3), round(disturbance_rms(3, fs=1250.0), 3)
    (0.3, 0.15)
    """
    if isinstance(level, bool) or not isinstance(level, (int, np.integer)):
        raise TypeError(f"level must be an int 0-4, got {level!r}")
    if not 0 <= int(level) < len(DISTURBANCE_LEVELS_VRMS):
        raise ValueError(f"{level=} must be 0, 1, 2, 3 or 4")
    validate.real(fs, "fs", ">0")
    return float(DISTURBANCE_LEVELS_VRMS[int(level)] * np.sqrt(fs / _FS_REF))


def disturbance_levels(levels: Iterable[int] = (0, 1, 2, 3, 4),
                       fs: float = _FS_REF) -> dict[int, float]:
    """Return ``{level: rms}`` of the disturbance levels at `fs`, for ``ndcsim.simulate_batch``.

    Parameters
    ----------
    levels : iterable of int
        Disturbance levels 0-4 of §6.1, in the order wanted.
    fs : float
        Sample rate (Hz), positive.

    Returns
    -------
    dict of int to float
        Driver-input rms (V) of each level at `fs` (:func:`disturbance_rms`).

    Examples
    --------
    >>> disturbance_levels((0, 4))
    {0: 0.01, 4: 0.7}
    """
    if isinstance(levels, str) or not isinstance(levels, Iterable):
        raise TypeError(f"levels={levels!r} must be an iterable of ints 0-4")
    levels = tuple(levels)
    if not levels:
        raise ValueError(f"{levels=} must not be empty")
    for lev in levels:
        validate.integer(lev, "levels item", 0, len(DISTURBANCE_LEVELS_VRMS) - 1)
    return {int(lev): disturbance_rms(lev, fs) for lev in levels}


def disturbance(level: int, n: int, fs: float, rng: np.random.Generator | int) -> np.ndarray:
    """Return a zero-mean Gaussian disturbance record (V) of `level`, `n` samples at `fs`.

    Parameters
    ----------
    level : int
        Disturbance level 0-4 of §6.1.
    n : int
        Number of samples, non-negative.
    fs : float
        Sample rate (Hz), positive; it sets the rms (:func:`disturbance_rms`).
    rng : numpy.random.Generator or int
        Random source (an int is a seed).

    Returns
    -------
    numpy.ndarray
        White disturbance at the driver input (V), shape ``(n,)``.

    Examples
    --------
    >>> d = disturbance(2, 50000, 5000.0, rng=0)
    >>> d.shape, round(float(d.std()), 2)
    ((50000,), 0.1)
    """
    validate.integer(n, "n", 0)
    sigma = disturbance_rms(level, fs)
    return sigma * as_generator(rng).standard_normal(int(n))
