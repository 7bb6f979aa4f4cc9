"""Loop analysis for the ECP labs: margins, closed-loop responses, sensitivity (§6.2i-6.7i)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import control
import numpy as np
from numpy.typing import ArrayLike

from ndclab.linear._common import numeric
from ndclab.linear._loops import check_law, eval_coeffs, plant_fr
from ndclab.linear.design import ControlLaw
from ndclab.rig.ecp205 import PlantParams, plant_matrices
from ndclab.rig.style import styled
from ndclab.validate import integer, real, show

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = [
    "Margins",
    "loop_margins",
    "LoopComparison",
    "compare_loops",
    "closed_loop_response",
    "closed_loop_poles",
    "InertiaSensitivity",
    "inertia_sensitivity",
    "root_locus_data",
    "state_feedback_open_loop",
    "state_feedback_closed_loop",
]


@dataclass(frozen=True)
class Margins:
    """Stability margins of a loop gain L(s).

    Attributes
    ----------
    gm_db : float
        Gain margin (dB) at the -180 deg crossing python-control selects, ``-20 log10 |L|``
        there; ``inf`` if the phase never crosses -180 deg. Positive: the usual (upper)
        margin, a gain increase. Negative: that crossing lies where ``|L| > 1`` and the value
        is the lower (gain-reduction) margin of a conditionally stable loop, with the sign
        of ``ndclab.nonlinear.loopshape.gain_margins(...).lower_db`` (the gain may fall to
        ``10 ** (gm_db / 20)``). Look at `all_gm_db` for the other margin.
    pm_deg : float
        Phase margin (deg); ``inf`` without a gain crossover.
    phase_crossover_hz, gain_crossover_hz : float
        Frequencies of the gain and phase margins (Hz), ``nan`` if absent.
    all_gm_db, all_phase_crossovers_hz : tuple of float
        ``-20 log10 |L|`` (dB, same sign convention as `gm_db`) at every -180 deg crossing
        python-control finds (``returnall=True``), including one at DC (0 Hz) when ``L(0)``
        is finite and negative (a real closed-loop pole reaching 0).
    closed_loop_stable : bool or None
        Whether the unity negative-feedback loop ``L/(1+L)`` is stable (poles in the open
        left half plane, or inside the unit circle for a discrete loop); None for
        frequency-response data. **Margins mean nothing when it is False**: a negative
        ``gm_db`` then does not describe a tolerated gain reduction.
    all_pm_deg, all_gain_crossovers_hz : tuple of float
        The phase margin at every gain crossover (|L| = 1), and the crossovers (Hz).
    delay_margin_s : float
        The smallest pure delay that destabilises the loop: the minimum over every gain
        crossover w_i of ``(PM_i mod 360 deg) / w_i`` (PM in rad), not only the crossover
        of `pm_deg`; ``inf`` without a crossover, 0 when the loop is unstable.
    """

    gm_db: float
    pm_deg: float
    phase_crossover_hz: float
    gain_crossover_hz: float
    all_gm_db: tuple = ()
    all_phase_crossovers_hz: tuple = ()
    closed_loop_stable: bool | None = None
    all_pm_deg: tuple = ()
    all_gain_crossovers_hz: tuple = ()
    delay_margin_s: float = math.inf

    @property
    def upper_gm_db(self) -> float:
        """The upper gain margin (dB, > 0): the smallest positive entry of `all_gm_db`.

        ``inf`` when no -180 deg crossing allows a gain increase. With `lower_gm_db` it
        splits the margins of a loop that is stable between two gains.

        Examples
        --------
        >>> Margins(-9.3, 55.0, 2.0, 1.0, all_gm_db=(-9.3, 28.8, 35.0)).upper_gm_db
        28.8
        """
        return min((g for g in self.all_gm_db if g > 0), default=math.inf)

    @property
    def lower_gm_db(self) -> float:
        """The lower (gain-reduction) margin (dB, < 0, the course's sign).

        The negative entry of `all_gm_db` closest to 0 dB; ``-inf`` when the gain may fall
        to zero.

        Examples
        --------
        >>> Margins(-9.3, 55.0, 2.0, 1.0, all_gm_db=(-20.0, -9.3, 28.8)).lower_gm_db
        -9.3
        """
        return max((g for g in self.all_gm_db if g < 0), default=-math.inf)


def loop_margins(L: control.LTI) -> Margins:
    """Compute the gain and phase margins of `L` with ``control.stability_margins``.

    Parameters
    ----------
    L : control.LTI
        SISO loop gain (continuous or discrete; an FRD works too), negative feedback assumed.

    Returns
    -------
    Margins
        The margins, their crossover frequencies (Hz) and every -180 deg crossing.

    Examples
    --------
    >>> m = loop_margins(control.tf([1.0], [1.0, 1.0, 0.0]))  # 1/(s(s+1))
    >>> round(m.pm_deg, 1), m.gm_db, round(m.delay_margin_s, 3)
    (51.8, inf, 1.151)
    """
    if not isinstance(L, control.LTI):
        raise TypeError(f"L={L!r} must be a python-control LTI system")
    if L.ninputs != 1 or L.noutputs != 1:
        raise ValueError(f"L must be SISO, got {L.ninputs} inputs and {L.noutputs} outputs")
    gm, pm, _, wpc, wgc, _ = control.stability_margins(L)
    gm_db = math.inf if not np.isfinite(gm) else 20 * math.log10(gm)
    pm = math.inf if not np.isfinite(pm) else float(pm)
    hz = [float(w) / (2 * math.pi) if np.isfinite(w) else math.nan for w in (wpc, wgc)]
    gms, pms, _, wpcs, wgcs, _ = control.stability_margins(L, returnall=True)
    keep = [(g, w) for g, w in zip(gms, wpcs, strict=True) if g > 1e-12]  # drop |L(0)| = inf
    cross = [(float(p), float(w)) for p, w in zip(pms, wgcs, strict=True)
             if np.isfinite(p) and w > 0]
    stable = None
    if not isinstance(L, control.FrequencyResponseData):
        poles = control.feedback(L, 1).poles()
        stable = bool(np.all(np.abs(poles) < 1.0) if L.isdtime() else np.all(poles.real < 0))
    delays = [math.radians(p % 360.0) / w for p, w in cross]
    delay = 0.0 if stable is False else min(delays, default=math.inf)
    return Margins(gm_db=gm_db, pm_deg=pm, phase_crossover_hz=hz[0], gain_crossover_hz=hz[1],
                   all_gm_db=tuple(20 * math.log10(g) for g, _ in keep),
                   all_phase_crossovers_hz=tuple(float(w) / (2 * math.pi) for _, w in keep),
                   closed_loop_stable=stable, all_pm_deg=tuple(p for p, _ in cross),
                   all_gain_crossovers_hz=tuple(w / (2 * math.pi) for _, w in cross),
                   delay_margin_s=float(delay))


@dataclass(frozen=True)
class LoopComparison:
    """Bode data of two loops on one frequency grid (Fig. 6.6-2i, 6.6-3i).

    Attributes
    ----------
    omega : numpy.ndarray
        Frequencies (rad/s), shape ``(n,)``.
    mag_db, phase_deg : numpy.ndarray
        Shape ``(2, n)``: row 0 reduced (design), row 1 full order.
    """

    omega: np.ndarray
    mag_db: np.ndarray
    phase_deg: np.ndarray

    @styled
    def plot(self, ax: Axes | None = None) -> Axes:
        """Plot both magnitudes (dB) against frequency (Hz) on `ax`.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None creates a new figure.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on, with a legend naming the two loops.
        """
        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots()
        for row, label in zip(self.mag_db, ("reduced order (design)", "full order"), strict=True):
            ax.semilogx(self.omega / (2 * np.pi), row, label=label)
        ax.set_xlabel("Frequency (Hz)")
        ax.set_ylabel("Magnitude (dB)")
        ax.grid(True, which="both")
        ax.legend()
        return ax


def compare_loops(reduced: control.LTI, full: control.LTI, omega: ArrayLike) -> LoopComparison:
    """Evaluate the frequency responses of a reduced- and a full-order loop at `omega` (rad/s).

    Parameters
    ----------
    reduced : control.LTI
        SISO design (reduced-order) loop.
    full : control.LTI
        SISO full-order loop.
    omega : array_like
        Frequencies (rad/s), > 0, shape ``(n,)`` (a scalar is one frequency).

    Returns
    -------
    LoopComparison
        Magnitudes (dB) and unwrapped phases (deg), row 0 `reduced`, row 1 `full`.

    Examples
    --------
    >>> c = compare_loops(control.tf([1], [1, 1]), control.tf([1], [1, 1]), [1.0])
    >>> np.round(c.mag_db, 2).tolist()
    [[-3.01], [-3.01]]
    """
    numeric(omega, "omega")
    w = np.atleast_1d(np.asarray(omega, float))
    if w.ndim != 1 or w.size == 0 or not np.all(np.isfinite(w) & (w > 0)):
        raise ValueError(f"{omega=} must be positive frequencies (rad/s)")
    h = np.array([_siso_fr(sys, w, name) for sys, name in ((reduced, "reduced"), (full, "full"))])
    return LoopComparison(omega=w, mag_db=20 * np.log10(np.abs(h)),
                          phase_deg=np.degrees(np.unwrap(np.angle(h), axis=1)))


def _siso_fr(sys: object, w: np.ndarray, name: str) -> np.ndarray:
    if not isinstance(sys, control.LTI) or sys.ninputs != 1 or sys.noutputs != 1:
        raise TypeError(f"{name}={sys!r} must be a SISO python-control system")
    return np.asarray(sys(1j * w), complex).ravel()


def closed_loop_response(params: PlantParams, law: ControlLaw | ArrayLike, omega: ArrayLike,
                         output: int = 2) -> np.ndarray:
    """Evaluate ``theta_output(j w) / r(j w)`` of the plant under `law`.

    Parameters
    ----------
    params : PlantParams
        Plant parameters (A.1i model).
    law : ControlLaw or array_like
        A `ControlLaw`, or state-feedback gains ``K`` of length ``2 n_disks`` (counts, counts/s)
        with the prefilter the sum of the position gains.
    omega : array_like
        Frequencies (rad/s), shape ``(n,)`` (a scalar is one frequency).
    output : int
        Disk number (1-based) whose position is the output.

    Returns
    -------
    numpy.ndarray
        Complex response (counts per count of reference), shape ``(n,)``.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> K = [0.717, 0.0294, 0.283, 0.0847]  # §6.7i LQR, r = 1
    >>> round(float(abs(closed_loop_response(manual_plant(2), K, [1e-3])[0])), 3)
    1.0
    """
    law = check_law(params, law)
    integer(output, "output")
    if output not in range(1, params.n_disks + 1):
        raise ValueError(f"{output=} must be a disk number 1..{params.n_disks}")
    numeric(omega, "omega")
    w = np.atleast_1d(np.asarray(omega, float))
    if w.ndim != 1 or w.size == 0 or not np.all(np.isfinite(w)):
        raise ValueError(f"omega={show(omega)} must be finite frequencies (rad/s), shape (n,)")
    s = 1j * np.atleast_1d(np.asarray(omega, float))
    Gu, _ = plant_fr(params, s)
    cy = np.column_stack([eval_coeffs(c, s) for c in law.y])
    return Gu[:, output - 1] * eval_coeffs(law.r, s) / (1.0 + np.sum(cy * Gu, axis=1))


def closed_loop_poles(params: PlantParams, law: ControlLaw | ArrayLike) -> np.ndarray:
    """Compute the closed-loop poles (rad/s) of the A.1i plant under `law`, sorted by frequency.

    The characteristic polynomial is ``D prod_i d_i + sum_j n_j khw N_j prod_(i != j) d_i``
    for channels ``Cy_j = n_j/d_j`` (fine for the 2- and 4-state plants of the labs).

    Parameters
    ----------
    params : PlantParams
        Plant parameters.
    law : ControlLaw or array_like
        A `ControlLaw`, or state-feedback gains ``K`` of length ``2 n_disks``.

    Returns
    -------
    numpy.ndarray
        Complex poles (rad/s), sorted by magnitude, then imaginary part.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> law = ControlLaw.from_tfs(1.0, [control.tf([0.09, 1.0], [1]), 0.0])
    >>> p = closed_loop_poles(manual_plant(2), law) / (2 * np.pi)  # §6.4i high gain (Hz)
    >>> np.round(p.real, 2).tolist()
    [-0.05, -0.05, -2.01, -21.09]
    """
    from ndclab.linear.design import plant_tfs

    law = check_law(params, law)
    nums, D = plant_tfs(params)
    dens = [np.asarray(c[1], float) for c in law.y]
    char = D
    for d in dens:
        char = np.polymul(char, d)
    for j, (num, _) in enumerate(law.y):
        term = np.polymul(np.asarray(num, float), nums[j])
        for i, d in enumerate(dens):
            if i != j:
                term = np.polymul(term, d)
        char = np.polyadd(char, term)
    r = np.roots(np.trim_zeros(char, "f"))
    return r[np.lexsort((r.imag, np.abs(r)))]


@dataclass(frozen=True)
class InertiaSensitivity:
    """Closed-loop sensitivity ``S_J = (dT/dJ)(J/T)`` over frequency (Eq. 6.2-4i).

    Attributes
    ----------
    omega : numpy.ndarray
        Frequencies (rad/s), shape ``(n,)``.
    which : str
        ``"J1"``, ``"J2"`` or ``"J3"``.
    S : numpy.ndarray
        Complex sensitivity, shape ``(n,)``.
    """

    omega: np.ndarray
    which: str
    S: np.ndarray

    @styled
    def plot(self, ax: Axes | None = None) -> Axes:
        """Plot ``|S_J|`` in dB against frequency (Hz) on `ax` (Fig. 6.2-5i).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None creates a new figure.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on; the line is labelled with `which`.
        """
        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots()
        ax.semilogx(self.omega / (2 * np.pi), 20 * np.log10(np.abs(self.S)), label=self.which)
        ax.set_xlabel("Frequency (Hz)")
        ax.set_ylabel("Magnitude (dB)")
        ax.grid(True, which="both")
        return ax


def inertia_sensitivity(params: PlantParams, law: ControlLaw | ArrayLike, which: str = "J2",
                        omega: ArrayLike | None = None,
                        output: int | None = None) -> InertiaSensitivity:
    """Compute the sensitivity of ``theta_output/r`` to one inertia (central difference in ln J).

    The relative step is 1e-5 (truncation error ~1e-10 relative). `output` defaults to the
    last disk; `omega` to 200 points from 0.1 to 10 Hz.

    Parameters
    ----------
    params : PlantParams
        Plant parameters.
    law : ControlLaw or array_like
        A `ControlLaw`, or state-feedback gains ``K`` of length ``2 n_disks``.
    which : str
        Inertia to perturb: ``"J1"``, ``"J2"`` or ``"J3"`` (up to ``n_disks``).
    omega : array_like, optional
        Frequencies (rad/s), > 0, shape ``(n,)``; None: 200 log-spaced points, 0.1 to 10 Hz.
    output : int, optional
        Disk number (1-based) of the output; None: the last disk.

    Returns
    -------
    InertiaSensitivity
        The complex sensitivity ``S_J(j w)`` on `omega`.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> p = manual_plant(1)
    >>> law = ControlLaw.from_tfs(control.tf([0.016, 0.1], [1]), [control.tf([0.016, 0.1], [1])])
    >>> S = inertia_sensitivity(p, law, "J1", omega=[1e3])
    >>> round(float(abs(S.S[0])), 2)  # high frequency: sensitivity 1 (§6.2i)
    1.0
    """
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    valid = ("J1", "J2", "J3")[: params.n_disks]
    if which not in valid:
        raise ValueError(f"which={which!r} must be one of {valid}")
    if omega is not None:
        numeric(omega, "omega")
    if output is not None:
        integer(output, "output")
    w = (2 * np.pi * np.logspace(-1, 1, 200) if omega is None
         else np.atleast_1d(np.asarray(omega, float)))
    if w.ndim != 1 or w.size == 0 or not np.all(np.isfinite(w) & (w > 0)):
        raise ValueError(f"{omega=} must be positive frequencies (rad/s)")
    out = params.n_disks if output is None else output
    h = 1e-5
    J = getattr(params, which)
    up = dataclasses.replace(params, **{which: J * (1 + h)})
    dn = dataclasses.replace(params, **{which: J * (1 - h)})
    T0 = closed_loop_response(params, law, w, out)
    dT = closed_loop_response(up, law, w, out) - closed_loop_response(dn, law, w, out)
    return InertiaSensitivity(omega=w, which=which, S=dT / (2 * h) / T0)


def root_locus_data(L: control.LTI, gains: ArrayLike | None = None) -> control.PoleZeroData:
    """Compute the closed-loop poles of ``1 + k L`` over `gains` (``control.root_locus_map``).

    Parameters
    ----------
    L : control.LTI
        SISO loop gain.
    gains : array_like, optional
        Gains ``k``, shape ``(n_gains,)``; None lets python-control choose them.

    Returns
    -------
    control.PoleZeroData
        ``loci`` has shape ``(n_gains, n_poles)``; open-loop poles and zeros are included.

    Examples
    --------
    >>> d = root_locus_data(control.tf([1], [1, 1, 0]), [0.25])
    >>> np.round(np.sort(d.loci[0].real), 3).tolist()
    [-0.5, -0.5]
    """
    if not isinstance(L, control.LTI):
        raise TypeError(f"L={L!r} must be a python-control LTI system")
    if L.ninputs != 1 or L.noutputs != 1:
        raise ValueError(f"L must be SISO, got {L.ninputs} inputs and {L.noutputs} outputs")
    if gains is not None:
        numeric(gains, "gains")
        k = np.atleast_1d(np.asarray(gains, float))
        if k.ndim != 1 or k.size == 0 or not np.all(np.isfinite(k)):
            raise ValueError(f"gains={show(gains)} must be finite gains, shape (n_gains,)")
    return control.root_locus_map(L, gains=None if gains is None else np.asarray(gains, float))


def _check_gains(params: PlantParams, K: ArrayLike) -> np.ndarray:
    if not isinstance(params, PlantParams):
        raise TypeError(f"params={params!r} must be a PlantParams")
    numeric(K, "K")
    arr = np.atleast_1d(np.asarray(K, float))
    if arr.ndim != 1 or arr.size != 2 * params.n_disks or not np.all(np.isfinite(arr)):
        raise ValueError(f"K={K!r} must be {2 * params.n_disks} finite state-feedback gains")
    return arr


def state_feedback_open_loop(params: PlantParams, K: ArrayLike) -> control.StateSpace:
    """Return the loop gain ``L(s) = K (sI - A)^-1 B`` broken at the plant input (Eq. 6.7-3i).

    Equal to ``khw (N1 (K1 + K2 s) + N2 (K3 + K4 s)) / D`` for Plant #2; ``1 + L`` is the
    closed-loop characteristic function of ``u = -K x``.

    Parameters
    ----------
    params : PlantParams
        Plant parameters (states in counts and counts/s).
    K : array_like
        State-feedback gains, length ``2 n_disks``, finite, ordered
        ``[theta1, theta1_dot, theta2, theta2_dot, ...]``.

    Returns
    -------
    control.StateSpace
        Continuous SISO loop gain from the control effort ``u`` to ``K x``.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> L = state_feedback_open_loop(manual_plant(2), [0.717, 0.0294, 0.283, 0.0847])
    >>> m = loop_margins(L)  # §6.7i answer B: "GM 10 dB" (a gain reduction), PM 55 deg
    >>> round(m.gm_db, 1), round(m.pm_deg)
    (-9.6, 60)
    """
    K = _check_gains(params, K)
    A, Bu, _ = plant_matrices(params)
    return control.ss(A, Bu.reshape(-1, 1), K.reshape(1, -1), np.zeros((1, 1)))


def state_feedback_closed_loop(params: PlantParams, K: ArrayLike,
                               kpf: float | None = None) -> control.StateSpace:
    """Return the ideal continuous closed loop ``u = kpf r - K x`` from ``r`` to every disk (A.4i).

    `kpf` defaults to the sum of the position gains, A.4i's step-response scaling ("must
    multiply by the sum of the proportional gains"), which gives unit DC gain at every disk.

    Parameters
    ----------
    params : PlantParams
        Plant parameters.
    K : array_like
        State-feedback gains, length ``2 n_disks``, finite.
    kpf : float, optional
        Reference prefilter; None: the sum of the position gains ``K[0::2]``.

    Returns
    -------
    control.StateSpace
        Input ``"r"``, outputs ``"theta1"``... (counts), one per disk.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> T = state_feedback_closed_loop(manual_plant(2), [0.717, 0.0294, 0.283, 0.0847])
    >>> np.round(control.dcgain(T).ravel(), 6).tolist()
    [1.0, 1.0]
    """
    K = _check_gains(params, K)
    if kpf is not None:
        real(kpf, "kpf")
    g = float(K[0::2].sum()) if kpf is None else float(kpf)
    if not math.isfinite(g):
        raise ValueError(f"{kpf=} must be finite")
    A, Bu, _ = plant_matrices(params)
    n = params.n_disks
    C = np.zeros((n, 2 * n))
    C[np.arange(n), 2 * np.arange(n)] = 1.0
    return control.ss(A - np.outer(Bu, K), g * Bu.reshape(-1, 1), C, np.zeros((n, 1)),
                      inputs=["r"], outputs=[f"theta{i + 1}" for i in range(n)])
