"""Direct digital design (§6.11i 2): ZOH plant, z-plane pole placement, Ts sweeps of a design."""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import control
import numpy as np
from numpy.typing import ArrayLike

from ndclab.linear.sampling import sampled_open_loop
from ndclab.linear.statefb import sylvester_matrix
from ndclab.rig.apparatus import Rig
from ndclab.rig.controllers import Controller, GeneralForm
from ndclab.rig.ecp205 import KC, KS, PlantParams, plant_ss
from ndclab.rig.hardware import UnstableDesignWarning
from ndclab.rig.run import Run
from ndclab.rig.style import styled
from ndclab.rig.trajectory import step
from ndclab.validate import positive

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["s_to_z", "zoh_tf", "DigitalDesign", "discrete_pole_placement", "sampled_loop_poles",
           "IndicialResponse", "indicial_response", "TsSweep", "ts_sweep", "plot_z_plane"]

def s_to_z(poles_s: ArrayLike, Ts: float) -> np.ndarray:
    """Map s-plane poles (rad/s) to the z-plane of sampling period `Ts`: ``z = exp(s Ts)``.

    Parameters
    ----------
    poles_s : array_like
        Poles in the s-plane (rad/s), real or complex, any shape.
    Ts : float
        Sampling period (s), > 0.

    Returns
    -------
    numpy.ndarray
        Complex array of the shape of `poles_s`.

    Examples
    --------
    >>> z = s_to_z([-10.0 + 20.0j], 0.05)  # |z| = exp(-0.5), angle 1 rad
    >>> round(float(abs(z[0])), 4), round(float(np.angle(z[0])), 4)
    (0.6065, 1.0)
    """
    return np.exp(np.asarray(poles_s, dtype=complex) * positive(Ts, "Ts"))


def _continuous_siso(plant: object, encoder: int) -> control.LTI:
    """Return the continuous SISO model from the effort to encoder `encoder` (validated)."""
    if isinstance(plant, PlantParams):
        if isinstance(encoder, bool) or not isinstance(encoder, int | np.integer):
            raise TypeError(f"encoder={encoder!r} must be an int")
        if not 1 <= encoder <= plant.n_disks:
            raise ValueError(f"{encoder=} must be 1..{plant.n_disks} (the plant's disks)")
        return plant_ss(plant)[int(encoder) - 1, 0]
    if not isinstance(plant, control.StateSpace | control.TransferFunction):
        raise TypeError(f"plant={plant!r} must be a PlantParams or a python-control system")
    if not plant.isctime(strict=True):
        raise ValueError(f"plant={plant!r} must be a continuous-time system (dt = 0)")
    if (plant.ninputs, plant.noutputs) != (1, 1):
        raise ValueError(f"plant has {plant.ninputs} inputs, {plant.noutputs} outputs: not SISO")
    return plant


def zoh_tf(plant: PlantParams | control.LTI, Ts: float,
           encoder: int = 1) -> control.TransferFunction:
    """Return the exact ZOH sampling ``B(z)/A(z)`` of a strictly proper continuous plant.

    ``control.sample_system(..., method="zoh")``: exact at the sample instants for an input
    held over each period, as the rig's DAC holds it.

    Parameters
    ----------
    plant : PlantParams or control.LTI
        The A.1i model (effort to encoder `encoder`, counts) or any continuous SISO
        python-control system with no direct feedthrough.
    Ts : float
        Sampling period (s), > 0.
    encoder : int
        Output encoder of a `PlantParams` (1..``n_disks``); ignored for a system.

    Returns
    -------
    control.TransferFunction
        Discrete transfer function (``dt = Ts``), denominator monic of degree n, numerator
        of degree <= n - 1.

    Examples
    --------
    >>> G = zoh_tf(control.tf([1.0], [1.0, 0.0]), 0.1)  # an integrator: Ts / (z - 1)
    >>> num, den = control.tfdata(G)
    >>> np.round(np.ravel(num[0][0]), 6).tolist(), np.round(np.ravel(den[0][0]), 6).tolist()
    ([0.1], [1.0, -1.0])
    """
    Ts = positive(Ts, "Ts")
    sys = _continuous_siso(plant, encoder)
    if abs(float(np.real(control.ss(sys).D[0, 0]))) > 0:
        raise ValueError("plant must be strictly proper (no direct feedthrough)")
    G = control.tf(control.sample_system(control.ss(sys), Ts, method="zoh"))
    num, den = (np.ravel(p[0][0]).astype(float) for p in control.tfdata(G))
    return control.tf(num / den[0], den / den[0], Ts)


def _z_polys(G: control.TransferFunction) -> tuple[np.ndarray, np.ndarray]:
    """Return ``a, b`` of ``B/A`` in ascending powers of ``z^-1`` (length n + 1, ``b0 = 0``)."""
    num, den = (np.ravel(p[0][0]).astype(float) for p in control.tfdata(G))
    b = np.concatenate([np.zeros(den.size - num.size), num])
    b[0] = 0.0  # strictly proper: the hold delays the plant by one sample
    return den, b


def _ascending_to_tf(num: np.ndarray, den: np.ndarray, Ts: float) -> control.TransferFunction:
    """``num(z^-1) / den(z^-1)`` as a python-control transfer function in z."""
    L = max(num.size, den.size)  # multiply both by z^(L-1): descending powers of z
    n, d = np.pad(num, (0, L - num.size)), np.pad(den, (0, L - den.size))
    while n.size > 1 and n[-1] == 0 and d[-1] == 0:  # common factors z
        n, d = n[:-1], d[:-1]
    return control.tf(n, d, Ts)


@dataclass(frozen=True)
class DigitalDesign:
    """A discrete pole-placement controller ``R u = T r - S y`` (powers of ``z^-1``).

    Attributes
    ----------
    R, S, T : tuple of float
        Controller polynomials, ascending powers of ``z^-1`` (``R[0] = 1``), as the ECP
        general-form dialog takes them.
    Ts : float
        Sampling period (s) the design is valid for.
    poles_z : numpy.ndarray
        All closed-loop poles, the roots of ``A R + B S`` (complex, sorted).
    plant : control.TransferFunction
        The ZOH plant ``B(z)/A(z)`` the design is made on.
    encoder : int
        Feedback encoder.
    """

    R: tuple[float, ...]
    S: tuple[float, ...]
    T: tuple[float, ...]
    Ts: float
    poles_z: np.ndarray = field(compare=False)
    plant: control.TransferFunction = field(compare=False, repr=False)
    encoder: int = 1

    def controller(self) -> GeneralForm:
        """Return the rig controller (`GeneralForm` with this `Ts` and encoder).

        Returns
        -------
        GeneralForm
            ``R u = T r - S y`` on `encoder`.
        """
        return GeneralForm(R=self.R, S=self.S, T=self.T, Ts=self.Ts, encoder=self.encoder)

    def closed_loop(self) -> control.TransferFunction:
        """Return the reference-to-output transfer function ``B T / (A R + B S)``.

        Returns
        -------
        control.TransferFunction
            Discrete (``dt = Ts``); exact at the sample instants for the ZOH plant.
        """
        a, b = _z_polys(self.plant)
        R, S, T = (np.array(p) for p in (self.R, self.S, self.T))
        den = np.polynomial.polynomial.polyadd(np.convolve(a, R), np.convolve(b, S))
        return _ascending_to_tf(np.convolve(b, T), den, self.Ts)

    @styled
    def plot(self, ax: Axes | None = None, label: str | None = "direct digital design") -> Axes:
        """Plot the closed-loop poles in the z-plane with the unit circle.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None creates a new figure.
        label : str or None
            Legend label of the poles.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on.
        """
        return plot_z_plane(self.poles_z, ax=ax, label=label)


def _desired_poles(poles_s: ArrayLike | None, poles_z: ArrayLike | None, Ts: float,
                   n_cl: int) -> np.ndarray:
    if (poles_s is None) == (poles_z is None):
        raise ValueError("give exactly one of poles_s and poles_z")
    z = np.atleast_1d(np.asarray(poles_z if poles_s is None else poles_s, dtype=complex))
    if poles_s is not None:
        if not np.all(z.real < 0):
            raise ValueError(f"poles_s={poles_s!r} must have negative real parts")
        z = s_to_z(z, Ts)
    if z.ndim != 1 or not 1 <= z.size <= n_cl:
        raise ValueError(f"{z.size} poles given: the plant takes 1 to {n_cl} (2 n - 1)")
    if not np.all(np.abs(z) < 1):
        raise ValueError(f"poles {np.round(z, 4).tolist()} must lie inside the unit circle")
    c = np.poly(z)
    if np.max(np.abs(c.imag)) > 1e-9 * np.max(np.abs(c)):
        raise ValueError("complex poles must come in conjugate pairs")
    return z


def discrete_pole_placement(
    plant: PlantParams | control.LTI, Ts: float, *, poles_s: ArrayLike | None = None,
    poles_z: ArrayLike | None = None, extra_z: float = 0.0, encoder: int = 1,
) -> DigitalDesign:
    """Place the closed-loop poles of the ZOH-sampled plant: ``A R + B S = Am Ao``.

    The plant ``B/A`` (degree n, `zoh_tf`) takes ``R`` (monic) and ``S`` of degree n - 1, so
    the loop has 2n - 1 poles: the given ones (``Am``; `poles_s` mapped by ``z = exp(s
    Ts)``) and the rest at `extra_z` (``Ao``; 0 is deadbeat). The Sylvester system is A.3i's
    (`statefb.sylvester_matrix`) in powers of ``z^-1``. ``T = t0 Ao`` with ``t0 = Am(1) /
    B(1)``, so that ``Ao`` cancels from the reference response ``y/r = t0 B / Am`` and the
    DC gain is one.

    Parameters
    ----------
    plant : PlantParams or control.LTI
        The model (see `zoh_tf`).
    Ts : float
        Sampling period (s), > 0.
    poles_s, poles_z : array_like, optional
        The desired poles, in the s-plane (rad/s, negative real parts) or the z-plane
        (inside the unit circle); give exactly one; complex ones in conjugate pairs; at most
        2n - 1.
    extra_z : float
        Where the remaining 2n - 1 - len(poles) poles go (real, ``|extra_z| < 1``).
    encoder : int
        Output encoder of a `PlantParams`, and the controller's feedback encoder.

    Returns
    -------
    DigitalDesign
        The controller, its closed-loop poles and the ZOH plant.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> wn, zeta = 2 * np.pi * 4.0, 0.7
    >>> spec = np.roots([1.0, 2 * zeta * wn, wn**2])
    >>> d = discrete_pole_placement(manual_plant(1), 0.0354, poles_s=spec)
    >>> len(d.R), len(d.S), len(d.T), round(d.T[0], 4)
    (2, 2, 1, 0.2126)
    >>> bool(np.max(np.abs(d.poles_z)) < 1)
    True
    """
    Ts = positive(Ts, "Ts")
    G = zoh_tf(plant, Ts, encoder)
    a, b = _z_polys(G)
    n = a.size - 1
    z = _desired_poles(poles_s, poles_z, Ts, 2 * n - 1)
    if isinstance(extra_z, bool) or not isinstance(extra_z, int | float | np.floating):
        raise TypeError(f"extra_z={extra_z!r} must be a real number")
    if not abs(extra_z) < 1:
        raise ValueError(f"extra_z={extra_z!r} must lie inside the unit circle")
    extra = np.full(2 * n - 1 - z.size, float(extra_z))
    if abs(b.sum()) < 1e-12 * np.max(np.abs(b)):
        raise ValueError("the plant has a zero at z = 1 (no DC gain): no unit-gain T")
    M = sylvester_matrix(a, b, n - 1)  # ascending z^-1: the same convolution structure
    if np.linalg.cond(M) > 1e12:
        raise ValueError("A(z) and B(z) share a factor (uncontrollable or unobservable "
                         "mode): the poles cannot be placed")
    Am, Ao = np.real(np.poly(z)), np.real(np.poly(extra)) if extra.size else np.ones(1)
    x = np.linalg.solve(M, np.convolve(Am, Ao))
    R, S = x[:n], x[n:]
    T = np.trim_zeros(Am.sum() / b.sum() * Ao, "b")  # Ao = 1 for deadbeat extra poles
    poles = np.concatenate([z, extra.astype(complex)])
    return DigitalDesign(R=tuple(R.tolist()), S=tuple(S.tolist()), T=tuple(T.tolist()),
                         Ts=Ts, poles_z=np.sort_complex(poles), plant=G, encoder=int(encoder))


def sampled_loop_poles(params: PlantParams, controller: Controller, Ts: float,
                       amp_lag_s: float = 0.0) -> np.ndarray:
    """Return the closed-loop poles (z-plane) of a rig controller around the ZOH plant.

    The zeros of ``1 + L(z)`` with ``L`` from `sampling.sampled_open_loop` (plant, hold,
    optional amplifier lag and the compiled controller's states); their largest magnitude
    is `sampling.sampled_loop_radius`.

    Parameters
    ----------
    params : PlantParams
        The plant.
    controller : Controller
        A rig controller (`PID`, `GeneralForm`, `StateFeedback`...), compiled at `Ts`.
    Ts : float
        Controller sampling period (s), > 0.
    amp_lag_s : float
        Amplifier time constant (s), >= 0.

    Returns
    -------
    numpy.ndarray
        Complex poles, sorted.

    Examples
    --------
    >>> from ndclab.rig.controllers import PID
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> p = sampled_loop_poles(manual_plant(1), PID(kp=0.0989, kd=0.0157), 0.09)
    >>> bool(np.max(np.abs(p)) > 1)  # the 2 Hz PD is unstable at 90 ms (Lab 08)
    True
    """
    L = sampled_open_loop(params, controller, positive(Ts, "Ts"), amp_lag_s)
    return np.sort_complex(np.asarray(control.feedback(L, 1).poles(), dtype=complex))


@dataclass(frozen=True)
class IndicialResponse:
    """The control effort of a general-form controller for a step reference, ``u = T/R r``.

    Attributes
    ----------
    t : numpy.ndarray
        Controller sample times ``k Ts`` (s).
    u : numpy.ndarray
        Control effort (effort units) at those times, unquantized.
    amplitude : float
        The step height (counts).
    """

    t: np.ndarray
    u: np.ndarray
    amplitude: float

    @property
    def volts(self) -> np.ndarray:
        """The effort in DAC volts (``u ks kc`` = ``u 10/1024``), as ``Run.control_v``."""
        return self.u * (KS * KC)

    @styled
    def plot(self, ax: Axes | None = None, label: str | None = "python-control") -> Axes:
        """Plot the effort (V) as the held staircase the DAC outputs.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None creates a new figure.
        label : str or None
            Legend label.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on.
        """
        ax = _axes(ax)
        ax.step(self.t, self.volts, where="post", label=label)
        ax.set(xlabel="Time (s)", ylabel="Control effort (V)")
        return ax


def indicial_response(controller: GeneralForm, n_samples: int,
                      amplitude: float = 1.0) -> IndicialResponse:
    """Simulate the reference path ``T(z)/R(z)`` of `controller` for a step (§6.11i 2c).

    With the feedback polynomial ``S`` set to zero the rig's effort is this response
    whatever the plant does; ``control.forced_response`` computes it.

    Parameters
    ----------
    controller : GeneralForm
        The controller, with its `Ts` set.
    n_samples : int
        Number of controller samples, >= 1.
    amplitude : float
        Step height (counts).

    Returns
    -------
    IndicialResponse
        Times and efforts at the controller's samples.

    Examples
    --------
    >>> g = GeneralForm(R=[1.0, -0.5], S=[0.0], T=[1.0], Ts=0.01)
    >>> indicial_response(g, 4).u.round(4).tolist()  # 1, 1.5, 1.75, 1.875
    [1.0, 1.5, 1.75, 1.875]
    """
    if not isinstance(controller, GeneralForm):
        raise TypeError(f"controller={controller!r} must be a GeneralForm")
    if controller.Ts is None:
        raise ValueError("controller.Ts=None: give the GeneralForm its sampling period")
    if isinstance(n_samples, bool) or not isinstance(n_samples, int | np.integer):
        raise TypeError(f"n_samples={n_samples!r} must be an int")
    if n_samples < 1:
        raise ValueError(f"{n_samples=} must be >= 1")
    if not (isinstance(amplitude, int | float | np.floating) and math.isfinite(amplitude)):
        raise ValueError(f"amplitude={amplitude!r} must be a finite number")
    G = _ascending_to_tf(np.array(controller.T), np.array(controller.R), controller.Ts)
    t = controller.Ts * np.arange(n_samples)
    resp = control.forced_response(G, T=t, U=np.full(n_samples, float(amplitude)))
    return IndicialResponse(t=t, u=np.ravel(resp.outputs).astype(float), amplitude=float(amplitude))


@dataclass(frozen=True)
class TsSweep:
    """Step runs of one design on one rig at growing controller periods (§6.11i 2a).

    Attributes
    ----------
    Ts : numpy.ndarray
        Controller periods (s): the servo multiples times ``rig.Ts``.
    overshoot_pct : numpy.ndarray
        ``100 (max y - A) / A`` over the step's dwell (over what was recorded if aborted).
    prev_pp_counts, late_pp_counts : numpy.ndarray
        Peak-to-peak of the encoder over the second before the last and over the last
        second of the dwell (counts); 0 where the run aborted before.
    aborted : numpy.ndarray
        True where a safety limit ended the run.
    abort_limit : tuple of str
        The limit that tripped (``"speed"``, ``"saturation"``...), or ``""``.
    amplitude : float
        Step height (counts).
    runs : tuple of Run
        The runs, in order.
    """

    Ts: np.ndarray
    overshoot_pct: np.ndarray
    prev_pp_counts: np.ndarray
    late_pp_counts: np.ndarray
    aborted: np.ndarray
    abort_limit: tuple[str, ...]
    amplitude: float
    runs: tuple[Run, ...] = field(repr=False, compare=False)

    def unstable(self, min_pp: float = 20.0, ratio: float = 0.8) -> np.ndarray:
        """Return True where the run aborted or its oscillation did not die out.

        Not dying out: over `min_pp` counts peak-to-peak in the last second and at least
        `ratio` times the second before (a lightly damped but stable loop decays faster).

        Parameters
        ----------
        min_pp : float
            Peak-to-peak (counts) below which the loop has settled.
        ratio : float
            Smallest last-to-previous peak-to-peak ratio of a sustained oscillation.

        Returns
        -------
        numpy.ndarray
            Boolean array, one entry per period.
        """
        late = self.late_pp_counts
        return self.aborted | ((late > min_pp) & (late >= ratio * self.prev_pp_counts))

    @styled
    def plot(self, ax: Axes | None = None, label: str | None = None) -> Axes:
        """Plot the overshoot against Ts (ms); unstable periods get a red cross.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None creates a new figure.
        label : str or None
            Legend label of the overshoot line.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on.
        """
        ax = _axes(ax)
        ms, bad = 1e3 * self.Ts, self.unstable()
        ax.plot(ms, self.overshoot_pct, ".-", label=label)
        if bad.any():
            ax.plot(ms[bad], self.overshoot_pct[bad], "x", color="tab:red", ms=7,
                    label="unstable (oscillation or abort)")
        ax.set(xlabel="Controller period Ts (ms)", ylabel="Step overshoot (%)")
        return ax


def ts_sweep(rig: Rig, design: Controller | Callable[[float], Controller],
             multiples: Sequence[int], *, amplitude: float = 500.0, dwell_s: float = 3.0,
             encoder: int = 1) -> TsSweep:
    """Run a step at each servo multiple of `rig`; measure its overshoot and settling.

    The Executive's sample-period setting, one experiment each: the controller runs every
    ``m`` servo periods. The rig's `UnstableDesignWarning` is expected here and is not
    shown; the runs record what happened (an abort, or an oscillation that does not die).

    Parameters
    ----------
    rig : Rig
        The apparatus; its `servo_multiple` is replaced by each of `multiples`.
    design : Controller or callable
        One controller for every period (an emulated continuous design), or a function
        ``Ts -> Controller`` that designs for each period (a direct digital design).
    multiples : sequence of int
        Servo multiples (>= 1), e.g. ``range(1, 46)``.
    amplitude : float
        Step height (counts), > 0.
    dwell_s : float
        Length of each run (s), > 2 (its last two seconds show whether it settles).
    encoder : int
        The encoder measured.

    Returns
    -------
    TsSweep
        The measurements and the runs.

    Examples
    --------
    >>> from ndclab.rig.controllers import PID
    >>> sw = ts_sweep(Rig(config=1), PID(kp=0.0989, kd=0.0157, derivative="return"),
    ...               [10, 70], amplitude=200.0, dwell_s=4.0)
    >>> sw.unstable().tolist()  # 2 Hz PD: stable at 8.8 ms, not at 62 ms (Lab 08)
    [False, True]
    """
    if not isinstance(rig, Rig):
        raise TypeError(f"rig={rig!r} must be a Rig")
    if not (isinstance(design, Controller) or callable(design)):
        raise TypeError(f"design={design!r} must be a Controller or a function of Ts")
    ms = [int(m) for m in multiples]
    if not ms or min(ms) < 1:
        raise ValueError(f"multiples={multiples!r} must be a non-empty sequence of ints >= 1")
    if not (math.isfinite(amplitude) and amplitude > 0):
        raise ValueError(f"amplitude={amplitude!r} must be a positive number (counts)")
    if not (math.isfinite(dwell_s) and dwell_s > 2.0):
        raise ValueError(f"dwell_s={dwell_s!r} must be longer than 2 s")
    runs, over, pp, lim = [], [], [], []
    for m in ms:
        r = dataclasses.replace(rig, servo_multiple=m)
        c = design if isinstance(design, Controller) else design(r.Ts_control)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnstableDesignWarning)
            run = r.run(c, step(amplitude, dwell_s=dwell_s), duration_s=dwell_s)
        y = run.enc(encoder)
        runs.append(run)
        over.append(100.0 * (np.max(y) - amplitude) / amplitude)
        wins = [(run.t > dwell_s - k) & (run.t <= dwell_s + 1 - k) for k in (2.0, 1.0)]
        pp.append([float(np.ptp(y[w])) if w.any() else 0.0 for w in wins])
        lim.append(run.abort.limit if run.aborted else "")
    pp = np.array(pp)
    return TsSweep(Ts=rig.Ts * np.array(ms, dtype=float), overshoot_pct=np.array(over),
                   prev_pp_counts=pp[:, 0], late_pp_counts=pp[:, 1],
                   aborted=np.array([r.aborted for r in runs]), abort_limit=tuple(lim),
                   amplitude=float(amplitude), runs=tuple(runs))


def _axes(ax: Axes | None) -> Axes:
    import matplotlib.pyplot as plt

    return plt.subplots()[1] if ax is None else ax


@styled
def plot_z_plane(poles_z: ArrayLike, ax: Axes | None = None, label: str | None = None,
                 marker: str = "x") -> Axes:
    """Plot poles in the z-plane with the unit circle (the stability boundary).

    Parameters
    ----------
    poles_z : array_like
        The poles (complex).
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; None creates a new figure.
    label : str or None
        Legend label of the poles.
    marker : str
        Matplotlib marker.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn on (equal aspect, real and imaginary axes labelled).

    Examples
    --------
    >>> ax = plot_z_plane([0.5 + 0.5j, 0.5 - 0.5j], label="poles")
    >>> ax.lines[-1].get_ydata().tolist()
    [0.5, -0.5]
    """
    z = np.atleast_1d(np.asarray(poles_z, dtype=complex))
    ax = _axes(ax)
    if "unit circle" not in [line.get_label() for line in ax.lines]:  # draw it once
        th = np.linspace(0, 2 * np.pi, 361)
        ax.plot(np.cos(th), np.sin(th), "k-", lw=0.8, label="unit circle")
        ax.axhline(0, color="k", lw=0.4), ax.axvline(0, color="k", lw=0.4)
        ax.set(aspect="equal", xlabel="Re z", ylabel="Im z")
    ax.plot(z.real, z.imag, marker, ls="none", ms=8, mew=1.5, label=label)
    return ax
