"""Phase of a sine response read from its time shift, as §6.2i's optional experiment A does.

The Executive plots the commanded position and the encoder position of a fixed-frequency
sine run; the student zooms into one cycle near the end (after 10-20 cycles, in steady
state) and reads the time ``dt`` by which the output follows the command. The phase is then
``phi = -360 f dt`` degrees (§6.2i, Fig. 6.2-6i). `phase_from_time_shift` reads ``dt`` the
same way, between upward crossings of each signal's mean level in the last whole cycle
(crossings are sharper than the flat, quantized peaks of an encoder record).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ndclab.linear._records import check_record

__all__ = ["PhaseShift", "phase_from_time_shift"]


@dataclass(frozen=True)
class PhaseShift:
    """The time shift of a sine response and the phase it means.

    Attributes
    ----------
    freq_hz : float
        Frequency of the sine (Hz).
    dt_s : float
        Time (s) by which the output's upward crossing follows the command's, in
        ``[0, 1 / freq_hz)``.
    phase_deg : float
        ``-360 freq_hz dt_s``, in ``(-360, 0]`` (a lag is negative).
    t_ref_s, t_out_s : float
        The two upward crossings of the mean level (s), of the command and of the output.
    ref_level, out_level : float
        The mean levels crossed (the signals' means over the cycles read).
    """

    freq_hz: float
    dt_s: float
    phase_deg: float
    t_ref_s: float
    t_out_s: float
    ref_level: float
    out_level: float


def _up_crossings(t: np.ndarray, y: np.ndarray, level: float) -> np.ndarray:
    """Return the times of the upward crossings of `level`, interpolated between samples."""
    below = y < level
    k = np.flatnonzero(below[:-1] & ~below[1:])
    frac = (level - y[k]) / (y[k + 1] - y[k])
    return t[k] + frac * (t[k + 1] - t[k])


def phase_from_time_shift(t: ArrayLike, reference: ArrayLike, output: ArrayLike,
                          freq_hz: float, *, cycles: int = 2) -> PhaseShift:
    """Read the phase of `output` relative to a sine `reference` from their time shift.

    The means of both signals over the last `cycles` whole periods of the record set the
    levels; ``dt`` runs from the last upward crossing of the command that the output
    follows within the record to the output's next upward crossing, so the result is the
    steady state at the end of the run.

    Parameters
    ----------
    t : array_like
        Times (s), shape ``(n,)``, strictly increasing.
    reference : array_like
        The commanded sine, shape ``(n,)``.
    output : array_like
        The response (e.g. encoder counts), shape ``(n,)``.
    freq_hz : float
        Frequency of the sine (Hz), > 0.
    cycles : int
        Whole periods at the end of the record whose means set the levels (>= 1); the
        record must hold at least ``cycles + 1`` periods.

    Returns
    -------
    PhaseShift
        The time shift, the phase ``-360 f dt`` (deg) and the crossings read.

    Raises
    ------
    ValueError
        If the record is too short or a signal does not cross its mean level.

    Examples
    --------
    >>> t = np.arange(0.0, 5.0, 1e-4)
    >>> r = 100 * np.sin(2 * np.pi * 2.0 * t)
    >>> y = 80 * np.sin(2 * np.pi * 2.0 * t - np.pi / 3)
    >>> p = phase_from_time_shift(t, r, y, 2.0)
    >>> round(p.dt_s, 4), round(p.phase_deg, 1)
    (0.0833, -60.0)
    """
    tt, rr = check_record(t, reference, "reference")
    _, yy = check_record(t, output, "output")
    if isinstance(freq_hz, bool) or not isinstance(freq_hz, int | float | np.floating):
        raise TypeError(f"freq_hz={freq_hz!r} must be a real number")
    if not (math.isfinite(freq_hz) and freq_hz > 0):
        raise ValueError(f"{freq_hz=} must be positive")
    if isinstance(cycles, bool) or not isinstance(cycles, int):
        raise TypeError(f"cycles={cycles!r} must be an int")
    if cycles < 1:
        raise ValueError(f"{cycles=} must be >= 1")
    period = 1.0 / float(freq_hz)
    if tt[-1] - tt[0] < (cycles + 1) * period:
        raise ValueError(f"the record ({tt[-1] - tt[0]:.3g} s) must hold cycles + 1 = "
                         f"{cycles + 1} periods of {freq_hz=} Hz")
    window = tt >= tt[-1] - cycles * period
    ref_level, out_level = float(np.mean(rr[window])), float(np.mean(yy[window]))
    up_r = _up_crossings(tt, rr, ref_level)
    up_y = _up_crossings(tt, yy, out_level)
    if up_r.size == 0 or up_y.size == 0:
        raise ValueError("reference and output must both cross their mean level upwards")
    # An output crossing up to half a sample before the command's counts as simultaneous.
    half = 0.5 * float(np.median(np.diff(tt)))
    followed = up_r[up_r - half < up_y[-1]]
    if followed.size == 0:
        raise ValueError("the output does not cross its mean level after the reference does")
    t_ref = float(followed[-1])
    t_out = float(up_y[np.searchsorted(up_y, t_ref - half, side="left")])
    dt = max(t_out - t_ref, 0.0)
    if dt >= period:
        raise ValueError(f"the output's crossing follows the reference's by {dt=:.4g} s, "
                         f"more than one period: is {freq_hz=} the sine's frequency?")
    return PhaseShift(freq_hz=float(freq_hz), dt_s=dt, phase_deg=-360.0 * float(freq_hz) * dt,
                      t_ref_s=t_ref, t_out_s=t_out, ref_level=ref_level, out_level=out_level)
