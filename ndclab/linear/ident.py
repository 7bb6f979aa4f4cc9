"""Plant identification for the Model 205 (§6.1i): J/c/k from free oscillations, khw, spin-down."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import integrate

from ndclab.linear._common import numeric
from ndclab.linear._records import check_record
from ndclab.linear.freedecay import FreeResponse
from ndclab.validate import flag, nonnegative, positive, real

__all__ = [
    "DiskParams", "KhwEstimate", "SpinDown", "TwoDiskParams",
    "jck_from_free_oscillation", "khw_from_acceleration", "spin_down", "two_disk_params",
]

# Appendix A.1i: kc = 10/32768 V per DAC count, ks = 32 (software gain).
_KC = 10.0 / 32768.0
_KS = 32.0


@dataclass(frozen=True)
class DiskParams:
    """Inertia, spring and damping of one disk from two free-oscillation tests (§6.1i).

    Attributes
    ----------
    J : float
        Inertia of the unloaded disk (kg·m²): ``J = J_added ωw² / (ωn² - ωw²)``.
    J_loaded : float
        ``J + J_added`` (kg·m²).
    k : float
        Torsional stiffness seen by the disk (N·m/rad): ``k = J ωn²``.
    c : float
        Viscous damping from the unloaded test, ``2 ζ ωn J`` (N·m·s/rad); the manual uses
        this one (the lower value, conservative for stability).
    c_loaded : float
        Damping from the loaded test, ``2 ζw ωw (J + J_added)``; Coulomb friction makes it
        differ from ``c``.
    omega_n, omega_n_loaded, zeta, zeta_loaded : float
        Natural frequencies (rad/s) and damping ratios of the two tests.
    assumptions : tuple of str
        The modelling assumptions behind the formulas.
    """

    J: float
    J_loaded: float
    k: float
    c: float
    c_loaded: float
    omega_n: float
    omega_n_loaded: float
    zeta: float
    zeta_loaded: float
    assumptions: tuple[str, ...]


_JCK_ASSUMPTIONS = (
    "each test is a single-degree-of-freedom oscillator J θ'' + c θ' + k θ = 0 "
    "(the other disks clamped)",
    "the added weights change the inertia only, by exactly J_added; k is unchanged",
    "friction is viscous (c); the decrement-based c is an equivalent value for Coulomb friction",
    "c is taken from the unloaded test (manual §6.1i: lower, conservative)",
)


def jck_from_free_oscillation(test_unloaded: FreeResponse, test_loaded: FreeResponse,
                              J_added: float) -> DiskParams:
    """Disk inertia, stiffness and damping from tests without and with added weights.

    From ``ωn² = k/J`` and ``ωw² = k/(J + J_added)``:
    ``J = J_added ωw² / (ωn² - ωw²)``, ``k = J ωn²``, ``c = 2 ζ ωn J``.

    Parameters
    ----------
    test_unloaded, test_loaded : FreeResponse
        Free oscillations of the disk without and with the brass weights.
    J_added : float
        Inertia of the added weights about the shaft (kg·m²), e.g. 0.016825 for four 0.5 kg
        weights at 9 cm (§6.1i, includes each weight's inertia about its own centre).

    Returns
    -------
    DiskParams
        J, k, c of the disk, both tests' ωn and ζ, and the assumptions used.

    Examples
    --------
    >>> import numpy as np
    >>> from ndclab.linear.freedecay import free_response
    >>> t = np.arange(0, 8, 1e-3)
    >>> def decay(wn, z):
    ...     return free_response(t, np.exp(-z*wn*t) * np.cos(wn*np.sqrt(1-z*z)*t))
    >>> p = jck_from_free_oscillation(decay(38.0, 0.01), decay(12.0, 0.01), 0.016825)
    >>> round(p.J, 5), round(p.k, 3)
    (0.00186, 2.691)
    """
    for name, tst in (("test_unloaded", test_unloaded), ("test_loaded", test_loaded)):
        if not isinstance(tst, FreeResponse):
            raise TypeError(f"{name} must be a FreeResponse, got {type(tst).__name__}")
    positive(J_added, "J_added")
    wn, ww = test_unloaded.omega_n, test_loaded.omega_n
    if not wn > ww:
        raise ValueError(f"test_loaded must oscillate slower than test_unloaded: omega_n={wn}, "
                         f"loaded={ww}")
    J = J_added * ww**2 / (wn**2 - ww**2)
    return DiskParams(J=J, J_loaded=J + J_added, k=J * wn**2,
                      c=2 * test_unloaded.zeta * wn * J,
                      c_loaded=2 * test_loaded.zeta * ww * (J + J_added), omega_n=wn,
                      omega_n_loaded=ww, zeta=test_unloaded.zeta, zeta_loaded=test_loaded.zeta,
                      assumptions=_JCK_ASSUMPTIONS)


@dataclass(frozen=True)
class TwoDiskParams:
    """Plant #2 (disk 1 and disk 3, middle disk removed) parameters built from disk tests.

    Attributes
    ----------
    J1, J2 : float
        Lower and upper inertias including the weights mounted in the configuration (kg·m²).
    c1, c2 : float
        Viscous damping of the lower and upper disk (N·m·s/rad).
    k1 : float
        Stiffness between the disks: the two shaft springs in series,
        ``k_lower k_upper / (k_lower + k_upper)`` (N·m/rad).
    """

    J1: float
    J2: float
    c1: float
    c2: float
    k1: float


def two_disk_params(lower: DiskParams, upper: DiskParams, J_added_each: float) -> TwoDiskParams:
    """Combine the lower- and upper-disk tests into Plant #2 parameters (§6.1i, Question B).

    The tests are run with the middle disk clamped, so each disk sees one shaft spring; in
    Plant #2 the middle disk is removed and the springs act in series.

    Parameters
    ----------
    lower, upper : DiskParams
        Results for disk 1 (lower, with the drive) and disk 3 (upper).
    J_added_each : float
        Weight inertia mounted on each disk in the configuration (kg·m²); §6.1i uses
        ``Jw/2`` (two of the four weights per disk).

    Returns
    -------
    TwoDiskParams
        J1, J2, c1, c2 and the series stiffness k1 of Plant #2.

    Examples
    --------
    >>> a = ("",)
    >>> lo = DiskParams(0.0024, 0.0192, 2.7, 0.007, 0.007, 33.5, 11.9, 0.04, 0.04, a)
    >>> up = DiskParams(0.0019, 0.0187, 2.8, 0.001, 0.001, 38.4, 12.2, 0.01, 0.01, a)
    >>> p = two_disk_params(lo, up, 0.016825 / 2)
    >>> round(p.J1, 4), round(p.J2, 4), round(p.k1, 2)
    (0.0108, 0.0103, 1.37)
    """
    for name, d in (("lower", lower), ("upper", upper)):
        if not isinstance(d, DiskParams):
            raise TypeError(f"{name} must be a DiskParams, got {type(d).__name__}")
    nonnegative(J_added_each, "J_added_each")
    return TwoDiskParams(J1=lower.J + J_added_each, J2=upper.J + J_added_each, c1=lower.c,
                         c2=upper.c, k1=lower.k * upper.k / (lower.k + upper.k))


@dataclass(frozen=True)
class KhwEstimate:
    """Hardware gain from an open-loop acceleration test of a known inertia.

    Attributes
    ----------
    khw : float
        Hardware gain in the manual's units: counts per (controller effort unit) such that
        ``θ_counts'' = khw u / J``.
    gain_per_volt : float
        ``ka kt kp ke`` (N·m·counts/(V·rad)) = ``khw / (kc ks)``; §6.1i expects ≈ 1780.
    accel : float
        Fitted acceleration per unit input, ``θ'' / u`` (counts/s² per input unit).
    theta0, omega0 : float
        Fitted initial position (counts) and velocity (counts/s).
    c_star : float
        Fitted viscous rigid-body damping ``c/J`` (1/s); 0 unless ``fit_damping``.
    residual_rms : float
        RMS residual of the fit (counts).
    """

    khw: float
    gain_per_volt: float
    accel: float
    theta0: float
    omega0: float
    c_star: float
    residual_rms: float


def khw_from_acceleration(t: ArrayLike, y_counts: ArrayLike, u: float | ArrayLike, J: float, *,
                          u_units: str = "V", kc: float = _KC, ks: float = _KS,
                          fit_damping: bool = False) -> KhwEstimate:
    """Fit ``θ = θ0 + ω0 t + g ∬u`` (g = gain/J) to an open-loop step of a rigid body (§6.1i).

    For a constant step this is the manual's parabola ``θ = ½ (khw u / J) t²``; the double
    integral of the actual ``u`` also handles a step that starts inside the record. Viscous
    friction bends the parabola down (by about ``c* t/3`` relative over ``t``) and biases
    khw low; ``fit_damping=True`` fits ``θ'' = g u - c* θ'`` instead, i.e. adds the regressor
    ``-∫θ dt``. Coulomb friction during a one-signed motion is a constant deceleration,
    indistinguishable from a smaller ``u``: it biases khw low by ``T_c/(gain u)`` (use a
    drive well above friction, or average a positive and a negative step).

    Parameters
    ----------
    t : array_like, shape (n,)
        Times (s).
    y_counts : array_like, shape (n,)
        Encoder position (counts) of the driven disk.
    u : float or array_like, shape (n,)
        Drive: DAC volts (``u_units="V"``, as ``Run.control_v``) or controller effort
        (``u_units="effort"``, where volts = effort·ks·kc).
    J : float
        Known total inertia of the rigid body (kg·m²), e.g. disk 1 without springs plus
        weights (the manual: other disks disconnected).
    u_units : str
        ``"V"`` (DAC volts) or ``"effort"`` (controller effort units), the units of `u`.
    kc, ks : float
        DAC gain (V per count) and software gain (Appendix A.1i: 10/32768 and 32).
    fit_damping : bool
        Also fit the viscous term ``c*`` (see above).

    Returns
    -------
    KhwEstimate
        khw, ``ka kt kp ke``, the fitted acceleration, initial conditions and residual.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 1, 1e-3)
    >>> y = 0.5 * 1780 * 0.5 / 0.02 * t**2       # 0.5 V step, J = 0.02
    >>> est = khw_from_acceleration(t, y, 0.5, 0.02)
    >>> round(est.gain_per_volt, 6), round(est.khw, 3)
    (1780.0, 17.383)
    """
    t, y = check_record(t, y_counts, "y_counts")
    numeric(u, "u")
    u = np.broadcast_to(np.asarray(u, dtype=float), t.shape) if np.ndim(u) == 0 else u
    u = np.asarray(u, dtype=float)
    if u.shape != t.shape:
        raise ValueError(f"u must be a scalar or match t; got {u.shape=}, {t.shape=}")
    if not np.all(np.isfinite(u)):
        raise ValueError("u must be finite (it holds NaN or inf)")
    positive(J, "J")
    if u_units not in ("V", "effort"):
        raise ValueError(f"{u_units=} must be 'V' or 'effort'")
    positive(kc, "kc")
    positive(ks, "ks")
    flag(fit_damping, "fit_damping")
    if not np.any(u != 0):
        raise ValueError("u is identically zero; no acceleration to fit")
    tt = t - t[0]
    uu = integrate.cumulative_trapezoid(integrate.cumulative_trapezoid(u, tt, initial=0.0),
                                        tt, initial=0.0)
    cols = [np.ones_like(tt), tt, uu]
    if fit_damping:
        cols.append(-integrate.cumulative_trapezoid(y, tt, initial=0.0))
    A = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = y - A @ coef
    th0, a1, g = coef[:3]
    c_star = coef[3] if fit_damping else 0.0
    w0 = a1 - c_star * th0  # θ = θ0 + (ω0 + c* θ0) t + g ∬u - c* ∫θ
    gain = g * J
    khw = gain * kc * ks if u_units == "V" else gain
    return KhwEstimate(khw=float(khw), gain_per_volt=float(khw / (kc * ks)), accel=float(g),
                       theta0=float(th0), omega0=float(w0), c_star=float(c_star),
                       residual_rms=float(np.sqrt(np.mean(res**2))))


@dataclass(frozen=True)
class SpinDown:
    """Rigid-body damping from a spin-down (§6.1i, c* in 1/s).

    Attributes
    ----------
    c_star : float
        Viscous part ``c/J`` (1/s) of the fit ``ω' = -c* ω - a_c sign(ω)``.
    coulomb_decel : float
        Coulomb part ``a_c`` (velocity units per s), ``T_coulomb / J``.
    c_star_high_speed : float
        The manual's conservative single-number value ``-ω'/ω`` from a straight line through
        the first ``window_s`` seconds (viscous and Coulomb lumped; lower at higher speed).
    """

    c_star: float
    coulomb_decel: float
    c_star_high_speed: float


def spin_down(t: ArrayLike, omega: ArrayLike, *, v_min_fraction: float = 0.05,
              window_s: float | None = None) -> SpinDown:
    """Estimate c* from a free spin-down of a rigid body (velocity record).

    The model ``ω' = -c* ω - a_c sign(ω)`` is fitted in integrated form,
    ``ω(t) = ω0 - c* ∫ω dt - a_c (t - t0)`` (least squares, no differentiation of noisy
    velocity), on samples until ``|ω|`` first falls below ``v_min_fraction`` of its start.

    Parameters
    ----------
    t : array_like, shape (n,)
        Times (s), starting after the hand lets go.
    omega : array_like, shape (n,)
        Velocity (any unit: counts/s, rad/s); one sign during the decay.
    v_min_fraction : float
        The fit stops where ``|ω|`` first falls below this fraction of ``|ω[0]|``, in (0, 1).
    window_s : float, optional
        Length of the start window for ``c_star_high_speed`` (default: first quarter of the
        fitted span).

    Returns
    -------
    SpinDown
        Viscous ``c*`` (1/s), Coulomb deceleration and the manual's high-speed ``c*``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 3, 1e-3)
    >>> c, a, w0 = 0.8, 2.0, 30.0
    >>> w = (w0 + a / c) * np.exp(-c * t) - a / c
    >>> sd = spin_down(t, w)
    >>> round(sd.c_star, 4), round(sd.coulomb_decel, 3)
    (0.8, 2.0)
    """
    t, w = check_record(t, omega, "omega")
    if window_s is not None:
        real(window_s, "window_s", inf_ok=True)
    if not 0 < real(v_min_fraction, "v_min_fraction") < 1:
        raise ValueError(f"{v_min_fraction=} must be in (0, 1)")
    sgn = np.sign(w[0])
    if sgn == 0:
        raise ValueError("omega[0] is zero: the record must start spinning")
    w = sgn * w
    below = np.flatnonzero(w < v_min_fraction * w[0])
    n = w.size if below.size == 0 else int(below[0])
    if n < 16:
        raise ValueError(f"only {n} samples before the spin-down stops; need 16")
    t, w = t[:n] - t[0], w[:n]
    A = np.column_stack([np.ones(n), -integrate.cumulative_trapezoid(w, t, initial=0.0), -t])
    (_, c_star, a_c), *_ = np.linalg.lstsq(A, w, rcond=None)
    if window_s is None:
        window_s = t[-1] / 4
    if not window_s > 0:
        raise ValueError(f"{window_s=} must be positive")
    win = t <= window_s
    if np.count_nonzero(win) < 3:
        raise ValueError(f"{window_s=} contains fewer than 3 samples")
    slope = np.polyfit(t[win], w[win], 1)[0]
    return SpinDown(c_star=float(c_star), coulomb_decel=float(a_c),
                    c_star_high_speed=float(-slope / np.mean(w[win])))
