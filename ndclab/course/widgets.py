"""Live ipywidgets panels for the key labs, with a static figure for the book.

Each figure has one simulation function (parameters -> data) and one artist class that
creates its lines on two Axes once and updates them in place for new data. The book's
figures (:func:`pd_figure`, :func:`notch_figure`, :func:`plr_figure`) simulate, create the
artists on the caller's Axes and update them once. A panel (:func:`pd_panel`,
:func:`notch_panel`, :func:`plr_panel`) is a :class:`~ndclab.course.livepanel.LivePanel`
(re-exported here): it creates the artists once on its own figure (not a pyplot figure, so
nothing else displays it), fixes the layout once, and on every slider move re-simulates,
updates the artists and puts the figure's PNG in an ``ipywidgets.Image``. Nothing waits for
events: building a panel renders once and returns, so a run without a front end (nbclient,
plain ``python``) never blocks.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ndclab import validate
from ndclab.course.livepanel import LivePanel
from ndclab.linear.design import pd_natural_frequency, rate_feedback_notch
from ndclab.rig import Rig
from ndclab.rig.controllers import PID
from ndclab.rig.style import styled
from ndclab.rig.trajectory import step

if TYPE_CHECKING:
    import ipywidgets
    from matplotlib.axes import Axes

    from ndclab.nonlinear.ndcsim import Result
    from ndclab.rig.run import Run

__all__ = ["LivePanel", "live_panel_of", "notch_figure", "notch_panel", "notch_step_and_loop",
           "pd_figure", "pd_panel", "pd_step_and_sweep", "plr_figure", "plr_panel", "plr_spectra"]

#: the two runs of the PLR figure, in drawing order
_PLR_NAMES = ("PLR (paper limits)", "PLRQC")


def _new_axes() -> np.ndarray:
    """Two Axes side by side on a new 8 x 3 inch pyplot figure (the book's figures)."""
    import matplotlib.pyplot as plt

    return plt.subplots(1, 2, figsize=(8, 3), dpi=80)[1]


def _rescale(axes: Sequence[Axes]) -> None:
    for ax in axes:
        ax.relim()
        ax.autoscale_view()


def live_panel_of(widget: ipywidgets.VBox) -> LivePanel:
    """Return the :class:`LivePanel` behind a panel widget (``widget.ndclab_panel``).

    Parameters
    ----------
    widget : ipywidgets.VBox
        What :func:`pd_panel`, :func:`notch_panel` or :func:`plr_panel` returned.

    Returns
    -------
    LivePanel
        The panel, whose :meth:`LivePanel.update` is what a slider move calls.

    Raises
    ------
    TypeError
        If `widget` was not built by a :class:`LivePanel`.
    """
    panel = getattr(widget, "ndclab_panel", None)
    if not isinstance(panel, LivePanel):
        raise TypeError(f"{type(widget).__name__} is not a LivePanel's widget")
    return panel


# --------------------------------------------------------------------------- step + magnitude
class _StepMagnitude:
    """Artists of a step response (left) and a magnitude curve (right), updated in place."""

    def __init__(self, axes: Sequence[Axes], encoder: int, ylabel: str, title2: str,
                 ref_db: float) -> None:
        ax1, ax2 = self.axes = tuple(axes)
        self.encoder = encoder
        (self.command,) = ax1.plot([], [], "k--", lw=0.8, label="command")
        (self.response,) = ax1.plot([], [], label=f"encoder {encoder}")
        ax1.set(xlabel="Time (s)", ylabel="Position (counts)")
        ax1.legend(loc="center right")
        (self.magnitude,) = ax2.semilogx([], [])
        ax2.axhline(ref_db, color="0.6", lw=0.6, ls=":")
        ax2.set(xlabel="Frequency (Hz)", ylabel=ylabel, title=title2)
        for ax in self.axes:
            ax.grid(True, alpha=0.3)

    def update(self, data: tuple[Run, np.ndarray, np.ndarray, str]) -> None:
        run, f, mag_db, title = data
        self.command.set_data(run.t, run.reference)
        self.response.set_data(run.t, run.encoders[self.encoder - 1])
        self.magnitude.set_data(f, mag_db)
        self.axes[0].title.set_text(title)
        _rescale(self.axes)


def _check_rig(rig: object) -> None:
    if rig is not None and not isinstance(rig, Rig):
        raise TypeError(f"rig must be a Rig or None, got {type(rig).__name__}")


def pd_step_and_sweep(kp: float, kd: float, *, rig: Rig | None = None,
                      amplitude: float = 500.0,
                      ) -> tuple[Run, np.ndarray, np.ndarray, tuple[float, float]]:
    """Simulate a rigid-body PD step on the rig and the ideal closed-loop magnitude.

    Returns ``(run, f_hz, mag_db, (wn_hz, zeta))``; the frequency response is that of the
    continuous loop ``kp khw / (J s^2 + kd khw s + kp khw)``.

    Parameters
    ----------
    kp : float
        Proportional gain, positive.
    kd : float
        Derivative gain, non-negative.
    rig : Rig or None
        The rigid-body rig to run on; None is ``Rig(config=1)``, the manual's apparatus.
    amplitude : float
        Step height (counts).

    Returns
    -------
    run : ndclab.rig.run.Run
        The step run (one 1.5 s dwell).
    f_hz : numpy.ndarray
        200 frequencies (Hz), log-spaced from 0.1 Hz to about 20 Hz.
    mag_db : numpy.ndarray
        Closed-loop magnitude (dB) at `f_hz`.
    (wn_hz, zeta) : tuple of float
        Natural frequency (Hz) and damping ratio of the closed loop.

    Raises
    ------
    ValueError
        If `kp` is not positive and finite or `kd` not non-negative and finite.
    """
    validate.real(kp, "kp", ">0")
    validate.real(kd, "kd", ">=0")
    _check_rig(rig)
    rig = Rig(config=1) if rig is None else rig
    run = rig.run(PID(kp=kp, kd=kd), step(amplitude, dwell_s=1.5, repetitions=1))
    p = rig.params
    f = np.logspace(-1, 1.3, 200)
    s = 2j * np.pi * f
    T = kp * p.khw / (p.J1 * s**2 + kd * p.khw * s + kp * p.khw)
    wn, zeta = pd_natural_frequency(kp, kd, p.J1, p.khw)
    return run, f, 20 * np.log10(np.abs(T)), (wn / (2 * np.pi), zeta)


_PD_ARTISTS = (1, "Magnitude (dB)", "closed loop", -3.0)  # encoder, ylabel, title, ref dB


def _pd_data(kp: float, kd: float, rig: Rig | None = None,
             ) -> tuple[Run, np.ndarray, np.ndarray, str]:
    run, f, mag, (wn_hz, zeta) = pd_step_and_sweep(kp, kd, rig=rig)
    return run, f, mag, f"kp={kp:.3f}, kd={kd:.4f}: wn={wn_hz:.2f} Hz, zeta={zeta:.2f}"


@styled
def pd_figure(kp: float = 0.10, kd: float = 0.016, *, rig: Rig | None = None,
              axes: Sequence[Axes] | None = None) -> Sequence[Axes]:
    """Step response on the rig and closed-loop magnitude for PD gains (§6.2i).

    Parameters
    ----------
    kp, kd : float
        PD gains (see :func:`pd_step_and_sweep`).
    rig : Rig or None
        The rigid-body rig; None is ``Rig(config=1)``.
    axes : sequence of two matplotlib.axes.Axes, or None
        Where to draw (left, right); None draws on a new 8 x 3 inch figure.

    Returns
    -------
    sequence of matplotlib.axes.Axes
        The two Axes drawn on (``axes``, or the new figure's array of Axes).
    """
    data = _pd_data(kp, kd, rig)
    axes = _new_axes() if axes is None else axes
    _StepMagnitude(axes, *_PD_ARTISTS).update(data)
    return axes


def pd_panel() -> ipywidgets.VBox:
    """Build an ipywidgets panel: PD gains against the rig's step response and the sweep.

    Sliders for ``kp`` and ``kd`` (log scale) redraw the figure of :func:`pd_figure` in
    place (a :class:`LivePanel`). Building it draws once and returns.

    Returns
    -------
    ipywidgets.VBox
        The sliders, a status label and the figure's image; ``.ndclab_update(kp=..., kd=...)``
        is :meth:`LivePanel.update` and ``.ndclab_panel`` the :class:`LivePanel`.
    """
    import ipywidgets as w

    return LivePanel(_pd_data, lambda axes: _StepMagnitude(axes, *_PD_ARTISTS).update, {
        "kp": w.FloatLogSlider(value=0.10, base=10, min=-2, max=0, step=0.05,
                               description="kp"),
        "kd": w.FloatLogSlider(value=0.016, base=10, min=-3.5, max=-1, step=0.05,
                               description="kd"),
    }).widget


# --------------------------------------------------------------------------- notch (Plant #2)
def notch_step_and_loop(Kv: float = 0.01, notch_hz: float = 10.0, kp: float = 0.06, *,
                        rig: Rig | None = None) -> tuple[Run, np.ndarray, np.ndarray]:
    """Simulate the rate feedback + notch design (§6.5i): a step on the rig and |L(jw)|.

    Parameters
    ----------
    Kv : float
        Collocated rate-feedback gain (s/count), positive.
    notch_hz : float
        Natural frequency (Hz) of the first notch pole pair, positive; the second stays at
        40 Hz.
    kp : float
        Proportional gain of the noncollocated loop, positive.
    rig : Rig or None
        The Plant #2 rig to run on; None is ``Rig(config=2)``, the manual's apparatus.

    Returns
    -------
    run : ndclab.rig.run.Run
        The 500-count step run (1.5 s dwells), encoder 2 is the noncollocated disk.
    f_hz : numpy.ndarray
        300 frequencies (Hz), log-spaced from about 0.3 Hz to 50 Hz.
    mag_db : numpy.ndarray
        Open-loop magnitude ``20 log10 |L|`` (dB) of the design at `f_hz`.

    Raises
    ------
    ValueError
        If a parameter is not positive and finite (the message names it).
    """
    import control

    for name, val in (("Kv", Kv), ("notch_hz", notch_hz), ("kp", kp)):
        validate.real(val, name, ">0")
    _check_rig(rig)
    rig = Rig(config=2) if rig is None else rig
    d = rate_feedback_notch(rig.params, Kv=Kv, notch_hz=(notch_hz, 40.0), kp=kp)
    run = rig.run(d.law(), step(500, dwell_s=1.5))
    f = np.logspace(-0.5, 1.7, 300)
    L = np.abs(control.frequency_response(d.open_loop(), 2 * np.pi * f).magnitude).ravel()
    return run, f, 20 * np.log10(L)


_NOTCH_ARTISTS = (2, "|L| (dB)", "open loop", 0.0)  # encoder, ylabel, title, ref dB


def _notch_data(Kv: float, notch_hz: float, kp: float,
                ) -> tuple[Run, np.ndarray, np.ndarray, str]:
    run, f, mag = notch_step_and_loop(Kv, notch_hz, kp)
    return run, f, mag, f"Kv={Kv:.3f}, notch {notch_hz:.0f} Hz, kp={kp:.3f}"


@styled
def notch_figure(Kv: float = 0.01, notch_hz: float = 10.0, kp: float = 0.06, *,
                 axes: Sequence[Axes] | None = None) -> Sequence[Axes]:
    """Rate feedback + notch design (§6.5i): step on the rig and the open-loop magnitude.

    Parameters
    ----------
    Kv : float
        Collocated rate-feedback gain (s/count).
    notch_hz : float
        Natural frequency (Hz) of the first notch pole pair; the second stays at 40 Hz.
    kp : float
        Proportional gain of the noncollocated loop.
    axes : sequence of two matplotlib.axes.Axes, or None
        Where to draw (left, right); None draws on a new 8 x 3 inch figure.

    Returns
    -------
    sequence of matplotlib.axes.Axes
        The two Axes drawn on (``axes``, or the new figure's array of Axes).
    """
    data = _notch_data(Kv, notch_hz, kp)
    axes = _new_axes() if axes is None else axes
    _StepMagnitude(axes, *_NOTCH_ARTISTS).update(data)
    return axes


def notch_panel() -> ipywidgets.VBox:
    """Build an ipywidgets panel: rate-feedback gain, notch frequency and kp vs the response.

    Sliders for ``Kv``, ``notch_hz`` and ``kp`` redraw the figure of :func:`notch_figure` in
    place (a :class:`LivePanel`). Building it draws once and returns.

    Returns
    -------
    ipywidgets.VBox
        The sliders, a status label and the figure's image; ``.ndclab_update(Kv=...)`` is
        :meth:`LivePanel.update` and ``.ndclab_panel`` the :class:`LivePanel`.
    """
    import ipywidgets as w

    return LivePanel(_notch_data, lambda axes: _StepMagnitude(axes, *_NOTCH_ARTISTS).update, {
        "Kv": w.FloatSlider(value=0.01, min=0.002, max=0.03, step=0.002, description="Kv",
                            readout_format=".3f"),
        "notch_hz": w.FloatSlider(value=10.0, min=4.0, max=20.0, step=1.0,
                                  description="notch Hz"),
        "kp": w.FloatSlider(value=0.06, min=0.01, max=0.3, step=0.01, description="kp"),
    }).widget


# --------------------------------------------------------------------------- PLR / PLRQC
@functools.lru_cache(maxsize=1)
def _plr_designs():
    """Surrogate PLR / PLRQC of Lab 14 (deterministic; built once, thresholds swapped later)."""
    from ndclab.nonlinear import ndcdesign
    from ndclab.obrien2019 import identification, paper, voicecoil

    P = voicecoil.surrogate_plant()
    mech = voicecoil.Mechanism()
    C = paper.nyquist_stable_controller(P)
    CAS = paper.surrogate_cas(P)
    u3 = ndcdesign.design_u3ndc(P, C, CAS)
    dm = identification.fit_diminishing_models(mech, rng=np.random.default_rng(14),
                                               rms_v=(0.04, 0.02, 0.01, 0.005),
                                               duration_s=2.0)
    lims = (0.014, 0.012, 0.005, 0.003)
    plr = ndcdesign.design_plr(P, C, dm.models, lims, u3=u3)
    q = ndcdesign.design_plrqc(P, C, dm.models[:3], lims, quiescent=CAS, u3=u3)
    return P, mech, plr, q


def _plr_run(name: str, arch, level: int, duration_s: float,
             seed: int) -> tuple[Result, np.ndarray, np.ndarray]:
    """One run at `level` with the disturbance record of `seed`, and its measured feedback."""
    from ndclab.nonlinear import ndcsim
    from ndclab.obrien2019 import voicecoil

    P, mech, _, _ = _plr_designs()
    # simulate_batch draws the level's disturbance first from the seeded generator, so every
    # architecture run on its own sees the record it would see in a joint batch
    (r,) = ndcsim.simulate_batch({name: arch}, mech, rng=np.random.default_rng(seed),
                                 levels=voicecoil.disturbance_levels((level,)),
                                 duration_s=duration_s).values()
    return r, *ndcsim.spectral_feedback_db(r, P)


@functools.lru_cache(maxsize=8)
def _plr_reference(level: int, duration_s: float,
                   seed: int) -> tuple[Result, np.ndarray, np.ndarray]:
    """Run the PLR with the paper's limits once: no threshold changes it (arrays read-only)."""
    r, f, fb = _plr_run(_PLR_NAMES[0], _plr_designs()[2], level, duration_s, seed)
    for a in (f, fb, *(getattr(r, fl.name) for fl in dataclasses.fields(r))):
        if isinstance(a, np.ndarray):
            a.flags.writeable = False
    return r, f, fb


def plr_spectra(u11: float = 0.014, u12: float = 0.012, u13: float = 0.005, u14: float = 0.003,
                *, level: int = 1, duration_s: float = 1.0,
                seed: int = 14) -> dict[str, tuple[Result, np.ndarray, np.ndarray]]:
    """Run the re-simulation behind :func:`plr_figure` (no drawing).

    The PLRQC of Lab 14 (surrogate models) with limits ``u11 > u12 > u13 > u14`` and the PLR
    with the paper's limits see the same disturbance (``level``, ``seed``) for ``duration_s``
    on the nonlinear mechanism. Returns ``{name: (result, f_hz, feedback_db)}`` with the
    measured feedback of :func:`ndclab.nonlinear.ndcsim.spectral_feedback_db`. The PLR run
    does not depend on the thresholds: it is simulated once per ``(level, duration_s, seed)``
    and shared between calls (its arrays are read-only).

    Parameters
    ----------
    u11, u12, u13, u14 : float
        Saturation limits (V) of the four PLRQC U1 paths, positive and strictly decreasing
        ``u11 > u12 > u13 > u14``.
    level : int
        Disturbance level 0-4 of §6.1 (:func:`ndclab.obrien2019.voicecoil.disturbance_levels`).
    duration_s : float
        Simulated time (s) of each run.
    seed : int
        Seed of the common disturbance record.

    Returns
    -------
    dict
        ``{"PLR (paper limits)": ..., "PLRQC": ...}``, each ``(result, f_hz, feedback_db)``:
        the :class:`ndclab.nonlinear.ndcsim.Result`, the frequencies (Hz) and the measured
        feedback (dB).

    Raises
    ------
    ValueError
        If a limit is not positive and finite or not below the one before it (the message
        names it), or is above the actuator limit.
    """
    from ndclab.nonlinear.architectures import PLRQC, U1Path

    lims = (u11, u12, u13, u14)
    names = ("u11", "u12", "u13", "u14")
    validate.integer(level, "level", 0, 4)
    validate.real(duration_s, "duration_s", ">0")
    validate.integer(seed, "seed", 0)
    for k, (name, lim) in enumerate(zip(names, lims, strict=True)):
        validate.real(lim, name, ">0")
        if k and not lim < lims[k - 1]:
            raise ValueError(f"{name}={lim!r} must be below {names[k - 1]}={lims[k - 1]!r}: "
                             "the limits are strictly decreasing (eq. 13)")
    q0 = _plr_designs()[3]
    q = PLRQC(q0.C, q0.u3, tuple(U1Path(p.N, lim) for p, lim in zip(q0.paths, lims,
                                                                       strict=True)))
    return {_PLR_NAMES[0]: _plr_reference(level, duration_s, seed),
            _PLR_NAMES[1]: _plr_run(_PLR_NAMES[1], q, level, duration_s, seed)}


class _PLRSpectra:
    """Artists of the PLR figure: sensor PSDs (left), measured feedback (right), in place."""

    def __init__(self, axes: Sequence[Axes], level: int) -> None:
        ax1, ax2 = self.axes = tuple(axes)
        self.psd = [ax1.semilogx([], [], lw=0.8)[0] for _ in _PLR_NAMES]
        ax1.set(xlabel="frequency (Hz)", ylabel="PSD of y (dB/Hz)", xlim=(1, 1000),
                title=f"Level {level} sensor PSD")
        self.feedback = [ax2.semilogx([], [], lw=0.8, label=name)[0] for name in _PLR_NAMES]
        ax2.axhline(0, color="0.5", lw=0.6)
        ax2.axvspan(50, 100, color="0.9", zorder=0)
        ax2.set(xlim=(1, 1000), xlabel="frequency (Hz)", ylabel="feedback (dB)")
        for ax in self.axes:
            ax.grid(True, which="both", alpha=0.3)
        ax2.legend()
        self._psd_labels: list[str] | None = None

    def update(self, out: dict[str, tuple[Result, np.ndarray, np.ndarray]]) -> None:
        for psd, feedback, (r, f, fb) in zip(self.psd, self.feedback, out.values(),
                                             strict=True):
            fp, p = r.spectrum("y")  # as Result.plot_spectrum draws it
            psd.set_data(fp[1:], 10 * np.log10(np.maximum(p[1:], 1e-300)))
            psd.set_label(r.label)
            feedback.set_data(f, fb)
        labels = [r.label for r, _, _ in out.values()]
        if labels != self._psd_labels:  # the run labels name the level: legend on first data
            self.axes[0].legend()
            self._psd_labels = labels
        _, f, fb = out[_PLR_NAMES[1]]
        lo, hi = (f >= 1) & (f <= 10), (f >= 50) & (f <= 100)
        self.axes[1].title.set_text(f"PLRQC: {np.mean(fb[lo]):.1f} dB (1-10 Hz), "
                                    f"peak {np.round(-np.min(fb[hi]), 1) + 0.0:.1f} dB")
        _rescale(self.axes)


@styled
def plr_figure(u11: float = 0.014, u12: float = 0.012, u13: float = 0.005, u14: float = 0.003,
               *, level: int = 1, duration_s: float = 1.0, seed: int = 14,
               axes: Sequence[Axes] | None = None) -> Sequence[Axes]:
    """PLRQC thresholds (eq. 13) against the sensor spectrum at a disturbance level (§6.8).

    The runs of :func:`plr_spectra`. Left: sensor PSDs; right: the measured feedback, with the
    PLRQC's mean over 1-10 Hz and its worst regeneration over 50-100 Hz in the title. Returns
    the two Axes.

    Parameters
    ----------
    u11, u12, u13, u14 : float
        Saturation limits (V) of the four PLRQC U1 paths, normally ``u11 > u12 > u13 > u14``.
    level : int
        Disturbance level 0-4 of §6.1 (:func:`ndclab.obrien2019.voicecoil.disturbance_levels`).
    duration_s : float
        Simulated time (s) of each run.
    seed : int
        Seed of the common disturbance record.
    axes : sequence of two matplotlib.axes.Axes, or None
        Where to draw (left, right); None draws on a new 8 x 3 inch figure.

    Returns
    -------
    sequence of matplotlib.axes.Axes
        The two Axes drawn on (``axes``, or the new figure's array of Axes).
    """
    out = plr_spectra(u11, u12, u13, u14, level=level, duration_s=duration_s, seed=seed)
    axes = _new_axes() if axes is None else axes
    _PLRSpectra(axes, level).update(out)
    return axes


def plr_panel() -> ipywidgets.VBox:
    """Build an ipywidgets panel: the four PLRQC thresholds against the Level 1 spectra.

    Sliders for ``u11`` ... ``u14`` redraw the figure of :func:`plr_figure` in place (a
    :class:`LivePanel`) when released (``continuous_update=False``: one update re-runs a 1 s
    NDC simulation). Building it draws once and returns.

    Returns
    -------
    ipywidgets.VBox
        The sliders, a status label and the figure's image; ``.ndclab_update(u11=...)`` is
        :meth:`LivePanel.update` and ``.ndclab_panel`` the :class:`LivePanel`.
    """
    import ipywidgets as w

    def slider(v, lo, hi, name):
        return w.FloatSlider(value=v, min=lo, max=hi, step=0.0005, description=name,
                             readout_format=".4f", continuous_update=False)

    return LivePanel(plr_spectra, lambda axes: _PLRSpectra(axes, 1).update,
                     {"u11": slider(0.014, 0.006, 0.04, "u11"),
                      "u12": slider(0.012, 0.004, 0.035, "u12"),
                      "u13": slider(0.005, 0.002, 0.02, "u13"),
                      "u14": slider(0.003, 0.0005, 0.01, "u14")}).widget
