"""Characteristic loci, encirclement counting and the generalized Nyquist test for MIMO loops."""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import linear_sum_assignment

from ndclab import validate
from ndclab.nonlinear import lti as _lti
from ndclab.nonlinear.lti import check_model

__all__ = [
    "NyquistCount",
    "as_statespace",
    "characteristic_loci",
    "classify_poles",
    "contour_response",
    "count_encirclements",
    "default_omega",
    "eval_ss",
    "generalized_nyquist",
    "nyquist_contour",
]

def as_statespace(G: ct.StateSpace | ct.TransferFunction) -> ct.StateSpace:
    """Return a continuous-time `StateSpace` for `G` (MIMO transfer functions included).

    A MIMO `TransferFunction` is realized element by element (python-control needs slycot for
    that); the result is generally not minimal: pass it to `minimal_realization`.

    Parameters
    ----------
    G : control.StateSpace or control.TransferFunction
        Continuous-time system, SISO or MIMO.

    Returns
    -------
    control.StateSpace
        `G` itself when it is already a StateSpace, else a realization of it.

    Examples
    --------
    >>> import control as ct
    >>> as_statespace(ct.tf([1], [1, 1])).nstates
    1
    """
    if not isinstance(G, (ct.StateSpace, ct.TransferFunction)):
        raise TypeError(f"G must be a control.StateSpace or TransferFunction, not {type(G)}")
    if not G.isctime():
        raise ValueError(f"G must be continuous time, got G.dt={G.dt}")
    check_model("G", G)
    if isinstance(G, ct.StateSpace):
        return G
    p, m = G.noutputs, G.ninputs
    if p == 1 and m == 1:
        return ct.tf2ss(G)
    blocks = [[ct.tf2ss(ct.tf(G.num[i][j], G.den[i][j])) for j in range(m)] for i in range(p)]
    ns = [[b.nstates for b in row] for row in blocks]
    n = int(sum(map(sum, ns)))
    A, B, C = np.zeros((n, n)), np.zeros((n, m)), np.zeros((p, n))
    D = np.zeros((p, m))
    k = 0
    for i in range(p):
        for j in range(m):
            b, q = blocks[i][j], ns[i][j]
            A[k:k + q, k:k + q] = b.A
            B[k:k + q, j:j + 1] = b.B
            C[i:i + 1, k:k + q] = b.C
            D[i, j] = b.D[0, 0]
            k += q
    return ct.ss(A, B, C, D)


def minimal_realization(G: ct.StateSpace | ct.TransferFunction) -> ct.StateSpace:
    """Minimal state-space realization by orthogonal Krylov projections (no slycot needed).

    The controllable part is kept first, then the observable part of it; the eigenvalues of the
    result are the Smith-McMillan poles of `G`. Wraps ``lti.minimal_realization``.

    Examples
    --------
    >>> import control as ct
    >>> G = ct.ss([[-1, 0], [0, 2]], [[1], [0]], [[1, 1]], 0)  # unstable mode not controllable
    >>> minimal_realization(G).poles()
    array([-1.+0.j])
    """
    return _lti.minimal_realization(as_statespace(G))


def eval_ss(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
            s: ArrayLike) -> np.ndarray:
    """Evaluate C (sI - A)^-1 B + D at complex points `s`; returns shape (len(s), p, m).

    Parameters
    ----------
    A, B, C, D : numpy.ndarray
        State-space matrices, shapes (n, n), (n, m), (p, n) and (p, m); n may be 0.
    s : array_like
        Complex evaluation points (a scalar counts as one point).

    Returns
    -------
    numpy.ndarray
        Complex frequency response, shape (len(s), p, m).

    Examples
    --------
    >>> eval_ss(np.array([[-1.0]]), np.eye(1), np.eye(1), np.zeros((1, 1)), np.array([0j]))
    array([[[1.+0.j]]])
    """
    A, B, C, D = (validate.array(M, k, ndim=2) for k, M in zip("ABCD", (A, B, C, D), strict=True))
    n = A.shape[0]
    if A.shape != (n, n) or B.shape[0] != n or C.shape[1] != n \
            or D.shape != (C.shape[0], B.shape[1]):
        raise ValueError(f"A, B, C, D have shapes {A.shape}, {B.shape}, {C.shape}, {D.shape}; "
                         "they must be (n, n), (n, m), (p, n) and (p, m)")
    s = np.atleast_1d(validate.array(s, "s", dtype=complex))
    out = np.empty((s.size, C.shape[0], B.shape[1]), dtype=complex)
    if n == 0:
        out[:] = D
        return out
    eye = np.eye(n)
    for k in range(0, s.size, 512):
        sk = s[k:k + 512]
        X = np.linalg.solve(sk[:, None, None] * eye - A, np.broadcast_to(B, (sk.size,) + B.shape))
        out[k:k + 512] = C @ X + D
    return out


def default_omega(poles: ArrayLike, n: int = 1500) -> np.ndarray:
    """Log-spaced grid from 1e-3 x the slowest to 1e3 x the fastest nonzero pole (rad/s).

    Parameters
    ----------
    poles : array_like
        Poles of the system (complex); those with modulus <= 1e-9 are ignored, and with
        none left the grid is 1e-3 to 1e3 rad/s.
    n : int
        Number of grid points.

    Returns
    -------
    numpy.ndarray
        Increasing frequencies in rad/s, shape (n,).

    Examples
    --------
    >>> w = default_omega(np.array([-1.0, -10.0]), n=5)
    >>> float(w[0]), float(w[-1])
    (0.001, 10000.0)
    """
    n = validate.integer(n, "n", 2)
    mag = np.abs(validate.array(poles, "poles", dtype=complex))
    mag = mag[mag > 1e-9]
    lo = 1e-3 * (mag.min() if mag.size else 1.0)
    hi = 1e3 * (mag.max() if mag.size else 1.0)
    return np.logspace(np.log10(lo), np.log10(hi), n)


def check_omega(omega: ArrayLike | None) -> np.ndarray | None:
    """Validate a user frequency grid for the frequency-domain criteria.

    Parameters
    ----------
    omega : array_like or None
        Frequencies in rad/s: 1-D, at least two points, finite, >= 0 and strictly increasing.
        None (use the default grid of the caller) is passed through.

    Returns
    -------
    numpy.ndarray or None
        `omega` as a float array, or None when `omega` is None.

    Examples
    --------
    >>> check_omega([0.0, 1.0, 10.0])
    array([ 0.,  1., 10.])
    """
    if omega is None:
        return None
    w = validate.array(omega, "omega", finite=False)
    if w.ndim != 1 or w.size < 2 or not np.all(np.isfinite(w)) or np.any(w < 0) \
            or np.any(np.diff(w) <= 0):
        raise ValueError(f"omega must be 1-D, finite, >= 0 and increasing, got {omega!r}")
    return w


def classify_poles(poles: ArrayLike) -> tuple[int, np.ndarray, np.ndarray]:
    """Count right-half-plane poles and find the imaginary-axis ones, robust to rounding.

    Poles closer than 1e-4 * max(1, max|p|) are grouped; a repeated pole (an integrator
    chain, say) comes out of an eigenvalue solver spread around its true value, but the
    group mean is accurate. A group whose mean has |Re| <= 1e-10 * max(1, max|p|) lies on
    the imaginary axis; any other group counts as right-half plane when its mean has Re > 0
    (so a slow unstable pole at 5e-6 beside a fast one at 1e4 rad/s stays unstable).

    Parameters
    ----------
    poles : array_like
        Poles (complex), any shape; flattened.

    Returns
    -------
    n_rhp : int
        Open right-half-plane poles (with multiplicity).
    axis_w : ndarray
        Frequencies w >= 0 of the imaginary-axis pole groups.
    axis_spread : ndarray
        Largest distance of a group member from the group mean.

    Examples
    --------
    >>> n, w, _ = classify_poles(np.array([1.0, -2.0, 3e-6, -1.5e-6 + 2.6e-6j, -1.5e-6 - 2.6e-6j]))
    >>> n, w.round(12)
    (1, array([0.]))
    """
    poles = validate.array(poles, "poles", dtype=complex).ravel()
    scale = max(1.0, np.max(np.abs(poles), initial=0.0))
    groups: list[list[complex]] = []
    for p in poles:  # single-linkage grouping
        hit = [g for g in groups if np.min(np.abs(np.array(g) - p)) < 1e-4 * scale]
        groups = [g for g in groups if all(g is not h for h in hit)]
        groups.append([p] + [q for g in hit for q in g])
    n_rhp, axis_w, spread = 0, [], []
    for g in groups:
        members = np.array(g)
        mean = members.mean()
        if abs(mean.real) <= 1e-10 * scale:  # a group mean is accurate to ~eps * scale
            if mean.imag >= -1e-9 * scale:
                axis_w.append(abs(mean.imag) if abs(mean.imag) <= 1e-9 * scale else mean.imag)
                spread.append(np.max(np.abs(members - mean)))
        elif mean.real > 0:
            n_rhp += members.size
    return n_rhp, np.array(axis_w, dtype=float), np.array(spread, dtype=float)


def nyquist_contour(omega: ArrayLike, poles: ArrayLike) -> np.ndarray:
    """Upper half (s = jw, w >= 0) of the Nyquist contour, indented around imaginary-axis poles.

    Indentation convention: each pole j*wp on the imaginary axis (see `classify_poles`) is
    passed on the RIGHT by a semicircle of radius r = max(1e-3 * max(|wp|, w0), 100 * spread)
    (w0 = smallest positive grid frequency; a quarter circle from s = r to s = j r for a pole
    at the origin), so such poles count as *stable* open-loop poles, and the loci follow
    arcs of large radius there.

    Parameters
    ----------
    omega : array_like
        Frequency grid in rad/s (w >= 0, increasing, with at least one positive value);
        s = 0 is always included.
    poles : array_like
        Open-loop poles, used to find the imaginary-axis poles to indent around.

    Returns
    -------
    numpy.ndarray
        Complex contour points, ordered by increasing Im(s).

    Examples
    --------
    >>> s = nyquist_contour(np.array([1.0, 2.0]), np.array([0.0]))
    >>> bool(abs(s[0] - 1e-3) < 1e-12)
    True
    """
    omega = validate.array(omega, "omega", ndim=1)
    if not np.any(omega > 0) or np.any(omega < 0) or np.any(np.diff(omega) <= 0):
        raise ValueError(f"omega={omega!r} must be >= 0, increasing, with a positive value")
    _, wp, spread = classify_poles(poles)
    s = 1j * np.concatenate([[0.0], omega[omega > 0]])
    w0 = omega[omega > 0][0]
    for w, sp in zip(wp, spread, strict=True):
        r = max(1e-3 * max(abs(w), w0), 100 * sp)
        s = s[np.abs(s - 1j * w) > r]
        th = np.linspace(0.0 if abs(w) <= r else -np.pi / 2, np.pi / 2, 41)
        s = np.concatenate([s, 1j * w + r * np.exp(1j * th)])
    return s[np.argsort(s.imag, kind="stable")]  # Im(s) is monotonic along each indentation


def track_loci(eigs: np.ndarray) -> np.ndarray:
    """Reorder eigenvalues (n_points, m) into continuous branches by nearest-neighbour matching."""
    out = eigs.copy()
    for k in range(1, out.shape[0]):
        cost = np.abs(out[k - 1][:, None] - out[k][None, :])
        _, col = linear_sum_assignment(cost)
        out[k] = out[k][col]
    return out


def characteristic_loci(G: ct.StateSpace | ct.TransferFunction, omega: np.ndarray, *,
                        K: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues of K G(jw) over `omega`, tracked into continuous branches.

    Parameters
    ----------
    G : StateSpace or TransferFunction
        Square system.
    omega : array_like
        Frequencies in rad/s.
    K : array_like, optional
        Constant gain multiplying G on the left (default identity).

    Returns
    -------
    omega : ndarray
        The frequencies, shape (n_omega,).
    loci : ndarray
        Complex, shape (m, n_omega); row i is one characteristic locus.

    Examples
    --------
    >>> import control as ct
    >>> G = ct.ss(-np.eye(2), np.eye(2), np.diag([1.0, 2.0]), 0)
    >>> w, L = characteristic_loci(G, [0.0])
    >>> np.sort(L[:, 0].real)
    array([1., 2.])
    """
    S = as_statespace(G)
    if S.ninputs != S.noutputs:
        raise ValueError(f"G must be square, got {S.noutputs}x{S.ninputs}")
    omega = validate.array(omega, "omega", ndim=1)
    Gw = eval_ss(S.A, S.B, S.C, S.D, 1j * omega)
    if K is not None:
        K = validate.array(K, "K", ndim=2)
        if K.shape != (S.ninputs, S.ninputs):
            raise ValueError(f"K.shape={K.shape} must be ({S.ninputs}, {S.ninputs}) to match G")
        Gw = K @ Gw
    return omega, track_loci(np.linalg.eigvals(Gw)).T


def count_encirclements(curve: np.ndarray, point: complex = -1.0) -> int:
    """Net anticlockwise encirclements of `point` by a closed curve.

    Parameters
    ----------
    curve : array_like
        Complex, shape (n,) or (k, n); the rows are pieces whose phase changes about `point`
        add up (e.g. characteristic loci for w >= 0 plus their mirror images for w <= 0).
        Each piece must be sampled finely enough that `point` turns by less than pi per step.
    point : complex
        The point encircled.

    Returns
    -------
    int
        Anticlockwise count (clockwise encirclements are negative).

    Examples
    --------
    >>> t = np.linspace(0, 2 * np.pi, 200)
    >>> count_encirclements(np.exp(1j * t), 0.0), count_encirclements(np.exp(-1j * t), 0.0)
    (1, -1)
    """
    z = np.atleast_2d(validate.array(curve, "curve", dtype=complex, min_size=2))
    if point is None or isinstance(point, (str, bytes, bool)) or np.ndim(point) != 0:
        raise TypeError(f"{point=} must be a complex number")
    if not np.isfinite(point):
        raise ValueError(f"{point=} must be finite")
    z = z - point
    if np.any(np.abs(z) == 0):
        raise ValueError(f"curve passes through {point=}")
    turns = float(np.sum(np.diff(np.unwrap(np.angle(z), axis=-1), axis=-1))) / (2 * np.pi)
    if abs(turns - round(turns)) > 0.25:
        raise ValueError(f"curve is not closed around {point=}: {turns=:.3f}")
    return int(round(turns))


@dataclass(frozen=True)
class NyquistCount:
    """Generalized Nyquist count for det(I + L(s)) along the indented contour.

    Attributes
    ----------
    s : ndarray
        Upper-half contour points (complex, ascending along the contour).
    loci : ndarray
        Eigenvalues of L(s) along `s`, tracked, shape (m, len(s)).
    n_ccw_loci : int or None
        Anticlockwise encirclements of -1 by the loci over the full contour (None when a
        locus passes through -1).
    n_ccw_det : int or None
        The same count from the phase of det(I + L(s)) = prod(1 + lambda_i) (cross-check).
    min_distance : float
        Smallest |1 + lambda_i(s)| along the contour (0 means a locus hits -1).
    """

    s: np.ndarray
    loci: np.ndarray
    n_ccw_loci: int | None
    n_ccw_det: int | None
    min_distance: float


def _refine(s: np.ndarray, f_eval, max_pass: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Insert contour midpoints where the eigenvalues of L jump or det(I + L) turns > pi/4."""
    vals = f_eval(s)
    for _ in range(max_pass):
        lam = np.sort_complex(vals)
        d = np.prod(1.0 + vals, axis=1)
        jump = np.abs(np.diff(np.unwrap(np.angle(d)))) > np.pi / 4
        rel = np.abs(np.diff(lam, axis=0)).max(axis=1) / (1 + np.abs(lam[1:]).max(axis=1))
        bad = np.flatnonzero(jump | (rel > 0.2))
        if bad.size == 0 or s.size > 40000:
            break
        mid = 0.5 * (s[bad] + s[bad + 1])
        s = np.insert(s, bad + 1, mid)
        vals = np.insert(vals, bad + 1, f_eval(mid), axis=0)
    return s, vals


def contour_response(L: ct.StateSpace, omega: ArrayLike | None = None
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Tracked eigenvalues of L(s) along the refined, indented upper-half Nyquist contour.

    Returns the contour points s (complex, w >= 0) and the loci, shape (m, len(s)).

    Parameters
    ----------
    L : control.StateSpace
        Square continuous-time loop transmission.
    omega : array_like or None
        Frequency grid in rad/s (None: `default_omega` of the poles of L); midpoints are
        inserted where the loci jump.

    Returns
    -------
    s : numpy.ndarray
        Complex contour points of the upper half (w >= 0), shape (n_s,).
    loci : numpy.ndarray
        Complex eigenvalues of L(s), tracked into branches, shape (m, n_s).

    Examples
    --------
    >>> import control as ct
    >>> s, loci = contour_response(ct.ss(ct.tf([1], [1, 1])))
    >>> complex(s[0]), complex(loci[0, 0])
    (0j, (1+0j))
    """
    if not isinstance(L, ct.StateSpace):
        raise TypeError(f"L must be a control.StateSpace, not {type(L)}")
    if L.ninputs != L.noutputs:
        raise ValueError(f"L must be square, got {L.noutputs}x{L.ninputs}")
    check_model("L", L)
    poles = np.linalg.eigvals(L.A) if L.nstates else np.zeros(0)
    w = default_omega(poles) if omega is None else check_omega(omega)
    s0 = nyquist_contour(w, poles)

    def f_eval(s):
        return np.linalg.eigvals(eval_ss(L.A, L.B, L.C, L.D, s))

    s, vals = _refine(s0, f_eval)
    return s, track_loci(vals).T


def generalized_nyquist(L: ct.StateSpace, omega: ArrayLike | None = None) -> NyquistCount:
    """Count encirclements of -1 by the characteristic loci of a square loop L(s).

    The closed loop (I + L)^-1 is stable iff the count equals the number of open right-half
    plane poles of L (imaginary-axis poles are indented on the right: see `nyquist_contour`).
    When a locus passes through -1 (to 1e-12) the counts are None.

    Parameters
    ----------
    L : control.StateSpace
        Square continuous-time loop transmission.
    omega : array_like or None
        Frequency grid in rad/s (None: `default_omega` of the poles of L).

    Returns
    -------
    NyquistCount
        The contour, the loci and the encirclement counts from the loci and from
        det(I + L).

    Examples
    --------
    >>> import control as ct
    >>> generalized_nyquist(ct.ss(ct.tf([2], [1, -1]))).n_ccw_loci  # 2/(s-1): one encirclement
    1
    """
    s, loci = contour_response(L, omega)
    dist = float(np.abs(1.0 + loci).min())
    if dist <= 1e-12:
        return NyquistCount(s=s, loci=loci, n_ccw_loci=None, n_ccw_det=None, min_distance=dist)
    n_loci = count_encirclements(np.vstack([loci, np.conj(loci[:, ::-1])]), -1.0)
    d = np.prod(1.0 + loci, axis=0)
    n_det = count_encirclements(np.vstack([d, np.conj(d[::-1])]), 0.0)
    return NyquistCount(s=s, loci=loci, n_ccw_loci=n_loci, n_ccw_det=n_det, min_distance=dist)
