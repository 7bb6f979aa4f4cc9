"""The Popov criterion for a SISO loop with one sector nonlinearity."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import control as ct
import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import minimize_scalar

from ndclab import validate
from ndclab.nonlinear.charloci import check_omega, default_omega, eval_ss, minimal_realization
from ndclab.nonlinear.lti import check_model
from ndclab.rig.style import styled

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["PopovResult", "critical_frequencies", "popov_criterion"]


@dataclass(frozen=True)
class PopovResult:
    """Outcome of the Popov criterion for a time-invariant psi in the sector [0, k].

    Attributes
    ----------
    passed : bool
        Some q >= 0 satisfies 1/k + Re[(1 + j w q) G(jw)] > 0 for all w on the grid.
    k : float
        Upper sector bound.
    omega : ndarray
        Frequencies (rad/s).
    x, y : ndarray
        Popov plot: x = Re G(jw), y = w Im G(jw); the condition reads x - q y > -1/k.
    q_min, q_max : float
        Feasible q form the open interval (q_min, q_max) (q_max may be inf; empty when
        q_min >= q_max).
    q : float
        The feasible q with the largest clearance (nan when infeasible).
    k_max : float
        Largest Popov sector bound: sup over q >= 0 of the admissible k (inf if unbounded).
    q_k_max : float
        The q attaining `k_max`.
    """

    passed: bool
    k: float
    omega: np.ndarray
    x: np.ndarray
    y: np.ndarray
    q_min: float
    q_max: float
    q: float
    k_max: float
    q_k_max: float

    @styled
    def plot(self, ax: Axes | None = None) -> Axes:
        """Draw the Popov plot with the Popov line (see `stabplots.plot_popov`).

        Parameters
        ----------
        ax : matplotlib.axes.Axes or None
            Axes to draw on; None draws on the current axes (``plt.gca()``).

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn on.
        """
        from ndclab.nonlinear.stabplots import plot_popov

        return plot_popov(self, ax=ax)


def _popov_line_max(x: np.ndarray, y: np.ndarray, q_hi: float) -> tuple[float, float]:
    """Maximize the concave f(q) = min_w (x - q y) over 0 <= q <= q_hi; return (q, f)."""
    qs = np.concatenate([[0.0], np.logspace(np.log10(q_hi) - 12, np.log10(q_hi), 241)])
    f = np.array([np.min(x - q * y) for q in qs])
    i = int(np.argmax(f))
    lo, hi = qs[max(i - 1, 0)], qs[min(i + 1, qs.size - 1)]
    if hi > lo:
        r = minimize_scalar(lambda q: -np.min(x - q * y), bounds=(lo, hi), method="bounded",
                            options={"xatol": 1e-10 * hi})
        if -r.fun > f[i]:
            return float(r.x), float(-r.fun)
    return float(qs[i]), float(f[i])


def _on_imag_axis(coeffs: np.ndarray, sign: float) -> np.ndarray:
    """Coefficients in w (highest first) of p(sign j w) for the polynomial p(s)."""
    n = coeffs.size - 1
    return np.array([c * (sign * 1j) ** (n - i) for i, c in enumerate(coeffs)])


def _polish(S: ct.StateSpace, w: float) -> float:
    """Move a phase crossover `w` to where the evaluated Im G(jw) is closest to 0.

    The roots of Im[N(jw) D(-jw)] come from the transfer-function coefficients of `S`, which
    carry its conversion's rounding (spurious 1e-13 coefficients): near a lightly damped pole
    Im G changes so fast that such a root is no crossover of `S` (Popov's k_max came out
    1.5e-9 above the Hurwitz limit of 0.125/(s^3 + 0.5395 s^2 + 390.08 s + 195.03)). Secant
    steps on Im G(jw) from `S` itself, kept within 1e-6 of `w`, return the best point tried.
    """
    def im(x: float) -> float:
        return float(eval_ss(S.A, S.B, S.C, S.D, np.array([1j * x]))[0, 0, 0].imag)

    best, f_best = w, abs(im(w))
    x0, x1 = w, w * (1 + 1e-9)
    f0, f1 = im(x0), im(x1)
    for _ in range(8):
        if f1 == f0 or f_best == 0.0:
            break
        x0, f0, x1 = x1, f1, x1 - f1 * (x1 - x0) / (f1 - f0)
        if not abs(x1 - w) <= 1e-6 * w:
            break
        f1 = im(x1)
        if abs(f1) < f_best:
            best, f_best = x1, abs(f1)
    return float(best)


def critical_frequencies(G: ct.StateSpace | ct.TransferFunction) -> np.ndarray:
    """Frequencies (rad/s) a grid must hold to decide a frequency condition on `G` exactly.

    The phase crossovers, where Im G(jw) = 0 (there Popov's condition does not depend on
    the multiplier, and it is 1/k + Re G(jw) > 0), found as the real roots of the
    polynomial Im[N(jw) D(-jw)], and a dense band around every lightly damped pole (ten
    half-power widths each side), where a log grid would step over the resonance.

    Parameters
    ----------
    G : control.StateSpace or control.TransferFunction
        SISO linear system.

    Returns
    -------
    numpy.ndarray
        Increasing positive frequencies (rad/s).

    Examples
    --------
    >>> w = critical_frequencies(ct.tf([1], [1, 3, 3, 1]))  # Im G(jw) = 0 at w = sqrt(3)
    >>> bool(np.any(np.isclose(w, 3 ** 0.5, rtol=1e-9)))
    True
    """
    if not isinstance(G, (ct.StateSpace, ct.TransferFunction)):
        raise TypeError(f"G must be a control StateSpace or TransferFunction, not {type(G)}")
    if G.ninputs != 1 or G.noutputs != 1:
        raise ValueError(f"G must be SISO, got {G.noutputs}x{G.ninputs}")
    check_model("G", G)
    tf = ct.tf(G)
    num = np.atleast_1d(np.squeeze(tf.num[0][0])).astype(float)
    den = np.atleast_1d(np.squeeze(tf.den[0][0])).astype(float)
    P = np.polymul(_on_imag_axis(num, 1.0), _on_imag_axis(den, -1.0)).imag
    P = np.trim_zeros(np.where(np.abs(P) > 1e-13 * np.abs(P).max(initial=0.0), P, 0.0), "f")
    out = []
    if P.size > 1:
        r = np.roots(P)
        S = ct.ss(G)
        out += [_polish(S, float(x.real)) for x in r
                if abs(x.imag) <= 1e-9 * max(1.0, abs(x)) and x.real > 0]
    for p in np.roots(den):
        wn, sig = abs(p), -p.real
        if p.imag > 0 and sig < 0.2 * wn:  # lightly damped: resonance narrower than a decade
            out += list(np.linspace(max(wn - 10 * sig, 1e-12), wn + 10 * sig, 201))
    return np.unique(np.array(out, dtype=float))


def popov_criterion(G: ct.StateSpace | ct.TransferFunction, k: float, *,
                    omega: ArrayLike | None = None) -> PopovResult:
    """Popov criterion (Khalil Thm 7.3) for y = G u, u = -psi(y), psi in [0, k], time invariant.

    G must be SISO, strictly proper and Hurwitz (integrators are not handled). The condition
    1/k + Re G(jw) - q w Im G(jw) > 0 is linear in q at each w, so the feasible q is an
    interval, computed exactly on the frequency grid. The grid always holds the
    `critical_frequencies` of G (its phase crossovers, where the condition is exact and
    independent of q, and dense points around lightly damped poles), so the result never
    claims a sector beyond the Hurwitz (Nyquist) limit.

    Parameters
    ----------
    G : control.StateSpace or control.TransferFunction
        SISO, strictly proper, Hurwitz continuous-time linear part.
    k : float
        Upper bound of the sector [0, k] of psi, positive and finite.
    omega : array_like or None
        Frequency grid in rad/s, 1-D, >= 0 and increasing; None uses a 4000-point log grid
        set by the poles of G. The point w = 0 and the `critical_frequencies` are always
        added.

    Returns
    -------
    PopovResult
        Feasible interval of the Popov multiplier q, the largest Popov sector bound and the
        Popov-plot data.

    Examples
    --------
    >>> import control as ct
    >>> r = popov_criterion(ct.tf([1], [1, 3, 3, 1]), 6.0)  # Popov sector of 1/(s+1)^3 is [0, 8)
    >>> r.passed, round(r.k_max, 2), round(r.q_k_max, 1)
    (True, 8.0, 1.0)
    """
    if not isinstance(G, (ct.StateSpace, ct.TransferFunction)):
        raise TypeError(f"G must be a control StateSpace or TransferFunction, not {type(G)}")
    if G.ninputs != 1 or G.noutputs != 1:
        raise ValueError(f"G must be SISO, got {G.noutputs}x{G.ninputs}")
    check_model("G", G)
    k = validate.real(k, "k", ">0")
    S = minimal_realization(G)
    poles = np.linalg.eigvals(S.A) if S.nstates else np.zeros(0)
    if np.any(poles.real >= 0):
        raise ValueError(f"G must be Hurwitz for the Popov criterion, poles={poles.tolist()}")
    if np.abs(S.D).max() > 0:
        raise ValueError(f"G must be strictly proper, D={S.D.tolist()}")
    w = default_omega(poles, 4000) if omega is None else check_omega(omega)
    w = np.unique(np.concatenate([[0.0], w[w > 0], critical_frequencies(S)]))
    g = eval_ss(S.A, S.B, S.C, S.D, 1j * w)[:, 0, 0]
    x, y = g.real, w * g.imag
    a, c = 1.0 / k + x, -y  # condition a + q c > 0
    tiny = 1e-14 * max(1.0, np.abs(c).max())
    pos, neg, zer = c > tiny, c < -tiny, np.abs(c) <= tiny
    q_min = max(0.0, float(np.max(-a[pos] / c[pos], initial=-np.inf)))
    q_max = float(np.min(a[neg] / -c[neg], initial=np.inf))
    ok = bool(q_min < q_max and np.all(a[zer] > 0))
    # the clearance 1/k + min_w (x - q y) is concave in q; its maximizer gives q and k_max
    q_k, f_k = _popov_line_max(x, y, 1e4 / max(w[1], 1e-12))
    k_max = -1.0 / f_k if f_k < 0 else np.inf
    return PopovResult(passed=ok, k=k, omega=w, x=x, y=y, q_min=q_min, q_max=q_max,
                       q=q_k if ok else np.nan, k_max=float(k_max), q_k_max=q_k)
