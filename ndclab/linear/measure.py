"""Measurements on responses: sine fits, sustained oscillation, the step that starts a cycle.

Sine fits of §6.3i, the sustained-oscillation test of §6.5i, and §6.8i's search for the step
height at which a loop no longer settles (a limit cycle), run on the rig.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ndclab.linear._records import check_record
from ndclab.rig.trajectory import step

if TYPE_CHECKING:
    from ndclab.rig.apparatus import Rig
    from ndclab.rig.controllers import Controller
    from ndclab.rig.run import Run

__all__ = [
    "OnsetSearch",
    "SineFit",
    "describe_step",
    "oscillation_onset",
    "sine_fit",
    "sustained_oscillation",
]


@dataclass(frozen=True)
class SineFit:
    """Least-squares fit ``y ~ offset + amplitude sin(2 pi freq_hz t + phase_rad)``.

    Attributes
    ----------
    freq_hz : float
        The (given) frequency of the fit (Hz).
    amplitude : float
        Amplitude, >= 0, in the units of ``y``.
    phase_rad : float
        Phase in (-pi, pi] (rad), sine convention.
    offset : float
        Constant term.
    rms_residual : float
        RMS of ``y`` minus the fit (noise, harmonics, transients).
    """

    freq_hz: float
    amplitude: float
    phase_rad: float
    offset: float
    rms_residual: float

    @property
    def phasor(self) -> complex:
        """``amplitude exp(j phase_rad)``; a ratio of phasors is a frequency response."""
        return complex(self.amplitude * np.exp(1j * self.phase_rad))


def sine_fit(t: ArrayLike, y: ArrayLike, freq_hz: float) -> SineFit:
    """Fit a sinusoid of known frequency plus a constant to a record (linear least squares).

    Used to measure a disturbance attenuation ``|theta / T_d|`` at one frequency (§6.3i):
    fit both signals over the same steady-state window and divide the phasors. Fit over a
    whole number of periods where possible; other windows work but weigh noise unevenly.

    Parameters
    ----------
    t : array_like
        Times (s), shape ``(n,)``, finite.
    y : array_like
        Samples, shape ``(n,)``, finite.
    freq_hz : float
        Frequency of the sinusoid (Hz), > 0.

    Returns
    -------
    SineFit
        Amplitude, phase and offset of the fit and the RMS of the residual.

    Examples
    --------
    >>> t = np.arange(0.0, 2.0, 1e-3)
    >>> f = sine_fit(t, 1.5 + 0.3 * np.sin(2 * np.pi * 2.0 * t + 0.5), 2.0)
    >>> round(f.amplitude, 6), round(f.phase_rad, 6), round(f.offset, 6)
    (0.3, 0.5, 1.5)
    """
    tt, yy = check_record(t, y, min_samples=3)
    if isinstance(freq_hz, bool) or not isinstance(freq_hz, int | float | np.floating):
        raise TypeError(f"freq_hz={freq_hz!r} must be a real number")
    if not (math.isfinite(freq_hz) and freq_hz > 0):
        raise ValueError(f"{freq_hz=} must be positive")
    wt = 2 * np.pi * float(freq_hz) * tt
    A = np.column_stack([np.sin(wt), np.cos(wt), np.ones_like(tt)])
    if np.linalg.matrix_rank(A) < 3:
        raise ValueError(f"the samples of t cannot resolve a sine at {freq_hz=} Hz")
    (a, b, c), *_ = np.linalg.lstsq(A, yy, rcond=None)
    resid = yy - A @ np.array([a, b, c])
    return SineFit(freq_hz=float(freq_hz), amplitude=float(math.hypot(a, b)),
                   phase_rad=float(math.atan2(b, a)), offset=float(c),
                   rms_residual=float(np.sqrt(np.mean(resid**2))))


def sustained_oscillation(t: ArrayLike, y: ArrayLike, *,
                          early_s: tuple[float, float] = (2.0, 3.0),
                          last_s: float = 1.0, keep_ratio: float = 0.5,
                          min_pp: float = 20.0) -> bool:
    """Tell whether an oscillation in ``y`` is sustained: it has not decayed since ``early_s``.

    True when the peak-to-peak of ``y`` over the last ``last_s`` seconds is more than
    ``keep_ratio`` times that over the window ``early_s`` and above ``min_pp`` (counts: above
    encoder quantization and friction-limited creep). The manual's test of §6.5i
    ("raise the gains until the oscillation sustains") in numbers.

    Parameters
    ----------
    t : array_like
        Times (s), shape ``(n,)``, strictly increasing.
    y : array_like
        Samples (counts), shape ``(n,)``.
    early_s : tuple of float
        Start and end (s) of the early window; it must end before the last window begins.
    last_s : float
        Length (s) of the final window, ending at ``t[-1]``.
    keep_ratio : float
        Fraction of the early peak-to-peak the final one must exceed.
    min_pp : float
        Smallest final peak-to-peak (units of `y`) that counts as an oscillation.

    Returns
    -------
    bool
        True when the oscillation is sustained.

    Examples
    --------
    >>> t = np.arange(0, 8, 1e-3)
    >>> sustained_oscillation(t, 100 * np.sin(2 * np.pi * 3 * t))
    True
    >>> sustained_oscillation(t, 100 * np.exp(-t) * np.sin(2 * np.pi * 3 * t))
    False
    """
    tt, yy = check_record(t, y, min_samples=2)
    first = (tt > early_s[0]) & (tt < early_s[1])
    last = tt > tt[-1] - last_s
    if not first.any() or early_s[1] > tt[-1] - last_s:
        raise ValueError(f"{early_s=} must lie before the last {last_s=} s of the record")
    early, late = np.ptp(yy[first]), np.ptp(yy[last])
    return bool(late > keep_ratio * early and late > min_pp)


def describe_step(run: Run, amplitude: float, *, effort_limit_v: float = 10.0,
                  encoder: int = 2, last_s: float = 0.5) -> str:
    """One line on a step run: abort, saturated share, largest twist, final oscillation.

    Parameters
    ----------
    run : Run
        A step run of a two- or three-disk plant.
    amplitude : float
        The step height (counts), printed first.
    effort_limit_v : float
        DAC limit (V): the share of samples with ``|control_v| >= effort_limit_v`` is
        reported as saturated.
    encoder : int
        Encoder whose peak-to-peak over the last `last_s` seconds is reported.
    last_s : float
        Length (s) of the final window.

    Returns
    -------
    str
        E.g. ``"  4500 counts: ran, saturated 12.0 % of the time, largest twist 2400
        counts, last 0.5 s peak-to-peak 3100"``.
    """
    twist = np.max(np.abs(run.enc(1) - run.enc(2)))
    late = run.t > run.t[-1] - last_s
    sat = np.mean(np.abs(run.control_v) >= effort_limit_v - 1e-9)
    abort = f"aborted at {run.abort.time_s:.3f} s ({run.abort.limit})" if run.aborted else "ran"
    return (f"{amplitude:6.0f} counts: {abort}, saturated {100 * sat:4.1f} % of the time, "
            f"largest twist {twist:5.0f} counts, last {last_s:g} s peak-to-peak "
            f"{np.ptp(run.enc(encoder)[late]):6.0f}")


@dataclass(frozen=True)
class OnsetSearch:
    """Result of `oscillation_onset`: the first step that did not settle, and all runs tried.

    Attributes
    ----------
    amplitude : float or None
        The first step height (counts) whose run aborted or kept oscillating; None if every
        step settled.
    runs : tuple of (float, Run)
        ``(amplitude, run)`` of every step tried, in order (the last one is the onset).
    """

    amplitude: float | None
    runs: tuple[tuple[float, Run], ...]

    @property
    def run(self) -> Run:
        """The run of the last step tried (the onset, when there is one)."""
        return self.runs[-1][1]


def oscillation_onset(rig: Rig, controller: Controller, amplitudes: Iterable[float], *,
                      dwell_s: float = 3.0, encoder: int = 2, last_s: float = 0.5,
                      min_pp: float = 100.0) -> OnsetSearch:
    """§6.8i procedure: raise the step until the loop no longer settles (a limit cycle).

    Each step of `amplitudes` (counts, increasing) is run for `dwell_s` seconds; the search
    stops at the first run that aborts (a safety limit) or whose encoder `encoder` still moves
    more than `min_pp` counts peak-to-peak over its last `last_s` seconds.

    Parameters
    ----------
    rig : Rig
        The apparatus (e.g. with its deflection limit off, to watch the cycle grow).
    controller : Controller
        The control law.
    amplitudes : iterable of float
        Step heights (counts), tried in order.
    dwell_s : float
        Length of each run (s).
    encoder : int
        Encoder watched for the oscillation.
    last_s : float
        Final window (s); it must be shorter than `dwell_s`.
    min_pp : float
        Peak-to-peak (counts) above which the final window counts as oscillating.

    Returns
    -------
    OnsetSearch
        The onset amplitude (None if none) and the runs tried.

    Raises
    ------
    ValueError
        If `amplitudes` is empty, or `last_s` is not in (0, `dwell_s`).
    """
    amps = [float(a) for a in amplitudes]
    if not amps:
        raise ValueError("amplitudes must not be empty")
    if not 0 < last_s < dwell_s:
        raise ValueError(f"last_s={last_s!r} must be in (0, dwell_s={dwell_s!r})")
    runs = []
    for a in amps:
        run = rig.run(controller, step(a, dwell_s=dwell_s), duration_s=dwell_s)
        runs.append((a, run))
        if run.aborted or np.ptp(run.enc(encoder)[run.t > run.t[-1] - last_s]) > min_pp:
            return OnsetSearch(a, tuple(runs))
    return OnsetSearch(None, tuple(runs))
