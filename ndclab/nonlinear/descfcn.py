"""Describing functions and limit-cycle prediction, on python-control's describing_function."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import control as ct
import numpy as np
from numpy.typing import ArrayLike

from ndclab import validate
from ndclab.nonlinear.charloci import check_omega
from ndclab.nonlinear.lti import check_model

__all__ = [
    "saturation_df",
    "coulomb_df",
    "deadzone_df",
    "relay_hysteresis_df",
    "DeadZoneNonlinearity",
    "LimitCycleResult",
    "predict_limit_cycles",
    "GainTableNonlinearity",
]

def _positive(name: str, value: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
        raise TypeError(f"{name}={value!r} must be a real number")
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name}={value!r} must be positive and finite")
    return float(value)


def _amplitudes(amplitude: ArrayLike) -> np.ndarray:
    A = validate.array(amplitude, "amplitude", finite=False)
    if np.any(~np.isfinite(A)) or np.any(A <= 0):
        raise ValueError(f"amplitude={amplitude!r} must be positive and finite")
    return A


def saturation_df(amplitude: ArrayLike, limit: float = 1.0, slope: float = 1.0) -> np.ndarray:
    r"""Closed-form describing function of the saturation y = clip(k u, -a, a).

    With the breakpoint d = a/k: N(A) = k for A <= d, else
    (2k/pi) [asin(d/A) + (d/A) sqrt(1 - (d/A)^2)].

    Parameters
    ----------
    amplitude : array_like
        Amplitudes A > 0 of the sinusoidal input, any shape.
    limit : float
        Output limit a > 0 (the input breakpoint for the default unit slope).
    slope : float
        Slope k > 0 of the linear part.

    Returns
    -------
    numpy.ndarray
        Real gains N(A) in (0, k], same shape as `amplitude`.

    Examples
    --------
    >>> round(float(saturation_df(2.0, 1.0)), 6)  # (2/pi)(pi/6 + sqrt(3)/4)
    0.608998
    >>> round(float(saturation_df(2.0, 2.0, slope=2.0)), 6)  # the same shape, twice the gain
    1.217996
    """
    limit, k = _positive("limit", limit), _positive("slope", slope)
    A = _amplitudes(amplitude)
    r = np.minimum(limit / k / A, 1.0)
    # the shape (2/pi)(asin r + r sqrt(1 - r^2)) is <= 1 (= 1 for A <= d); computed first and
    # capped, so that rounding never gives N(A) above k (k (2/pi) (pi/2) can be k + 1 ulp)
    shape = (2 / np.pi) * (np.arcsin(r) + r * np.sqrt(1 - r * r))
    return k * np.minimum(shape, 1.0)


def coulomb_df(amplitude: ArrayLike, force: float) -> np.ndarray:
    r"""Return the describing function of Coulomb friction F sign(v), v a sinusoidal velocity.

    The ideal relay: N(A) = 4 F / (pi A), A the velocity amplitude. As a damper it is the
    equivalent viscous coefficient c_eq = N(A): Coulomb friction damps small motions most.

    Parameters
    ----------
    amplitude : array_like
        Velocity amplitudes A > 0, any shape.
    force : float
        Friction force or torque F > 0.

    Returns
    -------
    numpy.ndarray
        Real gains N(A), same shape as `amplitude`.

    Examples
    --------
    >>> round(float(coulomb_df(1.0, np.pi / 4)), 12)
    1.0
    """
    F = _positive("force", force)
    return 4 * F / (np.pi * _amplitudes(amplitude))


def deadzone_df(amplitude: ArrayLike, width: float, slope: float = 1.0) -> np.ndarray:
    """Return the describing function of a dead zone of half-width d and slope k.

    N(A) = k (1 - sat_df(A, d)), with sat_df the unit-slope `saturation_df`.

    Parameters
    ----------
    amplitude : array_like
        Amplitudes A > 0 of the sinusoidal input, any shape.
    width : float
        Half-width d > 0 of the dead zone.
    slope : float
        Slope k > 0 outside the zone.

    Returns
    -------
    numpy.ndarray
        Real gains N(A) in [0, k), 0 for A <= d, same shape as `amplitude`.

    Examples
    --------
    >>> float(deadzone_df(0.5, 1.0))
    0.0
    """
    width, k = _positive("width", width), _positive("slope", slope)
    return k * (1.0 - saturation_df(amplitude, width))


def relay_hysteresis_df(amplitude: ArrayLike, b: float, c: float) -> np.ndarray:
    """Return the describing function of a relay of output +-b with hysteresis half-width c.

    N(A) = (4 b / (pi A)) (sqrt(1 - (c/A)^2) - j c/A), as `control.relay_hysteresis_nonlinearity`.

    Parameters
    ----------
    amplitude : array_like
        Amplitudes A > c of the sinusoidal input, any shape.
    b : float
        Relay output level, positive.
    c : float
        Hysteresis half-width, >= 0 (0: ideal relay).

    Returns
    -------
    numpy.ndarray
        Complex gains N(A), same shape as `amplitude`.

    Examples
    --------
    >>> complex(relay_hysteresis_df(1.0, 1.0, 0.0)).real == 4 / np.pi
    True
    """
    validate.real(b, "b", ">0")
    if not validate.real(c, "c") >= 0:
        raise ValueError(f"need b > 0 and c >= 0, got {b=}, {c=}")
    A = validate.array(amplitude, "amplitude")
    if np.any(A <= c):
        raise ValueError(f"amplitude={amplitude!r} must exceed the hysteresis {c=}")
    r = c / A
    return 4 * b / (np.pi * A) * (np.sqrt(1 - r * r) - 1j * r)


class DeadZoneNonlinearity(ct.DescribingFunctionNonlinearity):
    """Unit-slope dead zone of half-width `width`, usable with python-control's DF tools.

    Parameters
    ----------
    width : float
        Half-width of the dead zone, positive; the output is sign(x) max(|x| - width, 0).

    Examples
    --------
    >>> F = DeadZoneNonlinearity(0.5)
    >>> float(F(2.0)), float(F(0.2))
    (1.5, 0.0)
    """

    def __init__(self, width: float) -> None:
        super().__init__()
        self.width = validate.real(width, "width", ">0")

    def __call__(self, x: ArrayLike) -> np.ndarray:
        """Return the dead-zone output sign(x) max(|x| - width, 0)."""
        return np.sign(x) * np.maximum(np.abs(x) - self.width, 0.0)

    def _isstatic(self):
        return True

    def describing_function(self, A: float) -> float:
        """Closed-form describing function at amplitude A.

        Parameters
        ----------
        A : float
            Amplitude of the sinusoidal input, positive.

        Returns
        -------
        float
            N(A) = ``deadzone_df(A, width)``.
        """
        validate.real(A, "A", ">0")
        return float(deadzone_df(A, self.width))


@dataclass(frozen=True)
class LimitCycleResult:
    """Limit cycles predicted by describing-function analysis (python-control underneath).

    Attributes
    ----------
    amplitudes, frequencies : ndarray
        Amplitude at the nonlinearity input and frequency (rad/s) of each intersection of
        G(jw) with -1/N(A); empty when no limit cycle is predicted.
    response : control.DescribingFunctionResponse or None
        The python-control response (Nyquist data and N(A) values); None when no amplitude
        has a nonzero describing function (e.g. all inside a dead zone).
    """

    amplitudes: np.ndarray
    frequencies: np.ndarray
    response: ct.DescribingFunctionResponse | None


def predict_limit_cycles(G: ct.StateSpace | ct.TransferFunction,
                         nonlinearity: ct.DescribingFunctionNonlinearity | Callable,
                         amplitudes: ArrayLike, *,
                         omega: ArrayLike | None = None) -> LimitCycleResult:
    """Limit cycles of y = G u, u = -F(y) predicted by `control.describing_function_response`.

    Parameters
    ----------
    G : StateSpace or TransferFunction
        SISO linear part.
    nonlinearity : callable
        E.g. `control.saturation_nonlinearity(a)`, `DeadZoneNonlinearity(d)`,
        `control.relay_hysteresis_nonlinearity(b, c)`.
    amplitudes : array_like
        Increasing amplitudes at which N(A) is evaluated.
    omega : array_like or None
        Frequencies (rad/s) for the Nyquist curve of G (None: python-control's default).

    Returns
    -------
    LimitCycleResult
        Amplitude and frequency of each predicted limit cycle (empty arrays when none).

    Examples
    --------
    >>> import control as ct
    >>> G = ct.tf([8], [1, 2, 2, 1])  # crosses -8/3 at w = sqrt(2)
    >>> r = predict_limit_cycles(G, ct.saturation_nonlinearity(1), np.linspace(1, 5, 40))
    >>> np.round(r.amplitudes, 2), np.round(r.frequencies, 3)
    (array([3.34]), array([1.414]))
    """
    if not isinstance(G, (ct.StateSpace, ct.TransferFunction)):
        raise TypeError(f"G must be a control StateSpace or TransferFunction, not {type(G)}")
    if G.ninputs != 1 or G.noutputs != 1:
        raise ValueError(f"G must be SISO, got {G.noutputs}x{G.ninputs}")
    check_model("G", G)
    if not callable(nonlinearity):
        raise TypeError(f"nonlinearity={nonlinearity!r} must be callable (a "
                        "DescribingFunctionNonlinearity or a static function)")
    omega = check_omega(omega)
    A = validate.array(amplitudes, "amplitudes", finite=False)
    if A.ndim != 1 or A.size < 2 or not np.all(np.isfinite(A)) or np.any(A <= 0) \
            or np.any(np.diff(A) <= 0):
        raise ValueError(f"amplitudes={amplitudes!r} must be finite, positive and increasing")
    if isinstance(nonlinearity, ct.DescribingFunctionNonlinearity):
        # where N(A) = 0 (inside a dead zone) the loop is open and -1/N is at infinity: no
        # limit cycle there, and python-control would refine NaNs for minutes
        N = np.array([_number(nonlinearity.describing_function(a), nonlinearity, a)
                      for a in A])
        A = A[np.abs(N) > 0]
        if A.size < 2:
            empty = np.zeros(0)
            return LimitCycleResult(amplitudes=empty, frequencies=empty, response=None)
    else:
        _number(nonlinearity(float(A[0])), nonlinearity, A[0])
    resp = ct.describing_function_response(G, nonlinearity, A, omega=omega, refine=True,
                                           warn_nyquist=False)
    pts = np.array(resp.intersections, dtype=float).reshape(-1, 2)
    return LimitCycleResult(amplitudes=pts[:, 0], frequencies=pts[:, 1], response=resp)


def _number(value: object, nonlinearity: object, a: float) -> complex:
    """`value`, returned by the user's `nonlinearity` at amplitude `a`, as a finite number."""
    if isinstance(value, (str, bytes)) or np.size(value) != 1:
        raise TypeError(f"nonlinearity={nonlinearity!r} returned {value!r} at A={a:g}; "
                        "it must return a number")
    try:
        z = complex(np.ravel(value)[0])
    except (TypeError, ValueError):
        raise TypeError(f"nonlinearity={nonlinearity!r} returned {value!r} at A={a:g}; "
                        "it must return a number") from None
    if not np.isfinite(z):
        raise ValueError(f"nonlinearity={nonlinearity!r} returned {value!r} at A={a:g}")
    return z


class GainTableNonlinearity(ct.DescribingFunctionNonlinearity):
    """Amplitude-dependent gain N(A) from a measured table, for python-control's DF tools.

    A quasi-linear element whose describing function depends only on the input amplitude:
    N(A) is interpolated (real and imaginary parts) linearly in log(A) between the table
    points and held constant beyond them. Use it for a gain change measured at several drive
    levels, e.g. the ratio of ``obrien2019.identify_at_rms`` estimates to P at one
    frequency (complex: gain and phase); it ignores the frequency dependence of the element.

    Parameters
    ----------
    amplitudes : array_like
        Increasing, positive input amplitudes of the table.
    gains : array_like
        Finite real or complex gains at those amplitudes (same length, at least 2); real gains
        must be non-negative.

    Examples
    --------
    >>> F = GainTableNonlinearity([0.01, 0.1], [0.2, 1.0])
    >>> round(F.describing_function(np.sqrt(0.01 * 0.1)), 6), F.describing_function(1.0)
    (0.6, 1.0)
    >>> round(float(F(0.1)), 6)
    0.1
    """

    def __init__(self, amplitudes: ArrayLike, gains: ArrayLike) -> None:
        super().__init__()
        a = validate.array(amplitudes, "amplitudes", finite=False)
        g = np.asarray(gains)
        if a.ndim != 1 or a.size < 2 or np.any(~np.isfinite(a)) or np.any(a <= 0) \
                or np.any(np.diff(a) <= 0):
            raise ValueError(f"amplitudes={amplitudes!r} must be >= 2 positive, increasing values")
        if g.shape != a.shape or not np.issubdtype(g.dtype, np.number) \
                or np.any(~np.isfinite(g)):
            raise ValueError(f"gains={gains!r} must be {a.size} finite numbers")
        self.is_complex = bool(np.iscomplexobj(g) and np.any(np.imag(g) != 0))
        if not self.is_complex and np.any(np.real(g) < 0):
            raise ValueError(f"gains={gains!r}: real gains must be non-negative")
        self.amplitudes = a.copy()
        self.gains = g.astype(complex) if self.is_complex else np.real(g).astype(float)

    def describing_function(self, A: float) -> complex | float:
        """Interpolated gain at amplitude A (linear in log A, constant outside the table).

        Parameters
        ----------
        A : float
            Input amplitude, >= 0 (0 gives the first table gain).

        Returns
        -------
        complex or float
            N(A): complex for a complex table, float otherwise.
        """
        if not validate.real(A, "A") >= 0:
            raise ValueError(f"{A=} must be non-negative")
        if A == 0:
            g = self.gains[0]
        else:
            la, lt = np.log(A), np.log(self.amplitudes)
            g = np.interp(la, lt, np.real(self.gains)) + 1j * np.interp(la, lt,
                                                                      np.imag(self.gains))
        return complex(g) if self.is_complex else float(np.real(g))

    def __call__(self, x: float) -> float:
        """Quasi-static output ``Re N(|x|) x``.

        The describing function is the exact N only for a constant real table.
        """
        return float(np.real(self.describing_function(abs(float(x))))) * x

    def _isstatic(self):
        return True
