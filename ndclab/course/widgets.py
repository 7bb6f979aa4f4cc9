"""Live ipywidgets panels for the key labs, with a static figure for the book."""

from __future__ import annotations

import functools
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING

import matplotlib.pyplot as plt
import numpy as np

from ndclab.linear.design import pd_natural_frequency, rate_feedback_notch
from ndclab.rig import Rig
from ndclab.rig.controllers import PID
from ndclab.rig.trajectory import step

if TYPE_CHECKING:
    import ipywidgets
    from matplotlib.axes import Axes

    from ndclab.nonlinear.ndcsim import Result
    from ndclab.rig.run import Run

__all__ = ["notch_figure", "notch_panel", "pd_figure", "pd_panel", "pd_step_and_sweep",
           "plr_figure", "plr_panel", "plr_spectra"]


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
    """
    if kp <= 0 or kd < 0:
        raise ValueError(f"{kp=} must be positive and {kd=} non-negative")
    rig = Rig(config=1) if rig is None else rig
    run = rig.run(PID(kp=kp, kd=kd), step(amplitude, dwell_s=1.5, repetitions=1))
    p = rig.params
    f = np.logspace(-1, 1.3, 200)
    s = 2j * np.pi * f
    T = kp * p.khw / (p.J1 * s**2 + kd * p.khw * s + kp * p.khw)
    wn, zeta = pd_natural_frequency(kp, kd, p.J1, p.khw)
    return run, f, 20 * np.log10(np.abs(T)), (wn / (2 * np.pi), zeta)


def _draw(axes, run, encoder: int, title: str, f, mag_db, spec) -> None:
    """Step response of ``encoder`` on the left, a magnitude curve on the right."""
    ylabel, title2, ref_db = spec
    ax1, ax2 = axes
    ax1.plot(run.t, run.reference, "k--", lw=0.8, label="command")
    ax1.plot(run.t, run.encoders[encoder - 1], label=f"encoder {encoder}")
    ax1.set(xlabel="Time (s)", ylabel="Position (counts)", title=title)
    ax1.legend(loc="center right", fontsize=8)
    ax2.semilogx(f, mag_db)
    ax2.axhline(ref_db, color="0.6", lw=0.6, ls=":")
    ax2.set(xlabel="Frequency (Hz)", ylabel=ylabel, title=title2)
    for ax in axes:
        ax.grid(True, alpha=0.3)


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
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(8, 3), dpi=80)
    run, f, mag, (wn_hz, zeta) = pd_step_and_sweep(kp, kd, rig=rig)
    title = f"kp={kp:.3f}, kd={kd:.4f}: wn={wn_hz:.2f} Hz, zeta={zeta:.2f}"
    _draw(axes, run, 1, title, f, mag, ("Magnitude (dB)", "closed loop", -3.0))
    return axes


def _panel(figure_fn, sliders: dict):
    import ipywidgets as w

    out = w.Output()
    status = w.Label()

    def update(**values):
        t0 = time.perf_counter()
        with out:
            out.clear_output(wait=True)
            fig, axes = plt.subplots(1, 2, figsize=(8, 3), dpi=80)
            figure_fn(**values, axes=axes)
            fig.tight_layout()
            plt.show()
        status.value = f"re-simulated in {1e3 * (time.perf_counter() - t0):.0f} ms"

    controls = w.interactive(update, **sliders)
    return w.VBox([w.HBox(list(controls.children[:-1])), status, out])


def pd_panel() -> ipywidgets.VBox:
    """Build an ipywidgets panel: PD gains against the rig's step response and the sweep.

    Sliders for ``kp`` and ``kd`` (log scale) redraw :func:`pd_figure`.

    Returns
    -------
    ipywidgets.VBox
        The sliders, a label with the last re-simulation time, and the figure output.
    """
    import ipywidgets as w

    return _panel(pd_figure, {
        "kp": w.FloatLogSlider(value=0.10, base=10, min=-2, max=0, step=0.05,
                               description="kp"),
        "kd": w.FloatLogSlider(value=0.016, base=10, min=-3.5, max=-1, step=0.05,
                               description="kd"),
    })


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
    import control

    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(8, 3), dpi=80)
    rig = Rig(config=2)
    d = rate_feedback_notch(rig.params, Kv=Kv, notch_hz=(notch_hz, 40.0), kp=kp)
    run = rig.run(d.law(), step(500, dwell_s=1.5))
    f = np.logspace(-0.5, 1.7, 300)
    L = np.abs(control.frequency_response(d.open_loop(), 2 * np.pi * f).magnitude).ravel()
    title = f"Kv={Kv:.3f}, notch {notch_hz:.0f} Hz, kp={kp:.3f}"
    _draw(axes, run, 2, title, f, 20 * np.log10(L), ("|L| (dB)", "open loop", 0.0))
    return axes


def notch_panel() -> ipywidgets.VBox:
    """Build an ipywidgets panel: rate-feedback gain, notch frequency and kp vs the response.

    Sliders for ``Kv``, ``notch_hz`` and ``kp`` redraw :func:`notch_figure`.

    Returns
    -------
    ipywidgets.VBox
        The sliders, a label with the last re-simulation time, and the figure output.
    """
    import ipywidgets as w

    return _panel(notch_figure, {
        "Kv": w.FloatSlider(value=0.01, min=0.002, max=0.03, step=0.002, description="Kv",
                            readout_format=".3f"),
        "notch_hz": w.FloatSlider(value=10.0, min=4.0, max=20.0, step=1.0,
                                  description="notch Hz"),
        "kp": w.FloatSlider(value=0.06, min=0.01, max=0.3, step=0.01, description="kp"),
    })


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


def plr_spectra(u11: float = 0.014, u12: float = 0.012, u13: float = 0.005, u14: float = 0.003,
                *, level: int = 1, duration_s: float = 1.0,
                seed: int = 14) -> dict[str, tuple[Result, np.ndarray, np.ndarray]]:
    """Run the re-simulation behind :func:`plr_figure` (no drawing).

    The PLRQC of Lab 14 (surrogate models) with limits ``u11 > u12 > u13 > u14`` and the PLR
    with the paper's limits see the same disturbance (``level``, ``seed``) for ``duration_s``
    on the nonlinear mechanism. Returns ``{name: (result, f_hz, feedback_db)}`` with the
    measured feedback of :func:`ndclab.nonlinear.ndcsim.spectral_feedback_db`.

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

    Returns
    -------
    dict
        ``{"PLR (paper limits)": ..., "PLRQC": ...}``, each ``(result, f_hz, feedback_db)``:
        the :class:`ndclab.nonlinear.ndcsim.Result`, the frequencies (Hz) and the measured
        feedback (dB).
    """
    from ndclab.nonlinear import ndcsim
    from ndclab.nonlinear.architectures import PLRQC, U1Path
    from ndclab.obrien2019 import voicecoil

    lims = (u11, u12, u13, u14)
    P, mech, plr, q0 = _plr_designs()
    q = PLRQC(q0.C, q0.u3, tuple(U1Path(p.N, lim) for p, lim in zip(q0.paths, lims,
                                                                       strict=True)))
    runs = ndcsim.simulate_batch({"PLR (paper limits)": plr, "PLRQC": q}, mech,
                                 levels=voicecoil.disturbance_levels((level,)),
                                 rng=np.random.default_rng(seed), duration_s=duration_s)
    return {name: (r, *ndcsim.spectral_feedback_db(r, P)) for (name, _), r in runs.items()}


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
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(8, 3), dpi=80)
    ax1, ax2 = axes
    for name, (r, f, fb) in out.items():
        r.plot_spectrum(ax=ax1, lw=0.8)
        ax2.semilogx(f, fb, lw=0.8, label=name)
    _, f, fb = out["PLRQC"]
    lo, hi = (f >= 1) & (f <= 10), (f >= 50) & (f <= 100)
    ax1.set(xlim=(1, 1000), title=f"Level {level} sensor PSD")
    ax2.axhline(0, color="0.5", lw=0.6)
    ax2.axvspan(50, 100, color="0.9", zorder=0)
    ax2.set(xlim=(1, 1000), xlabel="frequency (Hz)", ylabel="feedback (dB)",
            title=f"PLRQC: {np.mean(fb[lo]):.1f} dB (1-10 Hz), "
                  f"peak {np.round(-np.min(fb[hi]), 1) + 0.0:.1f} dB")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    return axes


def plr_panel() -> ipywidgets.VBox:
    """Build an ipywidgets panel: the four PLRQC thresholds against the Level 1 spectra.

    Sliders for ``u11`` ... ``u14`` redraw :func:`plr_figure`.

    Returns
    -------
    ipywidgets.VBox
        The sliders, a label with the last re-simulation time, and the figure output.
    """
    import ipywidgets as w

    def slider(v, lo, hi, name):
        return w.FloatSlider(value=v, min=lo, max=hi, step=0.0005, description=name,
                             readout_format=".4f")

    return _panel(plr_figure, {"u11": slider(0.014, 0.006, 0.04, "u11"),
                               "u12": slider(0.012, 0.004, 0.035, "u12"),
                               "u13": slider(0.005, 0.002, 0.02, "u13"),
                               "u14": slider(0.003, 0.0005, 0.01, "u14")})
