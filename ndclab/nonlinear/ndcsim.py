"""Fast sampled closed-loop simulation of NDC architectures, with the spectra of its records.

The loop of ``nonlinear.architectures`` is run at ``fs`` (default 5 kHz) by a numba kernel:

* sensor y_k from the plant state; e_k = -y_k (regulation, zero reference);
* controller bank: C(z), N1i(z), TNDC3(z) discretised by **Tustin** (bilinear).  The linear
  parts are emulations of continuous compensators, and Tustin keeps stability, the DC gain and
  the frequency response within (w Ts)^2/12 of the continuous one (0.5 % in frequency at
  200 Hz, 5 kHz); ZOH of a compensator would add a Ts/2 delay (3.6 deg at 200 Hz);
* the algebraic loop u = v - sum_i D_i B1i(u) - D3 (u - B3(u)) created by the direct
  feed-through of the Tustin blocks is solved exactly: it is piecewise linear in u, and
  well-posed (unique root) when every segment slope is positive, which is checked;
* driver input a_k = B3(u_k) + d_k: the software limit (+-0.2 V) then the zero-mean Gaussian
  disturbance at the driver input (paper §6.1), held for one sample (ZOH) and applied to the
  plant.  A linear ``control.StateSpace`` plant is discretised exactly by ZOH.

Sample rate: 5 kHz is 25x the highest compensator poles (200 Hz pole pair, the two-octave lead
centred at 100 Hz reaches 200 Hz), 125x the 40 Hz crossover, and leaves headroom above the
gain-stabilised plant modes; the Nyquist frequency (2.5 kHz) is above every mode that the
loop shape relies on.  Runs never produce NaN/inf: a run whose |u| or |y| exceeds ``blowup``
is stopped, the rest of its record is held at zero and it is flagged ``diverged``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Union

import control as ct
import numpy as np
import scipy.signal as sps
from numpy.typing import ArrayLike

from ndclab import validate
from ndclab.nonlinear import _ndc_kernel as K
from ndclab.nonlinear import mechanism_kernel as MK
from ndclab.nonlinear.architectures import Architecture, as_siso
from ndclab.nonlinear.limitcycle import LimitCycle, detect_limit_cycle
from ndclab.nonlinear.lti import freqresp_siso, sparse_realization
from ndclab.rig.style import styled

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = [
    "Bank",
    "Result",
    "discretize_bank",
    "simulate",
    "simulate_batch",
    "spectral_feedback_db",
]

#: a plant of the loop: the nonlinear mechanism kernel or a strictly proper linear model
Plant = Union[MK.KernelMechanism, ct.StateSpace, ct.TransferFunction]


@dataclass(frozen=True, eq=False)
class Bank:
    """Discretised controller bank [C, N11, ..., N1m, TNDC3] as one flat state vector.

    Each block is Tustin-discretised and brought to a sparse similar form
    (``ndclab.nonlinear.lti.sparse_realization``: real modal, else real Schur); the N states of all
    blocks are stacked, block i owning states ``offsets[i]:offsets[i + 1]``.  The kernel's
    update is x <- A x + B inp[blk], and the state part of the controller pre-output is
    ``Cv @ x`` (v = D[0] e + Cv x).

    Attributes
    ----------
    A : numpy.ndarray
        Block-diagonal state matrix, (N, N).
    band : numpy.ndarray
        Sub-, main and super-diagonal of A, (N, 3); used when ``banded`` (every block modal).
    banded : bool
        True when A is tridiagonal (all blocks in real modal form).
    cols : numpy.ndarray
        Column range [start, stop) of the nonzeros of each row of A, (N, 2).
    B : numpy.ndarray
        Input vector, (N,); state r is driven by block ``blk[r]``'s input.
    Cv : numpy.ndarray
        Output weights toward v, (N,): +C of C(s), -C of the NDC blocks.
    D : numpy.ndarray
        Direct feed-through of each block, (nb,).
    n, offsets, blk : numpy.ndarray
        Block orders (nb,), state offsets (nb + 1,), owning block of each state (N,).
    limits : numpy.ndarray
        [u11, ..., u1m, B3].
    breakpoints : numpy.ndarray
        Sorted +-limits, the kinks of the algebraic-loop function h(u) (u = h^-1(v)).
    h_at_breakpoints : numpy.ndarray
        h at the breakpoints (increasing when the loop is well posed).
    outer_slope : float
        Slope of h beyond every limit, 1 + D[-1].
    Ts : float
        Sample period, s.
    """

    A: np.ndarray
    band: np.ndarray
    banded: bool
    cols: np.ndarray
    B: np.ndarray
    Cv: np.ndarray
    D: np.ndarray
    n: np.ndarray
    offsets: np.ndarray
    blk: np.ndarray
    limits: np.ndarray
    breakpoints: np.ndarray
    h_at_breakpoints: np.ndarray
    outer_slope: float
    Ts: float


def tustin_blocks(arch: Architecture, Ts: float) -> list[ct.StateSpace]:
    """Return the linear parts [C, N11..N1m, TNDC3] of `arch` discretised by Tustin at `Ts` s.

    Parameters
    ----------
    arch : Architecture
        The compensator.
    Ts : float
        Sample period, s; static blocks (no states) are kept as they are.

    Returns
    -------
    list of control.StateSpace
        The m+2 discrete-time (or static) blocks, python-control's own realisations.
    """
    return [ct.c2d(b, Ts, "tustin") if b.nstates else b for b in arch.blocks()]


def discretize_bank(arch: Architecture, fs: float, gains: ArrayLike | None = None) -> Bank:
    """Tustin-discretise the linear parts of ``arch`` and check well-posedness.

    Parameters
    ----------
    arch : Architecture
        The compensator (GDNDC, GINDC, PLR, PLRQC or LinearLoop).
    fs : float
        Sample rate, Hz, positive.
    gains : array_like or None
        Channel gains [k0, k1..km, k3], shape (m+2,), used in the well-posedness check of
        the algebraic loop (None: ones, the true nonlinearities).

    Returns
    -------
    Bank
        The stacked sparse realisation of [C, N11..N1m, TNDC3] and the algebraic-loop data.
    """
    kg = channel_gains(arch, gains)
    validate.real(fs, "fs", ">0")
    Ts = 1.0 / fs
    blocks = tustin_blocks(arch, Ts)
    n = np.array([b.nstates for b in blocks], dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(n)]).astype(np.int64)
    N = int(offsets[-1])
    A, B, Cv = np.zeros((N, N)), np.zeros(N), np.zeros(N)
    D = np.array([float(b.D[0, 0]) for b in blocks])
    blk = np.repeat(np.arange(len(blocks)), n).astype(np.int64)
    for i, b in enumerate(blocks):
        Ai, Bi, Ci = sparse_realization(np.asarray(b.A), np.asarray(b.B)[:, 0],
                                        np.asarray(b.C)[0])
        sl = slice(offsets[i], offsets[i + 1])
        A[sl, sl], B[sl], Cv[sl] = Ai, Bi, (Ci if i == 0 else -Ci)
    cols = np.zeros((N, 2), dtype=np.int64)
    for r in range(N):
        nz = np.flatnonzero(A[r])
        cols[r] = (nz[0], nz[-1] + 1) if nz.size else (0, 0)
    rows, cc = np.nonzero(A)
    banded = bool(rows.size == 0 or np.max(np.abs(rows - cc)) <= 1)
    band = np.zeros((N, 3))
    for r in range(N):
        band[r] = [A[r, r - 1] if r else 0.0, A[r, r], A[r, r + 1] if r + 1 < N else 0.0]
    lims = arch.limits.astype(float)
    bp = np.sort(np.concatenate([-lims, lims]))
    hb = _h(bp, D, lims, kg)
    _check_well_posed(bp, hb, 1.0 + float(D[-1]))
    return Bank(A, band, banded, cols, B, Cv, D, n, offsets, blk, lims, bp, hb,
                1.0 + float(D[-1]), Ts)


def _h(u: np.ndarray, D, lims, kg) -> np.ndarray:
    """h(u) = u + sum_i D_i k_i sat_i(u) + D3 (u - k3 sat3(u)): the loop reads u = h^-1(v)."""
    u = np.asarray(u, dtype=float)[:, None]
    sat = np.clip(u, -lims, lims)
    return (u[:, 0] + sat[:, :-1] @ (D[1:-1] * kg[1:-1])
            + D[-1] * (u[:, 0] - kg[-1] * sat[:, -1]))


def _check_well_posed(bp: np.ndarray, hb: np.ndarray, outer_slope: float) -> None:
    """Every slope of the piecewise-linear h (between and beyond its kinks) must be positive."""
    wide = np.diff(bp) > 0
    mids = ((bp[:-1] + bp[1:]) / 2)[wide]
    slopes = (np.diff(hb)[wide] / np.diff(bp)[wide])
    for u, slope in [(bp[-1] + 1.0, outer_slope), *zip(mids, slopes, strict=True)]:
        if slope <= 1e-12:
            raise ValueError(f"algebraic loop ill-posed: slope {slope:.3g} at |u| = {abs(u):.3g}"
                             " (direct feed-through of N1i/TNDC3 too negative)")


@dataclass(frozen=True, eq=False)
class Result:
    """Record of one closed-loop run.

    Attributes
    ----------
    y : numpy.ndarray
        Sensor signal, (n_steps,).
    u : numpy.ndarray
        Controller output (before the actuator limit), (n_steps,).
    b : numpy.ndarray
        NDC nonlinearity outputs [B11(u), ..., B1m(u), B3(u)], (m+1, n_steps).
    d : numpy.ndarray
        Disturbance at the driver input, (n_steps,).
    fs : float
        Sample rate, Hz.
    label : str
        Architecture and level.
    diverged_at : int
        First sample at which |u| or |y| exceeded ``blowup`` (record zero from there), or -1.
    meta : dict
        Run settings (``Ts``).
    """

    y: np.ndarray
    u: np.ndarray
    b: np.ndarray
    d: np.ndarray
    fs: float
    label: str = ""
    diverged_at: int = -1
    meta: dict = field(default_factory=dict)

    @property
    def diverged(self) -> bool:
        """True when the run was stopped as unstable."""
        return self.diverged_at >= 0

    @property
    def t(self) -> np.ndarray:
        """Time vector, s."""
        return np.arange(self.y.size) / self.fs

    def spectrum(self, signal: str = "y", resolution_hz: float = 1.0) -> tuple[np.ndarray,
                                                                              np.ndarray]:
        """Welch power spectral density (frequency Hz, PSD unit^2/Hz) of ``y``, ``u`` or ``d``.

        Parameters
        ----------
        signal : str
            ``"y"`` (sensor), ``"u"`` (controller output) or ``"d"`` (disturbance).
        resolution_hz : float
            Bin width, Hz: segments of ``fs / resolution_hz`` samples (at most the record).

        Returns
        -------
        f_hz, psd : numpy.ndarray
            Frequencies (Hz, from 0) and the one-sided PSD (unit^2/Hz), same length.
        """
        if not isinstance(signal, str):
            raise TypeError(f"{signal=} must be 'y', 'u' or 'd'")
        x = {"y": self.y, "u": self.u, "d": self.d}.get(signal)
        if x is None:
            raise ValueError(f"{signal=} must be 'y', 'u' or 'd'")
        validate.real(resolution_hz, "resolution_hz", ">0")
        nper = min(x.size, int(round(self.fs / resolution_hz)))
        return sps.welch(x, fs=self.fs, nperseg=nper, detrend="constant")

    def limit_cycle(self, **kw: Any) -> LimitCycle | None:
        """Run :func:`~ndclab.nonlinear.limitcycle.detect_limit_cycle` on the sensor signal.

        Parameters
        ----------
        **kw
            Detection settings passed to ``detect_limit_cycle`` (``n_segments``,
            ``resolution_hz``, ``min_concentration``, ``min_amplitude``).

        Returns
        -------
        LimitCycle or None
            The detected oscillation; None when there is none or the run diverged.
        """
        return None if self.diverged else detect_limit_cycle(self.y, self.fs, **kw)

    @styled
    def plot_spectrum(self, ax: Axes | None = None, signal: str = "y", **kw: Any) -> Axes:
        """Plot the PSD in dB on ``ax`` (log frequency axis); returns the Axes.

        Parameters
        ----------
        ax : matplotlib.axes.Axes or None
            Axes to draw on; None draws on the current axes (``plt.gca()``).
        signal : str
            ``"y"``, ``"u"`` or ``"d"`` (see :meth:`spectrum`, 1 Hz bins).
        **kw
            Passed to ``ax.semilogx``.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        import matplotlib.pyplot as plt

        ax = plt.gca() if ax is None else ax
        f, p = self.spectrum(signal)
        ax.semilogx(f[1:], 10 * np.log10(np.maximum(p[1:], 1e-300)), label=self.label, **kw)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel(f"PSD of {signal} (dB/Hz)")
        return ax

    @styled
    def plot(self, ax: Axes | None = None, **kw: Any) -> Axes:
        """Plot the sensor signal against time on ``ax``; returns the Axes.

        Parameters
        ----------
        ax : matplotlib.axes.Axes or None
            Axes to draw on; None draws on the current axes (``plt.gca()``).
        **kw
            Passed to ``ax.plot``.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        import matplotlib.pyplot as plt

        ax = plt.gca() if ax is None else ax
        ax.plot(self.t, self.y, label=self.label, **kw)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("sensor")
        return ax


def zoh_plant(plant: ct.StateSpace | ct.TransferFunction,
              Ts: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Discretise a strictly proper linear SISO plant exactly by ZOH at period `Ts` s.

    Parameters
    ----------
    plant : control.StateSpace or control.TransferFunction
        Continuous-time SISO plant with D = 0.
    Ts : float
        Sample period, s.

    Returns
    -------
    Ap, Bp, Cp : numpy.ndarray
        Discrete state matrix (n, n) (C-contiguous), input vector (n,) and output vector (n,).
    """
    P = as_siso(plant, "plant")
    if abs(float(P.D[0, 0])) > 0:
        raise ValueError(f"plant must be strictly proper, got D={float(P.D[0, 0])}")
    Pd = ct.c2d(P, Ts, "zoh")
    return np.ascontiguousarray(Pd.A), Pd.B[:, 0].copy(), Pd.C[0].copy()


def _disturbance(n: int, d_rms: float, rng, d) -> np.ndarray:
    if d is not None:
        d = validate.array(d, "d", finite=False, min_size=1)
        if d.shape != (n,):
            raise ValueError(f"d has shape {d.shape}, expected ({n},)")
        if not np.all(np.isfinite(d)):
            raise ValueError("d must be finite")
        return d.copy()
    if validate.real(d_rms, "d_rms") < 0:
        raise ValueError(f"{d_rms=} must be non-negative")
    if d_rms == 0:
        return np.zeros(n)
    return d_rms * rng.standard_normal(n)


def _generator(rng: np.random.Generator | int | None) -> np.random.Generator:
    if isinstance(rng, np.random.Generator):
        return rng
    try:
        return np.random.default_rng(rng)
    except (TypeError, ValueError):
        raise TypeError(f"{rng=} must be a numpy Generator, a seed or None") from None


def channel_gains(arch: Architecture, gains: ArrayLike | None) -> np.ndarray:
    """Validate the channel gains [k0, k1..km, k3] of `arch` (None: ones).

    Parameters
    ----------
    arch : Architecture
        The compensator, for its number m of U1 paths.
    gains : array_like or None
        Scale factors of [A, B11..B1m, B3], shape (m+2,); None gives ones.

    Returns
    -------
    numpy.ndarray
        The gains as floats, shape (m+2,).
    """
    if not isinstance(arch, Architecture):
        raise TypeError(f"arch={arch!r} must be an Architecture (GDNDC, GINDC, PLR, PLRQC or "
                        "LinearLoop)")
    if gains is None:
        return np.ones(arch.m + 2)
    g = validate.array(gains, "gains")
    if g.shape != (arch.m + 2,):
        raise ValueError(f"gains has shape {g.shape}, expected ({arch.m + 2},)")
    return g


def simulate(arch: Architecture, plant: Plant, *, duration_s: float = 8.0, fs: float = 5000.0,
             d_rms: float = 0.0, rng: np.random.Generator | int | None = None,
             d: ArrayLike | None = None, gains: ArrayLike | None = None,
             blowup: float = 1e6, label: str | None = None) -> Result:
    """Simulate the sampled closed loop of ``arch`` around ``plant``.

    Parameters
    ----------
    arch : GDNDC, GINDC, PLR, PLRQC or LinearLoop
        The compensator.
    plant : KernelMechanism, control.StateSpace or control.TransferFunction
        The nonlinear voice-coil mechanism (its own kernel, drive clipped at its limit), or a
        strictly proper continuous linear plant (discretised by ZOH).
    duration_s, fs : float
        Record length (s) and sample rate (Hz).
    d_rms : float
        RMS of the Gaussian driver-input disturbance (ignored when ``d`` is given); the paper's
        levels 0-4 are ``ndclab.obrien2019.disturbance_rms(level, fs)``.
    rng : numpy.random.Generator or int, optional
        Random source for the disturbance.
    d : array_like, optional
        Explicit disturbance sequence, (n_steps,); its length overrides ``duration_s``.
    gains : array_like, optional
        Scale factors [k0, k1..km, k3] of [A, B11..B1m, B3] (ones = the true nonlinearities);
        with very large limits the loop is then the linear loop of Teq under diag(k).
    blowup : float
        Divergence threshold on |u| and |y|.
    label : str, optional
        Label of the result (default: the architecture kind).

    Returns
    -------
    Result
        The records y, u, the NDC nonlinearity outputs and d, with the divergence flag.

    Examples
    --------
    >>> import control as ct
    >>> from ndclab.nonlinear.architectures import LinearLoop
    >>> s = ct.tf('s')
    >>> r = simulate(LinearLoop(2.0), 100 / (s + 100), duration_s=0.2, d_rms=0.01, rng=1)
    >>> r.y.shape, r.diverged
    ((1000,), False)
    """
    validate.real(duration_s, "duration_s", ">0")
    validate.real(blowup, "blowup", ">0")
    if label is not None and not isinstance(label, str):
        raise TypeError(f"{label=} must be a str or None")
    kg = channel_gains(arch, gains)
    bank = discretize_bank(arch, fs, kg)
    n = int(round(duration_s * fs)) if d is None else int(np.size(d))
    if d is None and n < 1:
        raise ValueError(f"{duration_s=} is shorter than one sample at {fs=}")
    dist = _disturbance(n, d_rms, _generator(rng), d)
    y, u = np.zeros(n), np.zeros(n)
    b = np.zeros((arch.m + 1, n))
    args = (bank.A, bank.band, bank.banded, bank.cols, bank.B, bank.Cv, bank.D, bank.blk,
            np.zeros(bank.B.size), bank.limits, kg, bank.breakpoints, bank.h_at_breakpoints,
            bank.outer_slope)
    if isinstance(plant, MK.KernelMechanism):
        p = plant.params_array(bank.Ts)
        k = K.run_mech(*args, p, plant.initial_state(), dist, blowup, y, u, b)
    else:
        Ap, Bp, Cp = zoh_plant(plant, bank.Ts)
        k = K.run_linear(*args, Ap, Bp, Cp, np.zeros(Bp.size), dist, blowup, y, u, b)
    lab = arch.kind if label is None else label
    return Result(y, u, b, dist, float(fs), lab, int(k), {"Ts": bank.Ts})


def simulate_batch(archs: Mapping[str, Architecture], plant: Plant, *,
                   levels: Sequence[float] | Mapping[object, float] = (0.001,),
                   rng: np.random.Generator | int | None = None,
                   **kw: Any) -> dict[tuple[str, object], Result]:
    """Simulate several architectures at several disturbance levels with common noise.

    ``levels`` are disturbance RMS values (V), or a mapping ``{key: rms}`` (e.g. the paper's
    levels, ``ndclab.obrien2019.disturbance_levels((0, 1, 4))``).  Every architecture sees the
    same disturbance sequence at a given level (paired comparison).  Returns
    ``{(name, key): Result}``; other keywords go to :func:`simulate`.

    Parameters
    ----------
    archs : mapping of str to Architecture
        Compensators by name.
    plant : KernelMechanism, control.StateSpace or control.TransferFunction
        The plant, as in :func:`simulate`.
    levels : sequence of float or mapping
        Disturbance RMS values (V), each its own key, or ``{key: rms}``.
    rng : numpy.random.Generator or int or None
        Random source; the levels draw their sequences from it in turn.
    **kw
        Passed to :func:`simulate` (``duration_s`` and ``fs`` also set the record length).

    Returns
    -------
    dict
        ``{(name, key): Result}``, labelled ``"name @ key"``.
    """
    if not isinstance(archs, Mapping) or not archs:
        raise (ValueError if isinstance(archs, Mapping) else TypeError)(
            f"archs={archs!r} must be a non-empty mapping of names to Architectures")
    for name, arch in archs.items():
        if not isinstance(arch, Architecture):
            raise TypeError(f"archs[{name!r}]={arch!r} must be an Architecture")
    if isinstance(levels, (str, bytes)) or not hasattr(levels, "__iter__"):
        raise TypeError(f"levels={levels!r} must be a sequence or a mapping of RMS values")
    rng = _generator(rng)
    table = dict(levels) if isinstance(levels, Mapping) else {lev: lev for lev in levels}
    if not table:
        raise ValueError(f"levels={levels!r} must not be empty")
    for key, rms in table.items():
        if validate.real(rms, f"levels[{key!r}]") < 0:
            raise ValueError(f"levels[{key!r}]={rms!r} must be non-negative")
    fs = validate.real(kw.get("fs", 5000.0), "fs", ">0")
    n = int(round(validate.real(kw.get("duration_s", 8.0), "duration_s", ">0") * fs))
    out = {}
    for key, rms in table.items():
        d = _disturbance(n, float(rms), rng, None)
        for name, arch in archs.items():
            out[(name, key)] = simulate(arch, plant, d=d, label=f"{name} @ {key}", **kw)
    return out


def spectral_feedback_db(result: Result, plant: ct.StateSpace | ct.TransferFunction,
                         resolution_hz: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Measured feedback 10 log10(|P(jw)|^2 S_dd / S_yy) of a closed-loop run, dB per bin.

    ``|P|^2 S_dd`` is the sensor spectrum the same disturbance would give in open loop through
    the linear model ``plant``; the ratio estimates |1 + T(jw)|^2 from the run (the loop's
    attenuation of the disturbance, positive dB = feedback, negative = regeneration).  Both
    spectra are Welch estimates of the same record (``Result.spectrum``, ``resolution_hz``).

    Parameters
    ----------
    result : Result
        A run with a nonzero disturbance (from :func:`simulate`).
    plant : control.StateSpace or control.TransferFunction
        Linear SISO model P of the plant, for the open-loop sensor spectrum.
    resolution_hz : float
        Welch bin width, Hz.

    Returns
    -------
    f_hz, feedback_db : numpy.ndarray
        Frequencies (Hz, the zero bin dropped) and the feedback in dB.

    Examples
    --------
    >>> import control as ct
    >>> from ndclab.nonlinear.architectures import LinearLoop
    >>> s = ct.tf('s')
    >>> P = 100 / (s + 100)
    >>> r = simulate(LinearLoop(3.0), P, duration_s=20.0, d_rms=0.01, rng=1)
    >>> f, fb = spectral_feedback_db(r, P)
    >>> round(float(np.mean(fb[(f >= 1) & (f <= 5)])))  # 20 log10(1 + 3) = 12.04
    12
    """
    if not isinstance(result, Result):
        raise TypeError(f"result must be a Result, got {type(result)}")
    P = as_siso(plant, "plant")
    validate.real(resolution_hz, "resolution_hz", ">0")
    f, syy = result.spectrum("y", resolution_hz)
    _, sdd = result.spectrum("d", resolution_hz)
    f, syy, sdd = f[1:], syy[1:], sdd[1:]
    if not np.all(syy > 0) or not np.all(sdd > 0):
        raise ValueError("the run must have a nonzero disturbance and sensor signal")
    pw = np.abs(freqresp_siso(P, 2j * np.pi * f)) ** 2
    return f, 10 * np.log10(pw * sdd / syy)
