"""Comparing NDC architectures: run metrics, one-nonlinearity loops and amplitude thresholds.

Three tools for putting the architectures of :mod:`ndclab.nonlinear.architectures` side by side
(O'Brien & O'Brien 2019, §4-§6):

* :func:`run_metrics` summarises one closed-loop record of :func:`ndcsim.simulate` (regulation
  error, feedback over the functional band, regenerative peak, time in U1 and in saturation,
  limit cycle), so that several designs driven by the same disturbance can be tabulated
  (:func:`metrics_table`);
* :func:`channel_loop` is the SISO linear part seen by ONE nonlinearity when the others are
  replaced by fixed linear gains: the single-nonlinearity (Nyquist / circle / Popov) view of a
  multi-path loop, e.g. the U3 NDC alone of §4.1.2 and §5 (A = B3 = sat), whose linear part is
  ``(C P - TNDC3) / (1 + TNDC3)``; :class:`U3Only` is that architecture (no U1 NDC);
* :func:`burst_threshold` probes, by simulation, the amplitude of a sinusoidal burst above
  which a loop does not return to rest: the simulated counterpart of a describing-function
  amplitude threshold (an unstable limit cycle predicted by first-harmonic balance).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import ClassVar

import control as ct
import numpy as np

from ndclab.nonlinear.architectures import U3NDC, Architecture, U1Path
from ndclab.nonlinear.lti import as_siso, minimal_realization
from ndclab.nonlinear.ndcsim import Plant, Result, simulate, spectral_feedback_db

__all__ = ["BurstThreshold", "RunMetrics", "U3Only", "burst_threshold", "channel_loop",
           "metrics_table", "run_metrics"]

_ZERO = ct.ss([], [], [], [[0.0]])
_ONE = ct.ss([], [], [], [[1.0]])


# ------------------------------------------------------------------------------ run metrics
@dataclass(frozen=True)
class RunMetrics:
    """Summary of one closed-loop record (regulation: the error is e = -y).

    Attributes
    ----------
    label : str
        The record's label (architecture and level).
    y_rms, u_rms : float
        RMS of the sensor (the regulation error) and of the controller output u (V).
    feedback_db : float
        Mean measured feedback (``ndcsim.spectral_feedback_db``) over the functional band, dB.
    peak_db : float
        Regenerative peak: -min of the measured feedback over the regeneration band, dB
        (> 0: the loop amplifies the disturbance there).
    peak_hz : float
        Frequency of that peak, Hz.
    frac_u1 : float
        Fraction of the samples with |u| <= eps1 (the control signal in U1).
    frac_saturated : float
        Fraction of the samples with |u| > the actuator limit (U3).
    limit_cycle_hz : float
        Frequency of the sustained line found by ``Result.limit_cycle()`` (nan: none found, or
        the record was too short to look; see `limit_cycle_checked`).
    limit_cycle_checked : bool
        The record was long enough for the limit-cycle detector (>= 4 s per second half
        segment at the default 1 Hz resolution, i.e. 8 s).
    diverged : bool
        The run was stopped as unstable.
    """

    label: str
    y_rms: float
    u_rms: float
    feedback_db: float
    peak_db: float
    peak_hz: float
    frac_u1: float
    frac_saturated: float
    limit_cycle_hz: float
    limit_cycle_checked: bool
    diverged: bool


def _band(name: str, band: Sequence[float]) -> tuple[float, float]:
    lo, hi = (float(x) for x in band)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ValueError(f"{name}={tuple(band)} must be (lo, hi) with 0 < lo < hi")
    return lo, hi


def run_metrics(result: Result, plant: ct.StateSpace | ct.TransferFunction, *,
                functional_hz: Sequence[float] = (1.0, 10.0),
                regen_hz: Sequence[float] = (50.0, 100.0), eps1: float = 0.04,
                limit: float = 0.2) -> RunMetrics:
    """Summarise a closed-loop record: error, feedback, regenerative peak, domains, limit cycle.

    Parameters
    ----------
    result : ndcsim.Result
        A run of :func:`ndcsim.simulate` with a nonzero disturbance.
    plant : control.StateSpace or control.TransferFunction
        Linear model P for the measured feedback (``spectral_feedback_db``).
    functional_hz : sequence of two floats
        Band (Hz) over which the feedback is averaged (the paper's 10 Hz functional band).
    regen_hz : sequence of two floats
        Band (Hz) searched for the regenerative peak (the paper's octave 50-100 Hz).
    eps1 : float
        Upper edge of U1 (V), positive.
    limit : float
        Actuator limit (V), above `eps1`.

    Returns
    -------
    RunMetrics
        The summary; the limit cycle is looked for only in records of at least 8 s.

    Examples
    --------
    >>> import control as ct
    >>> from ndclab.nonlinear.architectures import LinearLoop
    >>> s = ct.tf('s')
    >>> P = 100 / (s + 100)
    >>> r = simulate(LinearLoop(3.0), P, duration_s=8.0, d_rms=0.01, rng=1)
    >>> m = run_metrics(r, P, functional_hz=(1, 5), regen_hz=(20, 40))
    >>> round(m.feedback_db), m.frac_u1, m.limit_cycle_checked, bool(np.isnan(m.limit_cycle_hz))
    (12, 1.0, True, True)
    """
    if not isinstance(result, Result):
        raise TypeError(f"result must be an ndcsim.Result, got {type(result).__name__}")
    f_lo, f_hi = _band("functional_hz", functional_hz)
    r_lo, r_hi = _band("regen_hz", regen_hz)
    if not (np.isfinite(eps1) and np.isfinite(limit) and 0 < eps1 < limit):
        raise ValueError(f"need 0 < {eps1=} < {limit=}")
    f, fb = spectral_feedback_db(result, plant)
    k_f, k_r = (f >= f_lo) & (f <= f_hi), (f >= r_lo) & (f <= r_hi)
    if not (np.any(k_f) and np.any(k_r)):
        raise ValueError(f"no 1 Hz bin in {functional_hz=} or {regen_hz=} of this record")
    i_pk = int(np.argmin(fb[k_r]))
    checked = result.u.size >= 8 * result.fs
    lc = result.limit_cycle() if checked else None
    au = np.abs(result.u)
    return RunMetrics(
        label=result.label, y_rms=float(np.std(result.y)), u_rms=float(np.std(result.u)),
        feedback_db=float(np.mean(fb[k_f])), peak_db=float(-fb[k_r][i_pk]),
        peak_hz=float(f[k_r][i_pk]), frac_u1=float(np.mean(au <= eps1)),
        frac_saturated=float(np.mean(au > limit)),
        limit_cycle_hz=float("nan") if lc is None else float(lc.frequency_hz),
        limit_cycle_checked=bool(checked), diverged=result.diverged)


def metrics_table(metrics: Mapping[tuple[str, object], RunMetrics]) -> str:
    """Format ``{(name, level): RunMetrics}`` as a text table, one row per run.

    Parameters
    ----------
    metrics : mapping
        ``{(name, level): RunMetrics}``, e.g. built from the dict of ``simulate_batch``.

    Returns
    -------
    str
        Two header lines and one line per run (at most 82 columns): level, name, y rms (mV),
        u rms (mV), the feedback (dB), the regenerative peak (dB, Hz), % in U1, % saturated,
        limit cycle.

    Examples
    --------
    >>> m = RunMetrics("x", 1e-3, 0.01, 20.0, -1.0, 80.0, 1.0, 0.0, float("nan"), True, False)
    >>> print(metrics_table({("GDNDC", 1): m}))
    level  design    y rms   u rms  feedback       peak dB   in U1    sat  limit
                      (mV)    (mV)      (dB)         at Hz     (%)    (%)  cycle
      1    GDNDC      1.00    10.0      20.0   -1.0 at  80   100.0    0.0  none
    """
    head = [("level", "design", "y rms", "u rms", "feedback", "peak dB", "in U1", "sat", "limit"),
            ("", "", "(mV)", "(mV)", "(dB)", "at Hz", "(%)", "(%)", "cycle")]
    lines = [f"{a:<6} {b:<7} {c:>7} {d:>7} {e:>9} {f:>13} {g:>7} {h:>6}  {i}"
             for a, b, c, d, e, f, g, h, i in head]
    for (name, lev), m in metrics.items():
        if not isinstance(m, RunMetrics):
            raise TypeError(f"metrics[{(name, lev)!r}] must be a RunMetrics, got {type(m)}")
        if m.diverged:
            lc = "diverged"
        elif not m.limit_cycle_checked:
            lc = "not checked"
        else:
            lc = "none" if np.isnan(m.limit_cycle_hz) else f"{m.limit_cycle_hz:.1f} Hz"
        lines.append(f"  {lev!s:<4} {name:<7} {1e3 * m.y_rms:7.2f} {1e3 * m.u_rms:7.1f}"
                     f" {m.feedback_db:9.1f} {m.peak_db:6.1f} at {m.peak_hz:3.0f}"
                     f" {100 * m.frac_u1:7.1f} {100 * m.frac_saturated:6.1f}  {lc}")
    return "\n".join(lines)


# ---------------------------------------------------------------- one-nonlinearity loops
@dataclass(frozen=True, eq=False)
class U3Only(Architecture):
    """The U3 NDC of §4.1.2 alone: TNDC3 on the saturation excess, no U1 NDC path.

    Embedded, like ``LinearLoop``, with inactive U1 channels (N1i = 0) so that its Teq has the
    shape of the NDC it is compared with and the same sectors apply.

    Attributes
    ----------
    C : control.StateSpace
        Linear (Nyquist-stable) compensator.
    u3 : U3NDC
        The saturation NDC (TNDC3, B3).
    limits_u1 : tuple of float
        Limits of the inactive U1 channels.
    """

    C: ct.StateSpace
    u3: U3NDC
    limits_u1: tuple[float, ...] = (0.0055,)
    kind: ClassVar[str] = "U3 NDC only"

    @property
    def paths(self) -> tuple[U1Path, ...]:
        """Inactive U1 paths: N1i = 0 with the limits ``limits_u1``."""
        return tuple(U1Path(_ZERO, lim) for lim in self.limits_u1)

    def __post_init__(self) -> None:
        object.__setattr__(self, "limits_u1", tuple(float(x) for x in self.limits_u1))
        self._validate()


def channel_loop(arch: Architecture, P: ct.StateSpace | ct.TransferFunction,
                 channels: Sequence[int], gains: Sequence[float] | None = None
                 ) -> ct.StateSpace:
    """SISO linear part G seen by one nonlinearity psi that drives the given channels.

    The channels of ``arch`` are [A, B11, ..., B1m, B3] (all with input u). One nonlinearity
    psi(u) replaces every channel in ``channels``; every other channel j is the linear gain
    ``gains[j]``. With the row r = [C P, N11, ..., N1m, -TNDC3] / (1 + TNDC3) of Teq,

        u = -G psi(u),    G = sum_{i in channels} r_i / (1 + sum_{j not in channels} k_j r_j),

    the convention y = G v, v = -psi(y) of ``absstab.circle_criterion`` and
    ``popov.popov_criterion``. Examples: ``channels=[0]`` with all other gains 1 gives
    C P / (1 + sum N1i) (the loop seen by the actuator while every path is linear); for
    ``U3Only`` and ``channels=[0, m+1]`` (A = B3 = sat, §5) it gives (C P - TNDC3)/(1 + TNDC3)
    of eq. (10).

    Parameters
    ----------
    arch : Architecture
        GDNDC, GINDC, PLR, PLRQC, LinearLoop or U3Only.
    P : control.StateSpace or control.TransferFunction
        SISO plant model.
    channels : sequence of int
        Distinct channel indices in 0..m+1 driven by the single nonlinearity (non-empty).
    gains : sequence of float or None
        Linear gains of all m+2 channels (the entries in ``channels`` are ignored); None: 1.

    Returns
    -------
    control.StateSpace
        G, SISO, minimal realization.

    Examples
    --------
    >>> import control as ct
    >>> from ndclab.nonlinear.ndcdesign import design_gdndc
    >>> s = ct.tf('s')
    >>> gd = design_gdndc(1 / (s + 1), 10.0, 1.0)  # N11 = 9: C / (1 + N11) = CAS = 1
    >>> round(float(channel_loop(gd, 1 / (s + 1), [0]).dcgain()), 6)
    1.0
    >>> round(float(channel_loop(gd, 1 / (s + 1), [0], gains=[1, 0, 1]).dcgain()), 6)  # C P
    10.0
    """
    if not isinstance(arch, Architecture):
        raise TypeError(f"arch must be an Architecture, got {type(arch).__name__}")
    n = arch.m + 2
    sel = np.asarray(channels, dtype=int).ravel()
    if sel.size == 0 or np.any((sel < 0) | (sel >= n)) or np.unique(sel).size != sel.size:
        raise ValueError(f"channels={list(channels)} must be distinct indices in 0..{n - 1}")
    k = np.ones(n) if gains is None else np.array(gains, dtype=float).ravel()
    if k.shape != (n,) or not np.all(np.isfinite(k)):
        raise ValueError(f"gains must be {n} finite numbers, got {gains!r}")
    on = np.zeros(n, dtype=bool)
    on[sel] = True
    # u (1 + TNDC3) = -[C P, N11.., -TNDC3] psi: TNDC3 enters the denominator with the
    # coefficient 1 - k3 when B3 is a fixed gain k3 (structurally, so that k3 = 1 removes it)
    T3 = arch.u3.TNDC3
    blocks = [arch.C * as_siso(P, "P")] + [p.N for p in arch.paths]
    num, den = _ZERO, _ONE + (1.0 if on[-1] else 1.0 - k[-1]) * T3
    if on[-1]:
        num = num - T3
    for i, blk in enumerate(blocks):
        if on[i]:
            num = num + blk
        elif k[i] != 0.0:
            den = den + k[i] * blk
    d_inf = float(minimal_realization(den).D[0, 0])
    if abs(d_inf) < 1e-12:
        raise ValueError(f"the denominator's feed-through is {d_inf} (ill-posed loop)")
    return minimal_realization(num * ct.feedback(_ONE, den - _ONE))


# ----------------------------------------------------------------- amplitude thresholds
@dataclass(frozen=True)
class BurstThreshold:
    """Smallest sinusoidal burst after which a loop does not return to rest (bisection).

    Attributes
    ----------
    f_hz : float
        Frequency of the burst, Hz.
    d_rest, d_escape : float
        Burst amplitudes (V, at the driver input) that bracket the threshold: after
        `d_rest` the loop returns to rest, after `d_escape` it does not.
    u_rest, u_escape : float
        Amplitude of u (max |u| over the last period of the burst) in those two runs: the
        threshold expressed as an amplitude of the controller output, V.
    u_final : float
        max |u| over the last `tail_s` of the `d_escape` run (the motion it ends in), V.
    f_final_hz : float
        Frequency of that motion from the zero crossings of u over the last second, Hz (nan
        when u has fewer than three crossings there).
    tail_s : float
        Length of the record end inspected for "rest", s.
    """

    f_hz: float
    d_rest: float
    d_escape: float
    u_rest: float
    u_escape: float
    u_final: float
    f_final_hz: float
    tail_s: float


def burst_threshold(arch: Architecture, plant: Plant, f_hz: float, *,
                    bracket: Sequence[float] = (0.01, 1.0), burst_s: float = 0.3,
                    duration_s: float = 2.0, fs: float = 5000.0, rest_tol: float = 1e-3,
                    n_iter: int = 14) -> BurstThreshold:
    """Bisect the amplitude of a sinusoidal driver-input burst that knocks a loop off rest.

    The loop starts at rest; the disturbance is ``a sin(2 pi f t)`` for ``burst_s`` and zero
    after. The run "returns to rest" when max |u| over the last 0.5 s is below ``rest_tol``.
    The bracket must rest at its low end and escape at its high end; between them the
    threshold is found by geometric bisection (assuming one crossing). The state at the end of
    the burst is one point of the state space: the threshold depends on the burst's frequency
    and length, and no single amplitude bounds the region of attraction.

    Parameters
    ----------
    arch : Architecture
        The compensator.
    plant : KernelMechanism, control.StateSpace or control.TransferFunction
        The plant, as in :func:`ndcsim.simulate`.
    f_hz : float
        Burst frequency, Hz (positive).
    bracket : sequence of two floats
        Burst amplitudes (V) (low: returns to rest, high: does not), 0 < low < high.
    burst_s, duration_s : float
        Burst length and record length (s), 0 < burst_s < duration_s - 1.
    fs : float
        Sample rate, Hz.
    rest_tol : float
        "At rest" threshold on max |u| over the last 0.5 s, V.
    n_iter : int
        Bisection steps (the bracket narrows by a factor (high/low)^(2^-n_iter)).

    Returns
    -------
    BurstThreshold
        The bracketing amplitudes, the u amplitudes at the end of the two bursts and the final
        motion of the escaping run.

    Examples
    --------
    >>> import control as ct
    >>> from ndclab.nonlinear.architectures import LinearLoop
    >>> s = ct.tf('s')
    >>> bt = burst_threshold(LinearLoop(2.0, B3=0.2), 50 / (s + 50) ** 2, 5.0,
    ...                      bracket=(0.01, 0.1), n_iter=2)  # stable for every gain: no escape
    Traceback (most recent call last):
    ...
    ValueError: the loop returns to rest after the largest burst of bracket=(0.01, 0.1)...
    """
    lo, hi = (float(x) for x in bracket)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ValueError(f"bracket={tuple(bracket)} must be (low, high) with 0 < low < high")
    if not (np.isfinite(f_hz) and f_hz > 0):
        raise ValueError(f"{f_hz=} must be positive")
    if not (0 < burst_s < duration_s - 1.0):
        raise ValueError(f"need 0 < {burst_s=} < {duration_s=} - 1 s")
    if not (np.isfinite(rest_tol) and rest_tol > 0) or int(n_iter) < 0:
        raise ValueError(f"{rest_tol=} must be positive and {n_iter=} non-negative")
    t = np.arange(int(round(duration_s * fs))) / fs
    in_last = (t >= burst_s - 1.0 / f_hz) & (t < burst_s)
    tail = t >= t[-1] - 0.5

    def trial(a: float) -> tuple[bool, float, float, np.ndarray]:
        d = np.where(t < burst_s, a * np.sin(2 * np.pi * f_hz * t), 0.0)
        r = simulate(arch, plant, d=d, fs=fs)
        u_end, u_fin = float(np.max(np.abs(r.u[in_last]))), float(np.max(np.abs(r.u[tail])))
        return (not r.diverged and u_fin < rest_tol), u_end, u_fin, r.u

    def frequency(u: np.ndarray) -> float:
        x = u[t >= t[-1] - 1.0]
        i = np.nonzero(np.signbit(x[:-1]) != np.signbit(x[1:]))[0]
        if i.size < 3:
            return float("nan")
        tc = (i + x[i] / (x[i] - x[i + 1])) / fs  # linear interpolation of each crossing
        return float((i.size - 1) / (2.0 * (tc[-1] - tc[0])))

    rest_lo, u_lo, _, _ = trial(lo)
    rest_hi, u_hi, fin_hi, u_rec = trial(hi)
    if not rest_lo:
        raise ValueError(f"the loop does not return to rest after the smallest burst of "
                         f"{bracket=}")
    if rest_hi:
        raise ValueError(f"the loop returns to rest after the largest burst of {bracket=}: "
                         "no threshold inside")
    for _ in range(int(n_iter)):
        mid = float(np.sqrt(lo * hi))
        ok, u_m, fin_m, rec = trial(mid)
        if ok:
            lo, u_lo = mid, u_m
        else:
            hi, u_hi, fin_hi, u_rec = mid, u_m, fin_m, rec
    return BurstThreshold(f_hz=float(f_hz), d_rest=lo, d_escape=hi, u_rest=u_lo,
                          u_escape=u_hi, u_final=fin_hi, f_final_hz=frequency(u_rec),
                          tail_s=0.5)
