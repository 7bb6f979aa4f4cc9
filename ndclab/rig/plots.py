"""ECP-Executive-like plots: time histories, sine sweeps, Bode (Hz, dB) and poles in Hz."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import control
import numpy as np
from matplotlib.ticker import NullFormatter
from numpy.typing import ArrayLike

from ndclab.rig.signals import signal_label
from ndclab.rig.style import styled
from ndclab.validate import flag, real_array

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ndclab.rig.run import Run
    from ndclab.rig.trajectory import Trajectory

__all__ = [
    "plot_time", "plot_sweep", "plot_trajectory", "plot_bode", "plot_poles_hz",
]

TIME_LABEL = "Time (s)"
FREQ_LABEL = "Frequency (Hz)"


def _new_ax(ax: Axes | None) -> Axes:
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    return ax


def _run(run: Any) -> None:
    # duck-typed: ndclab.rig.run imports this module (Run.plot)
    if not (hasattr(run, "t") and callable(getattr(run, "signal", None))):
        raise TypeError(f"run={run!r} must be an ndclab.rig.Run")


def _signals(signals: str | Sequence[str]) -> list[str]:
    if not isinstance(signals, str) and not hasattr(signals, "__iter__"):
        raise TypeError(f"signals={signals!r} must be a signal name or a sequence of them")
    names = [signals] if isinstance(signals, str) else list(signals)
    if not names:
        raise ValueError(f"{signals=} must name at least one signal")
    return names


def _ylabel(names: list[str]) -> str:
    labels = [signal_label(s) for s in names]
    if len(set(labels)) == 1:
        return labels[0]
    units = sorted({lab[lab.rindex("(") + 1:-1] for lab in labels})
    if units == ["counts"]:
        return "Position (counts)"
    return "Value (" + ", ".join(units) + ")"


def _values(run: Run, name: str, remove_dc_bias: bool) -> np.ndarray:
    y = run.signal(name)
    return y - np.mean(y) if remove_dc_bias else y


@styled
def plot_time(
    run: Run,
    signals: str | Sequence[str] = ("reference", "enc1"),
    ax: Axes | None = None,
    remove_dc_bias: bool = False,
) -> Axes:
    """Plot Run signals against time (the Executive's "Linear time / Linear amplitude").

    One line per signal, labelled for a legend. ``remove_dc_bias`` subtracts each signal's
    mean, like the Executive's "Remove DC Bias" option.

    Parameters
    ----------
    run : Run
        The experiment.
    signals : str or sequence of str
        Signal names or aliases (see `signal_label`), e.g. ``"enc1"`` or
        ``("reference", "enc1")``.
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None creates a new figure.
    remove_dc_bias : bool
        Subtract each signal's mean before plotting.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on; a legend is added when there are several signals.

    Examples
    --------
    >>> import numpy as np
    >>> from ndclab.rig.run import Run
    >>> from ndclab.rig.plots import plot_time
    >>> run = Run(np.arange(5) * 0.1, np.ones(5), np.zeros((3, 5)), np.zeros(5), np.zeros(5))
    >>> ax = plot_time(run, ["reference", "enc1", "control"])
    >>> len(ax.lines), ax.get_xlabel()
    (3, 'Time (s)')
    """
    _run(run)
    flag(remove_dc_bias, "remove_dc_bias")
    names = _signals(signals)
    ax = _new_ax(ax)
    for name in names:
        ax.plot(run.t, _values(run, name, remove_dc_bias), label=signal_label(name))
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel(_ylabel(names))
    if len(names) > 1:
        ax.legend()
    return ax


def _sweep_frequency(run: Run, freq_hz: np.ndarray | None) -> np.ndarray:
    if freq_hz is not None:
        f = real_array(freq_hz, "freq_hz")
        if f.shape != run.t.shape:
            raise ValueError(f"freq_hz has shape {f.shape}, expected {run.t.shape} like run.t")
        return f
    traj = run.meta.get("trajectory")
    kind = getattr(traj, "kind", None)
    if kind not in ("sweep", "sine"):
        raise ValueError(
            f"xaxis='frequency' needs run.meta['trajectory'] to be a sweep (got kind={kind!r}) "
            "or an explicit freq_hz array"
        )
    t0 = float(run.meta.get("trajectory_start_s", 0.0))
    return traj.frequency_hz(run.t - t0)


@styled
def plot_sweep(
    run: Run,
    signals: str | Sequence[str] = "enc1",
    ax: Axes | None = None,
    scale: str = "linear",
    remove_dc_bias: bool = False,
    freq_hz: np.ndarray | None = None,
) -> Axes:
    """Plot sine-sweep data against the sweep's instantaneous frequency.

    ``scale="linear"``: signal against frequency (Hz), linear axes. ``scale="db"``: the
    Executive's "log(w) / dB" option, ``20 log10 |signal|`` against log frequency (samples
    that are exactly 0 are left out). The frequency comes from ``run.meta["trajectory"]``
    (a sweep, started at ``meta.get("trajectory_start_s", 0)``) unless `freq_hz` (one value
    per sample) is given.

    Parameters
    ----------
    run : Run
        The experiment, usually driven by a `sweep` trajectory.
    signals : str or sequence of str
        Signal names or aliases (see `signal_label`).
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None creates a new figure.
    scale : str
        ``"linear"`` or ``"db"``.
    remove_dc_bias : bool
        Subtract each signal's mean before plotting (before the dB conversion).
    freq_hz : numpy.ndarray or None
        Instantaneous frequency (Hz) of each sample, shape ``(n_samples,)`` like ``run.t``;
        None computes it from ``run.meta["trajectory"]`` (a sweep or sine).

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.

    Examples
    --------
    >>> import numpy as np
    >>> from ndclab.rig.run import Run
    >>> from ndclab.rig.plots import plot_sweep
    >>> from ndclab.rig.trajectory import sweep
    >>> tr = sweep(100, 0.1, 10.0, 10.0, log=True)
    >>> t = np.arange(0, 10, 0.01)
    >>> r = tr.sample(t)
    >>> run = Run(t, r, np.vstack([r, 0 * r, 0 * r]), 0 * r, 0 * r, meta={"trajectory": tr})
    >>> ax = plot_sweep(run, "enc1", scale="db")
    >>> ax.get_xscale(), ax.get_ylabel()
    ('log', 'Encoder 1 Position (dB counts)')
    """
    if scale not in ("linear", "db"):
        raise ValueError(f"{scale=} must be 'linear' or 'db'")
    _run(run)
    flag(remove_dc_bias, "remove_dc_bias")
    names = _signals(signals)
    f = _sweep_frequency(run, freq_hz)
    ax = _new_ax(ax)
    for name in names:
        y = _values(run, name, remove_dc_bias)
        if scale == "db":
            mag = np.abs(y)
            keep = (mag > 0) & (f > 0)
            ax.plot(f[keep], 20.0 * np.log10(mag[keep]), label=signal_label(name))
        else:
            ax.plot(f, y, label=signal_label(name))
    ax.set_xlabel(FREQ_LABEL)
    label = _ylabel(names)
    if scale == "db":
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())  # minor labels overlap on short ranges
        label = label.replace("(", "(dB ", 1)
    ax.set_ylabel(label)
    if len(names) > 1:
        ax.legend()
    return ax


@styled
def plot_trajectory(traj: Trajectory, ax: Axes | None = None, n: int | None = None) -> Axes:
    """Plot a trajectory's commanded position over its duration (plus 5 %) on `ax`.

    Parameters
    ----------
    traj : Trajectory
        The trajectory.
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None creates a new figure.
    n : int or None
        Number of time samples (>= 2); None picks 2001 to 200,000, at least 40 per period
        of the highest frequency.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on.

    Examples
    --------
    >>> from ndclab.rig.trajectory import step
    >>> from ndclab.rig.plots import plot_trajectory
    >>> len(plot_trajectory(step(500)).lines)
    1
    """
    if not (hasattr(traj, "duration_s") and callable(getattr(traj, "sample", None))):
        raise TypeError(f"traj={traj!r} must be an ndclab.rig.Trajectory")
    if n is not None and (isinstance(n, bool) or not isinstance(n, int | np.integer)):
        raise TypeError(f"n={n!r} must be an int or None")
    if n is None:
        fmax = max(traj.f0_hz, traj.f1_hz)
        n = int(min(200_000, max(2001, 40 * fmax * traj.duration_s)))
    if n < 2:
        raise ValueError(f"{n=} must be >= 2")
    t = np.linspace(0.0, 1.05 * traj.duration_s, n)
    ax = _new_ax(ax)
    ax.plot(t, traj.sample(t), label=f"{traj.kind}")
    ax.set_xlabel(TIME_LABEL)
    ax.set_ylabel(signal_label("reference"))
    return ax


def _siso_response(sys: Any, omega: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """(omega rad/s, complex response) of a SISO LTI or FRD, via ``frequency_response``.

    At the system's own frequencies if `omega` is None.
    """
    if not isinstance(sys, control.LTI):
        raise TypeError(f"sys_or_list: {sys!r} must be a python-control LTI or "
                        "FrequencyResponseData")
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise ValueError(f"sys_or_list: each system must be SISO, got {sys.noutputs} outputs x "
                         f"{sys.ninputs} inputs")
    resp = control.frequency_response(sys, omega)
    return np.asarray(resp.omega, dtype=float), np.asarray(resp.complex).reshape(-1)


@styled
def plot_bode(
    sys_or_list: control.LTI | Sequence[control.LTI],
    ax: Axes | Sequence[Axes] | None = None,
    *,
    freq_hz: np.ndarray | None = None,
    labels: Sequence[str] | None = None,
    phase: bool = True,
) -> Axes | Sequence[Axes] | np.ndarray:
    """Bode plot in Hz and dB of one or several SISO systems; return the Axes drawn on.

    The response is computed by ``control.frequency_response`` (FRD data at their own
    frequencies unless `freq_hz` is given). `ax` is a pair ``(magnitude_ax, phase_ax)``, or a
    single Axes for the magnitude only; if None, a figure with two stacked Axes (one if
    ``phase=False``) is created and the array of Axes returned.

    Parameters
    ----------
    sys_or_list : control.LTI or sequence of control.LTI
        One SISO system (transfer function, state space or FRD) or a list/tuple of them.
    ax : matplotlib.axes.Axes, pair of Axes, or None
        ``(magnitude_ax, phase_ax)``, one Axes (magnitude only), or None for a new figure.
    freq_hz : numpy.ndarray or None
        Frequencies (Hz, 1-D, positive); None lets python-control choose (FRD: its own).
    labels : sequence of str or None
        Legend label of each system; None draws no legend.
    phase : bool
        With ``ax=None``, also create the phase Axes.

    Returns
    -------
    matplotlib.axes.Axes or sequence of Axes or numpy.ndarray
        `ax` as given, or the new Axes: an array ``(magnitude_ax, phase_ax)``, or a single
        Axes when ``phase=False``.

    Examples
    --------
    >>> import control
    >>> from ndclab.rig.plots import plot_bode
    >>> mag_ax, ph_ax = plot_bode([control.tf([1], [1, 1]), control.tf([10], [1, 10])])
    >>> len(mag_ax.lines), mag_ax.get_xlabel(), ph_ax.get_ylabel()
    (2, '', 'Phase (deg)')
    """
    systems = list(sys_or_list) if isinstance(sys_or_list, list | tuple) else [sys_or_list]
    if not systems:
        raise ValueError(f"sys_or_list={sys_or_list!r} must hold at least one system")
    if labels is not None and len(labels) != len(systems):
        raise ValueError(f"{len(labels)=} must equal the number of systems, {len(systems)}")
    omega = None
    if freq_hz is not None:
        omega = 2.0 * np.pi * real_array(freq_hz, "freq_hz")
        if omega.ndim != 1 or omega.size == 0 or not np.all(omega > 0):
            raise ValueError("freq_hz must be a 1-D array of positive frequencies")
    result = ax
    if ax is None:
        import matplotlib.pyplot as plt

        _, result = plt.subplots(2 if phase else 1, 1, sharex=True, squeeze=False)
        result = result[:, 0] if phase else result[0, 0]
    axes = [result] if not isinstance(result, Sequence | np.ndarray) else list(result)
    if len(axes) not in (1, 2):
        raise ValueError(f"ax must be one Axes or a (magnitude, phase) pair, got {len(axes)}")
    for k, sys in enumerate(systems):
        w, h = _siso_response(sys, omega)
        lab = None if labels is None else labels[k]
        with np.errstate(divide="ignore"):
            axes[0].semilogx(w / (2 * np.pi), 20 * np.log10(np.abs(h)), label=lab)
        if len(axes) == 2:
            axes[1].semilogx(w / (2 * np.pi), np.degrees(np.unwrap(np.angle(h))), label=lab)
    axes[0].set_ylabel("Magnitude (dB)")
    axes[-1].set_xlabel(FREQ_LABEL)
    if len(axes) == 2:
        axes[1].set_ylabel("Phase (deg)")
    if labels is not None:
        axes[0].legend()
    return result


def _poles_rad_s(p: Any) -> np.ndarray:
    if isinstance(p, control.LTI):
        poles = np.asarray(p.poles(), dtype=complex)
        if p.isdtime(strict=True):  # z-plane -> equivalent s-plane poles
            return np.log(poles.astype(complex)) / p.dt
        return poles
    return np.atleast_1d(np.asarray(p, dtype=complex))


def _pole_sets(poles_list: Any) -> list[Any]:
    """Split the input of plot_poles_hz into a list of pole sets."""
    if isinstance(poles_list, control.LTI) or np.isscalar(poles_list):
        return [poles_list]
    if isinstance(poles_list, np.ndarray):
        return [poles_list] if poles_list.ndim <= 1 else list(poles_list)
    items = list(poles_list)
    if all(np.isscalar(p) for p in items):
        return [np.asarray(items, dtype=complex)]
    return items


@styled
def plot_poles_hz(
    poles_list: ArrayLike | control.LTI | Sequence[ArrayLike | control.LTI],
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
    marker: str = "x",
) -> Axes:
    """Plot poles (rad/s) in the s-plane with both axes in Hz, like ECP Fig. 6.7-2i.

    `poles_list` is one array of poles, a python-control system (its poles; a discrete one is
    mapped by ``s = ln(z) / dt``), or a list of those; one marker series per entry.

    Parameters
    ----------
    poles_list : ArrayLike or control.LTI or sequence of those
        The pole sets (rad/s); a 2-D array is one set per row.
    ax : matplotlib.axes.Axes or None
        Axes to draw on; None creates a new figure.
    labels : sequence of str or None
        Legend label of each pole set; None draws no legend.
    marker : str
        Matplotlib marker of the poles.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on (with a grid; axes in Hz).

    Examples
    --------
    >>> import numpy as np
    >>> from ndclab.rig.plots import plot_poles_hz
    >>> wn = 2 * np.pi * 2.0  # 2 Hz, zeta = 0.2
    >>> p = np.roots([1, 2 * 0.2 * wn, wn**2])
    >>> ax = plot_poles_hz([p], labels=["PD"])
    >>> np.round(np.sort(ax.lines[0].get_ydata()), 3).tolist()
    [-1.96, 1.96]
    """
    try:
        sets = _pole_sets(poles_list)
        for p in sets:
            _poles_rad_s(p)
    except (TypeError, ValueError):
        raise TypeError(f"poles_list={poles_list!r} must be poles (complex numbers) or "
                        "python-control systems") from None
    if labels is not None and len(labels) != len(sets):
        raise ValueError(f"{len(labels)=} must equal the number of pole sets, {len(sets)}")
    ax = _new_ax(ax)
    for k, p in enumerate(sets):
        s = _poles_rad_s(p) / (2 * np.pi)
        ax.plot(s.real, s.imag, linestyle="none", marker=marker,
                label=None if labels is None else labels[k])
    ax.grid(True)
    ax.set_xlabel("Real (Hz)")
    ax.set_ylabel("Imaginary (Hz)")
    if labels is not None:
        ax.legend()
    return ax
