"""Modes of the disk chain: natural frequencies, mode shapes, zeros and measured shapes (§6.11i)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from ndclab.linear._common import check_params
from ndclab.linear.measure import SineFit, sine_fit
from ndclab.rig.style import styled
from ndclab.validate import positive

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ndclab.rig.ecp205 import PlantParams

__all__ = [
    "ChainEstimate",
    "Modes",
    "OperatingShape",
    "antiresonances",
    "chain_from_modes",
    "chain_matrices",
    "mode_shapes",
    "operating_shape",
    "response_shape",
]


def chain_matrices(params: PlantParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inertia, damping and stiffness matrices of the chain ``J θ'' + C θ' + K θ = τ``.

    Disk 1 - k1 - disk 2 - k2 - disk 3 (the disks `params` has); ``J`` and ``C`` are
    diagonal, ``K`` is the tridiagonal, singular (free-free) stiffness matrix.

    Parameters
    ----------
    params : PlantParams
        The plant (``n = params.n_disks`` disks).

    Returns
    -------
    J : numpy.ndarray
        Inertia matrix (kg·m²), shape ``(n, n)``.
    C : numpy.ndarray
        Viscous damping matrix (N·m·s/rad), shape ``(n, n)``.
    K : numpy.ndarray
        Stiffness matrix (N·m/rad), shape ``(n, n)``.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> J, C, K = chain_matrices(manual_plant(3))
    >>> K.tolist()
    [[2.8, -2.8, 0.0], [-2.8, 5.5, -2.7], [0.0, -2.7, 2.7]]
    """
    p = check_params(params)
    n = p.n_disks
    k = np.array([p.k1, p.k2])[: n - 1]
    K = np.zeros((n, n))
    for i, ki in enumerate(k):
        K[i : i + 2, i : i + 2] += ki * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return (np.diag(p.inertias[:n]), np.diag(np.array([p.c1, p.c2, p.c3])[:n]), K)


@dataclass(frozen=True)
class Modes:
    """Undamped natural frequencies and shapes of a chain, or the shapes at its zeros.

    Attributes
    ----------
    omega : numpy.ndarray
        Frequencies (rad/s), ascending, shape ``(m,)``; the rigid-body mode is 0.
    shapes : numpy.ndarray
        One shape per column, shape ``(n_disks, m)``: disk angles relative to each other.
        Mode shapes are scaled to disk 1 = 1; the shapes at zeros (where the output disk
        stands still) to a largest entry of +1.
    kind : str
        ``"mode"`` (natural modes) or ``"zero"`` (response shapes at the zeros of
        ``θ_output / u``).
    output : int or None
        For ``kind == "zero"``: the disk whose transfer function has these zeros.
    """

    omega: np.ndarray
    shapes: np.ndarray
    kind: str = "mode"
    output: int | None = None

    @property
    def freq_hz(self) -> np.ndarray:
        """Frequencies ``omega / 2π`` (Hz)."""
        return self.omega / (2 * np.pi)

    @styled
    def plot(self, ax: Axes | None = None, which: Sequence[int] | None = None) -> Axes:
        """Draw the shapes as disk angle against disk number, one line per shape.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None uses the current Axes (``plt.gca()``).
        which : sequence of int, optional
            Columns to draw; None draws all but a rigid-body mode (``omega == 0``).

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on, with labelled axes and a legend.
        """
        if ax is None:
            import matplotlib.pyplot as plt

            ax = plt.gca()
        cols = [i for i in range(self.omega.size) if self.omega[i] > 0] if which is None \
            else list(which)
        disks = np.arange(1, self.shapes.shape[0] + 1)
        name = "mode" if self.kind == "mode" else f"zero of θ{self.output}/u"
        for i in cols:
            ax.plot(disks, self.shapes[:, i], "-o", label=f"{name}, {self.freq_hz[i]:.2f} Hz")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xticks(disks)
        ax.set_xlabel("disk")
        ax.set_ylabel("relative disk angle")
        # short handles, little padding: the lines of a few disks fill the axes
        ax.legend(handlelength=1.2, handletextpad=0.5, borderaxespad=0.3)
        return ax


def mode_shapes(params: PlantParams) -> Modes:
    """Undamped modes of the chain: ``K v = ω² J v`` (the generalized eigenproblem).

    Parameters
    ----------
    params : PlantParams
        The plant; damping is ignored.

    Returns
    -------
    Modes
        ``n_disks`` modes, the rigid-body mode (ω = 0, shape all ones) first, shapes
        scaled to disk 1 = 1 (an end disk of a chain is never a node of a mode).

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> m = mode_shapes(manual_plant(2))
    >>> round(float(m.omega[1]), 2), np.round(m.shapes[:, 1], 3).tolist()
    (16.12, [1.0, -1.049])
    """
    J, _, K = chain_matrices(params)
    w2, V = scipy.linalg.eigh(K, J)
    omega = np.sqrt(np.clip(w2, 0.0, None))
    omega[0] = 0.0  # the free-free chain's rigid-body mode (eigh returns ~1e-14)
    return Modes(omega=omega, shapes=V / V[0], kind="mode")


def antiresonances(params: PlantParams, output: int = 1) -> Modes:
    """Zeros of ``θ_output / u`` (drive on disk 1) and the undamped response shape at each.

    The zeros are the natural frequencies of the disks beyond `output` with disk `output`
    held still; the collocated ``θ1/u`` has ``n - 1`` of them, interlaced with the modes.
    At a zero the forced response ``(K - ω² J)⁻¹ e1`` has ``θ_output = 0`` exactly.

    Parameters
    ----------
    params : PlantParams
        The plant; damping is ignored.
    output : int
        The output disk, 1..n_disks.

    Returns
    -------
    Modes
        ``kind="zero"``: frequencies ascending (``n_disks - output`` of them, none for the
        last disk) and the response shapes scaled to a largest entry of +1.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> z = antiresonances(manual_plant(2))  # sqrt(k1/J2)
    >>> round(float(z.omega[0]), 2), np.round(z.shapes[:, 0], 3).tolist()
    (11.53, [0.0, 1.0])
    """
    J, _, K = chain_matrices(params)
    n = J.shape[0]
    if isinstance(output, bool) or not isinstance(output, int | np.integer):
        raise TypeError(f"output={output!r} must be an int")
    if not 1 <= output <= n:
        raise ValueError(f"output={output!r} must be 1..{n} for config={params.config}")
    omega = np.sqrt(np.clip(scipy.linalg.eigvalsh(K[output:, output:], J[output:, output:]),
                            0.0, None)) if output < n else np.zeros(0)
    e1 = np.zeros(n)
    e1[0] = 1.0
    shapes = np.zeros((n, omega.size))
    for i, w in enumerate(omega):
        x = np.linalg.solve(K - w**2 * J, e1)
        x = x / x[np.argmax(np.abs(x))]
        x[output - 1] = 0.0  # exact zero (round-off ~1e-16)
        shapes[:, i] = x
    return Modes(omega=omega, shapes=shapes, kind="zero", output=int(output))


def response_shape(params: PlantParams, omega: float) -> np.ndarray:
    """Steady-state response of every disk to a sine drive ``u`` at `omega`, with damping.

    ``X = khw (K - ω² J + jω C)⁻¹ e1``: the frequency response ``θ_i / u`` of
    ``ecp205.plant_ss`` (counts per unit of control effort) at one frequency.

    Parameters
    ----------
    params : PlantParams
        The plant.
    omega : float
        Drive frequency (rad/s), > 0.

    Returns
    -------
    numpy.ndarray
        Complex amplitudes ``θ_i / u``, shape ``(n_disks,)``.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> x = response_shape(manual_plant(3), 23.604)  # at the first zero of θ1/u
    >>> np.round(np.abs(x), 2).tolist()  # disk 1 nearly still (damping: not exactly)
    [0.19, 6.2, 10.2]
    """
    J, C, K = chain_matrices(params)
    w = positive(omega, "omega")
    e1 = np.zeros(J.shape[0], dtype=complex)
    e1[0] = params.khw
    return np.linalg.solve(K - w**2 * J + 1j * w * C, e1)


@dataclass(frozen=True)
class OperatingShape:
    """Measured steady-state shape of a sine response: one sine fit per encoder.

    Attributes
    ----------
    freq_hz : float
        The drive frequency (Hz).
    fits : tuple of SineFit
        One fit per disk, in disk order.
    reference : int
        Disk (1-based) the ratios are taken to.
    """

    freq_hz: float
    fits: tuple[SineFit, ...]
    reference: int

    @property
    def amplitudes(self) -> np.ndarray:
        """Amplitude of each disk (the units of the record, e.g. counts)."""
        return np.array([f.amplitude for f in self.fits])

    @property
    def ratios(self) -> np.ndarray:
        """Complex ratios ``θ_i / θ_reference`` (1 at the reference disk)."""
        ph = np.array([f.phasor for f in self.fits])
        return ph / ph[self.reference - 1]

    @property
    def phase_deg(self) -> np.ndarray:
        """Phase of each disk relative to the reference (deg, in (-180, 180])."""
        return np.degrees(np.angle(self.ratios))

    @property
    def shape(self) -> np.ndarray:
        """Real shape: ``|ratio|`` signed by whether a disk moves with or against the reference."""
        r = self.ratios
        return np.abs(r) * np.where(np.cos(np.angle(r)) >= 0, 1.0, -1.0)

    @styled
    def plot(self, ax: Axes | None = None, label: str | None = None) -> Axes:
        """Draw `shape` as markers against disk number.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw on; None uses the current Axes (``plt.gca()``).
        label : str, optional
            Legend label; None: ``"measured, <f> Hz"``.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn on.
        """
        if ax is None:
            import matplotlib.pyplot as plt

            ax = plt.gca()
        disks = np.arange(1, len(self.fits) + 1)
        ax.plot(disks, self.shape, "s", ms=7, mfc="none",
                label=f"measured, {self.freq_hz:.2f} Hz" if label is None else label)
        ax.set_xticks(disks)
        ax.set_xlabel("disk")
        ax.set_ylabel("relative disk angle")
        return ax


def operating_shape(t: ArrayLike, encoders: ArrayLike, freq_hz: float, *,
                    window_s: float | None = None,
                    reference: int | None = None) -> OperatingShape:
    """Fit a sine at `freq_hz` to every encoder record: the shape of a sine response.

    Parameters
    ----------
    t : array_like
        Times (s), shape ``(n,)``, strictly increasing.
    encoders : array_like
        Records, shape ``(n_disks, n)`` (python-control orientation), e.g. ``Run.encoders``.
    freq_hz : float
        The drive frequency (Hz), > 0.
    window_s : float, optional
        Fit only the last whole number of periods within this many seconds (steady state);
        None fits the whole record.
    reference : int, optional
        Disk (1-based) the ratios refer to; None: the disk of the largest amplitude (use it
        at a zero, where the output disk barely moves).

    Returns
    -------
    OperatingShape
        The fits and the ratios to the reference disk.

    Examples
    --------
    >>> t = np.arange(0.0, 2.0, 1e-3)
    >>> y = np.vstack([np.sin(2 * np.pi * 5 * t), -0.5 * np.sin(2 * np.pi * 5 * t)])
    >>> np.round(operating_shape(t, y, 5.0, window_s=1.0).shape, 6).tolist()
    [1.0, -0.5]
    """
    tt = np.asarray(t, dtype=float)
    Y = np.atleast_2d(np.asarray(encoders, dtype=float))
    if Y.ndim != 2 or Y.shape[1] != tt.size:
        raise ValueError(f"encoders must have shape (n_disks, {tt.size}); got {Y.shape}")
    f = positive(freq_hz, "freq_hz")
    if window_s is not None:
        w = positive(window_s, "window_s")
        periods = math.floor(w * f)
        if periods < 1:
            raise ValueError(f"{window_s=} is shorter than one period at {freq_hz=} Hz")
        keep = tt >= tt[-1] - periods / f
        tt, Y = tt[keep], Y[:, keep]
    fits = tuple(sine_fit(tt, y, f) for y in Y)
    if reference is None:
        reference = 1 + int(np.argmax([x.amplitude for x in fits]))
    elif isinstance(reference, bool) or not isinstance(reference, int | np.integer):
        raise TypeError(f"reference={reference!r} must be an int or None")
    elif not 1 <= reference <= len(fits):
        raise ValueError(f"reference={reference!r} must be 1..{len(fits)}")
    if fits[reference - 1].amplitude == 0:
        raise ValueError(f"disk {reference} does not move: it cannot be the reference")
    return OperatingShape(freq_hz=f, fits=fits, reference=int(reference))


@dataclass(frozen=True)
class ChainEstimate:
    """A chain's inertias and springs identified from its modes (`chain_from_modes`).

    Attributes
    ----------
    J : numpy.ndarray
        Disk inertias (kg·m²), shape ``(n,)``; ``J[0]`` is the one given.
    k : numpy.ndarray
        Spring constants (N·m/rad) between neighbouring disks, shape ``(n - 1,)``.
    """

    J: np.ndarray
    k: np.ndarray


def chain_from_modes(omega: ArrayLike, shapes: ArrayLike, J1: float) -> ChainEstimate:
    """Identify a free-free chain from its elastic modes (modal identification, §6.11i 1h).

    The shapes are J-orthogonal to each other and to the rigid-body mode (all ones):
    ``Σ_i J_i v_ri v_si = 0``, linear in the inertias, which fixes their ratios to `J1`.
    Then ``K v_r = ω_r² J v_r`` is linear in the springs. Both are solved by least squares
    (exact for exact modes).

    Parameters
    ----------
    omega : array_like
        Elastic natural frequencies (rad/s), shape ``(m,)``, positive.
    shapes : array_like
        Their real shapes, shape ``(n, m)`` (any scaling per column).
    J1 : float
        Inertia of disk 1 (kg·m²), > 0: modes fix only the ratios.

    Returns
    -------
    ChainEstimate
        The inertias and springs.

    Examples
    --------
    >>> from ndclab.rig.ecp205 import manual_plant
    >>> m = mode_shapes(manual_plant(3))
    >>> est = chain_from_modes(m.omega[1:], m.shapes[:, 1:], J1=0.0024)
    >>> np.round(est.J, 6).tolist(), np.round(est.k, 6).tolist()
    ([0.0024, 0.0019, 0.0019], [2.8, 2.7])
    """
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    V = np.asarray(shapes, dtype=float)
    if V.ndim != 2 or V.shape[1] != w.size or V.shape[0] < 2:
        raise ValueError(f"shapes must have shape (n_disks >= 2, {w.size}); got {V.shape}")
    if not (np.all(np.isfinite(w)) and np.all(w > 0) and np.all(np.isfinite(V))):
        raise ValueError(f"omega={w.tolist()} must be positive and the shapes finite")
    J1 = positive(J1, "J1")
    n, m = V.shape
    allv = np.column_stack([np.ones(n), V])
    pairs = [(r, s) for r in range(m + 1) for s in range(r + 1, m + 1)]
    if len(pairs) < n - 1:
        raise ValueError(f"{m} mode(s) cannot fix the {n - 1} inertia ratios of {n} disks")
    A = np.array([allv[1:, r] * allv[1:, s] for r, s in pairs])
    b = np.array([-J1 * allv[0, r] * allv[0, s] for r, s in pairs])
    if np.linalg.matrix_rank(A) < n - 1:
        raise ValueError("the shapes are degenerate: they do not fix the inertia ratios")
    J = np.concatenate([[J1], np.linalg.lstsq(A, b, rcond=None)[0]])
    rows, rhs = [], []
    for r in range(m):
        v = V[:, r]
        B = np.zeros((n, n - 1))
        for i in range(n - 1):
            B[i, i] += v[i] - v[i + 1]
            B[i + 1, i] -= v[i] - v[i + 1]
        rows.append(B)
        rhs.append(w[r] ** 2 * J * v)
    k = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)[0]
    return ChainEstimate(J=J, k=k)
