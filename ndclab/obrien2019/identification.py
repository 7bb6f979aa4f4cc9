"""White-noise identification of the surrogate mechanism: eps1, U1 models, Fig. 7 shapes."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import control
import numpy as np

from ndclab import validate
from ndclab.obrien2019.voicecoil import Mechanism, as_generator, simulate_open_loop

if TYPE_CHECKING:
    from ndclab.linear.frf import FrfEstimate

__all__ = [
    "identify_at_rms",
    "choose_eps1",
    "DiminishingModels",
    "fit_diminishing_models",
    "ModulusShape",
    "modulus_shape",
]


def identify_at_rms(mech: Mechanism, rms_v: float, *, rng: np.random.Generator | int,
                    fs: float = 5000.0, duration_s: float = 8.0, nperseg: int | None = None,
                    saturate: bool = False) -> FrfEstimate:
    """Open-loop white-noise identification of `mech` at drive level `rms_v` (Vrms), as Fig. 7.

    A zero-mean Gaussian drive (independent samples, rms `rms_v`, held over each period) is
    applied from rest; the H1 estimate comes from ``ndclab.linear.frf.estimate_frf``. The paper
    identified up to 0.6 Vrms, three times the 0.2 V limit, which §6.1 says is "set in
    software" on the control signal: the test signal did not pass through it. The saturation is
    therefore removed unless ``saturate=True``.

    Parameters
    ----------
    mech : ndclab.obrien2019.voicecoil.Mechanism
        The mechanism, driven from rest.
    rms_v : float
        Drive rms (V), positive.
    rng : numpy.random.Generator or int
        Random source (an int is a seed).
    fs : float
        Sample rate (Hz), 5 kHz by default (the rate of :mod:`ndclab.nonlinear.ndcsim`).
    duration_s : float
        Record length (s).
    nperseg : int, optional
        Welch segment; default ``fs/2`` samples (2 Hz resolution).
    saturate : bool
        Keep the ``u_limit_v`` saturation in the identification path.

    Returns
    -------
    ndclab.linear.frf.FrfEstimate
        H1 estimate drive (V) -> sensor (V) with its coherence, on the Welch grid
        (single-output, ``H.shape == (n_freq,)``).

    Examples
    --------
    >>> from ndclab.obrien2019.voicecoil import surrogate_plant
    >>> est = identify_at_rms(Mechanism(), 0.5, rng=1, duration_s=2.0)
    >>> i = np.argmin(abs(est.freq_hz - 20.0))
    >>> P20 = abs(surrogate_plant()(2j * np.pi * est.freq_hz[i]))
    >>> bool(abs(20 * np.log10(abs(est.H[i]) / P20)) < 1.5)
    True
    """
    from ndclab.linear.frf import estimate_frf

    if not isinstance(mech, Mechanism):
        raise TypeError(f"mech must be a Mechanism, got {type(mech).__name__}")
    validate.real(rms_v, "rms_v", ">0")
    validate.real(fs, "fs", ">0")
    validate.real(duration_s, "duration_s", ">0")
    if nperseg is not None:
        validate.integer(nperseg, "nperseg")
    validate.flag(saturate, "saturate")
    gen = as_generator(rng)
    n = int(round(duration_s * fs))
    if n < 16:
        raise ValueError(f"{duration_s=} at {fs=} gives {n} samples; need at least 16")
    seg = min(n, int(round(fs / 2))) if nperseg is None else int(nperseg)
    m = mech if saturate else replace(mech, u_limit_v=np.inf)
    u = float(rms_v) * gen.standard_normal(n)
    y = simulate_open_loop(m, u, fs)
    return estimate_frf(u, y, fs, nperseg=seg)


def _band_db(est, f_band) -> float:
    k = (est.freq_hz >= f_band[0]) & (est.freq_hz <= f_band[1])
    return float(np.mean(20.0 * np.log10(np.abs(est.H[k]))))


def _check_band(f_band, name: str = "f_band") -> tuple[float, float]:
    if not isinstance(f_band, tuple | list | np.ndarray) or not all(
            isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool)
            for v in f_band):
        raise TypeError(f"{name}={f_band!r} must be a pair (f_lo, f_hi) of real numbers")
    if len(f_band) != 2 or not (0 < f_band[0] < f_band[1] < np.inf):  # NaN fails too
        raise ValueError(f"{name}={f_band!r} must be (f_lo, f_hi) with 0 < f_lo < f_hi")
    return float(f_band[0]), float(f_band[1])


def choose_eps1(mech: Mechanism, *, rng: np.random.Generator | int, tol_db: float = 6.0,
                rms_grid: Sequence[float] = (0.01, 0.02, 0.05, 0.1, 0.2),
                ref_rms: float = 0.5, f_band: tuple[float, float] = (5.0, 50.0),
                fs: float = 5000.0, duration_s: float = 8.0) -> float:
    """Width eps1 of U1: the drive rms at which the identified modulus recovers to `tol_db`.

    The mean dB modulus over `f_band` (the control band) is measured at each rms of `rms_grid`
    and at the mid-range `ref_rms`; eps1 is where the deficit crosses `tol_db`, interpolated
    linearly in (log rms, dB). With the defaults this gives
    :data:`~ndclab.obrien2019.voicecoil.DEFAULT_EPS1_V`.

    Parameters
    ----------
    mech : ndclab.obrien2019.voicecoil.Mechanism
        The mechanism to identify.
    rng : numpy.random.Generator or int
        Random source (an int is a seed); the records are drawn from it in turn.
    tol_db : float
        Deficit (dB) against the mid-range modulus that marks the edge of U1, positive.
    rms_grid : sequence of float
        Drive rms values (V) to identify at, at least two, positive (sorted before use); the
        deficit must cross `tol_db` between two of them.
    ref_rms : float
        Mid-range drive rms (V) of the reference identification.
    f_band : tuple of float
        ``(f_lo, f_hi)`` (Hz), ``0 < f_lo < f_hi``: the band of the mean dB modulus.
    fs : float
        Sample rate (Hz) of each identification.
    duration_s : float
        Record length (s) of each identification.

    Returns
    -------
    float
        eps1 (V), the interpolated crossing (the largest one if the deficit crosses twice).

    Raises
    ------
    ValueError
        If the deficit never falls through `tol_db` on `rms_grid`.

    Examples
    --------
    >>> e = choose_eps1(Mechanism(), rng=0, rms_grid=(0.02, 0.05, 0.1), duration_s=4.0)
    >>> bool(0.03 < e < 0.06)
    True
    """
    validate.real(tol_db, "tol_db", ">0")
    validate.real(ref_rms, "ref_rms", ">0")
    grid = np.sort(validate.array(rms_grid, "rms_grid"))
    if grid.ndim != 1 or grid.size < 2 or np.any(~(grid > 0)):
        raise ValueError(f"{rms_grid=} must hold at least two positive rms values (1-D)")
    band = _check_band(f_band)
    gen = as_generator(rng)
    ref = _band_db(identify_at_rms(mech, ref_rms, rng=gen, fs=fs, duration_s=duration_s), band)
    deficit = np.array([ref - _band_db(identify_at_rms(mech, r, rng=gen, fs=fs,
                                                       duration_s=duration_s), band)
                        for r in grid])
    idx = np.nonzero((deficit[:-1] > tol_db) & (deficit[1:] <= tol_db))[0]
    if idx.size == 0:
        raise ValueError(f"deficit {np.round(deficit, 2)} dB never crosses {tol_db=} "
                         f"on {rms_grid=}")
    i = int(idx[-1])
    t = (deficit[i] - tol_db) / (deficit[i] - deficit[i + 1])
    return float(np.exp(np.log(grid[i]) + t * np.log(grid[i + 1] / grid[i])))


@dataclass(frozen=True, eq=False)
class DiminishingModels:
    """U1 plant models P1..Pm of diminishing low-frequency modulus (for PLR, §4.3 and §6.7).

    Each Pi is ``g_i * P`` (P the linear model), g_i fitted in the least-squares sense to the
    log modulus of a white-noise identification at ``rms_v[i]`` over ``f_band``: the paper
    reports that in this range "the imperfections of the plant primarily affect a gain shift"
    (§6.5). Residuals are kept so that the fit quality can be checked. ``ndclab.linear.frf.fit_tf``
    (a polynomial Sanathanan-Koerner fit) is not used: a 9-pole polynomial fit of noisy,
    nonlinear data is ill-conditioned, and a gain-shifted P keeps the N1i of PLR simple.

    Attributes
    ----------
    rms_v : tuple of float
        Identification levels, decreasing.
    gain_db : tuple of float
        Fitted 20 log10 g_i (decreasing).
    residual_db : tuple of float
        RMS dB misfit over the band of each fit.
    models : tuple of control.StateSpace
        ``g_i * P``.
    estimates : tuple of FrfEstimate
        The identifications (usable directly as frequency-response data).
    f_band : tuple of float
        ``(f_lo, f_hi)`` (Hz), the band of the fits.
    """

    rms_v: tuple[float, ...]
    gain_db: tuple[float, ...]
    residual_db: tuple[float, ...]
    models: tuple[control.StateSpace, ...]
    estimates: tuple[FrfEstimate, ...]
    f_band: tuple[float, float]


def fit_diminishing_models(mech: Mechanism, *, rng: np.random.Generator | int,
                           rms_v: Sequence[float] = (0.2, 0.1, 0.05, 0.02),
                           f_band: tuple[float, float] = (5.0, 50.0), fs: float = 5000.0,
                           duration_s: float = 8.0) -> DiminishingModels:
    """Identify `mech` at each of `rms_v` and fit gain-shifted copies of P.

    See :class:`DiminishingModels`; P is ``mech.linear_plant()``.

    Parameters
    ----------
    mech : ndclab.obrien2019.voicecoil.Mechanism
        The mechanism to identify.
    rng : numpy.random.Generator or int
        Random source (an int is a seed); the records are drawn from it in turn.
    rms_v : sequence of float
        Drive rms values (V) of the identifications, positive and strictly decreasing.
    f_band : tuple of float
        ``(f_lo, f_hi)`` (Hz), ``0 < f_lo < f_hi``: the band of the fit (the control band).
    fs : float
        Sample rate (Hz) of each identification.
    duration_s : float
        Record length (s) of each identification.

    Returns
    -------
    DiminishingModels
        One model, gain, residual and estimate per level of `rms_v`.

    Examples
    --------
    >>> dm = fit_diminishing_models(Mechanism(), rng=0, rms_v=(0.1, 0.02), duration_s=2.0)
    >>> dm.gain_db[0] > dm.gain_db[1], len(dm.models)
    (True, 2)
    """
    if not isinstance(mech, Mechanism):
        raise TypeError(f"mech must be a Mechanism, got {type(mech).__name__}")
    arr = validate.array(rms_v, "rms_v")
    if arr.ndim != 1 or arr.size == 0 or np.any(~(arr > 0)):
        raise ValueError(f"{rms_v=} must be positive rms values (1-D, not empty)")
    levels = tuple(float(r) for r in arr)
    if any(a <= b for a, b in zip(levels[:-1], levels[1:], strict=False)):
        raise ValueError(f"{rms_v=} must be strictly decreasing")
    band = _check_band(f_band)
    gen = as_generator(rng)
    P = mech.linear_plant()
    gains, res, models, ests = [], [], [], []
    for r in levels:
        est = identify_at_rms(mech, r, rng=gen, fs=fs, duration_s=duration_s)
        k = (est.freq_hz >= band[0]) & (est.freq_hz <= band[1])
        err = 20 * np.log10(np.abs(est.H[k])) - 20 * np.log10(
            np.abs(np.asarray(P(2j * np.pi * est.freq_hz[k])).ravel()))
        g = float(np.mean(err))
        gains.append(g)
        res.append(float(np.sqrt(np.mean((err - g) ** 2))))
        models.append(P * (10 ** (g / 20)))
        ests.append(est)
    return DiminishingModels(levels, tuple(gains), tuple(res), tuple(models), tuple(ests), band)


# ----------------------------------------------------------------------------- Fig. 7 shapes
@dataclass(frozen=True)
class ModulusShape:
    """Shape measures of one identified modulus against a reference (the §6.5 / Fig. 7 claims).

    Attributes
    ----------
    deficit_db : float
        Mean over `deficit_band` of ``20 log10 |ref| - 20 log10 |H|`` (positive: H is lower).
    deficit_se_db : float
        Standard error of `deficit_db` from the estimator's random error: the per-bin dB error
        ``(20 / ln 10) * relative_std`` (Bendat & Piersol eq. 9.90), rms over the band, divided
        by sqrt(bins) (bins treated as independent).
    slope_db_per_oct : float
        Least-squares slope of ``20 log10 |H|`` against ``log2 f`` over `slope_band`.
    hf_deficit_db : float
        As `deficit_db`, over `hf_band` (above the band where imperfections act).
    deficit_band, slope_band, hf_band : tuple of float
        The bands (Hz).
    """

    deficit_db: float
    deficit_se_db: float
    slope_db_per_oct: float
    hf_deficit_db: float
    deficit_band: tuple[float, float]
    slope_band: tuple[float, float]
    hf_band: tuple[float, float]


def _ref_db(reference, est, k) -> np.ndarray:
    from ndclab.linear.frf import FrfEstimate

    if isinstance(reference, FrfEstimate):
        if reference.freq_hz.shape != est.freq_hz.shape or not np.allclose(
                reference.freq_hz, est.freq_hz, rtol=1e-12, atol=0.0):
            raise ValueError("reference FrfEstimate must share the frequency grid of est")
        return 20.0 * np.log10(np.abs(reference.H[k]))
    if isinstance(reference, control.LTI):
        return 20.0 * np.log10(np.abs(np.asarray(
            reference(2j * np.pi * est.freq_hz[k])).ravel()))
    raise TypeError(f"reference must be an FrfEstimate or a python-control LTI system, "
                    f"got {type(reference).__name__}")


def modulus_shape(est: FrfEstimate, reference: FrfEstimate | control.LTI, *,
                  deficit_band: tuple[float, float] = (16.0, 24.0),
                  slope_band: tuple[float, float] = (10.0, 50.0),
                  hf_band: tuple[float, float] = (300.0, 600.0)) -> ModulusShape:
    """Deficit, slope and high-frequency deficit of identification `est` against `reference`.

    `reference` is the linear model P (a python-control system) or another
    :class:`ndclab.linear.frf.FrfEstimate` on the same frequency grid (e.g. the mid-range one).
    The default bands are those used to tune :class:`~ndclab.obrien2019.voicecoil.Mechanism`.

    Parameters
    ----------
    est : ndclab.linear.frf.FrfEstimate
        Single-output identification (e.g. from :func:`identify_at_rms`).
    reference : ndclab.linear.frf.FrfEstimate or control.LTI
        The reference modulus: a SISO python-control system evaluated on the grid of `est`,
        or an estimate on the same grid.
    deficit_band : tuple of float
        ``(f_lo, f_hi)`` (Hz) of the mean deficit; it must hold at least two bins of `est`.
    slope_band : tuple of float
        ``(f_lo, f_hi)`` (Hz) of the slope fit; at least two bins.
    hf_band : tuple of float
        ``(f_lo, f_hi)`` (Hz) of the high-frequency deficit; at least two bins.

    Returns
    -------
    ModulusShape
        The deficits, their standard error, the slope and the bands.

    Examples
    --------
    >>> from ndclab.obrien2019.voicecoil import surrogate_plant
    >>> est = identify_at_rms(Mechanism(friction_n=0.0, breakaway_n=0.0), 0.1, rng=0,
    ...                       duration_s=2.0)
    >>> sh = modulus_shape(est, surrogate_plant())
    >>> bool(abs(sh.deficit_db) < 3 * sh.deficit_se_db + 0.2), round(sh.slope_db_per_oct)
    (True, -8)
    """
    from ndclab.linear.frf import FrfEstimate

    if not isinstance(est, FrfEstimate):
        raise TypeError(f"est must be an FrfEstimate, got {type(est).__name__}")
    if est.H.ndim != 1:
        raise ValueError(f"est must be single-output, got H.shape={est.H.shape}")
    if isinstance(reference, control.LTI) and (reference.ninputs, reference.noutputs) != (1, 1):
        raise ValueError(f"reference must be SISO, got {reference.noutputs}x{reference.ninputs}")
    if isinstance(reference, FrfEstimate) and reference.H.ndim != 1:
        raise ValueError(f"reference must be single-output, got H.shape={reference.H.shape}")
    names = ("deficit_band", "slope_band", "hf_band")
    bands = [_check_band(b, n) for b, n in zip((deficit_band, slope_band, hf_band), names,
                                                strict=True)]
    sel = []
    for b, name in zip(bands, names, strict=True):
        k = (est.freq_hz >= b[0]) & (est.freq_hz <= b[1])
        if np.count_nonzero(k) < 2:
            raise ValueError(f"{name}={b} holds fewer than two frequencies of est")
        sel.append(k)
    mag = 20.0 * np.log10(np.abs(est.H))
    d_k = _ref_db(reference, est, sel[0]) - mag[sel[0]]
    hf_k = _ref_db(reference, est, sel[2]) - mag[sel[2]]
    se_bin = 20.0 / np.log(10.0) * est.relative_std()[sel[0]]
    se = float(np.sqrt(np.sum(se_bin ** 2)) / se_bin.size)
    slope = float(np.polyfit(np.log2(est.freq_hz[sel[1]]), mag[sel[1]], 1)[0])
    return ModulusShape(float(np.mean(d_k)), se, slope, float(np.mean(hf_k)),
                        *(tuple(b) for b in bands))
