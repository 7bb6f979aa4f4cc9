"""Loop shaping from poles and zeros in Hz; the Nyquist-stable C(s) of O'Brien & O'Brien §6.4."""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg
import scipy.optimize

__all__ = [
    "real_zero", "real_pole", "complex_zeros", "complex_poles", "lead", "zpk_hz", "cascade",

    "feedback_db", "min_feedback_db", "crossover_hz", "worst_positive_feedback_db",
    "functional_bandwidth_hz", "NyquistStableReport", "is_nyquist_stable", "GainMargins",
    "gain_margins", "LoopReport", "loop_report", "plot_nichols",
]

_TWO_PI = 2.0 * np.pi


# ----------------------------------------------------------------------------- builders
def _check_f(name: str, f_hz: float) -> float:
    f = float(f_hz)
    if not np.isfinite(f) or f <= 0.0:
        raise ValueError(f"{name}={f_hz!r} must be a positive, finite frequency in Hz")
    return f


def _check_zeta(zeta: float) -> float:
    z = float(zeta)
    if not np.isfinite(z) or z <= 0.0:
        raise ValueError(f"zeta={zeta!r} must be positive (0 < zeta)")
    return z


def real_zero(f_hz: float) -> control.TransferFunction:
    """Real zero ``s/w + 1`` at `f_hz` (unity DC gain, improper on its own).

    Parameters
    ----------
    f_hz : float
        Corner frequency in Hz, positive.

    Returns
    -------
    control.TransferFunction
        ``s/(2 pi f_hz) + 1``. Combine it with poles through :func:`cascade`.

    Examples
    --------
    >>> abs(complex(real_zero(4.0)(2j * np.pi * 4.0)))  # sqrt(2) at the corner
    1.414...
    """
    w = _TWO_PI * _check_f("f_hz", f_hz)
    return control.tf([1.0 / w, 1.0], [1.0])


def real_pole(f_hz: float) -> control.TransferFunction:
    """Real pole ``1/(s/w + 1)`` at `f_hz`, unity DC gain.

    Examples
    --------
    >>> abs(complex(real_pole(10.0)(2j * np.pi * 10.0)))
    0.707...
    """
    w = _TWO_PI * _check_f("f_hz", f_hz)
    return control.tf([1.0], [1.0 / w, 1.0])


def complex_zeros(f_hz: float, zeta: float) -> control.TransferFunction:
    """Zero pair ``(s/w)^2 + 2 zeta s/w + 1`` at `f_hz` with damping `zeta`, unity DC gain.

    Examples
    --------
    >>> abs(complex(complex_zeros(60.0, 0.25)(2j * np.pi * 60.0)))  # 2 zeta at w
    0.5
    """
    w = _TWO_PI * _check_f("f_hz", f_hz)
    z = _check_zeta(zeta)
    return control.tf([1.0 / w**2, 2.0 * z / w, 1.0], [1.0])


def complex_poles(f_hz: float, zeta: float) -> control.TransferFunction:
    """Pole pair ``1/((s/w)^2 + 2 zeta s/w + 1)`` at `f_hz`, unity DC gain (``1/(2 zeta)`` at w).

    Examples
    --------
    >>> abs(complex(complex_poles(10.0, 0.1)(2j * np.pi * 10.0)))
    5.0...
    """
    w = _TWO_PI * _check_f("f_hz", f_hz)
    z = _check_zeta(zeta)
    return control.tf([1.0], [1.0 / w**2, 2.0 * z / w, 1.0])


def lead(f_center_hz: float, octaves: float = 2.0) -> control.TransferFunction:
    """Lead ``(s/wz + 1)/(s/wp + 1)`` `octaves` wide, centred (geometrically) at `f_center_hz`.

    The zero is at ``f/2**(octaves/2)``, the pole at ``f*2**(octaves/2)``; the gain is unity at
    DC (so ``2**octaves`` at high frequency, ``2**(octaves/2)`` in modulus at the centre, where
    the phase lead is largest: ``arcsin((a-1)/(a+1))`` with ``a = 2**octaves``).

    Examples
    --------
    >>> L = lead(100.0, 2.0)            # zero at 50 Hz, pole at 200 Hz
    >>> round(float(np.degrees(np.angle(complex(L(2j * np.pi * 100.0))))), 2)
    36.87
    """
    f = _check_f("f_center_hz", f_center_hz)
    octv = float(octaves)
    if not np.isfinite(octv) or octv <= 0.0:
        raise ValueError(f"{octaves=} must be positive")
    r = 2.0 ** (octv / 2.0)
    wz, wp = _TWO_PI * f / r, _TWO_PI * f * r
    return control.tf([1.0 / wz, 1.0], [1.0 / wp, 1.0])


def _section_ss(num: np.ndarray, den: np.ndarray) -> control.StateSpace:
    """Proper low-order section num/den -> balanced state space."""
    sys = control.ss(control.tf(num, den))
    A, B, C, D = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))
    if A.size:
        _, (sc, _perm) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
        A = A * sc[None, :] / sc[:, None]
        B = B / sc[:, None]
        C = C * sc[None, :]
    return control.ss(A, B, C, D)


def cascade(*factors: control.TransferFunction, gain: float = 1.0) -> control.StateSpace:
    """Series connection of low-order SISO factors as a well-scaled :class:`control.StateSpace`.

    Numerator factors are packed first-fit into the denominators of the other factors, so that
    each section is proper and of order at most two; the product is never formed as one
    high-order polynomial (the 7th-order C(s) spans 4 Hz to 200 Hz).

    Parameters
    ----------
    *factors : control.TransferFunction
        SISO factors of order at most 2 (as from :func:`real_zero`, :func:`complex_poles`, ...).
    gain : float
        Scalar gain in front of the product.

    Returns
    -------
    control.StateSpace

    Examples
    --------
    >>> S = cascade(real_zero(4.0), complex_poles(7.0, 0.5), gain=2.0)
    >>> S.nstates, round(float(S.dcgain()), 6)
    (2, 2.0)
    """
    if not factors:
        raise ValueError("factors must not be empty")
    nums: list[np.ndarray] = []
    dens: list[np.ndarray] = []
    for i, f in enumerate(factors):
        if not isinstance(f, control.TransferFunction) or f.ninputs != 1 or f.noutputs != 1:
            raise TypeError(f"factor {i} must be a SISO control.TransferFunction, got {f!r}")
        n = np.trim_zeros(np.atleast_1d(np.asarray(f.num[0][0], float)), "f")
        d = np.trim_zeros(np.atleast_1d(np.asarray(f.den[0][0], float)), "f")
        if n.size > 3 or d.size > 3:
            raise ValueError(f"factor {i} has order > 2; split it into first/second-order factors")
        if n.size > 1:
            nums.append(n)
        elif n.size == 1:
            d = d / n[0]
        if d.size > 1:
            dens.append(d)
        elif d.size == 1:
            gain = gain / d[0]
    slots = [[d, d.size - 1, np.array([1.0])] for d in dens]  # den, free order, num
    for n in sorted(nums, key=lambda p: -p.size):
        for s in slots:
            if s[1] >= n.size - 1:
                s[2] = np.polymul(s[2], n)
                s[1] -= n.size - 1
                break
        else:
            raise ValueError("cascade is improper: more zeros than poles")
    sys = control.ss([], [], [], [[float(gain)]])
    for d, _free, n in slots:
        sys = control.series(sys, _section_ss(n, d))
    return sys


def zpk_hz(
    zeros: list[float | tuple[float, float]],
    poles: list[float | tuple[float, float]],
    gain: float = 1.0,
) -> control.StateSpace:
    """Pole-zero-gain model from frequencies in Hz, each factor normalised to unity DC gain.

    Parameters
    ----------
    zeros, poles : list of float or (f_hz, zeta)
        A float is a real root at ``-2 pi f``; a pair ``(f_hz, zeta)`` a complex pair.
    gain : float
        DC gain of the result (the "K" of a Bode-form pole-zero-gain table).

    Returns
    -------
    control.StateSpace

    Examples
    --------
    >>> P = zpk_hz([4.0], [(7.0, 0.5), 100.0], gain=3.0)
    >>> P.nstates, round(float(P.dcgain()), 6)
    (3, 3.0)
    """

    def factor(item, real, cplx):
        if isinstance(item, tuple):
            if len(item) != 2:
                raise ValueError(f"{item=} must be f_hz or (f_hz, zeta)")
            return cplx(*item)
        return real(item)

    fz = [factor(z, real_zero, complex_zeros) for z in zeros]
    fp = [factor(p, real_pole, complex_poles) for p in poles]
    return cascade(*fz, *fp, gain=gain)


# ----------------------------------------------------------------------------- §6.4 controller


def _fresp(sys, f_hz) -> np.ndarray:
    """Complex SISO frequency response at `f_hz` (array)."""
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    return np.asarray(sys(2j * np.pi * f), dtype=complex).reshape(f.shape)


def _check_siso(sys, name: str = "T"):
    if not isinstance(sys, control.LTI):
        raise TypeError(f"{name} must be a python-control LTI system, got {type(sys).__name__}")
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise ValueError(f"{name} must be SISO, got {sys.noutputs}x{sys.ninputs}")
    if not sys.isctime():
        raise ValueError(f"{name} must be continuous-time")




# ----------------------------------------------------------------------------- measurements
_F_LO, _F_HI, _NF = 0.1, 5000.0, 6000


def _grid(f_lo: float = _F_LO, f_hi: float = _F_HI, n: int = _NF) -> np.ndarray:
    return np.logspace(np.log10(f_lo), np.log10(f_hi), n)


def feedback_db(T, f_hz):
    """Feedback ``20 log10 |1 + T(j 2 pi f)|`` in dB at `f_hz` (float or array, Hz).

    Examples
    --------
    >>> round(float(feedback_db(control.tf([99.0], [1.0]), 1.0)), 3)
    40.0
    """
    _check_siso(T)
    f = np.asarray(f_hz, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < 0):
        raise ValueError(f"{f_hz=} must be non-negative frequencies")
    out = 20.0 * np.log10(np.abs(1.0 + _fresp(T, f)))
    return float(out[0]) if f.ndim == 0 else out.reshape(f.shape)


def min_feedback_db(T, f_band: tuple[float, float] = (_F_LO, 10.0)) -> float:
    """Smallest feedback (dB) over the band ``f_band = (f_lo, f_hi)`` Hz (log grid, 500 points).

    Examples
    --------
    >>> round(min_feedback_db(control.tf([99.0], [1.0]), (1.0, 10.0)), 3)
    40.0
    """
    lo, hi = (float(v) for v in f_band)
    if not (0 < lo < hi and np.isfinite(hi)):
        raise ValueError(f"{f_band=} must be (f_lo, f_hi) with 0 < f_lo < f_hi")
    return float(np.min(feedback_db(T, _grid(lo, hi, 500))))


def crossover_hz(T) -> float:
    """Control bandwidth: the lowest frequency (Hz) where ``|T|`` falls through 1 (0 dB).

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


def worst_positive_feedback_db(T) -> float:
    """Worst positive feedback, ``max_f -20 log10 |1 + T|`` (dB) over 0.1 Hz - 5 kHz.

    Examples
    --------
    >>> T = control.tf([4.0], [1.0, 3.0, 3.0, 1.0])   # 4/(s+1)^3: |T| = 1/2 at -180 deg
    >>> round(worst_positive_feedback_db(T), 2)     # >= 6.02 dB, the value at -180 deg
    9.54
    """
    _check_siso(T)
    return _worst_pf(T)[0]


def functional_bandwidth_hz(T, tol_db: float = 3.0, large_db: float = 20.0) -> float:
    """Functional bandwidth (Hz): end of the plateau ``|T| ~ T0`` of large feedback (§2.1).

    The plateau is the highest frequency below crossover where ``|T| >= large_db`` (large
    feedback) and the log-log slope of ``|T|`` has a local maximum flatter than -3 dB/oct;
    ``T0`` is ``|T|`` there, and the functional bandwidth is the first frequency above it
    where ``|T|`` is `tol_db` below ``T0``.

    Examples
    --------
    >>> T = control.tf([100.0], [1.0 / (2 * np.pi * 10.0), 1.0])     # flat, breaks at 10 Hz
    >>> round(functional_bandwidth_hz(T, 3.0), 1)
    10.0
    """
    _check_siso(T)
    if not (np.isfinite(tol_db) and tol_db > 0):
        raise ValueError(f"{tol_db=} must be positive")
    if not np.isfinite(large_db):
        raise ValueError(f"{large_db=} must be finite")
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
    """Is ``T`` Nyquist-stable (§2.1)? Open loop stable, Nyquist criterion satisfied, and a
    roll-off steeper than -12 dB/oct over an interval below crossover.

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
    ok : bool
        All three conditions.
    """

    open_loop_stable: bool
    closed_loop_stable: bool
    steep_band_hz: tuple[float, float]
    steepest_db_per_oct: float
    crossover_hz: float
    ok: bool


def is_nyquist_stable(T) -> NyquistStableReport:
    """Check the Nyquist-stable definition of §2.1 for loop transmission `T`.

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
        The same in dB (``lower_db`` is negative: the gain *reduction* that destabilises a
        conditionally stable loop).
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


def gain_margins(T) -> GainMargins:
    """Upper and lower gain margins of a stable closed loop ``T/(1+T)``.

    Sweeps k over 1e-4..1e4 (400 log points) and bisects the first stability change on
    either side of k = 1.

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
    functional_bandwidth_hz : float
        See :func:`functional_bandwidth_hz` (about 10 Hz).
    nyquist : NyquistStableReport
    margins : GainMargins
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

    def plot_nichols(self, ax=None):
        """Nichols chart of ``T`` with the -180 deg line and the 6 dB M-contour; returns ax."""
        return plot_nichols(self.T, ax=ax)


def loop_report(T, f_functional_hz: float = 10.0) -> LoopReport:
    """Aggregate every loop measurement of this module for `T`.

    Examples
    --------
    >>> from ndclab.obrien2019 import nyquist_stable_controller, surrogate_plant
    >>> P = surrogate_plant()
    >>> rep = loop_report(control.series(nyquist_stable_controller(P), P))
    >>> round(rep.crossover_hz), rep.min_feedback_db > 38.0, rep.nyquist.ok
    (40, True, True)
    """
    _check_siso(T)
    f = _check_f("f_functional_hz", f_functional_hz)
    wpf, wpf_f = _worst_pf(T)
    return LoopReport(T, min_feedback_db(T, (_F_LO, f)), f, crossover_hz(T), wpf, wpf_f,
                      functional_bandwidth_hz(T), is_nyquist_stable(T), gain_margins(T))


def plot_nichols(T, ax=None, f_hz=None, m_db: float = 6.0, **line_kw):
    """Nichols chart: loop phase (deg, unwrapped) vs ``20 log10 |T|``, with the -180 deg line
    and the contour ``|1 + T| = 10**(-m_db/20)`` (positive feedback of `m_db` dB).

    Parameters
    ----------
    T : control.LTI
        SISO loop transmission.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on (a new figure if None).
    f_hz : array_like, optional
        Frequencies (Hz); default 0.5 Hz - 2 kHz.
    m_db : float
        Positive-feedback contour to draw (6 dB: the §6.4 bound).
    **line_kw
        Passed to ``ax.plot`` for the locus.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> ax = plot_nichols(control.tf([4.0], [1.0, 3.0, 3.0, 1.0]))
    >>> ax.get_xlabel()
    'phase (deg)'
    """
    _check_siso(T)
    if not (np.isfinite(m_db) and m_db > 0):
        raise ValueError(f"{m_db=} must be positive")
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
