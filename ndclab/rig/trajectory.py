"""Reference trajectories of the ECP Executive: step, ramp, sine, sweep, impulse, dwell, cycloid."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ndclab.rig.style import styled
from ndclab.rig.units import rad_to_counts
from ndclab.validate import flag as _flag
from ndclab.validate import nonnegative as _nonnegative
from ndclab.validate import positive as _positive
from ndclab.validate import real_array as _real_array

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["KINDS", "Trajectory", "step", "ramp", "sine", "sweep", "impulse", "dwell",
           "cycloid"]

KINDS = ("step", "ramp", "sine", "sweep", "impulse", "dwell", "cycloid")


@dataclass(frozen=True)
class Trajectory:
    """A commanded-position trajectory, as set up in the ECP Executive's Trajectory dialog.

    Build one with the constructors :func:`step`, :func:`ramp`, :func:`sine`, :func:`sweep`,
    :func:`impulse`, :func:`dwell` and :func:`cycloid`; they compute `duration_s`. Before
    ``t = 0`` and after ``t = duration_s`` the command is 0 counts.

    Attributes
    ----------
    kind : str
        One of ``KINDS``.
    duration_s : float
        Total length of the trajectory (s), > 0.
    amplitude : float
        Step height, ramp or cycloid end point, sine/sweep/impulse amplitude (counts).
    rate : float
        Ramp speed, or mean speed ``|amplitude| / move time`` of a cycloid (counts/s), > 0
        for both, else 0.
    f0_hz, f1_hz : float
        Sine frequency (``f0_hz == f1_hz``), or sweep start/end frequency (Hz).
    log : bool
        Logarithmic (exponential) sweep instead of linear.
    dwell_s : float
        Dwell time of steps, ramps, cycloids and impulses (s).
    width_s : float
        Impulse (pulse) width (s).
    repetitions : int
        Number of repetitions of a step, ramp or cycloid cycle.
    """

    kind: str
    duration_s: float
    amplitude: float = 0.0
    rate: float = 0.0
    f0_hz: float = 0.0
    f1_hz: float = 0.0
    log: bool = False
    dwell_s: float = 0.0
    width_s: float = 0.0
    repetitions: int = 1

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"kind={self.kind!r} must be one of {KINDS}")
        for name in ("duration_s", "amplitude", "rate", "f0_hz", "f1_hz", "dwell_s", "width_s"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float | np.number):
                raise TypeError(f"{name}={value!r} must be a real number")
            if not math.isfinite(value):
                raise ValueError(f"{name}={value!r} must be finite")
            object.__setattr__(self, name, float(value))
        for name in ("rate", "f0_hz", "f1_hz", "dwell_s", "width_s"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be non-negative")
        reps = self.repetitions
        if isinstance(reps, bool) or not isinstance(reps, int | np.integer):
            raise TypeError(f"repetitions={reps!r} must be an int")
        if reps < 1:
            raise ValueError(f"repetitions={reps!r} must be >= 1")
        object.__setattr__(self, "repetitions", int(reps))
        object.__setattr__(self, "log", _flag(self.log, "log"))
        if not self.duration_s > 0:
            raise ValueError(f"duration_s={self.duration_s!r} must be positive")
        self._check_kind()

    def _check_kind(self) -> None:
        if self.kind in ("ramp", "cycloid") and not self.rate > 0:
            raise ValueError(f"rate={self.rate!r} must be positive for a {self.kind}")
        if self.kind == "cycloid" and self.amplitude == 0.0:
            raise ValueError("amplitude=0.0 must be non-zero for a cycloid")
        if self.kind == "impulse" and not self.width_s > 0:
            raise ValueError(f"width_s={self.width_s!r} must be positive for an impulse")
        if self.kind in ("sine", "sweep") and not self.f1_hz > 0:
            raise ValueError(f"f1_hz={self.f1_hz!r} must be positive")
        if self.kind == "sine" and not self.f0_hz == self.f1_hz:
            raise ValueError(f"a sine needs f0_hz == f1_hz, got {self.f0_hz=}, {self.f1_hz=}")
        if self.kind == "sweep" and self.log and not self.f0_hz > 0:
            raise ValueError(f"f0_hz={self.f0_hz!r} must be positive for a log sweep")
        if self.kind == "step" and not self.dwell_s > 0:
            raise ValueError(f"dwell_s={self.dwell_s!r} must be positive for a step")
        if self.kind not in ("step", "ramp", "impulse", "cycloid"):
            return
        expected = self._cycle_s() * self.repetitions
        if abs(self.duration_s - expected) > 1e-9 * max(1.0, expected):
            raise ValueError(
                f"duration_s={self.duration_s!r} does not match the {self.kind} parameters "
                f"(expected {expected!r}); use the ndclab.rig.trajectory constructors"
            )

    def _cycle_s(self) -> float:
        """Length of one repetition for step/ramp/cycloid/impulse (0.0 for the other kinds)."""
        if self.kind == "step":
            return 2.0 * self.dwell_s
        if self.kind in ("ramp", "cycloid"):
            return 2.0 * abs(self.amplitude) / self.rate + 2.0 * self.dwell_s
        if self.kind == "impulse":
            return self.width_s + self.dwell_s
        return 0.0

    def sample(self, t: ArrayLike) -> np.ndarray:
        """Commanded position (counts) at times `t` (s), vectorized; same shape as `t`.

        Parameters
        ----------
        t : ArrayLike
            Times (s), finite, any shape; outside ``[0, duration_s)`` the command is 0.

        Returns
        -------
        numpy.ndarray
            The commanded position (counts), float array of the shape of `t`.

        Examples
        --------
        >>> from ndclab.rig.trajectory import step
        >>> step(500, dwell_s=1.0).sample([0.0, 0.5, 1.0, 1.5, 2.0]).tolist()
        [500.0, 500.0, 0.0, 0.0, 0.0]
        """
        t = _real_array(t, "t")
        if not np.all(np.isfinite(t)):
            raise ValueError("t must be finite")
        inside = (t >= 0.0) & (t < self.duration_s)
        tt = np.where(inside, t, 0.0)
        a = self.amplitude
        if self.kind == "dwell":
            y = np.zeros_like(tt)
        elif self.kind == "step":
            y = np.where(np.mod(tt, 2.0 * self.dwell_s) < self.dwell_s, a, 0.0)
        elif self.kind == "impulse":
            y = np.where(tt < self.width_s, a, 0.0)
        elif self.kind in ("ramp", "cycloid"):
            y = self._sample_ramp(tt)
        else:
            y = a * np.sin(self._phase(tt))
        return np.where(inside, y, 0.0)

    def _sample_ramp(self, tt: np.ndarray) -> np.ndarray:
        a, d = self.amplitude, self.dwell_s
        tr = abs(a) / self.rate
        tc = np.mod(tt, self._cycle_s())
        up = np.sign(a) * self.rate * tc
        down = a - np.sign(a) * self.rate * (tc - tr - d)
        if self.kind == "cycloid":  # s - sin(2 pi s) / (2 pi) of the ramp's fraction s
            up, down = (y - a * np.sin(2.0 * np.pi * y / a) / (2.0 * np.pi) for y in (up, down))
        return np.select(
            [tc < tr, tc < tr + d, tc < 2.0 * tr + d], [up, np.full_like(tc, a), down], 0.0
        )

    def _phase(self, tt: np.ndarray) -> np.ndarray:
        f0, f1, T = self.f0_hz, self.f1_hz, self.duration_s
        if self.kind == "sweep" and self.log and f1 != f0:
            k = math.log(f1 / f0)
            return 2.0 * np.pi * f0 * T / k * np.expm1(k * tt / T)
        return 2.0 * np.pi * (f0 * tt + (f1 - f0) * tt**2 / (2.0 * T))

    def frequency_hz(self, t: ArrayLike) -> np.ndarray:
        """Instantaneous frequency (Hz) of a sine or sweep at `t`; `t` is clipped to the run.

        Linear sweep: ``f0 + (f1 - f0) t / T``; log sweep: ``f0 (f1/f0)**(t/T)``.

        Parameters
        ----------
        t : ArrayLike
            Times (s) from the start of the trajectory, finite, any shape.

        Returns
        -------
        numpy.ndarray
            The frequency (Hz), float array of the shape of `t`.

        Raises
        ------
        ValueError
            If the trajectory is not a sine or a sweep.

        Examples
        --------
        >>> from ndclab.rig.trajectory import sweep
        >>> sweep(100, 0.1, 10.0, 60.0, log=True).frequency_hz([0.0, 30.0, 60.0]).round(6)
        array([ 0.1,  1. , 10. ])
        """
        if self.kind not in ("sine", "sweep"):
            raise ValueError(f"kind={self.kind!r} has no frequency; need 'sine' or 'sweep'")
        t = _real_array(t, "t")
        if not np.all(np.isfinite(t)):
            raise ValueError("t must be finite")
        x = np.clip(t, 0.0, self.duration_s) / self.duration_s
        f0, f1 = self.f0_hz, self.f1_hz
        if self.log:
            return f0 * (f1 / f0) ** x
        return f0 + (f1 - f0) * x

    def to_dict(self) -> dict[str, Any]:
        """Plain-JSON dictionary of the fields (inverse: ``Trajectory(**d)``).

        Returns
        -------
        dict of str to Any
            Every field by name: floats, a bool (`log`), an int (`repetitions`), a str.
        """
        return {
            "kind": self.kind, "duration_s": self.duration_s, "amplitude": self.amplitude,
            "rate": self.rate, "f0_hz": self.f0_hz, "f1_hz": self.f1_hz, "log": self.log,
            "dwell_s": self.dwell_s, "width_s": self.width_s, "repetitions": self.repetitions,
        }

    @styled
    def plot(self, ax: Axes | None = None) -> Axes:
        """Plot the commanded position against time on `ax` (created if None); return it.

        See :func:`ndclab.rig.plots.plot_trajectory`.

        Parameters
        ----------
        ax : matplotlib.axes.Axes or None
            Axes to draw on; None creates a new figure.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on.
        """
        from ndclab.rig.plots import plot_trajectory

        return plot_trajectory(self, ax=ax)


def _amp(amplitude: float, counts: bool, name: str = "amplitude") -> float:
    _flag(counts, "counts")
    if isinstance(amplitude, bool) or not isinstance(amplitude, int | float | np.number):
        raise TypeError(f"{name}={amplitude!r} must be a real number")
    if not math.isfinite(amplitude):
        raise ValueError(f"{name}={amplitude!r} must be finite")
    return float(amplitude) if counts else float(rad_to_counts(float(amplitude)))


def _reps(repetitions: int) -> int:
    if isinstance(repetitions, bool) or not isinstance(repetitions, int | np.integer):
        raise TypeError(f"repetitions={repetitions!r} must be an int")
    if repetitions < 1:
        raise ValueError(f"repetitions={repetitions!r} must be >= 1")
    return int(repetitions)


def step(
    amplitude: float, *, dwell_s: float = 1.0, repetitions: int = 1, counts: bool = True
) -> Trajectory:
    """Step up to `amplitude`, dwell, step back to 0, dwell; `repetitions` times.

    `counts=False` means `amplitude` is in radians.

    Parameters
    ----------
    amplitude : float
        Step height (counts, or rad if not `counts`); may be negative.
    dwell_s : float
        Time (s) at `amplitude` and then at 0 in each repetition, > 0.
    repetitions : int
        Number of up-and-down cycles, >= 1.
    counts : bool
        True: `amplitude` is in encoder counts; False: in radians (converted to counts).

    Returns
    -------
    Trajectory
        Kind ``"step"``, ``duration_s = 2 * dwell_s * repetitions``.

    Examples
    --------
    >>> from ndclab.rig.trajectory import step
    >>> tr = step(1000, dwell_s=0.5, repetitions=2)
    >>> tr.duration_s
    2.0
    >>> tr.sample([0.25, 0.75, 1.25, 1.75]).tolist()
    [1000.0, 0.0, 1000.0, 0.0]
    """
    a = _amp(amplitude, counts)
    d = _positive(dwell_s, "dwell_s")
    n = _reps(repetitions)
    return Trajectory("step", 2.0 * d * n, amplitude=a, dwell_s=d, repetitions=n)


def ramp(
    amplitude: float,
    rate: float,
    *,
    repetitions: int = 1,
    dwell_s: float = 0.0,
    counts: bool = True,
) -> Trajectory:
    """Ramp from 0 to `amplitude` at `rate` per second, dwell, ramp back to 0, dwell; repeated.

    With ``dwell_s=0`` this is a triangle wave. `rate` is a speed (> 0); the sign of
    `amplitude` gives the direction. `counts=False` means radians and radians/s.

    Parameters
    ----------
    amplitude : float
        End point of the ramp (counts, or rad if not `counts`).
    rate : float
        Ramp speed (counts/s, or rad/s if not `counts`), > 0.
    repetitions : int
        Number of cycles, >= 1.
    dwell_s : float
        Time (s) at `amplitude` and then at 0 in each cycle, >= 0.
    counts : bool
        True: `amplitude` and `rate` are in counts; False: in radians (converted to counts).

    Returns
    -------
    Trajectory
        Kind ``"ramp"``, ``duration_s = (2 |amplitude| / rate + 2 dwell_s) * repetitions``.

    Examples
    --------
    >>> from ndclab.rig.trajectory import ramp
    >>> tr = ramp(8000, 8000)  # ECP manual Sec. 6.10i: 8000 counts at 8000 counts/s
    >>> tr.duration_s
    2.0
    >>> tr.sample([0.5, 1.0, 1.5]).tolist()
    [4000.0, 8000.0, 4000.0]
    """
    a = _amp(amplitude, counts)
    r = _amp(_positive(rate, "rate"), counts, "rate")
    d = _nonnegative(dwell_s, "dwell_s")
    n = _reps(repetitions)
    cycle = 2.0 * abs(a) / r + 2.0 * d
    if cycle == 0.0:
        raise ValueError(f"ramp with {amplitude=} and {dwell_s=} has zero duration")
    return Trajectory("ramp", cycle * n, amplitude=a, rate=r, dwell_s=d, repetitions=n)


def sine(amplitude: float, freq_hz: float, duration_s: float, *, counts: bool = True) -> Trajectory:
    """Fixed-frequency sine ``amplitude * sin(2 pi freq_hz t)`` for `duration_s` seconds.

    Parameters
    ----------
    amplitude : float
        Amplitude (counts, or rad if not `counts`).
    freq_hz : float
        Frequency (Hz), > 0.
    duration_s : float
        Length (s), > 0.
    counts : bool
        True: `amplitude` is in encoder counts; False: in radians (converted to counts).

    Returns
    -------
    Trajectory
        Kind ``"sine"`` with ``f0_hz == f1_hz == freq_hz``.

    Examples
    --------
    >>> from ndclab.rig.trajectory import sine
    >>> sine(100, 2.0, 1.0).sample([0.125]).round(9).tolist()
    [100.0]
    """
    a = _amp(amplitude, counts)
    f = _positive(freq_hz, "freq_hz")
    return Trajectory("sine", _positive(duration_s, "duration_s"), amplitude=a, f0_hz=f, f1_hz=f)


def sweep(
    amplitude: float,
    f0_hz: float,
    f1_hz: float,
    duration_s: float,
    *,
    log: bool = False,
    counts: bool = True,
) -> Trajectory:
    """Sine sweep (chirp) ``amplitude * sin(phase(t))`` from `f0_hz` to `f1_hz` in `duration_s`.

    The instantaneous frequency (:meth:`Trajectory.frequency_hz`) is linear in time, or with
    ``log=True`` exponential (equal time per decade; needs ``f0_hz > 0``). The phase starts at
    0, so the command starts at 0 without a jump. Same waveform as
    ``scipy.signal.chirp(t, f0, T, f1, method, phi=-90)``.

    Parameters
    ----------
    amplitude : float
        Amplitude (counts, or rad if not `counts`).
    f0_hz : float
        Start frequency (Hz), >= 0 (> 0 for a log sweep).
    f1_hz : float
        End frequency (Hz), > 0; may be below `f0_hz` (a downward sweep).
    duration_s : float
        Length of the sweep (s), > 0.
    log : bool
        Exponential instead of linear frequency.
    counts : bool
        True: `amplitude` is in encoder counts; False: in radians (converted to counts).

    Returns
    -------
    Trajectory
        Kind ``"sweep"``.

    Examples
    --------
    >>> from ndclab.rig.trajectory import sweep
    >>> tr = sweep(100, 0.1, 10.0, 30.0)
    >>> float(tr.frequency_hz(15.0))
    5.05
    """
    a = _amp(amplitude, counts)
    f0 = _nonnegative(f0_hz, "f0_hz")
    f1 = _positive(f1_hz, "f1_hz")
    if _flag(log, "log") and f0 == 0.0:
        raise ValueError(f"f0_hz={f0_hz!r} must be positive for a log sweep")
    return Trajectory("sweep", _positive(duration_s, "duration_s"), amplitude=a, f0_hz=f0,
                      f1_hz=f1, log=bool(log))


def impulse(
    amplitude: float, width_s: float, *, dwell_s: float = 1.0, counts: bool = True
) -> Trajectory:
    """Rectangular pulse of `amplitude` lasting `width_s`, then `dwell_s` at 0.

    Parameters
    ----------
    amplitude : float
        Pulse height (counts, or rad if not `counts`).
    width_s : float
        Pulse width (s), > 0.
    dwell_s : float
        Time (s) at 0 after the pulse, >= 0.
    counts : bool
        True: `amplitude` is in encoder counts; False: in radians (converted to counts).

    Returns
    -------
    Trajectory
        Kind ``"impulse"``, ``duration_s = width_s + dwell_s``.

    Examples
    --------
    >>> from ndclab.rig.trajectory import impulse
    >>> impulse(500, 0.01, dwell_s=1.0).sample([0.005, 0.02]).tolist()
    [500.0, 0.0]
    """
    a = _amp(amplitude, counts)
    w = _positive(width_s, "width_s")
    d = _nonnegative(dwell_s, "dwell_s")
    return Trajectory("impulse", w + d, amplitude=a, width_s=w, dwell_s=d)


def cycloid(
    amplitude: float,
    move_s: float,
    *,
    repetitions: int = 1,
    dwell_s: float = 0.0,
    counts: bool = True,
) -> Trajectory:
    """Cycloidal move from 0 to `amplitude` in `move_s`, dwell, move back, dwell; repeated.

    The smooth counterpart of :func:`ramp` with the same end points and timing: during a move
    ``r = D (s - sin(2 pi s) / (2 pi))``, ``s = t / move_s``, so the speed rises from 0 to
    ``2 D / move_s`` and back, and the acceleration ``(2 pi D / move_s**2) sin(2 pi s)`` is 0
    at both ends (a ramp's is infinite there). `counts=False` means radians.

    Parameters
    ----------
    amplitude : float
        End point of the move, D (counts, or rad if not `counts`); non-zero.
    move_s : float
        Duration of each move (s), > 0.
    repetitions : int
        Number of cycles, >= 1.
    dwell_s : float
        Time (s) at `amplitude` and then at 0 in each cycle, >= 0.
    counts : bool
        True: `amplitude` is in encoder counts; False: in radians (converted to counts).

    Returns
    -------
    Trajectory
        Kind ``"cycloid"`` with ``rate = |amplitude| / move_s`` (the mean speed),
        ``duration_s = (2 move_s + 2 dwell_s) * repetitions``.

    Examples
    --------
    >>> from ndclab.rig.trajectory import cycloid
    >>> tr = cycloid(1000, 0.5, dwell_s=0.5)
    >>> tr.duration_s
    2.0
    >>> tr.sample([0.25, 0.5, 1.25]).round(9).tolist()
    [500.0, 1000.0, 500.0]
    """
    a = _amp(amplitude, counts)
    if a == 0.0:
        raise ValueError(f"{amplitude=} must be non-zero for a cycloid")
    T = _positive(move_s, "move_s")
    d = _nonnegative(dwell_s, "dwell_s")
    n = _reps(repetitions)
    return Trajectory("cycloid", (2.0 * T + 2.0 * d) * n, amplitude=a, rate=abs(a) / T,
                      dwell_s=d, repetitions=n)


def dwell(duration_s: float) -> Trajectory:
    """Zero command for `duration_s` seconds (e.g. a free-response or regulation run).

    Parameters
    ----------
    duration_s : float
        Length (s), > 0.

    Returns
    -------
    Trajectory
        Kind ``"dwell"``.

    Examples
    --------
    >>> from ndclab.rig.trajectory import dwell
    >>> dwell(2.0).sample([0.0, 1.0]).tolist()
    [0.0, 0.0]
    """
    return Trajectory("dwell", _positive(duration_s, "duration_s"))
