"""Free-decay analysis (§6.1i): damped frequency and damping of one mode or of several."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy import signal

from ndclab.linear._common import numeric
from ndclab.linear._records import check_record
from ndclab.rig.style import styled
from ndclab.validate import flag, integer, nonnegative, real

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["FreeResponse", "ModalEstimate", "free_response", "log_decrement", "modal_free_decay"]


def log_decrement(peaks: ArrayLike, n: int) -> float:
    """Logarithmic decrement per cycle, ``δ = ln(x_0 / x_n) / n``.

    Parameters
    ----------
    peaks : array_like
        Successive positive peak amplitudes, one per cycle.
    n : int
        Number of cycles spanned (uses ``peaks[0]`` and ``peaks[n]``).

    Returns
    -------
    float
        Decrement δ per cycle (> 0 for a decaying oscillation).

    Examples
    --------
    >>> round(log_decrement([1.0, 0.5, 0.25], 2), 6)
    0.693147
    """
    numeric(peaks, "peaks")
    integer(n, "n")
    p = np.asarray(peaks, dtype=float)
    if n < 1:
        raise ValueError(f"{n=} must be at least 1")
    if p.ndim != 1 or p.size <= n:
        raise ValueError(f"peaks needs more than n={n} values; got {p.size}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"peaks={p.tolist()!r} must be finite")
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

    @styled
    def plot(self, ax: Axes | None = None) -> Axes:
        """Plot the record and the extrema used; return the Axes.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None uses the current Axes (``plt.gca()``).

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on, titled with ωn and ζ.
        """
        if ax is None:
            import matplotlib.pyplot as plt

            ax = plt.gca()
        ax.plot(self.t, self.y, lw=0.8)
        ax.plot(self.peak_times, self.peak_values, "o", ms=3)
        ax.set_xlabel("time (s)")
        ax.set_title(f"ωn = {self.omega_n:.3g} rad/s, ζ = {self.zeta:.3g}")
        return ax


def _extrema(y: np.ndarray, dist: int) -> np.ndarray:
    """Return indices of alternating maxima/minima (the larger one kept when two in a row)."""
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


def free_response(t: ArrayLike, y: ArrayLike, *, n_cycles: int | None = None,
                  remove_mean: bool = True, min_fraction: float = 0.1) -> FreeResponse:
    """Estimate the damped frequency and damping ratio of a free oscillation (§6.1i, Steps 5–9).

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

    Returns
    -------
    FreeResponse
        ωd, ζ, ωn, δ and the extrema used, with the analysed record.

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
    if n_cycles is not None and integer(n_cycles, "n_cycles") < 1:
        raise ValueError(f"{n_cycles=} must be a positive integer")
    flag(remove_mean, "remove_mean")
    if not 0 < real(min_fraction, "min_fraction") < 1:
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

    @styled
    def plot(self, ax: Axes | None = None) -> Axes:
        """Plot each band-passed mode with its extrema on one Axes; return it.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None uses the current Axes (``plt.gca()``).

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on, titled with the modal frequencies.
        """
        for m in self.modes:
            ax = m.plot(ax)
        ax.set_title("modes: " + ", ".join(f"{w:.3g} rad/s" for w in self.omega_n))
        return ax


def modal_free_decay(t: ArrayLike, y: ArrayLike, bands_hz: Sequence[tuple[float, float]], *,
                     order: int = 2, trim_s: float | None = None,
                     n_cycles: int | None = None) -> ModalEstimate:
    """Estimate the frequency and damping of each mode of a free decay (§6.1i alternative).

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
    trim_s : float, optional
        Seconds discarded at each end of the filtered record; None: ``4 / (f_hi - f_lo)`` of
        the narrowest band.
    n_cycles : int, optional
        Passed to :func:`free_response` for each mode (None: least-squares decrement).

    Returns
    -------
    ModalEstimate
        One `FreeResponse` per band and the modal ωn (rad/s) and ζ, in the order of `bands_hz`.
        A ``UserWarning`` says when a band's decay rings outside that band (no mode in it).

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
    numeric(bands_hz, "bands_hz")
    integer(order, "order")
    if trim_s is not None:
        nonnegative(trim_s, "trim_s")
    if n_cycles is not None:
        integer(n_cycles, "n_cycles", 1)
    bands = np.asarray(bands_hz, dtype=float)
    if bands.ndim != 2 or bands.shape[1] != 2 or bands.shape[0] < 1:
        raise ValueError(f"bands_hz must be a sequence of (f_lo, f_hi); got shape {bands.shape}")
    fs = 1.0 / np.mean(np.diff(t))
    if not (np.all(bands[:, 0] > 0) and np.all(bands[:, 1] > bands[:, 0])
            and np.all(bands[:, 1] < fs / 2)):
        raise ValueError(f"bands_hz: each band needs 0 < f_lo < f_hi < fs/2={fs / 2}; got "
                         f"{bands.tolist()}")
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
        mode = free_response(t[keep], yb[keep], n_cycles=n_cycles)
        f_d = mode.omega_d / (2 * np.pi)
        if not lo <= f_d <= hi:
            import warnings

            warnings.warn(f"modal_free_decay: band ({lo:g}, {hi:g}) Hz holds no mode; the "
                          f"band-passed decay rings at {f_d:.3g} Hz (the filter's leakage)",
                          UserWarning, stacklevel=2)
        modes.append(mode)
    return ModalEstimate(modes=tuple(modes), omega_n=np.array([m.omega_n for m in modes]),
                         zeta=np.array([m.zeta for m in modes]))
