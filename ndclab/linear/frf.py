"""Frequency-response estimation from input/output records and rational transfer-function fits."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import control
import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from ndclab.linear._common import numeric
from ndclab.rig.style import styled
from ndclab.validate import flag, integer, nonnegative, positive, real, show

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = [
    "FrfEstimate",
    "TfFit",
    "antiresonance_hz",
    "estimate_frf",
    "fit_tf",
    "sweep_frf",
]


@dataclass(frozen=True)
class FrfEstimate:
    """A measured frequency response with its coherence.

    Attributes
    ----------
    freq_hz : ndarray, shape (n_freq,)
        Frequencies in Hz.
    H : ndarray, complex, shape (n_freq,) or (n_outputs, n_freq)
        Frequency response ``y/u`` (H1 estimate ``Pyu/Puu``).
    coherence : ndarray, shape like ``H``
        Magnitude-squared coherence between ``u`` and ``y`` (0..1).
    n_averages : float
        Number of averaged segments (or smoothed bins) behind each value; it sets the random
        error, see :meth:`relative_std`.
    """

    freq_hz: np.ndarray
    H: np.ndarray
    coherence: np.ndarray
    n_averages: float

    def relative_std(self) -> np.ndarray:
        """Return the normalised random error of ``|H|``: ``sqrt((1 - γ²) / (2 n_avg γ²))``.

        Bendat & Piersol, *Random Data*, eq. 9.90 (H1 estimator, independent averages).

        Returns
        -------
        numpy.ndarray
            Standard deviation of ``|H|`` relative to ``|H|``, shaped like `coherence`.
        """
        gam = np.clip(self.coherence, 1e-12, 1.0)
        return np.sqrt((1.0 - gam) / (2.0 * self.n_averages * gam))

    def to_frd(self) -> control.FrequencyResponseData:
        """Return a python-control ``FrequencyResponseData`` (ω in rad/s), DC bin dropped.

        Returns
        -------
        control.FrequencyResponseData
            SISO, or ``n_outputs`` outputs by one input when `H` is 2-D.
        """
        keep = self.freq_hz > 0
        omega = 2 * np.pi * self.freq_hz[keep]
        resp = self.H[..., keep]
        if resp.ndim == 2:
            resp = resp[:, np.newaxis, :]
        return control.FrequencyResponseData(resp, omega)

    @styled
    def plot(self, axes: Sequence[Axes] | None = None) -> Sequence[Axes]:
        """Draw magnitude (dB) and coherence versus frequency on two Axes; return them.

        Parameters
        ----------
        axes : sequence of matplotlib.axes.Axes, optional
            ``(magnitude_ax, coherence_ax)``; None creates a figure with two stacked Axes.

        Returns
        -------
        sequence of matplotlib.axes.Axes
            The two Axes drawn on (`axes` itself when given).
        """
        if axes is None:
            import matplotlib.pyplot as plt

            _, axes = plt.subplots(2, 1, sharex=True)
        ax_mag, ax_coh = axes
        keep = self.freq_hz > 0
        H = np.atleast_2d(self.H)[:, keep]
        coh = np.atleast_2d(self.coherence)[:, keep]
        for h, c in zip(H, coh, strict=True):
            ax_mag.semilogx(self.freq_hz[keep], 20 * np.log10(np.abs(h) + 1e-300))
            ax_coh.semilogx(self.freq_hz[keep], c)
        ax_mag.set_ylabel("|H| (dB)")
        ax_coh.set_ylabel("coherence")
        ax_coh.set_xlabel("frequency (Hz)")
        ax_coh.set_ylim(0, 1.05)
        return axes


def _check_records(u: ArrayLike, y: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    numeric(u, "u")
    numeric(y, "y")
    u = np.asarray(u, dtype=float)
    y = np.asarray(y, dtype=float)
    if u.ndim != 1:
        raise ValueError(f"u must be one-dimensional, got {u.shape=}")
    if u.shape[0] < 16:
        raise ValueError(f"u has {u.shape[0]=} samples; need at least 16")
    if y.ndim not in (1, 2) or y.shape[-1] != u.shape[0]:
        raise ValueError(f"y must have shape (n,) or (n_outputs, n) with n={u.shape[0]}; "
                         f"got {y.shape=}")
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
        raise ValueError("u and y must be finite")
    return u, y


def estimate_frf(u: ArrayLike, y: ArrayLike, fs: float, *, nperseg: int | None = None,
                 window: str | tuple | ArrayLike = "hann",
                 detrend: str | Callable[[np.ndarray], np.ndarray] | Literal[False] = "constant",
                 noverlap: int | None = None) -> FrfEstimate:
    """Estimate the H1 frequency response ``Pyu/Puu`` with coherence (Welch averaging).

    Parameters
    ----------
    u : array_like, shape (n,)
        Input record (e.g. volts).
    y : array_like, shape (n,) or (n_outputs, n)
        Output record(s) (e.g. encoder counts).
    fs : float
        Sample rate in Hz.
    nperseg : int, optional
        Segment length. Default ``n // 8`` (15 half-overlapping Hann segments).
    window : str, tuple or array_like
        Segment window, passed to ``scipy.signal.csd``/``welch``/``coherence``.
    detrend : str, callable or False
        Per-segment detrending, passed likewise.
    noverlap : int, optional
        Samples shared by adjacent segments, passed likewise. Default ``nperseg // 2``.

    Returns
    -------
    FrfEstimate
        One-sided H1 estimate on the Welch frequency grid (0 to ``fs/2``), with coherence.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> u = rng.standard_normal(4096)
    >>> est = estimate_frf(u, 2.0 * u, fs=100.0)
    >>> bool(np.allclose(est.H, 2.0)), bool(np.allclose(est.coherence, 1.0))
    (True, True)
    """
    u, y = _check_records(u, y)
    positive(fs, "fs")
    n = u.shape[0]
    if nperseg is None:
        nperseg = max(16, n // 8)
    if not 8 <= integer(nperseg, "nperseg") <= n:
        raise ValueError(f"{nperseg=} must be between 8 and the record length {n}")
    if noverlap is None:
        noverlap = nperseg // 2
    if not 0 <= integer(noverlap, "noverlap") < nperseg:
        raise ValueError(f"{noverlap=} must satisfy 0 <= noverlap < nperseg={nperseg}")
    if isinstance(window, str | tuple):
        try:
            signal.get_window(window, nperseg)
        except (ValueError, TypeError) as err:
            raise ValueError(f"{window=} is not a scipy window: {err}") from None
    else:
        numeric(window, "window")
    if not (detrend is False or detrend is None or callable(detrend)
            or detrend in ("constant", "linear")):
        raise ValueError(f"{detrend=} must be 'constant', 'linear', a callable or False")
    kw = dict(fs=fs, window=window, nperseg=nperseg, noverlap=noverlap, detrend=detrend)
    f, puu = signal.welch(u, **kw)
    _, pyu = signal.csd(u, y, **kw)  # scipy: Pxy = conj(X) Y, so Pyu/Puu = Y/U
    _, coh = signal.coherence(u, y, **kw)
    if np.any(puu <= 0):
        raise ValueError("u has no power in some frequency bins; H1 is undefined there")
    n_avg = 1 + (n - nperseg) // (nperseg - noverlap)
    return FrfEstimate(freq_hz=f, H=pyu / puu, coherence=coh, n_averages=float(n_avg))


def _smooth(x: np.ndarray, n: int) -> np.ndarray:
    """Return the moving average of n adjacent bins along the last axis (complex-safe)."""
    ker = np.ones(n) / n
    return np.apply_along_axis(np.convolve, -1, x, ker, mode="same")


def sweep_frf(t: ArrayLike, u: ArrayLike, y: ArrayLike, f0: float, f1: float, *,
              smooth_bins: int = 1, differentiate: bool = False) -> FrfEstimate:
    """Estimate the frequency response of one sine-sweep record in ``[f0, f1]``.

    It is the ratio of whole-record spectra.


    A slow sweep excites each frequency once, so Welch segments shorter than the record see
    only part of the band, and the ringing of a lightly damped mode (decay time 1/(ζωn), several
    seconds on the Model 205) spills from one segment into the next, where H1 counts it as
    noise and biases ``|H|`` low at resonance. The whole-record ratio ``Y(f)/U(f)`` treats the
    record as one input/output pair; it is exact for a linear plant that starts at rest and has
    rung down by the end of the record (leave a quiet tail after the sweep). Optional smoothing
    averages ``smooth_bins`` adjacent bins of ``Pyu`` and ``Puu`` (frequency-domain
    averaging), which gives a meaningful coherence at the cost of resolution; with
    ``smooth_bins=1`` the coherence is identically 1 and carries no information.

    A plant with a rigid-body mode never rings down in position: it ends displaced (or
    drifting), which leaks into every bin. With ``differentiate=True`` the ratio is formed on
    the central-difference velocity (which does ring down) and divided by the central
    difference's exact response ``j sin(ωΔ)/Δ``, giving the position response back.

    Parameters
    ----------
    t : array_like, shape (n,)
        Uniformly spaced sample times in seconds.
    u, y : array_like
        Input (n,) and output (n,) or (n_outputs, n).
    f0, f1 : float
        Swept band in Hz (0 < f0 < f1 < Nyquist); only bins inside it are returned.
    smooth_bins : int
        Odd number of adjacent bins averaged (1 = none).
    differentiate : bool
        Form the ratio on the central-difference velocity (the record is taken to be at rest
        outside ``t``) and undo the difference (rigid-body plants).

    Returns
    -------
    FrfEstimate
        Response on the FFT bins inside ``[f0, f1]``; ``n_averages`` is `smooth_bins`.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.signal import chirp
    >>> t = np.arange(0, 20, 0.01)
    >>> u = chirp(t, 0.5, 20, 5.0)
    >>> est = sweep_frf(t, u, 3.0 * u, 0.5, 5.0)
    >>> bool(np.allclose(est.H, 3.0))
    True
    """
    numeric(t, "t")
    t = np.asarray(t, dtype=float)
    u, y = _check_records(u, y)
    real(f0, "f0")
    real(f1, "f1")
    integer(smooth_bins, "smooth_bins")
    flag(differentiate, "differentiate")
    if t.shape != u.shape:
        raise ValueError(f"t and u must have the same shape; got {t.shape=}, {u.shape=}")
    dt = np.diff(t)
    if not (np.all(dt > 0) and np.allclose(dt, dt[0], rtol=1e-6)):
        raise ValueError("t must be strictly increasing and uniformly spaced")
    fs = 1.0 / dt[0]
    if not 0 < f0 < f1 < fs / 2:
        raise ValueError(f"need 0 < f0 < f1 < fs/2; got {f0=}, {f1=}, fs/2={fs / 2}")
    if smooth_bins < 1 or smooth_bins % 2 == 0:
        raise ValueError(f"{smooth_bins=} must be a positive odd integer")
    n = u.shape[0]
    if differentiate:  # central difference, at rest outside the record (edge padding)
        yp = np.pad(y, [(0, 0)] * (y.ndim - 1) + [(1, 1)], mode="edge")
        y = (yp[..., 2:] - yp[..., :-2]) / (2 * dt[0])
    kw = dict(fs=fs, window="boxcar", nperseg=n, noverlap=0, detrend="constant")
    f, puu = signal.welch(u, **kw)
    _, pyu = signal.csd(u, y, **kw)
    _, pyy = signal.welch(y, **kw)
    if smooth_bins > 1:
        puu, pyu, pyy = (_smooth(x, smooth_bins) for x in (puu, pyu, pyy))
    band = (f >= f0) & (f <= f1)
    if not np.any(band) or np.any(puu[band] <= 0):
        raise ValueError(f"u has no power in the band [{f0}, {f1}] Hz")
    H = pyu[..., band] / puu[band]
    if differentiate:
        H = H / (1j * np.sin(2 * np.pi * f[band] * dt[0]) / dt[0])
    coh = np.abs(pyu[..., band]) ** 2 / (puu[band] * pyy[..., band])
    return FrfEstimate(freq_hz=f[band], H=H, coherence=np.clip(coh, 0.0, 1.0),
                       n_averages=float(smooth_bins))


def antiresonance_hz(frf: FrfEstimate, f_lo: float, f_hi: float) -> float:
    """Locate the frequency (Hz) of the minimum of ``|H|`` in ``[f_lo, f_hi]``.

    The grid minimum is refined by a parabola in ``f²`` through ``|H|²`` at the three nearest
    bins: for a lightly damped zero pair ``|ωz² - ω² + 2jζωz ω|²`` is exactly quadratic in
    ``ω²``, so the refinement is exact up to the variation of the other factors.

    Parameters
    ----------
    frf : FrfEstimate
        SISO frequency response (1-D `H`).
    f_lo, f_hi : float
        Search band (Hz); it must contain at least 3 frequency points.

    Returns
    -------
    float
        Antiresonance frequency (Hz): the refined minimum, or the grid minimum when the
        parabola does not apply (minimum at a band edge, or not convex).

    Examples
    --------
    >>> import numpy as np
    >>> f = np.linspace(0.1, 5, 491)
    >>> H = (1 - (f / 2.0) ** 2) + 0.02j * f
    >>> round(antiresonance_hz(FrfEstimate(f, H, np.ones_like(f), 1.0), 1.0, 3.0), 2)
    2.0
    """
    if not isinstance(frf, FrfEstimate):
        raise TypeError(f"frf={show(frf)} must be an FrfEstimate")
    real(f_lo, "f_lo", inf_ok=True)
    real(f_hi, "f_hi", inf_ok=True)
    f = frf.freq_hz
    idx = np.flatnonzero((f >= f_lo) & (f <= f_hi))
    if frf.H.ndim != 1:
        raise ValueError(f"frf.H must be SISO (1-D); got shape {frf.H.shape}")
    if idx.size < 3:
        raise ValueError(f"need at least 3 frequency points in [{f_lo=}, {f_hi=}]")
    mag = np.abs(frf.H[idx]) ** 2
    i = int(np.argmin(mag))
    if 0 < i < idx.size - 1:
        x = f[idx[i - 1: i + 2]] ** 2
        c2, c1, _ = np.polyfit(x - x[1], mag[i - 1: i + 2], 2)
        if c2 > 0:
            x_min = x[1] - c1 / (2 * c2)
            if x[0] <= x_min <= x[2]:
                return float(np.sqrt(x_min))
    return float(f[idx[i]])


@dataclass(frozen=True)
class TfFit:
    """A rational transfer function fitted to frequency-response data.

    Attributes
    ----------
    tf : control.TransferFunction
        The fitted model ``k (s - z1)... / (s^m (s - p1)...)`` (s in rad/s).
    poles, zeros : ndarray, complex
        Poles and zeros in rad/s (``poles`` includes the ``m`` fixed integrators).
    gain : float
        Zero-pole-gain gain ``k``.
    rms_error_db : float
        RMS over the data of ``20 log10 |H_fit / H|`` (dB).
    rel_rms_error : float
        RMS of ``|H_fit - H| / |H|`` (complex relative error, includes phase).
    n_iter : int
        Sanathanan–Koerner iterations run.
    """

    tf: control.TransferFunction
    poles: np.ndarray
    zeros: np.ndarray
    gain: float
    rms_error_db: float
    rel_rms_error: float
    n_iter: int

    @property
    def poles_hz(self) -> np.ndarray:
        """Poles divided by 2π (complex, Hz)."""
        return self.poles / (2 * np.pi)

    @property
    def zeros_hz(self) -> np.ndarray:
        """Zeros divided by 2π (complex, Hz)."""
        return self.zeros / (2 * np.pi)


def _sk_solve(sn, G, wt, n_poles, n_zeros, w_prev):
    """One Sanathanan–Koerner step: weighted linear LS for N (free) and monic D."""
    vz = sn[:, None] ** np.arange(n_zeros + 1)  # Vandermonde in normalised s
    vp = sn[:, None] ** np.arange(n_poles)
    rows_w = wt / w_prev
    A = np.hstack([vz, -G[:, None] * vp]) * rows_w[:, None]
    rhs = G * sn**n_poles * rows_w
    A_ri = np.vstack([A.real, A.imag])
    b_ri = np.concatenate([rhs.real, rhs.imag])
    scale = np.linalg.norm(A_ri, axis=0)
    scale[scale == 0] = 1.0
    x, *_ = np.linalg.lstsq(A_ri / scale, b_ri, rcond=None)
    x = x / scale
    num = x[: n_zeros + 1]
    den = np.concatenate([x[n_zeros + 1:], [1.0]])
    return num, den  # ascending powers


def _check_fit_args(freq_hz, H, n_poles, n_zeros, weights, n_iter, n_integrators):
    """Validate the fit_tf arguments; return (f, H, weights) as arrays."""
    numeric(freq_hz, "freq_hz")
    numeric(H, "H", complex_ok=True)
    if weights is not None:
        numeric(weights, "weights")
    f = np.asarray(freq_hz, dtype=float)
    H = np.asarray(H, dtype=complex)
    if f.ndim != 1 or H.shape != f.shape:
        raise ValueError(f"freq_hz and H must be 1-D of equal length; got {f.shape=}, {H.shape=}")
    if not np.all(np.isfinite(f) & (f > 0)):
        raise ValueError("freq_hz must be positive and finite")
    if not (np.all(np.isfinite(H)) and np.all(H != 0)):
        raise ValueError("H must be finite and nonzero")
    for name, value in (("n_poles", n_poles), ("n_zeros", n_zeros), ("n_iter", n_iter),
                        ("n_integrators", n_integrators)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise TypeError(f"{name}={value!r} must be an int")
    if n_poles < 1:
        raise ValueError(f"{n_poles=} must be at least 1")
    if n_zeros < 0 or n_zeros > n_poles + n_integrators:
        raise ValueError(f"{n_zeros=} must be in [0, n_poles + n_integrators]")
    if n_integrators < 0:
        raise ValueError(f"{n_integrators=} must be non-negative")
    if n_iter < 1:
        raise ValueError(f"{n_iter=} must be at least 1")
    if 2 * f.size < n_poles + n_zeros + 1:
        raise ValueError(f"{f.size} frequencies are too few for {n_poles=}, {n_zeros=}")
    if weights is None:
        wt = 1.0 / np.abs(H)
    else:
        wt = np.asarray(weights, dtype=float)
        if wt.shape != f.shape or not np.all(np.isfinite(wt)) or np.any(wt < 0) or not np.any(
                wt > 0):
            raise ValueError("weights must be finite, non-negative, not all zero, shaped like "
                             "freq_hz")
    return f, H, wt


def fit_tf(freq_hz: ArrayLike, H: ArrayLike, n_poles: int, n_zeros: int, *,
           weights: ArrayLike | None = None, n_iter: int = 30, n_integrators: int = 0,
           tol: float = 1e-12, stable: bool = False) -> TfFit:
    """Fit ``H(s) ≈ N(s) / (s^m D(s))`` by Sanathanan–Koerner iteration.

    The frequency axis is normalised by its largest value (``s̃ = jω/ω_max``), the
    denominator is monic, and each iteration solves the linearised problem
    ``N(s̃) - G D(s̃) = 0`` (``G = H s̃^m``) weighted by ``weights / |D_prev(s̃)|`` with
    ``np.linalg.lstsq`` on stacked real and imaginary parts (so coefficients are real) and
    column-normalised regressors. On data generated by a model of the same order the
    linearised equation is exact, so the true model is recovered to rounding error.

    Parameters
    ----------
    freq_hz : array_like, shape (n,)
        Positive frequencies in Hz.
    H : array_like, complex, shape (n,)
        Frequency response at ``freq_hz``.
    n_poles : int
        Number of poles to fit, *excluding* the ``n_integrators`` fixed poles at s = 0.
    n_zeros : int
        Number of zeros (``n_zeros <= n_poles + n_integrators``).
    weights : array_like, shape (n,), optional
        Non-negative weights on the complex error. Default ``1/|H|`` (relative error, which
        treats decades of ``|H|`` evenly, as a dB plot does).
    n_iter : int
        Maximum number of iterations (stops earlier when the poles change by less than
        ``tol``, relative).
    n_integrators : int
        Known poles at the origin (e.g. 2 for a rigid body ``1/(J s²)``).
    tol : float
        Relative (and absolute) change of the normalised poles below which the iteration stops.
    stable : bool
        Reflect fitted poles in the right half plane to the left (``p -> -conj(p)``), which
        keeps the fitted magnitude response and changes only the phase, so the model is
        stable. Without it a right-half-plane pole raises a ``UserWarning``.

    Returns
    -------
    TfFit
        The model, its poles and zeros (rad/s) and the fit errors.

    Examples
    --------
    >>> import numpy as np, control
    >>> true = control.tf([2.0, 10.0], [1.0, 0.4, 25.0])
    >>> f = np.logspace(-1, 1, 100)
    >>> fit = fit_tf(f, true(2j * np.pi * f), n_poles=2, n_zeros=1)
    >>> np.round(np.sort_complex(fit.poles), 6)
    array([-0.2-4.995998j, -0.2+4.995998j])
    """
    f, H, wt = _check_fit_args(freq_hz, H, n_poles, n_zeros, weights, n_iter, n_integrators)
    nonnegative(tol, "tol")
    flag(stable, "stable")
    w0 = 2 * np.pi * f.max()
    sn = 1j * 2 * np.pi * f / w0
    G = H * sn**n_integrators
    d_prev = np.ones_like(f)
    p_old = None
    n_done = 0
    while n_done < n_iter:
        n_done += 1
        num, den = _sk_solve(sn, G, wt, n_poles, n_zeros, d_prev)
        p_new = np.sort_complex(np.roots(den[::-1]))
        d_prev = np.abs(np.polyval(den[::-1], sn))
        if p_old is not None and np.allclose(p_new, p_old, rtol=tol, atol=tol):
            break
        p_old = p_new
    roots = np.roots(den[::-1])
    if np.any(roots.real > 0):
        if stable:
            # |jw - p| = |jw + conj(p)|: the reflected denominator keeps |D(jw)|, so the fitted
            # magnitude is unchanged (the phase gains an all-pass factor)
            roots = np.where(roots.real > 0, -roots.conj(), roots)
            den = np.real(np.poly(roots))[::-1]
        else:
            import warnings

            warnings.warn(f"fit_tf: pole(s) {np.round(roots[roots.real > 0] * w0, 4).tolist()} "
                          "rad/s in the right half plane; pass stable=True for a stable fit",
                          UserWarning, stacklevel=2)
    return _make_fit(f, H, num, den, w0, n_integrators, n_done)


def _make_fit(f, H, num, den, w0, m, n_iter) -> TfFit:
    """Scale a normalised-s fit back to rad/s and measure its error."""
    nz = num.size - 1
    while nz > 0 and num[nz] == 0:
        nz -= 1
    num = num[: nz + 1]
    poles = np.concatenate([np.roots(den[::-1]) * w0, np.zeros(m)])
    zeros = np.roots(num[::-1]) * w0
    n_p = den.size - 1
    gain = float(num[-1] * w0 ** (m + n_p - nz))
    tf = control.tf(gain * np.real(np.poly(zeros)), np.real(np.poly(poles)))
    Hf = tf(2j * np.pi * f)
    ratio = Hf / H
    return TfFit(tf=tf, poles=poles, zeros=zeros, gain=gain,
                 rms_error_db=float(np.sqrt(np.mean((20 * np.log10(np.abs(ratio))) ** 2))),
                 rel_rms_error=float(np.sqrt(np.mean(np.abs(ratio - 1) ** 2))), n_iter=n_iter)
