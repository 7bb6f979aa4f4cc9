"""numba step kernel of a friction mechanism (saturation, Dahl friction, mass, linear modes).

The paper's surrogate voice coil (``ndclab.obrien2019.Mechanism``) is one such mechanism; any
object with ``params_array(dt)`` and ``initial_state()`` (the :class:`KernelMechanism`
protocol) can be run by the NDC simulator.

**Calling convention** (for closed-loop kernels written elsewhere, e.g. the NDC simulator).
Build the plain arrays once, in Python::

    p = mech.params_array(dt)        # float64 vector, layout below; dt = sample period (s)
    x = mech.initial_state()         # float64 vector, length state_size(p)

then, inside a numba loop, per sample k::

    y_k = mech_output(x, p)          # sensor signal (V) of the current state
    u_k = ...                        # controller (may use y_k)
    y_next = mech_step_inplace(x, u_k, p, dt)   # advances x over one period, returns y_{k+1}

``mech_step(x, u, p, dt) -> (x_new, y_new)`` is the same update without side effects (it copies
``x``); ``mech_run(x0, u, p, dt) -> (y, x_final)`` runs a whole input record (y[k] is the output
*before* u[k] is applied, so y[0] = mech_output(x0)). The drive ``u`` (V) is held constant over
the period (ZOH) and clipped to +-p[IDX_ULIM] (inf = no clipping). ``dt`` must equal the period
the arrays were built for (checked: ValueError otherwise).

State ``x = [q, v, z, r_1..r_nr]``: mass position q (m), velocity v (m/s), Dahl friction state z
(m; friction force sigma0*z), states of the linear "rest of P" R(s) (sensor electronics, helical
spring zero-pole pair, high-frequency modes), driven by the sensed position ks*q.

Integration, per period, ``n_sub`` sub-steps of h = dt/n_sub:

* LuGre friction without micro-damping (sigma1 = 0; the viscous term is in c), i.e. a Dahl
  model whose level has a Stribeck breakaway, g(v) = Fc + (Fs - Fc) exp(-(v/vs)^2), updated
  implicitly in |v|:  z <- (z + v h) / (1 + sigma0 |v| h / g(v)),
  which keeps |sigma0 z| <= max g exactly and is unconditionally stable (Fc = 0: no friction);
* mass, semi-implicit Euler with implicit viscous damping:
  v <- (v + h (F - k q - sigma0 z)/m) / (1 + h c/m),  q <- q + h v;
* R(s): exact ZOH matrices for h (computed in ``params_array``), input ks*q held over the sub-step.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numba import njit

from ndclab import validate

__all__ = [
    "KernelMechanism",
    "IDX_DT",
    "IDX_NSUB",
    "IDX_M",
    "IDX_C",
    "IDX_K",
    "IDX_FPV",
    "IDX_KS",
    "IDX_FC",
    "IDX_FS",
    "IDX_VS",
    "IDX_SIGMA0",
    "IDX_ULIM",
    "IDX_NR",
    "N_HEAD",
    "pack_params",
    "state_size",
    "mech_output",
    "mech_step_inplace", "mech_step_buffered",
    "mech_step",
    "mech_run",
]


@runtime_checkable
class KernelMechanism(Protocol):
    """What the NDC simulator needs of a nonlinear mechanism: the kernel's plain arrays."""

    def params_array(self, dt: float) -> np.ndarray:
        """Parameter vector for sample period `dt` (s), in the layout described above.

        Parameters
        ----------
        dt : float
            Sample period in s; the kernel functions must then be called with the same `dt`.

        Returns
        -------
        numpy.ndarray
            float64 vector: the ``N_HEAD`` header entries (indices ``IDX_*``) followed by
            the row-major ZOH matrices of R(s) (see `pack_params`).
        """
        ...

    def initial_state(self) -> np.ndarray:
        """State vector at rest, of length ``state_size(params_array(dt))``.

        Returns
        -------
        numpy.ndarray
            float64 state ``[q, v, z, r_1..r_nr]`` of the mechanism at rest.
        """
        ...

(IDX_DT, IDX_NSUB, IDX_M, IDX_C, IDX_K, IDX_FPV, IDX_KS, IDX_FC, IDX_FS, IDX_VS, IDX_SIGMA0,
 IDX_ULIM, IDX_NR) = range(13)
N_HEAD = 13


def pack_params(head: np.ndarray, Ad: np.ndarray, Bd: np.ndarray, Cd: np.ndarray,
                Dd: float) -> np.ndarray:
    """Concatenate the header and the row-major ZOH matrices of R(s) into one float64 array.

    Parameters
    ----------
    head : numpy.ndarray
        The ``N_HEAD`` header entries, indexed by the ``IDX_*`` constants.
    Ad, Bd, Cd : numpy.ndarray
        ZOH matrices of R(s) for one sub-step: Ad of shape (nr, nr), Bd and Cd of nr
        entries each (raveled); nr must equal ``head[IDX_NR]``.
    Dd : float
        Direct feed-through of R(s).

    Returns
    -------
    numpy.ndarray
        float64 vector ``[head, Ad.ravel(), Bd.ravel(), Cd.ravel(), Dd]``, length
        ``N_HEAD + nr * nr + 2 * nr + 1``.

    Raises
    ------
    TypeError
        If an argument does not hold real numbers.
    ValueError
        If `head` has not ``N_HEAD`` entries, holds NaN or an infinite entry other than
        ``head[IDX_ULIM]`` (+inf: no clipping), or if ``head[IDX_NR]`` is not a whole number
        >= 0; if a matrix has a non-finite entry or a size that does not fit nr.

    Examples
    --------
    >>> head = np.zeros(N_HEAD)
    >>> head[[IDX_DT, IDX_NSUB, IDX_M, IDX_ULIM, IDX_NR]] = 1e-3, 1, 1.0, np.inf, 1
    >>> pack_params(head, np.eye(1), np.ones(1), np.ones(1), 0.0).size
    17
    """
    h = validate.array(head, "head", finite=False, ndim=1)
    if h.size != N_HEAD:
        raise ValueError(f"head={validate.show(head)} must have N_HEAD={N_HEAD} "
                         f"entries, got {h.size}")
    bad = np.isnan(h) | (np.isinf(h) & (np.arange(N_HEAD) != IDX_ULIM))
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"head[{i}]={float(h[i])!r} must be finite")
    if not h[IDX_ULIM] >= 0:
        raise ValueError(f"head[IDX_ULIM]={float(h[IDX_ULIM])!r} must be >= 0 (inf: no clipping)")
    nr = int(h[IDX_NR])
    if nr < 0 or nr != h[IDX_NR]:
        raise ValueError(f"head[IDX_NR]={float(h[IDX_NR])!r} must be a whole number >= 0")
    a = validate.array(Ad, "Ad")
    if a.shape != (nr, nr):
        raise ValueError(f"Ad={validate.show(Ad)} must have shape ({nr}, {nr}) "
                         f"(nr = head[IDX_NR]), got {a.shape}")
    b, c = validate.array(Bd, "Bd"), validate.array(Cd, "Cd")
    for name, v, given in (("Bd", b, Bd), ("Cd", c, Cd)):
        if v.size != nr:
            raise ValueError(f"{name}={validate.show(given)} must have nr = head[IDX_NR] = {nr} "
                             f"entries, got {v.size}")
    dd = validate.real(Dd, "Dd")
    return np.concatenate([h, a.ravel(), b.ravel(), c.ravel(), [dd]])


@njit(cache=True)
def state_size(p):
    """Length of the state vector for parameter array ``p``."""
    return 3 + int(p[IDX_NR])


@njit(cache=True)
def mech_output(x, p):
    """Sensor signal (V) of state ``x``: y = Cd r + Dd ks q."""
    nr = int(p[IDX_NR])
    off_c = N_HEAD + nr * nr + nr
    y = p[off_c + nr] * p[IDX_KS] * x[0]
    for i in range(nr):
        y += p[off_c + i] * x[3 + i]
    return y


@njit(cache=True)
def mech_step_inplace(x, u, p, dt):
    """Advance ``x`` in place over one period with drive ``u`` (V); return the new output."""
    return mech_step_buffered(x, u, p, dt, np.empty(int(p[IDX_NR])))


@njit(cache=True, inline="always")
def mech_step_buffered(x, u, p, dt, tmp):
    """:func:`mech_step_inplace` with a caller-owned scratch array ``tmp`` (length >= nr).

    Closed-loop kernels call it every sample, so it allocates nothing.
    """
    if abs(dt - p[IDX_DT]) > 1e-9 * p[IDX_DT]:
        raise ValueError("dt differs from the period the parameter array was built for")
    nsub = int(p[IDX_NSUB])
    h = dt / nsub
    m, c, k = p[IDX_M], p[IDX_C], p[IDX_K]
    ks, fc, s0 = p[IDX_KS], p[IDX_FC], p[IDX_SIGMA0]
    fbr, vs = p[IDX_FS], p[IDX_VS]
    lim = p[IDX_ULIM]
    nr = int(p[IDX_NR])
    ua = u
    if ua > lim:
        ua = lim
    elif ua < -lim:
        ua = -lim
    force = p[IDX_FPV] * ua
    friction = fc > 0.0 and s0 > 0.0
    q, v, z = x[0], x[1], x[2]
    off_a = N_HEAD
    off_b = off_a + nr * nr
    for _ in range(nsub):
        ff = 0.0
        if friction:
            g = fc + (fbr - fc) * np.exp(-((v / vs) ** 2))
            z = (z + v * h) / (1.0 + s0 * abs(v) * h / g)
            ff = s0 * z
        v = (v + h * (force - k * q - ff) / m) / (1.0 + h * c / m)
        q = q + h * v
        rin = ks * q
        for i in range(nr):
            acc = p[off_b + i] * rin
            for j in range(nr):
                acc += p[off_a + i * nr + j] * x[3 + j]
            tmp[i] = acc
        for i in range(nr):
            x[3 + i] = tmp[i]
    x[0], x[1], x[2] = q, v, z
    return mech_output(x, p)


@njit(cache=True)
def mech_step(x, u, p, dt):
    """Pure version of :func:`mech_step_inplace`: returns ``(x_new, y_new)``, ``x`` unchanged."""
    xn = x.copy()
    y = mech_step_inplace(xn, u, p, dt)
    return xn, y


@njit(cache=True)
def mech_run(x0, u, p, dt):
    """Run a drive record ``u`` (V); returns ``(y, x_final)``, y[k] measured before u[k]."""
    x = x0.copy()
    n = u.shape[0]
    y = np.empty(n)
    yk = mech_output(x, p)
    for kk in range(n):
        y[kk] = yk
        yk = mech_step_inplace(x, u[kk], p, dt)
    return y, x
