"""LTI helpers shared by the nonlinear modules: minimal realizations, zpk sections, SISO checks.

python-control 0.10.2 needs slycot for ``minreal`` on state space; these orthogonal
Krylov-projection versions need only numpy.
"""

from __future__ import annotations

from typing import Any, Sequence

import control as ct
import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike

from ndclab import validate

__all__ = ["as_siso", "freqresp_siso", "hstack", "minimal_realization", "siso_ratio",
           "sparse_realization", "zpk_to_ss"]



def check_model(name: str, sys: Any) -> None:
    """Raise ValueError when the coefficients of an LTI model `sys` are not all finite.

    Parameters
    ----------
    name : str
        Name of the argument, used in the error messages.
    sys : control.LTI
        StateSpace, TransferFunction or FrequencyResponseData (other objects pass).

    Examples
    --------
    >>> check_model("G", ct.tf([1], [1, 1]))
    """
    if isinstance(sys, ct.StateSpace):
        mats = [sys.A, sys.B, sys.C, sys.D]
    elif isinstance(sys, ct.TransferFunction):
        mats = [c for rows in (sys.num, sys.den) for row in rows for c in row]
    elif isinstance(sys, ct.FrequencyResponseData):
        mats = [sys.frdata, sys.omega]
    else:
        return
    if not all(np.all(np.isfinite(np.asarray(m))) for m in mats):
        raise ValueError(f"{name} has NaN or inf coefficients")


def as_siso(sys: ct.StateSpace | ct.TransferFunction | float, name: str) -> ct.StateSpace:
    """Return ``sys`` as a continuous-time SISO StateSpace, validating it.

    Parameters
    ----------
    sys : control.StateSpace, control.TransferFunction or float
        SISO continuous-time system; a real number is a static gain.
    name : str
        Name of the argument, used in the error messages.

    Returns
    -------
    control.StateSpace
        `sys` itself when it is a StateSpace, else its realization (no states for a gain).
    """
    if not isinstance(name, str):
        raise TypeError(f"{name=} must be a str")
    if isinstance(sys, (int, float, np.floating, np.integer)) and not isinstance(sys, bool):
        return ct.ss([], [], [], [[validate.real(sys, name)]])
    if not isinstance(sys, (ct.StateSpace, ct.TransferFunction)):
        raise TypeError(f"{name} must be a control.StateSpace or TransferFunction, got {type(sys)}")
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise ValueError(f"{name} must be SISO, got {sys.noutputs}x{sys.ninputs}")
    if sys.dt not in (0, None):
        raise ValueError(f"{name} must be continuous-time, got {name}.dt={sys.dt}")
    check_model(name, sys)
    out = ct.ss(sys) if isinstance(sys, ct.TransferFunction) else sys
    if not np.all(np.isfinite(out.A)) or not np.all(np.isfinite(out.D)):
        raise ValueError(f"{name} has non-finite matrices")
    return out


def _krylov_basis(A: np.ndarray, B: np.ndarray, rtol: float) -> np.ndarray:
    """Orthonormal basis of the reachable subspace of (A, B) by block Arnoldi."""
    n = A.shape[0]
    V = np.zeros((n, 0))
    W = B.copy()
    for _ in range(n + 1):
        norm_w = np.linalg.norm(W)
        for _ in range(2):  # twice is enough (Kahan-Parlett)
            W = W - V @ (V.T @ W)
        if W.size == 0 or norm_w == 0.0:
            break
        U, s, _ = np.linalg.svd(W, full_matrices=False)
        keep = s > rtol * norm_w
        if not np.any(keep):
            break
        V = np.hstack([V, U[:, keep]])
        if V.shape[1] >= n:
            break
        W = A @ U[:, keep]
    return V


def minimal_realization(sys: ct.StateSpace, rtol: float = 1e-9) -> ct.StateSpace:
    """Remove uncontrollable and unobservable states (orthogonal Krylov projection, no slycot).

    Parameters
    ----------
    sys : control.StateSpace
        System to reduce.
    rtol : float
        Relative tolerance on the new Krylov directions.

    Returns
    -------
    control.StateSpace
        Minimal realisation with the same transfer matrix.

    Examples
    --------
    >>> import control as ct
    >>> G = ct.ss([[-1, 0], [0, -2]], [[1], [0]], [[1, 1]], [[0]])
    >>> minimal_realization(G).nstates
    1
    """
    if not isinstance(sys, ct.StateSpace):
        raise TypeError(f"sys must be a control.StateSpace, got {type(sys)}")
    check_model("sys", sys)
    validate.real(rtol, "rtol", ">0")
    if sys.nstates == 0:
        return sys
    A, B, C, D = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
    V = _krylov_basis(A, B, rtol)
    A, B, C = V.T @ A @ V, V.T @ B, C @ V
    W = _krylov_basis(A.T, C.T, rtol)
    A, B, C = W.T @ A @ W, W.T @ B, C @ W
    return ct.ss(A, B, C, D, sys.dt)


def _zpk(sys: ct.StateSpace) -> tuple[np.ndarray, np.ndarray, float]:
    """Zeros, poles and high-frequency gain of a SISO StateSpace."""
    sys = minimal_realization(sys)
    p = np.linalg.eigvals(sys.A) if sys.nstates else np.zeros(0, complex)
    z = np.asarray(sys.zeros(), dtype=complex) if sys.nstates else np.zeros(0, complex)
    scale = max(1.0, np.max(np.abs(p), initial=1.0))
    z = _symmetrize(_cluster(z[np.abs(z) < 1e8 * scale]))
    p = _symmetrize(_cluster(p))
    mags = np.abs(np.concatenate([p, z]))
    mags = mags[mags > 0]
    s0 = 1j * 1.37 * (np.exp(np.mean(np.log(mags))) if mags.size else 1.0)
    g = complex(np.squeeze(sys(s0)))
    k = g * np.prod(s0 - p) / np.prod(s0 - z)
    return z, p, float(k.real)


def _groups(roots: np.ndarray) -> list[np.ndarray]:
    """Group roots into conjugate pairs, real pairs and at most one single real root."""
    roots = np.asarray(roots, dtype=complex)
    cplx = roots[roots.imag > 1e-12 * np.maximum(1.0, np.abs(roots))]
    real = np.sort(roots[np.abs(roots.imag) <= 1e-12 * np.maximum(1.0, np.abs(roots))].real)
    out = [np.array([r, np.conj(r)]) for r in sorted(cplx, key=abs)]
    out += [real[i : i + 2].astype(complex) for i in range(0, real.size, 2)]
    return out


def _section_ss(zeros: np.ndarray, poles: np.ndarray) -> ct.StateSpace:
    """StateSpace of prod(s - z) / prod(s - p) for <= 2 poles, deg num <= deg den."""
    num = np.real(np.poly(zeros)) if zeros.size else np.array([1.0])
    den = np.real(np.poly(poles))
    return ct.ss(ct.tf(num, den))


def zpk_to_ss(z: Sequence[complex], p: Sequence[complex], k: float) -> ct.StateSpace:
    """Well-conditioned StateSpace of k prod(s - z)/prod(s - p) as a cascade of sections.

    Parameters
    ----------
    z, p : sequence of complex
        Zeros and poles (rad/s), closed under conjugation; no more zeros than poles.
    k : float
        Gain k in front of the products (not the DC gain).

    Returns
    -------
    control.StateSpace
        Series connection of first- and second-order sections, balanced by a diagonal
        similarity.
    """
    z = validate.array(z, "z", dtype=complex, ndim=1)
    p = validate.array(p, "p", dtype=complex, ndim=1)
    validate.real(k, "k")
    if z.size > p.size:
        raise ValueError(f"improper zpk: {z.size=} > {p.size=}")
    pg, zg = _groups(p), _groups(z)
    pg.sort(key=lambda g: (-g.size, float(np.max(np.abs(g)))))
    zg.sort(key=lambda g: (-g.size, float(np.max(np.abs(g)))))
    sys = ct.ss([], [], [], [[float(k)]])
    for i, poles in enumerate(pg):
        zeros = zg[i] if i < len(zg) else np.zeros(0, complex)
        sys = _section_ss(zeros, poles) * sys
    if sys.nstates:
        _, (sc, _perm) = sla.matrix_balance(sys.A, permute=False, separate=True)
        A = sys.A * sc[None, :] / sc[:, None]
        sys = ct.ss(A, sys.B / sc[:, None], sys.C * sc[None, :], sys.D)
    return sys


def _cluster(roots: np.ndarray, rtol: float = 1e-5) -> np.ndarray:
    """Replace each cluster of roots closer than rtol*|r| by its mean.

    The eigenvalues of a defective (repeated) root split by ~(eps |A|)^(1/k); their mean is
    accurate to round-off, so clustering restores exact multiple roots (and exact reals).
    """
    roots = np.asarray(roots, dtype=complex)
    out = roots.copy()
    done = np.zeros(roots.size, dtype=bool)
    for i in range(roots.size):
        if done[i]:
            continue
        near = (~done) & (np.abs(roots - roots[i]) <= rtol * max(1.0, abs(roots[i])))
        mean = roots[near].mean()
        if np.all(np.abs(roots[near].imag) <= rtol * max(1.0, abs(roots[i]))):
            mean = complex(mean.real, 0.0)
        out[near] = mean
        done |= near
    return out


def _symmetrize(roots: np.ndarray) -> np.ndarray:
    """Exact conjugate symmetry: reals, upper-half roots and their exact conjugates."""
    roots = np.asarray(roots, dtype=complex)
    tol = 1e-9 * np.maximum(1.0, np.abs(roots))
    real = roots[np.abs(roots.imag) <= tol].real
    upper = roots[roots.imag > tol]
    lower = roots[roots.imag < -tol]
    if upper.size != lower.size:  # unpaired complex roots: keep the real parts
        n = min(upper.size, lower.size)
        real = np.concatenate([real, np.sort_complex(upper)[n:].real,
                               np.sort_complex(lower)[n:].real])
        upper = np.sort_complex(upper)[:n]
    upper = np.sort_complex(upper)
    return np.concatenate([real.astype(complex), upper, np.conj(upper)])


def _cancel(z: np.ndarray, p: np.ndarray, rtol: float) -> tuple[np.ndarray, np.ndarray]:
    """Cancel common zeros and poles (|z - p| <= rtol * max(1, |p|)) in conjugate pairs."""
    z, p = list(z), list(p)
    for zi in [r for r in z if r.imag >= 0]:
        if zi not in z or not p:
            continue
        d = np.abs(np.array(p) - zi)
        j = int(np.argmin(d))
        if d[j] > rtol * max(1.0, abs(zi)) or (p[j].imag == 0) != (zi.imag == 0):
            continue
        pj = p.pop(j)
        z.remove(zi)
        if zi.imag != 0:
            z.remove(np.conj(zi))
            p.remove(np.conj(pj))
    return np.array(z, dtype=complex), np.array(p, dtype=complex)


def siso_ratio(num: ct.StateSpace | ct.TransferFunction | float,
               den: ct.StateSpace | ct.TransferFunction | float, *,
               roll_off_hz: float = 2000.0, rtol: float = 1e-7) -> ct.StateSpace:
    """Proper, stable rational realisation of num(s)/den(s) (e.g. Pj/P or C/CAS).

    Common roots are cancelled.  Poles in the closed right half plane (zeros of ``den``) are
    reflected to the left half plane (same modulus, different phase); if the ratio is improper,
    real poles at ``roll_off_hz`` are added.  Otherwise the ratio is exact.

    Parameters
    ----------
    num, den : control.StateSpace, control.TransferFunction or float
        SISO continuous-time systems (a float is a static gain).
    roll_off_hz : float
        Frequency of the poles added to make an improper ratio proper.
    rtol : float
        Relative tolerance for pole-zero cancellation.

    Returns
    -------
    control.StateSpace
        Stable, proper realisation of the ratio (see `zpk_to_ss`).

    Examples
    --------
    >>> import control as ct
    >>> s = ct.tf('s')
    >>> R = siso_ratio(2 / (s + 1), 1 / (s + 1))
    >>> round(float(R.D[0, 0]), 6), R.nstates
    (2.0, 0)
    """
    validate.real(roll_off_hz, "roll_off_hz", ">0")
    validate.real(rtol, "rtol", ">0")
    zn, pn, kn = _zpk(as_siso(num, "num"))
    zd, pd, kd = _zpk(as_siso(den, "den"))
    if kd == 0.0:
        raise ValueError("den must not be identically zero")
    z, p = _cancel(np.concatenate([zn, pd]), np.concatenate([pn, zd]), rtol)
    p = np.where(p.real >= 0, -np.abs(p.real) - 1e-9 * np.maximum(1, np.abs(p)) + 1j * p.imag, p)
    extra = z.size - p.size
    wr = 2 * np.pi * roll_off_hz
    if extra > 0:
        p = np.concatenate([p, -wr * np.ones(extra)])
    return zpk_to_ss(z, p, kn / kd * (wr**extra if extra > 0 else 1.0))


def hstack(blocks: Sequence[ct.StateSpace]) -> ct.StateSpace:
    """Build the 1 x k StateSpace [G1, ..., Gk] from SISO blocks (block-diagonal states).

    Parameters
    ----------
    blocks : sequence of control.StateSpace
        SISO blocks G1..Gk (any number of states each).

    Returns
    -------
    control.StateSpace
        One output, k inputs; the states of Gj are stacked in the order of `blocks`.
    """
    if isinstance(blocks, (str, bytes)) or not hasattr(blocks, "__iter__"):
        raise TypeError(f"blocks={blocks!r} must be a sequence of SISO StateSpace")
    blocks = list(blocks)
    if not blocks:
        raise ValueError(f"{blocks=} must not be empty")
    for i, b in enumerate(blocks):
        if not isinstance(b, ct.StateSpace):
            raise TypeError(f"blocks[{i}] must be a control.StateSpace, got {type(b)}")
        if b.ninputs != 1 or b.noutputs != 1:
            raise ValueError(f"blocks[{i}] must be SISO, got {b.noutputs}x{b.ninputs}")
    As = [b.A for b in blocks]
    A = sla.block_diag(*As) if sum(a.shape[0] for a in As) else np.zeros((0, 0))
    n = A.shape[0]
    B = np.zeros((n, len(blocks)))
    C = np.zeros((1, n))
    i = 0
    for j, b in enumerate(blocks):
        B[i : i + b.nstates, j] = b.B[:, 0]
        C[0, i : i + b.nstates] = b.C[0]
        i += b.nstates
    D = np.array([[float(b.D[0, 0]) for b in blocks]])
    return ct.ss(A, B, C, D)


def sparse_realization(A: np.ndarray, B: np.ndarray,
                       C: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Similar realisation with a sparse A: real modal (1x1/2x2 blocks) or real Schur.

    A is first balanced by an exact power-of-two diagonal similarity (LAPACK ``gebal``): the
    realisations built by interconnection (e.g. TNDC3 = (C - CAS) P / (1 + CAS P)) have states
    of very different scales, and unbalanced their eigenvector matrix has cond ~1e9 although
    the poles are distinct.  The modal form costs O(n) per sample instead of O(n^2); it is used
    when the eigenvector matrix of the balanced A is well conditioned (cond < 1e6), otherwise
    the orthogonal real Schur form of the balanced A.  Works for discrete or continuous A.

    Parameters
    ----------
    A, B, C : numpy.ndarray
        (n, n), (n,) and (n,) of a SISO realisation (input vector B, output vector C).

    Returns
    -------
    A, B, C : numpy.ndarray
        The similar realisation T^-1 A T, T^-1 B, C T (A C-contiguous).

    Examples
    --------
    >>> A = np.array([[-1.0, 1e6], [0.0, -2.0]])  # distinct poles, badly scaled states
    >>> Ar, Br, Cr = sparse_realization(A, np.array([0.0, 1.0]), np.array([1.0, 0.0]))
    >>> float(np.abs(Ar - np.diag(np.diag(Ar))).max()), np.sort(np.diag(Ar)).tolist()
    (0.0, [-2.0, -1.0])
    >>> round(float(Cr @ np.linalg.solve(-Ar, Br)), 6)  # DC gain 1e6 / 2 kept
    500000.0
    """
    A = validate.array(A, "A", ndim=2)
    B, C = validate.array(B, "B", ndim=1), validate.array(C, "C", ndim=1)
    if A.shape[1] != A.shape[0]:
        raise ValueError(f"A.shape={A.shape} must be square")
    for name, v in (("B", B), ("C", C)):
        if v.size != A.shape[0]:
            raise ValueError(f"{name}.shape={v.shape} must be ({A.shape[0]},) to match A")
    if A.shape[0] == 0:
        return A, B, C
    Ab, (scale, _) = sla.matrix_balance(A, permute=False, separate=True)
    Bb, Cb = B / scale, C * scale
    lam, V = np.linalg.eig(Ab)
    if np.linalg.cond(V) < 1e6:
        Ar, T = sla.cdf2rdf(lam, V)
        Ti = np.linalg.inv(T)
        return np.ascontiguousarray(Ar), Ti @ Bb, Cb @ T
    Tq, Z = sla.schur(Ab, output="real")
    Tq[np.tril_indices_from(Tq, -2)] = 0.0
    return np.ascontiguousarray(Tq), Z.T @ Bb, Cb @ Z


def freqresp_siso(sys: ct.StateSpace, s: ArrayLike) -> np.ndarray:
    """G(s) = C (sI - A)^-1 B + D of a SISO state space at many points, in one batched solve.

    python-control's ``sys(s)`` solves one system per point in a Python loop; for the
    thousands of Welch bins of a spectrum this is the same arithmetic in one LAPACK call.

    Parameters
    ----------
    sys : control.StateSpace
        SISO system (only the first input and output are used).
    s : array_like
        Complex evaluation points, any shape (flattened).

    Returns
    -------
    numpy.ndarray
        Complex G(s), shape (s.size,).

    Examples
    --------
    >>> G = ct.ss(ct.tf([1.0], [1.0, 1.0]))
    >>> freqresp_siso(G, np.array([0.0, 1j])).round(12).tolist()
    [(1+0j), (0.5-0.5j)]
    """
    if not isinstance(sys, ct.StateSpace):
        raise TypeError(f"sys must be a control.StateSpace, got {type(sys)}")
    check_model("sys", sys)
    s = validate.array(s, "s", dtype=complex).ravel()
    A, B = np.asarray(sys.A, dtype=float), np.asarray(sys.B, dtype=float)[:, :1]
    C, D = np.asarray(sys.C, dtype=float)[:1], complex(np.asarray(sys.D)[0, 0])
    if A.shape[0] == 0:
        return np.full(s.shape, D)
    M = s[:, None, None] * np.eye(A.shape[0]) - A
    X = np.linalg.solve(M, np.broadcast_to(B, (s.size, *B.shape)))
    return (C @ X)[:, 0, 0] + D
