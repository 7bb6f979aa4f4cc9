"""Loop measurements of a SISO loop transmission T in Hz: feedback, crossover, margins, Nichols.

These are the loop-shape targets of O'Brien & O'Brien §2.1 and §6.4 (the loop shapes
themselves are built from the factors of ``nonlinear.loopfactors``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import control
import numpy as np
import scipy.optimize
from numpy.typing import ArrayLike

from ndclab import validate
from ndclab.nonlinear.lti import check_model, freqresp_siso
from ndclab.rig.style import styled

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = [
    "feedback_db", "min_feedback_db", "crossover_hz", "worst_positive_feedback_db",
    "functional_bandwidth_hz", "NyquistStableReport", "is_nyquist_stable", "GainMargins",
    "gain_margins", "LoopReport", "loop_report", "plot_nichols",
]


def _fresp(sys, f_hz) -> np.ndarray:
    """Complex SISO frequency response at `f_hz` (array).

    A state space is evaluated in one batched solve (:func:`~ndclab.nonlinear.lti.
    freqresp_siso`: the same LAPACK arithmetic as ``sys(s)``, bit for bit, without its Python
    loop over points; 4x faster on the 16-state surrogate loop); a singular point falls back
    to ``sys(s)``, which warns about it.
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    if isinstance(sys, control.StateSpace):
        try:
            return freqresp_siso(sys, 2j * np.pi * f.ravel()).reshape(f.shape)
        except np.linalg.LinAlgError:
            pass
    return np.asarray(sys(2j * np.pi * f), dtype=complex).reshape(f.shape)


def _check_siso(sys, name: str = "T"):
    if not isinstance(sys, control.LTI):
        raise TypeError(f"{name} must be a python-control LTI system, got {type(sys).__name__}")
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise ValueError(f"{name} must be SISO, got {sys.noutputs}x{sys.ninputs}")
    if not sys.isctime():
        raise ValueError(f"{name} must be continuous-time")
    check_model(name, sys)


# ----------------------------------------------------------------------------- measurements
_F_LO, _F_HI, _NF = 0.1, 5000.0, 6000


def _grid(f_lo: float = _F_LO, f_hi: float = _F_HI, n: int = _NF) -> np.ndarray:
    return np.logspace(np.log10(f_lo), np.log10(f_hi), n)


def feedback_db(T: control.LTI, f_hz: ArrayLike) -> float | np.ndarray:
    """Feedback ``20 log10 |1 + T(j 2 pi f)|`` in dB at `f_hz` (float or array, Hz).

    Parameters
    ----------
    T : control.LTI
        SISO continuous-time loop transmission (e.g. ``control.series(C, P)``).
    f_hz : array_like
        Frequencies in Hz, >= 0, any shape.

    Returns
    -------
    float or numpy.ndarray
        Feedback in dB: a float for a scalar `f_hz`, else an array of its shape.

    Examples
    --------
    >>> round(float(feedback_db(control.tf([99.0], [1.0]), 1.0)), 3)
    40.0
    """
    _check_siso(T)
    f = validate.array(f_hz, "f_hz", finite=False)
    if np.any(~np.isfinite(f)) or np.any(f < 0):
        raise ValueError(f"{f_hz=} must be non-negative frequencies")
    out = 20.0 * np.log10(np.abs(1.0 + _fresp(T, f)))
    return float(out[0]) if f.ndim == 0 else out.reshape(f.shape)


def min_feedback_db(T: control.LTI, f_band: tuple[float, float] = (_F_LO, 10.0)) -> float:
    """Smallest feedback (dB) over the band ``f_band = (f_lo, f_hi)`` Hz (log grid, 500 points).

    Parameters
    ----------
    T : control.LTI
        SISO continuous-time loop transmission (e.g. ``control.series(C, P)``).
    f_band : tuple of float
        ``(f_lo, f_hi)`` in Hz with 0 < f_lo < f_hi.

    Returns
    -------
    float
        Minimum of ``20 log10 |1 + T|`` over the band, dB.

    Examples
    --------
    >>> round(min_feedback_db(control.tf([99.0], [1.0]), (1.0, 10.0)), 3)
    40.0
    """
    if validate.array(f_band, "f_band", finite=False, ndim=1).size != 2:
        raise ValueError(f"{f_band=} must be a pair (f_lo, f_hi)")
    lo, hi = (float(v) for v in f_band)
    if not (0 < lo < hi and np.isfinite(hi)):
        raise ValueError(f"{f_band=} must be (f_lo, f_hi) with 0 < f_lo < f_hi")
    return float(np.min(feedback_db(T, _grid(lo, hi, 500))))


def crossover_hz(T: control.LTI) -> float:
    """Control bandwidth: the lowest frequency (Hz) where ``|T|`` falls through 1 (0 dB).

    Parameters
    ----------
    T : control.LTI
        SISO continuous-time loop transmission (e.g. ``control.series(C, P)``).

    Returns
    -------
    float
        Crossover frequency in Hz, searched over 0.1 Hz - 5 kHz and refined by root finding.

    Examples
    --------
    >>> round(crossover_hz(control.tf([2 * np.pi * 40.0], [1.0, 0.0])), 6)
    40.0
    """
    _check_siso(T)
    f = _grid()
    lm = np.log(np.abs(_fresp(T, f)))
    idx = np.nonzero((lm[:-1] > 0.0) & (lm[1:] <= 0.0))[0]
    if idx.size == 0:
        raise ValueError("|T| never falls through 0 dB between 0.1 Hz and 5 kHz")
    i = int(idx[0])

    def g(logf):
        return float(np.log(np.abs(_fresp(T, np.exp(logf))[0])))

    return float(np.exp(scipy.optimize.brentq(g, np.log(f[i]), np.log(f[i + 1]), xtol=1e-12)))


def _worst_pf(T) -> tuple[float, float]:
    f = _grid()
    fb = 20.0 * np.log10(np.abs(1.0 + _fresp(T, f)))
    i = int(np.argmin(fb))
    return float(-fb[i]) + 0.0, float(f[i])


def worst_positive_feedback_db(T: control.LTI) -> float:
    """Worst positive feedback, ``max_f -20 log10 |1 + T|`` (dB) over 0.1 Hz - 5 kHz.

    Parameters
    ----------
    T : control.LTI
        SISO continuous-time loop transmission (e.g. ``control.series(C, P)``).

    Returns
    -------
    float
        The largest positive feedback in dB (negative when ``|1 + T| > 1`` everywhere).

    Examples
    --------
    >>> T = control.tf([4.0], [1.0, 3.0, 3.0, 1.0])   # 4/(s+1)^3: |T| = 1/2 at -180 deg
    >>> round(worst_positive_feedback_db(T), 2)     # >= 6.02 dB, the value at -180 deg
    9.54
    """
    _check_siso(T)
    return _worst_pf(T)[0]


def functional_bandwidth_hz(T: control.LTI, tol_db: float = 3.0,
                            large_db: float = 20.0) -> float:
    """Functional bandwidth (Hz): end of the plateau ``|T| ~ T0`` of large feedback (§2.1).

    The plateau is the highest frequency below crossover where ``|T| >= large_db`` (large
    feedback) and the log-log slope of ``|T|`` has a local maximum flatter than -3 dB/oct;
    ``T0`` is ``|T|`` there, and the functional bandwidth is the first frequency above it
    where ``|T|`` is `tol_db` below ``T0``.

    Parameters
    ----------
    T : control.LTI
        SISO continuous-time loop transmission (e.g. ``control.series(C, P)``).
    tol_db : float
        Drop below ``T0`` that ends the plateau, dB, positive.
    large_db : float
        Smallest ``|T|`` (dB) counted as large feedback.

    Returns
    -------
    float
        Functional bandwidth in Hz (the crossover frequency when ``|T|`` never drops
        `tol_db` below ``T0`` before it).

    Examples
    --------
    >>> T = control.tf([100.0], [1.0 / (2 * np.pi * 10.0), 1.0])     # flat, breaks at 10 Hz
    >>> round(functional_bandwidth_hz(T, 3.0), 1)
    10.0
    """
    _check_siso(T)
    validate.real(tol_db, "tol_db", ">0")
    validate.real(large_db, "large_db")
    fc = crossover_hz(T)
    f = _grid(_F_LO, fc, 3000)
    mag = 20.0 * np.log10(np.abs(_fresp(T, f)))
    slope = np.gradient(mag, np.log2(f))
    cand = [i for i in range(1, f.size - 1)
            if slope[i] >= slope[i - 1] and slope[i] >= slope[i + 1] and slope[i] > -3.0
            and mag[i] >= large_db]
    i0 = cand[-1] if cand else 0
    below = np.nonzero(mag[i0:] <= mag[i0] - tol_db)[0]
    if below.size == 0:
        return float(fc)
    j = i0 + int(below[0])
    return float(np.interp(mag[i0] - tol_db, [mag[j], mag[j - 1]], [f[j], f[j - 1]]))


def _cl_stable(T, k: float) -> bool:
    A = np.asarray(control.feedback(control.ss(T) * float(k), 1).A)
    return bool(A.size == 0 or np.max(np.linalg.eigvals(A).real) < 0.0)


@dataclass(frozen=True)
class NyquistStableReport:
    """Is ``T`` Nyquist-stable (§2.1)? The three conditions of the definition.

    Open loop stable, Nyquist criterion satisfied, and a roll-off steeper than -12 dB/oct
    over an interval below crossover.

    Attributes
    ----------
    open_loop_stable, closed_loop_stable : bool
        Poles of T, and of ``T/(1+T)`` (for a stable T the Nyquist criterion holds exactly when
        the closed loop is stable; checked by eigenvalues rather than by counting encirclements).
    steep_band_hz : tuple of float
        Widest interval (f_lo, f_hi) below crossover where the slope of ``|T|`` is below
        -12 dB/oct, or (nan, nan).
    steepest_db_per_oct : float
        Most negative slope of ``|T|`` below crossover (dB/oct).
    crossover_hz : float
        0 dB crossover of ``T``, Hz (see :func:`crossover_hz`).
    ok : bool
        All three conditions.
    """

    open_loop_stable: bool
    closed_loop_stable: bool
    steep_band_hz: tuple[float, float]
    steepest_db_per_oct: float
    crossover_hz: float
    ok: bool


def is_nyquist_stable(T: control.LTI) -> NyquistStableReport:
    """Check the Nyquist-stable definition of §2.1 for loop transmission `T`.

    Parameters
    ----------
    T : control.LTI
        SISO continuous-time loop transmission (e.g. ``control.series(C, P)``).

    Returns
    -------
    NyquistStableReport
        The three conditions, the steep band and the steepest slope below crossover.

    Examples
    --------
    >>> from ndclab.obrien2019 import nyquist_stable_controller, surrogate_plant
    >>> P = surrogate_plant()
    >>> r = is_nyquist_stable(control.series(nyquist_stable_controller(P), P))
    >>> r.ok, r.steepest_db_per_oct < -12.0
    (True, True)
    """
    _check_siso(T)
    ol = bool(np.all(np.real(control.ss(T).poles()) < 0.0))
    cl = _cl_stable(T, 1.0)
    fc = crossover_hz(T)
    f = _grid(_F_LO, fc, 3000)
    slope = np.gradient(20.0 * np.log10(np.abs(_fresp(T, f))), np.log2(f))
    steep = np.concatenate([[False], slope < -12.0, [False]]).astype(int)
    starts, ends = np.nonzero(np.diff(steep) == 1)[0], np.nonzero(np.diff(steep) == -1)[0] - 1
    band = (float("nan"), float("nan"))
    if starts.size:
        k = int(np.argmax(np.log(f[ends] / f[starts])))
        band = (float(f[starts[k]]), float(f[ends[k]]))
    has_band = bool(starts.size)
    return NyquistStableReport(ol, cl, band, float(slope.min()), fc, ol and cl and has_band)


@dataclass(frozen=True)
class GainMargins:
    """Upper and lower (conditional) gain margins from closed-loop eigenvalues swept over gain.

    Attributes
    ----------
    upper_factor, lower_factor : float
        Smallest gain k > 1 and largest gain k < 1 at which ``k T`` in unity negative feedback
        is unstable (``inf`` / ``0`` when none in [1e-4, 1e4]).
    upper_db, lower_db : float
        The same in dB, ``20 log10`` of the factors. ``upper_db`` is positive, ``lower_db``
        negative: the gain *reduction* that destabilises a conditionally stable loop, e.g.
        -7.5 dB for a loop whose gain may fall to x0.42 (``-inf`` when no reduction does).
        This is the course's one sign convention for the lower margin; python-control's
        ``gm_db`` at a crossing above 0 dB has the same sign.
    """

    upper_factor: float
    lower_factor: float
    upper_db: float
    lower_db: float


def _edge(T, k_stable: float, k_unstable: float) -> float:
    a, b = np.log(k_stable), np.log(k_unstable)
    for _ in range(40):
        mid = 0.5 * (a + b)
        if _cl_stable(T, np.exp(mid)):
            a = mid
        else:
            b = mid
    return float(np.exp(b))


def gain_margins(T: control.LTI) -> GainMargins:
    """Upper and lower gain margins of a stable closed loop ``T/(1+T)``.

    Sweeps k over 1e-4..1e4 (400 log points) and bisects the first stability change on
    either side of k = 1.

    Parameters
    ----------
    T : control.LTI
        SISO continuous-time loop transmission (e.g. ``control.series(C, P)``).
        The closed loop ``T/(1+T)`` must be stable.

    Returns
    -------
    GainMargins
        Upper and lower gain margins as factors and in dB.

    Examples
    --------
    >>> gm = gain_margins(control.tf([4.0], [1.0, 3.0, 3.0, 1.0]))   # unstable at k = 2
    >>> round(gm.upper_factor, 6), gm.lower_factor
    (2.0, 0.0)
    """
    _check_siso(T)
    if not _cl_stable(T, 1.0):
        raise ValueError("the closed loop T/(1+T) is unstable at unit gain")
    def first_unstable(ks, none):
        prev = 1.0
        for k in ks:
            if not _cl_stable(T, k):
                return _edge(T, prev, k)
            prev = k
        return none

    kup = first_unstable(np.logspace(0, 4, 201)[1:], np.inf)
    klo = first_unstable(np.logspace(0, -4, 201)[1:], 0.0)
    with np.errstate(divide="ignore"):
        return GainMargins(float(kup), float(klo), float(20 * np.log10(kup)),
                           float(20 * np.log10(klo)) if klo > 0 else -np.inf)


@dataclass(frozen=True, eq=False)
class LoopReport:
    """Loop-shape measurements of ``T = C P`` (the §6.4 targets in brackets).

    Attributes
    ----------
    T : control.LTI
        The loop transmission.
    min_feedback_db : float
        Smallest ``|1+T|`` below ``f_functional_hz`` (>= 38 dB).
    f_functional_hz : float
        Band edge used for ``min_feedback_db`` (10 Hz).
    crossover_hz : float
        0 dB crossover (about 40 Hz).
    worst_positive_feedback_db : float
        ``max -20 log10 |1+T|`` (<= 6 dB), at ``worst_positive_feedback_hz``.
    worst_positive_feedback_hz : float
        Frequency of the worst positive feedback, Hz.
    functional_bandwidth_hz : float
        See :func:`functional_bandwidth_hz` (about 10 Hz).
    nyquist : NyquistStableReport
        See :func:`is_nyquist_stable`.
    margins : GainMargins
        See :func:`gain_margins`.
    """

    T: object
    min_feedback_db: float
    f_functional_hz: float
    crossover_hz: float
    worst_positive_feedback_db: float
    worst_positive_feedback_hz: float
    functional_bandwidth_hz: float
    nyquist: NyquistStableReport
    margins: GainMargins

    @styled
    def plot_nichols(self, ax: Axes | None = None) -> Axes:
        """Nichols chart of ``T`` with the -180 deg line and the 6 dB M-contour; returns ax.

        Parameters
        ----------
        ax : matplotlib.axes.Axes or None
            Axes to draw on (a new figure if None).

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on (see :func:`plot_nichols`).
        """
        return plot_nichols(self.T, ax=ax)


def loop_report(T: control.LTI, f_functional_hz: float = 10.0) -> LoopReport:
    """Aggregate every loop measurement of this module for `T`.

    Parameters
    ----------
    T : control.LTI
        SISO continuous-time loop transmission (e.g. ``control.series(C, P)``).
        The closed loop ``T/(1+T)`` must be stable (see :func:`gain_margins`).
    f_functional_hz : float
        Upper edge (Hz) of the band 0.1 Hz - `f_functional_hz` of ``min_feedback_db``.

    Returns
    -------
    LoopReport
        Feedback, crossover, positive feedback, functional bandwidth, Nyquist stability
        and gain margins of `T`.

    Examples
    --------
    >>> from ndclab.obrien2019 import nyquist_stable_controller, surrogate_plant
    >>> P = surrogate_plant()
    >>> rep = loop_report(control.series(nyquist_stable_controller(P), P))
    >>> round(rep.crossover_hz), rep.min_feedback_db > 38.0, rep.nyquist.ok
    (40, True, True)
    """
    _check_siso(T)
    f = validate.real(f_functional_hz, "f_functional_hz")
    if not np.isfinite(f) or f <= 0.0:
        raise ValueError(f"f_functional_hz={f_functional_hz!r} must be a positive, finite "
                         "frequency in Hz")
    wpf, wpf_f = _worst_pf(T)
    return LoopReport(T, min_feedback_db(T, (_F_LO, f)), f, crossover_hz(T), wpf, wpf_f,
                      functional_bandwidth_hz(T), is_nyquist_stable(T), gain_margins(T))


@styled
def plot_nichols(T: control.LTI, ax: Axes | None = None, f_hz: ArrayLike | None = None,
                 m_db: float = 6.0, **line_kw: Any) -> Axes:
    """Draw the Nichols chart of `T` with the -180 deg line and a positive-feedback contour.

    Nichols chart: loop phase (deg, unwrapped) vs ``20 log10 |T|``, with the -180 deg line
    and the contour ``|1 + T| = 10**(-m_db/20)`` (positive feedback of `m_db` dB).

    Parameters
    ----------
    T : control.LTI
        SISO loop transmission.
    ax : matplotlib.axes.Axes or None
        Axes to draw on (a new figure if None).
    f_hz : array_like or None
        Frequencies (Hz); None: 3000 log-spaced points over 0.5 Hz - 2 kHz.
    m_db : float
        Positive-feedback contour to draw (6 dB: the §6.4 bound).
    **line_kw
        Passed to ``ax.plot`` for the locus.

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> ax = plot_nichols(control.tf([4.0], [1.0, 3.0, 3.0, 1.0]))
    >>> ax.get_xlabel()
    'phase (deg)'
    """
    _check_siso(T)
    validate.real(m_db, "m_db", ">0")
    if f_hz is not None and np.any(validate.array(f_hz, "f_hz", ndim=1, min_size=1) <= 0):
        raise ValueError(f"{f_hz=} must be positive frequencies")
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots()
    f = _grid(0.5, 2000.0, 3000) if f_hz is None else np.asarray(f_hz, float)
    H = _fresp(T, f)
    ph = np.degrees(np.unwrap(np.angle(H)))
    ax.plot(ph, 20 * np.log10(np.abs(H)), **line_kw)
    lo, hi = ax.get_xlim()
    for c in range(int(np.floor((lo + 180) / 360)), int(np.ceil((hi + 180) / 360)) + 1):
        centre = -180.0 + 360.0 * c
        if lo - 180 <= centre <= hi + 180:
            ax.axvline(centre, color="0.5", lw=0.8, ls="--")
            rad = 10 ** (-m_db / 20.0)
            phi = np.linspace(-np.pi, np.pi, 721)
            contour = -1.0 + rad * np.exp(1j * phi)         # |1 + T| = rad
            ax.plot(centre + np.degrees(np.angle(-contour)), 20 * np.log10(np.abs(contour)),
                    color="C3", lw=0.8)
    ax.set_xlabel("phase (deg)")
    ax.set_ylabel("|T| (dB)")
    return ax
