"""Detection of a sustained limit cycle in a sampled record from its Welch spectrum."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.signal as sps
from numpy.typing import ArrayLike

from ndclab import validate

__all__ = ["LimitCycle", "detect_limit_cycle"]


@dataclass(frozen=True, eq=False)
class LimitCycle:
    """A detected sustained oscillation.

    Attributes
    ----------
    frequency_hz : float
        Frequency of the dominant spectral line.
    amplitude : float
        Amplitude of the equivalent sinusoid (sqrt(2 x line power)).
    concentration : float
        Smallest fraction, over the segments, of the signal variance inside the line.
    """

    frequency_hz: float
    amplitude: float
    concentration: float


def _line(x: np.ndarray, fs: float, nper: int, half_width: int) -> tuple[float, float, float]:
    """Line frequency (power centroid of the peak bins), line power and variance fraction."""
    f, p = sps.welch(x, fs=fs, nperseg=nper, detrend="constant", window="hann")
    df = f[1] - f[0]
    p[0] = 0.0
    i = int(np.argmax(p))
    lo, hi = max(0, i - half_width), min(p.size, i + half_width + 1)
    total = float(np.sum(p) * df)
    line = float(np.sum(p[lo:hi]) * df)
    f_c = float(np.sum(f[lo:hi] * p[lo:hi]) / np.sum(p[lo:hi])) if line > 0 else 0.0
    return f_c, line, (line / total if total > 0 else 0.0)


def detect_limit_cycle(y: ArrayLike, fs: float, *, n_segments: int = 2,
                       resolution_hz: float = 1.0, min_concentration: float = 0.5,
                       min_amplitude: float = 0.0) -> LimitCycle | None:
    """Detect a sustained limit cycle: a narrow dominant spectral line in the second half.

    The second half of ``y`` is cut into ``n_segments``; in each, a Welch PSD with
    ``resolution_hz`` bins is taken.  A limit cycle is declared when in *every* segment
    (a) the dominant peak carries at least ``min_concentration`` of the variance within
    +-2 bins (the Hann main lobe), (b) the peak frequency agrees within 2 bins, and (c) the line
    amplitude stays within a factor 2 (sustained, not a decaying transient).  Justification: a
    sinusoid puts all its power into the main lobe; broadband noise through a stable loop spreads
    its power over the loop bandwidth, so >= 50 % inside 5 bins (5 Hz by default) needs a
    resonance with a half-power bandwidth of a few Hz (damping < ~0.03 at 16 Hz), i.e. a loop
    at the edge of oscillation; such borderline cases are reported with their concentration.
    White noise puts about 5/n_bins of its power there.  The default needs >= 8 s at any fs.

    Parameters
    ----------
    y : array_like
        Signal, 1-d.
    fs : float
        Sample rate, Hz.
    n_segments, resolution_hz, min_concentration, min_amplitude
        Detection settings (see above); ``min_amplitude`` rejects lines below a noise floor.
        Types: ``n_segments`` int >= 2; ``resolution_hz`` float (Hz); ``min_concentration``
        float in (0, 1]; ``min_amplitude`` float, in the unit of `y`.

    Returns
    -------
    LimitCycle or None
        The detected oscillation (frequency, amplitude, smallest concentration), or None.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(40000) / 5000
    >>> rng = np.random.default_rng(0)
    >>> lc = detect_limit_cycle(0.01 * np.sin(2 * np.pi * 63 * t)
    ...                         + 0.002 * rng.standard_normal(t.size), 5000)
    >>> round(lc.frequency_hz), round(lc.amplitude, 3)
    (63, 0.01)
    >>> detect_limit_cycle(rng.standard_normal(t.size), 5000) is None
    True
    """
    y = validate.array(y, "y", finite=False)  # a record that diverged (NaN) gives None
    if y.ndim != 1:
        raise ValueError(f"y must be 1-d, got shape {y.shape}")
    validate.real(fs, "fs", ">0")
    validate.integer(n_segments, "n_segments", 2)
    validate.real(resolution_hz, "resolution_hz", ">0")
    if not 0 < validate.real(min_concentration, "min_concentration") <= 1:
        raise ValueError(f"{min_concentration=} must be in (0, 1]")
    if validate.real(min_amplitude, "min_amplitude") < 0:
        raise ValueError(f"{min_amplitude=} must be non-negative")
    half = y[y.size // 2 :]
    seg_len = half.size // n_segments
    nper = int(round(fs / resolution_hz))
    if seg_len < 2 * nper:
        raise ValueError(f"record too short: {y.size=} samples give segments of {seg_len} < "
                         f"2 x {nper} (fs / resolution_hz)")
    if not np.all(np.isfinite(half)):
        return None
    res = [_line(half[k * seg_len : (k + 1) * seg_len], fs, nper, 2) for k in range(n_segments)]
    f0 = np.array([r[0] for r in res])
    amp = np.sqrt(2 * np.array([r[1] for r in res]))
    conc = np.array([r[2] for r in res])
    df = fs / nper
    if (np.all(conc >= min_concentration) and np.ptp(f0) <= 2 * df and f0.min() > 0
            and amp.min() >= 0.5 * amp.max() and amp.min() > min_amplitude):
        return LimitCycle(float(np.median(f0)), float(np.mean(amp)), float(conc.min()))
    return None
