"""numba kernels for the sampled NDC loop (controller bank, algebraic-loop solve, plant)."""

from __future__ import annotations

import numpy as np
from numba import njit

from ndclab.nonlinear.mechanism_kernel import IDX_NR, mech_output, mech_step_buffered

__all__ = ["solve_u", "run_linear", "run_mech", "bank_update"]


@njit(cache=True, inline="always")
def _sat(u, lim):
    if u > lim:
        return lim
    if u < -lim:
        return -lim
    return u


@njit(cache=True, inline="always")
def solve_u(v, bp, hb, slope):
    """Return the unique root u of h(u) = v, h increasing piecewise linear with kinks ``bp``.

    The kinks ``bp`` are sorted.

    ``hb`` = h(bp) and ``slope`` (beyond every kink) are precomputed per run; a bisection over
    the breakpoints finds the affine segment, then linear interpolation is exact (O(log m)).
    """
    nbp = bp.shape[0]
    if v <= hb[0]:
        return bp[0] + (v - hb[0]) / slope
    if v >= hb[nbp - 1]:
        return bp[nbp - 1] + (v - hb[nbp - 1]) / slope
    lo, hi = 0, nbp - 1  # invariant: hb[lo] < v < hb[hi]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if hb[mid] >= v:
            hi = mid
        else:
            lo = mid
    return bp[lo] + (bp[hi] - bp[lo]) * (v - hb[lo]) / (hb[hi] - hb[lo])


@njit(cache=True, inline="always")
def bank_update(inp, A, band, banded, cols, B, blk, x, tmp):
    """X <- A x + B inp[blk] over the flat bank state (tridiagonal fast path when modal)."""
    N = x.shape[0]
    if banded:
        for r in range(N):
            acc = B[r] * inp[blk[r]] + band[r, 1] * x[r]
            if r > 0:
                acc += band[r, 0] * x[r - 1]
            if r + 1 < N:
                acc += band[r, 2] * x[r + 1]
            tmp[r] = acc
    else:
        for r in range(N):
            acc = B[r] * inp[blk[r]]
            for c in range(cols[r, 0], cols[r, 1]):
                acc += A[r, c] * x[c]
            tmp[r] = acc
    for r in range(N):
        x[r] = tmp[r]


@njit(cache=True, inline="always")
def _ndc_step(y, A, band, banded, cols, B, Cv, D, blk, x, lims, kg, bp, hb, slope, inp, tmp,
              bout):
    """One controller sample: returns u; fills bout (B1.., B3 outputs) and updates the bank."""
    nb = D.shape[0]
    e = -y
    v = D[0] * e
    for r in range(x.shape[0]):
        v += Cv[r] * x[r]
    u = solve_u(v, bp, hb, slope)
    inp[0] = e
    for i in range(1, nb - 1):
        b = kg[i] * _sat(u, lims[i - 1])
        bout[i - 1] = b
        inp[i] = b
    b3 = _sat(u, lims[nb - 2])
    bout[nb - 2] = b3
    inp[nb - 1] = u - kg[nb - 1] * b3
    bank_update(inp, A, band, banded, cols, B, blk, x, tmp)
    return u


@njit(cache=True, inline="always")
def _record(k, y, u, bout, blowup, y_out, u_out, b_out):
    """Store sample k of y, u and the NDC outputs.

    Returns False (nothing stored) once |u| or |y| reaches ``blowup``.
    """
    if not (abs(u) < blowup and abs(y) < blowup):
        return False
    y_out[k] = y
    u_out[k] = u
    for i in range(bout.shape[0]):
        b_out[i, k] = bout[i]
    return True


@njit(cache=True)
def run_linear(A, band, banded, cols, B, Cv, D, blk, x0, lims, kg, bp, hb, slope, Ap, Bp, Cp,
               xp0, d, blowup, y_out, u_out, b_out):
    """Run the closed loop with a discrete linear plant x+ = Ap x + Bp a, y = Cp x.

    Driver input a = k0 sat(u, B3) + d.  Returns the index of divergence or -1.
    """
    n_steps = d.shape[0]
    x = x0.copy()
    xp = xp0.copy()
    npl = xp.shape[0]
    tmp = np.zeros(max(x.shape[0], npl, 1))
    inp = np.zeros(D.shape[0])
    bout = np.zeros(D.shape[0] - 1)
    for k in range(n_steps):
        y = 0.0
        for j in range(npl):
            y += Cp[j] * xp[j]
        u = _ndc_step(y, A, band, banded, cols, B, Cv, D, blk, x, lims, kg, bp, hb, slope, inp,
                      tmp, bout)
        if not _record(k, y, u, bout, blowup, y_out, u_out, b_out):
            return k
        a = kg[0] * bout[bout.shape[0] - 1] + d[k]
        for r in range(npl):
            acc = Bp[r] * a
            for c in range(npl):
                acc += Ap[r, c] * xp[c]
            tmp[r] = acc
        for r in range(npl):
            xp[r] = tmp[r]
    return -1


# This loop inlines the mechanism step of nonlinear.mechanism_kernel.  numba keys its on-disk
# cache on the caller's file only, so the hash of that file is written here: a change there
# must update MECHANISM_KERNEL_SHA256 (tests/test_ndcsim.py checks it), which changes this file
# and so invalidates the cached run_mech (5-8 s of compilation saved at every kernel start).
MECHANISM_KERNEL_SHA256 = "eb7091a7b5cec37b"


@njit(cache=True)
def run_mech(A, band, banded, cols, B, Cv, D, blk, x0, lims, kg, bp, hb, slope, p, xm0, d, blowup,
             y_out, u_out, b_out):
    """Run the closed loop with the nonlinear mechanism of ``nonlinear.mechanism_kernel``.

    The mechanism is e.g. the surrogate voice coil.

    Driver input a = k0 B3(u) + d, clipped again by the mechanism (voice-coil limit).
    Returns the index of divergence or -1.
    """
    n_steps = d.shape[0]
    dt = p[0]
    x = x0.copy()
    xm = xm0.copy()
    tmp = np.zeros(max(x.shape[0], 1))
    inp = np.zeros(D.shape[0])
    bout = np.zeros(D.shape[0] - 1)
    nb3 = bout.shape[0] - 1
    mtmp = np.empty(max(int(p[IDX_NR]), 1))
    y = mech_output(xm, p)
    for k in range(n_steps):
        u = _ndc_step(y, A, band, banded, cols, B, Cv, D, blk, x, lims, kg, bp, hb, slope, inp,
                      tmp, bout)
        if not _record(k, y, u, bout, blowup, y_out, u_out, b_out):
            return k
        y = mech_step_buffered(xm, kg[0] * bout[nb3] + d[k], p, dt, mtmp)
    return -1
