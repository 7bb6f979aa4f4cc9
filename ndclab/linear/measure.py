"""Measurements on responses: sine fits, sustained oscillation, the step that starts a cycle.

Sine fits of §6.3i, the sustained-oscillation test of §6.5i, §6.8i's search for the step
height at which a loop no longer settles (a limit cycle), run on the rig, and the modes of a
free response (Prony's method) for §6.8i's drift of wn and zeta with the sample period.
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
from ndclab.validate import integer, nonnegative, positive, real, show

if TYPE_CHECKING:
    from ndclab.rig.apparatus import Rig
    from ndclab.rig.controllers import Controller
    from ndclab.rig.run import Run

__all__ = [
    "OnsetSearch",
    "SineFit",
    "describe_step",
    "oscillation_onset",
    "prony_poles",
    "sine_fit",
    "slowest_modes",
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
    if isinstance(early_s, str) or not isinstance(early_s, tuple | list | np.ndarray):
        raise TypeError(f"early_s={show(early_s)} must be a (start, end) pair (s)")
    if len(early_s) != 2:
        raise ValueError(f"{early_s=} must be a (start, end) pair (s)")
    real(early_s[0], "early_s[0]")
    real(early_s[1], "early_s[1]")
    positive(last_s, "last_s")
    nonnegative(keep_ratio, "keep_ratio")
    nonnegative(min_pp, "min_pp")
    first = (tt > early_s[0]) & (tt < early_s[1])
    last = tt > tt[-1] - last_s
    if not first.any() or early_s[1] > tt[-1] - last_s:
        raise ValueError(f"{early_s=} must lie before the last {last_s=} s of the record")
    early, late = np.ptp(yy[first]), np.ptp(yy[last])
    return bool(late > keep_ratio * early and late > min_pp)


def describe_step(run: Run, amplitude: float, *, effort_limit_v: float = 10.0,
                  encoder: int = 2, last_s: float = 0.5) -> str:
    """Two lines on a step run: abort, saturated share; largest twist, final oscillation.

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
        E.g. ``"  4500 counts: ran, saturated 12.0 % of the time,"`` and, indented on a
        second line, ``"largest twist  2400 counts, last 0.5 s peak-to-peak   3100"`` (each
        line fits 88 columns, as the labs' printed output does).
    """
    from ndclab.rig.run import Run

    if not isinstance(run, Run):
        raise TypeError(f"run={show(run)} must be a Run")
    real(amplitude, "amplitude")
    positive(effort_limit_v, "effort_limit_v")
    integer(encoder, "encoder", 1, 3)
    positive(last_s, "last_s")
    twist = np.max(np.abs(run.enc(1) - run.enc(2)))
    late = run.t > run.t[-1] - last_s
    sat = np.mean(np.abs(run.control_v) >= effort_limit_v - 1e-9)
    abort = f"aborted at {run.abort.time_s:.3f} s ({run.abort.limit})" if run.aborted else "ran"
    head = f"{amplitude:6.0f} counts: "
    return (f"{head}{abort}, saturated {100 * sat:4.1f} % of the time,\n"
            f"{'':{len(head)}s}largest twist {twist:5.0f} counts, last {last_s:g} s "
            f"peak-to-peak {np.ptp(run.enc(encoder)[late]):6.0f}")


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
    from ndclab.rig.apparatus import Rig

    if not isinstance(rig, Rig):
        raise TypeError(f"rig={show(rig)} must be a Rig")
    if isinstance(amplitudes, str) or not isinstance(amplitudes, Iterable):
        raise TypeError(f"amplitudes={show(amplitudes)} must be an iterable of step heights")
    amplitudes = list(amplitudes)
    for i, a in enumerate(amplitudes):
        real(a, f"amplitudes[{i}]")
    positive(dwell_s, "dwell_s")
    integer(encoder, "encoder", 1, 3)
    positive(last_s, "last_s")
    nonnegative(min_pp, "min_pp")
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


def prony_poles(x: ArrayLike, h: float, order: int = 3) -> np.ndarray:
    """Fit a linear recursion of `order` to a free response; return its poles in s (1/s).

    Prony's method: ``x[k] = a_1 x[k-1] + ... + a_n x[k-n]`` by linear least squares over
    the record, the poles ``z_i`` are the roots of ``z^n - a_1 z^(n-1) - ... - a_n``, mapped
    to ``s_i = ln(z_i) / h``. Use a record free of input (e.g. the error after a step) that
    lasts several time constants of the slowest mode and is sampled at least a few times per
    period of the fastest one; a real negative ``z`` maps to a pole at the Nyquist frequency.

    Parameters
    ----------
    x : array_like
        Samples of the free response, shape ``(n,)``, finite, ``n > 2 order``.
    h : float
        Sample spacing of `x` (s), > 0.
    order : int
        Order of the recursion (number of poles), >= 1.

    Returns
    -------
    numpy.ndarray
        Complex poles ``s_i`` (1/s), shape ``(order,)``.

    Raises
    ------
    ValueError
        If `h` or `order` is out of range, or `x` is too short or not finite.

    Examples
    --------
    >>> t = np.arange(400) * 0.01
    >>> x = np.exp(-t) * np.cos(2 * np.pi * t)  # s = -1 +- 2 pi j
    >>> np.round(np.sort_complex(prony_poles(x, 0.01, order=2)), 6)
    array([-1.-6.283185j, -1.+6.283185j])
    """
    if isinstance(order, bool) or not isinstance(order, int) or order < 1:
        raise ValueError(f"order={order!r} must be an int >= 1")
    if not (isinstance(h, (int, float)) and math.isfinite(h) and h > 0):
        raise ValueError(f"h={h!r} must be a positive, finite sample spacing (s)")
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size <= 2 * order:
        raise ValueError(f"x has shape {x.shape}: need a 1-D record of more than {2 * order} "
                         "samples")
    if not np.all(np.isfinite(x)):
        raise ValueError("x must be finite (it holds NaN or inf)")
    X = np.column_stack([x[order - 1 - i:x.size - 1 - i] for i in range(order)])
    a = np.linalg.lstsq(X, x[order:], rcond=None)[0]
    return np.log(np.roots(np.r_[1.0, -a]).astype(complex)) / h


def slowest_modes(poles: ArrayLike, n: int = 2) -> list[tuple[float, float]]:
    """Return ``(wn_hz, zeta)`` of the `n` slowest modes, a complex pair counted once.

    Parameters
    ----------
    poles : array_like
        Continuous-time poles (1/s), complex, e.g. from :func:`prony_poles`.
    n : int
        Number of modes, >= 1.

    Returns
    -------
    list of tuple of float
        ``(wn_hz, zeta)`` by increasing ``|s|``: natural frequency ``|s| / 2 pi`` (Hz) and
        damping ratio ``-Re(s) / |s|`` (1 for a real stable pole). Fewer than `n` when there
        are fewer modes.

    Raises
    ------
    ValueError
        If `n` is not an int >= 1.

    Examples
    --------
    >>> slowest_modes([-1.0, -3 + 4j, -3 - 4j, -50.0], n=2)
    [(0.15915494309189535, 1.0), (0.7957747154594768, 0.6)]
    """
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n={n!r} must be an int >= 1")
    s = np.atleast_1d(np.asarray(poles, dtype=complex))
    s = sorted(s[s.imag >= -1e-9 * np.maximum(np.abs(s), 1.0)], key=abs)[:n]
    return [(float(abs(x) / (2 * np.pi)), float(-x.real / abs(x))) for x in s]
