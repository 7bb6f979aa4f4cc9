"""Plant identification for the Model 205 (§6.1i): free response, J/c/k, khw, modal method."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import integrate, signal

from ndclab.linear._records import check_record

__all__ = [
    "DiskParams", "FreeResponse", "KhwEstimate", "ModalEstimate", "SpinDown", "TwoDiskParams",
    "free_response", "jck_from_free_oscillation", "khw_from_acceleration", "log_decrement",
    "modal_free_decay", "spin_down", "two_disk_params",
]

# Appendix A.1i: kc = 10/32768 V per DAC count, ks = 32 (software gain).
_KC = 10.0 / 32768.0
_KS = 32.0


def log_decrement(peaks, n: int) -> float:
    """Logarithmic decrement per cycle, ``δ = ln(x_0 / x_n) / n``.

    Parameters
    ----------
    peaks : array_like
        Successive positive peak amplitudes, one per cycle.
    n : int
        Number of cycles spanned (uses ``peaks[0]`` and ``peaks[n]``).

    Examples
    --------
    >>> round(log_decrement([1.0, 0.5, 0.25], 2), 6)
    0.693147
    """
    p = np.asarray(peaks, dtype=float)
    if n < 1:
        raise ValueError(f"{n=} must be at least 1")
    if p.ndim != 1 or p.size <= n:
        raise ValueError(f"peaks needs more than n={n} values; got {p.size}")
    if not (p[0] > 0 and p[n] > 0):
        raise ValueError("peaks must be positive")
    return float(np.log(p[0] / p[n]) / n)


@dataclass(frozen=True)
class FreeResponse:
    """Result of a free-oscillation analysis.

    Attributes
    ----------
    t, y : ndarray
        The analysed record (``y`` with its mean removed if requested).
    peak_times, peak_values : ndarray
        Alternating extrema (maxima and minima) used, parabolically refined.
    omega_d : float
        Damped frequency (rad/s), from a least-squares fit of the extremum times
        (extrema of a damped sinusoid are exactly π/ωd apart).
    zeta : float
        Damping ratio from the logarithmic decrement, ``ζ = δ / sqrt(4π² + δ²)``.
    omega_n : float
        Natural frequency ``ωd / sqrt(1 - ζ²)`` (rad/s).
    log_dec : float
        Logarithmic decrement per cycle δ.
    n_cycles : float
        Number of cycles spanned by the amplitudes used.
    """

    t: np.ndarray
    y: np.ndarray
    peak_times: np.ndarray
    peak_values: np.ndarray
    omega_d: float
    zeta: float
    omega_n: float
    log_dec: float
    n_cycles: float

    def plot(self, ax=None):
        """Plot the record and the extrema used; return the Axes."""
        if ax is None:
            import matplotlib.pyplot as plt

            ax = plt.gca()
        ax.plot(self.t, self.y, lw=0.8)
        ax.plot(self.peak_times, self.peak_values, "o", ms=3)
        ax.set_xlabel("time (s)")
        ax.set_title(f"ωn = {self.omega_n:.3g} rad/s, ζ = {self.zeta:.3g}")
        return ax


def _extrema(y: np.ndarray, dist: int) -> np.ndarray:
    """Indices of alternating maxima/minima (the larger one kept when two in a row)."""
    imax, _ = signal.find_peaks(y, distance=dist)
    imin, _ = signal.find_peaks(-y, distance=dist)
    idx = np.concatenate([imax, imin])
    kind = np.concatenate([np.ones(imax.size), -np.ones(imin.size)])
    order = np.argsort(idx, kind="stable")
    out: list[int] = []
    last = 0.0
    for i, k in zip(idx[order], kind[order], strict=True):
        if out and k == last:
            if k * y[i] > k * y[out[-1]]:
                out[-1] = int(i)
            continue
        out.append(int(i))
        last = k
    return np.asarray(out, dtype=int)


def _refine(t: np.ndarray, y: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Parabolic vertex through three samples around each extremum (flat tops stay put)."""
    i = idx[(idx > 0) & (idx < y.size - 1)]
    a, b, c = y[i - 1], y[i], y[i + 1]
    den = a - 2 * b + c
    safe = np.where(den != 0, den, 1.0)
    shift = np.where(den != 0, 0.5 * (a - c) / safe, 0.0)
    dt = 0.5 * (t[i + 1] - t[i - 1])
    return t[i] + shift * dt, b - 0.25 * (a - c) * shift


def free_response(t, y, *, n_cycles: int | None = None, remove_mean: bool = True,
                  min_fraction: float = 0.1) -> FreeResponse:
    """Damped frequency and damping ratio of a free oscillation (§6.1i, Steps 5–9).

    Extrema are found with ``scipy.signal.find_peaks`` (minimum spacing 0.6 of the period
    estimated from the FFT peak), so flat, quantized tops count once. Amplitudes are the
    half-cycle peak-to-peak heights ``|e[i+1] - e[i]|``: their ratios are exactly
    ``exp(-ζωn π/ωd)`` for a damped sinusoid on any constant offset, and a slow linear
    drift only adds an alternating error that cancels in the fit.

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniformly sampled times (s).
    y : array_like, shape (n,)
        Position (counts or rad) or velocity; integer counts are fine.
    n_cycles : int, optional
        If given, ``δ`` is the manual's two-point decrement between the first amplitude and
        the one ``n_cycles`` cycles later. If None, ``δ`` is a least-squares slope of
        ``ln(amplitude)`` through all amplitudes above ``min_fraction`` of the first, which
        is less sensitive to quantization.
    remove_mean : bool
        Subtract the mean of ``y`` (affects the stored record and plot only; the analysis
        uses peak-to-peak heights).
    min_fraction : float
        Amplitudes below this fraction of the first are dropped (quantization floor,
        Coulomb friction tail).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 10, 1e-3)
    >>> wn, z = 12.0, 0.02
    >>> y = np.exp(-z * wn * t) * np.cos(wn * np.sqrt(1 - z**2) * t)
    >>> fr = free_response(t, y)
    >>> round(fr.omega_n, 4), round(fr.zeta, 5)
    (12.0, 0.02)
    """
    t, y = check_record(t, y)
    if n_cycles is not None and n_cycles < 1:
        raise ValueError(f"{n_cycles=} must be a positive integer")
    if not 0 < min_fraction < 1:
        raise ValueError(f"{min_fraction=} must be in (0, 1)")
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-3):
        raise ValueError("t must be uniformly spaced")
    y0 = y - y.mean() if remove_mean else y.copy()
    spec = np.abs(np.fft.rfft(signal.detrend(y0) * np.hanning(y0.size)))
    k = 1 + int(np.argmax(spec[1:]))
    period_samples = y0.size / k
    idx = _extrema(y0, max(1, int(0.6 * period_samples)))
    if idx.size < 3:
        raise ValueError(f"too few peaks: found {idx.size} extrema, need at least 3")
    tp, yp = _refine(t, y0, idx)
    d = np.abs(np.diff(yp))
    keep = np.flatnonzero(d < min_fraction * d[0])
    n_d = d.size if keep.size == 0 else int(keep[0])
    if n_d < 2:
        raise ValueError(f"too few peaks above {min_fraction=} of the first amplitude")
    tp, yp, d = tp[: n_d + 1], yp[: n_d + 1], d[:n_d]
    half = np.polyfit(np.arange(tp.size), tp, 1)[0]
    omega_d = float(np.pi / half)
    if n_cycles is None:
        delta = float(-2.0 * np.polyfit(np.arange(d.size), np.log(d), 1)[0])
        cycles = (d.size - 1) / 2
    else:
        if d.size <= 2 * n_cycles:
            raise ValueError(f"{n_cycles=} exceeds the {d.size // 2} usable cycles")
        delta = log_decrement(d[::2], n_cycles)
        cycles = float(n_cycles)
    zeta = float(delta / np.sqrt(4 * np.pi**2 + delta**2))
    return FreeResponse(t=t, y=y0, peak_times=tp, peak_values=yp, omega_d=omega_d, zeta=zeta,
                        omega_n=float(omega_d / np.sqrt(1 - zeta**2)), log_dec=delta,
                        n_cycles=float(cycles))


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

    Examples
    --------
    >>> import numpy as np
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
    if not J_added > 0:
        raise ValueError(f"{J_added=} must be positive")
    wn, ww = test_unloaded.omega_n, test_loaded.omega_n
    if not wn > ww:
        raise ValueError(f"the loaded test must oscillate slower: omega_n={wn}, loaded={ww}")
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
    if not J_added_each >= 0:
        raise ValueError(f"{J_added_each=} must be non-negative")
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


def khw_from_acceleration(t, y_counts, u, J: float, *, u_units: str = "V", kc: float = _KC,
                          ks: float = _KS, fit_damping: bool = False) -> KhwEstimate:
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
    kc, ks : float
        DAC gain (V per count) and software gain (Appendix A.1i: 10/32768 and 32).
    fit_damping : bool
        Also fit the viscous term ``c*`` (see above).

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
    u = np.broadcast_to(np.asarray(u, dtype=float), t.shape) if np.ndim(u) == 0 else u
    u = np.asarray(u, dtype=float)
    if u.shape != t.shape:
        raise ValueError(f"u must be a scalar or match t; got {u.shape=}, {t.shape=}")
    if not J > 0:
        raise ValueError(f"{J=} must be positive")
    if u_units not in ("V", "effort"):
        raise ValueError(f"{u_units=} must be 'V' or 'effort'")
    if not (kc > 0 and ks > 0):
        raise ValueError(f"{kc=} and {ks=} must be positive")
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
class ModalEstimate:
    """Modal frequencies and damping from a multi-mode free decay.

    Attributes
    ----------
    modes : tuple of FreeResponse
        One analysis per band, on the zero-phase band-passed record.
    omega_n : ndarray
        Modal natural frequencies (rad/s).
    zeta : ndarray
        Modal damping ratios.
    """

    modes: tuple[FreeResponse, ...]
    omega_n: np.ndarray
    zeta: np.ndarray

    def plot(self, ax=None):
        """Plot each band-passed mode with its extrema on one Axes; return it."""
        for m in self.modes:
            ax = m.plot(ax)
        ax.set_title("modes: " + ", ".join(f"{w:.3g} rad/s" for w in self.omega_n))
        return ax


def modal_free_decay(t, y, bands_hz, *, order: int = 2, trim_s: float | None = None,
                     n_cycles: int | None = None) -> ModalEstimate:
    """Frequency and damping of each mode of a free decay (§6.1i alternative method).

    Each band is isolated with a zero-phase Butterworth band-pass (``sosfiltfilt``). A
    damped sinusoid ``exp(-σt) cos(ωd t)`` is an eigen-signal of any linear filter, forward
    and backward, so the filter changes neither ωd nor σ away from the record ends; the
    first and last ``trim_s`` seconds (default ``4 / (f_hi - f_lo)`` of the narrowest band,
    several filter time constants) are discarded before :func:`free_response`.

    Parameters
    ----------
    t, y : array_like, shape (n,)
        Uniformly sampled free decay (velocity is best: no drift).
    bands_hz : sequence of (f_lo, f_hi)
        One frequency band (Hz) per mode, each containing one modal frequency.
    order : int
        Butterworth order of each band-pass.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 20, 2e-3)
    >>> y = (np.exp(-0.03 * 35 * t) * np.cos(35 * t)
    ...      + 0.5 * np.exp(-0.012 * 64 * t) * np.cos(64 * t))
    >>> est = modal_free_decay(t, y, [(4.0, 7.0), (8.5, 12.0)])
    >>> np.round(est.omega_n, 1), np.round(est.zeta, 3)
    (array([35., 64.]), array([0.03 , 0.012]))
    """
    t, y = check_record(t, y)
    bands = np.asarray(bands_hz, dtype=float)
    if bands.ndim != 2 or bands.shape[1] != 2 or bands.shape[0] < 1:
        raise ValueError(f"bands_hz must be a sequence of (f_lo, f_hi); got shape {bands.shape}")
    fs = 1.0 / np.mean(np.diff(t))
    if not (np.all(bands[:, 0] > 0) and np.all(bands[:, 1] > bands[:, 0])
            and np.all(bands[:, 1] < fs / 2)):
        raise ValueError(f"each band needs 0 < f_lo < f_hi < fs/2={fs / 2}; got {bands.tolist()}")
    if order < 1:
        raise ValueError(f"{order=} must be at least 1")
    if trim_s is None:
        trim_s = 4.0 / float(np.min(bands[:, 1] - bands[:, 0]))
    if not trim_s >= 0:
        raise ValueError(f"{trim_s=} must be non-negative")
    keep = (t >= t[0] + trim_s) & (t <= t[-1] - trim_s)
    if np.count_nonzero(keep) < 16:
        raise ValueError(f"{trim_s=} leaves too few samples of the record")
    modes = []
    for lo, hi in bands:
        sos = signal.butter(order, [lo, hi], btype="bandpass", fs=fs, output="sos")
        yb = signal.sosfiltfilt(sos, y - y.mean())
        modes.append(free_response(t[keep], yb[keep], n_cycles=n_cycles))
    return ModalEstimate(modes=tuple(modes), omega_n=np.array([m.omega_n for m in modes]),
                         zeta=np.array([m.zeta for m in modes]))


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


def spin_down(t, omega, *, v_min_fraction: float = 0.05,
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
    window_s : float, optional
        Length of the start window for ``c_star_high_speed`` (default: first quarter of the
        fitted span).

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
    if not 0 < v_min_fraction < 1:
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
