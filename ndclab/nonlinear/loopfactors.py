"""Loop-shaping factors in Hz (real and complex poles and zeros, leads) and their cascade."""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg

from ndclab import validate

__all__ = ["real_zero", "real_pole", "complex_zeros", "complex_poles", "lead", "zpk_hz", "cascade"]

_TWO_PI = 2.0 * np.pi


def _check_f(name: str, f_hz: float) -> float:
    f = validate.real(f_hz, name)
    if not np.isfinite(f) or f <= 0.0:
        raise ValueError(f"{name}={f_hz!r} must be a positive, finite frequency in Hz")
    return f


def _check_zeta(zeta: float) -> float:
    z = validate.real(zeta, "zeta")
    if not np.isfinite(z) or z <= 0.0:
        raise ValueError(f"zeta={zeta!r} must be positive (0 < zeta)")
    return z


def real_zero(f_hz: float) -> control.TransferFunction:
    """Real zero ``s/w + 1`` at `f_hz` (unity DC gain, improper on its own).

    Parameters
    ----------
    f_hz : float
        Corner frequency in Hz, positive.

    Returns
    -------
    control.TransferFunction
        ``s/(2 pi f_hz) + 1``. Combine it with poles through :func:`cascade`.

    Examples
    --------
    >>> abs(complex(real_zero(4.0)(2j * np.pi * 4.0)))  # sqrt(2) at the corner
    1.414...
    """
    w = _TWO_PI * _check_f("f_hz", f_hz)
    return control.tf([1.0 / w, 1.0], [1.0])


def real_pole(f_hz: float) -> control.TransferFunction:
    """Real pole ``1/(s/w + 1)`` at `f_hz`, unity DC gain.

    Parameters
    ----------
    f_hz : float
        Corner frequency in Hz, positive.

    Returns
    -------
    control.TransferFunction
        ``1/(s/(2 pi f_hz) + 1)``.

    Examples
    --------
    >>> abs(complex(real_pole(10.0)(2j * np.pi * 10.0)))
    0.707...
    """
    w = _TWO_PI * _check_f("f_hz", f_hz)
    return control.tf([1.0], [1.0 / w, 1.0])


def complex_zeros(f_hz: float, zeta: float) -> control.TransferFunction:
    """Zero pair ``(s/w)^2 + 2 zeta s/w + 1`` at `f_hz` with damping `zeta`, unity DC gain.

    Parameters
    ----------
    f_hz : float
        Natural frequency w/(2 pi) of the pair in Hz, positive.
    zeta : float
        Damping ratio, positive.

    Returns
    -------
    control.TransferFunction
        The (improper) second-order numerator; combine it with poles through :func:`cascade`.

    Examples
    --------
    >>> abs(complex(complex_zeros(60.0, 0.25)(2j * np.pi * 60.0)))  # 2 zeta at w
    0.5
    """
    w = _TWO_PI * _check_f("f_hz", f_hz)
    z = _check_zeta(zeta)
    return control.tf([1.0 / w**2, 2.0 * z / w, 1.0], [1.0])


def complex_poles(f_hz: float, zeta: float) -> control.TransferFunction:
    """Pole pair ``1/((s/w)^2 + 2 zeta s/w + 1)`` at `f_hz`, unity DC gain (``1/(2 zeta)`` at w).

    Parameters
    ----------
    f_hz : float
        Natural frequency w/(2 pi) of the pair in Hz, positive.
    zeta : float
        Damping ratio, positive.

    Returns
    -------
    control.TransferFunction
        The second-order low-pass section.

    Examples
    --------
    >>> abs(complex(complex_poles(10.0, 0.1)(2j * np.pi * 10.0)))
    5.0...
    """
    w = _TWO_PI * _check_f("f_hz", f_hz)
    z = _check_zeta(zeta)
    return control.tf([1.0], [1.0 / w**2, 2.0 * z / w, 1.0])


def lead(f_center_hz: float, octaves: float = 2.0) -> control.TransferFunction:
    """Lead ``(s/wz + 1)/(s/wp + 1)`` `octaves` wide, centred (geometrically) at `f_center_hz`.

    The zero is at ``f/2**(octaves/2)``, the pole at ``f*2**(octaves/2)``; the gain is unity at
    DC (so ``2**octaves`` at high frequency, ``2**(octaves/2)`` in modulus at the centre, where
    the phase lead is largest: ``arcsin((a-1)/(a+1))`` with ``a = 2**octaves``).

    Parameters
    ----------
    f_center_hz : float
        Geometric centre of the zero and the pole in Hz, positive.
    octaves : float
        Distance from the zero to the pole in octaves, positive.

    Returns
    -------
    control.TransferFunction
        ``(s/wz + 1)/(s/wp + 1)``.

    Examples
    --------
    >>> L = lead(100.0, 2.0)            # zero at 50 Hz, pole at 200 Hz
    >>> round(float(np.degrees(np.angle(complex(L(2j * np.pi * 100.0))))), 2)
    36.87
    """
    f = _check_f("f_center_hz", f_center_hz)
    octv = validate.real(octaves, "octaves")
    if not np.isfinite(octv) or octv <= 0.0:
        raise ValueError(f"{octaves=} must be positive")
    r = 2.0 ** (octv / 2.0)
    wz, wp = _TWO_PI * f / r, _TWO_PI * f * r
    return control.tf([1.0 / wz, 1.0], [1.0 / wp, 1.0])


def _section_ss(num: np.ndarray, den: np.ndarray) -> control.StateSpace:
    """Proper low-order section num/den -> balanced state space."""
    sys = control.ss(control.tf(num, den))
    A, B, C, D = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))
    if A.size:
        _, (sc, _perm) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
        A = A * sc[None, :] / sc[:, None]
        B = B / sc[:, None]
        C = C * sc[None, :]
    return control.ss(A, B, C, D)


def cascade(*factors: control.TransferFunction, gain: float = 1.0) -> control.StateSpace:
    """Series connection of low-order SISO factors as a well-scaled :class:`control.StateSpace`.

    Numerator factors are packed first-fit into the denominators of the other factors, so that
    each section is proper and of order at most two; the product is never formed as one
    high-order polynomial (the 7th-order C(s) spans 4 Hz to 200 Hz).

    Parameters
    ----------
    *factors : control.TransferFunction
        SISO factors of order at most 2 (as from :func:`real_zero`, :func:`complex_poles`, ...).
    gain : float
        Scalar gain in front of the product.

    Returns
    -------
    control.StateSpace
        The product as a series of balanced sections of order <= 2.

    Examples
    --------
    >>> S = cascade(real_zero(4.0), complex_poles(7.0, 0.5), gain=2.0)
    >>> S.nstates, round(float(S.dcgain()), 6)
    (2, 2.0)
    """
    if not factors:
        raise ValueError("factors must not be empty")
    validate.real(gain, "gain")
    nums: list[np.ndarray] = []
    dens: list[np.ndarray] = []
    for i, f in enumerate(factors):
        if not isinstance(f, control.TransferFunction) or f.ninputs != 1 or f.noutputs != 1:
            raise TypeError(f"factors: factor {i} must be a SISO control.TransferFunction, "
                            f"got {f!r}")
        n = np.trim_zeros(np.atleast_1d(np.asarray(f.num[0][0], float)), "f")
        d = np.trim_zeros(np.atleast_1d(np.asarray(f.den[0][0], float)), "f")
        if n.size > 3 or d.size > 3:
            raise ValueError(f"factors: factor {i} has order > 2; split it into first/second-order "
                             "factors")
        if n.size > 1:
            nums.append(n)
        elif n.size == 1:
            d = d / n[0]
        if d.size > 1:
            dens.append(d)
        elif d.size == 1:
            gain = gain / d[0]
    slots = [[d, d.size - 1, np.array([1.0])] for d in dens]  # den, free order, num
    for n in sorted(nums, key=lambda p: -p.size):
        for s in slots:
            if s[1] >= n.size - 1:
                s[2] = np.polymul(s[2], n)
                s[1] -= n.size - 1
                break
        else:
            raise ValueError("factors make an improper cascade: more zeros than poles")
    sys = control.ss([], [], [], [[float(gain)]])
    for d, _free, n in slots:
        sys = control.series(sys, _section_ss(n, d))
    return sys


def zpk_hz(
    zeros: list[float | tuple[float, float]],
    poles: list[float | tuple[float, float]],
    gain: float = 1.0,
) -> control.StateSpace:
    """Pole-zero-gain model from frequencies in Hz, each factor normalised to unity DC gain.

    Parameters
    ----------
    zeros, poles : list of float or (f_hz, zeta)
        A float is a real root at ``-2 pi f``; a pair ``(f_hz, zeta)`` a complex pair.
    gain : float
        DC gain of the result (the "K" of a Bode-form pole-zero-gain table).

    Returns
    -------
    control.StateSpace
        The :func:`cascade` of the factors.

    Examples
    --------
    >>> P = zpk_hz([4.0], [(7.0, 0.5), 100.0], gain=3.0)
    >>> P.nstates, round(float(P.dcgain()), 6)
    (3, 3.0)
    """

    def factor(item, real, cplx, where):
        try:
            if isinstance(item, tuple):
                if len(item) != 2:
                    raise ValueError(f"{item=} must be f_hz or (f_hz, zeta)")
                return cplx(*item)
            return real(item)
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"{where}: {exc}") from None

    for name, roots in (("zeros", zeros), ("poles", poles)):
        if isinstance(roots, (str, bytes)) or not hasattr(roots, "__iter__"):
            raise TypeError(f"{name}={roots!r} must be a list of f_hz or (f_hz, zeta)")
    fz = [factor(z, real_zero, complex_zeros, f"zeros[{i}]") for i, z in enumerate(zeros)]
    fp = [factor(p, real_pole, complex_poles, f"poles[{i}]") for i, p in enumerate(poles)]
    return cascade(*fz, *fp, gain=gain)
