"""Argument checks shared by every room: messages name the parameter and show its value.

Each check returns the value converted (``float``, ``int``, ``bool``, an array...) and raises
TypeError for a value of the wrong type, ValueError for a bad value of the right type
(``Ts=-1.0 must be positive``). Only numpy is imported.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["array", "flag", "integer", "nonnegative", "positive", "real", "real_array", "show",
           "text"]

#: sign -> (test, wording) for :func:`real`
_SIGNS = {
    "": (lambda v: True, ""),
    ">0": (lambda v: v > 0, "positive"),
    ">=0": (lambda v: v >= 0, "non-negative"),
    "<0": (lambda v: v < 0, "negative"),
    "<=0": (lambda v: v <= 0, "non-positive"),
}


def show(value: object) -> str:
    """``repr(value)`` cut to 60 characters, so that arrays in messages stay readable.

    Parameters
    ----------
    value : object
        Anything.

    Returns
    -------
    str
        The repr, ending in ``...`` when it was cut.

    Examples
    --------
    >>> show(0.5), len(show(list(range(100))))
    ('0.5', 60)
    """
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def real(value: object, name: str, sign: str = "", *, inf_ok: bool = False) -> float:
    """Return `value` as a float after checking it is a real number (not a bool) and finite.

    Parameters
    ----------
    value : float
        The argument: an int, float, numpy real scalar, 0-d real array or other
        ``numbers.Real``; a str, None, bool, complex or sequence is a TypeError.
    name : str
        The parameter's name, for the messages.
    sign : {"", ">0", ">=0", "<0", "<=0"}
        Required sign ("": any).
    inf_ok : bool
        Let +-inf pass (NaN never does); `sign` still applies.

    Returns
    -------
    float
        ``float(value)``.

    Examples
    --------
    >>> real(2, "Ts", ">0")
    2.0
    >>> real(-1.0, "Ts", ">0")
    Traceback (most recent call last):
    ValueError: Ts=-1.0 must be positive
    """
    ok, wording = _SIGNS[sign]
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value[()]  # a 0-d real array counts as a number
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}={show(value)} must be a real number")
    v = float(value)
    if math.isnan(v) or (math.isinf(v) and not inf_ok):
        need = "a number" if inf_ok else f"{wording} and finite" if wording else "finite"
        raise ValueError(f"{name}={value!r} must be {need}")
    if not ok(v):
        raise ValueError(f"{name}={value!r} must be {wording}")
    return v


def positive(value: object, name: str, *, inf_ok: bool = False) -> float:
    """Return `value` as a float after checking it is a finite real number > 0.

    The same as ``real(value, name, ">0", inf_ok=inf_ok)``.

    Parameters
    ----------
    value : float
        The argument (see :func:`real`).
    name : str
        The parameter's name, for the messages.
    inf_ok : bool
        Let +inf pass.

    Returns
    -------
    float
        ``float(value)``.

    Examples
    --------
    >>> positive(0.25, "Ts")
    0.25
    """
    return real(value, name, ">0", inf_ok=inf_ok)


def nonnegative(value: object, name: str, *, inf_ok: bool = False) -> float:
    """Return `value` as a float after checking it is a finite real number >= 0.

    The same as ``real(value, name, ">=0", inf_ok=inf_ok)``.

    Parameters
    ----------
    value : float
        The argument (see :func:`real`).
    name : str
        The parameter's name, for the messages.
    inf_ok : bool
        Let +inf pass.

    Returns
    -------
    float
        ``float(value)``.

    Examples
    --------
    >>> nonnegative(0, "delay")
    0.0
    """
    return real(value, name, ">=0", inf_ok=inf_ok)


def integer(value: object, name: str, low: int | None = None, high: int | None = None) -> int:
    """Return `value` as an int after checking it is an int (not a bool) in ``[low, high]``.

    Parameters
    ----------
    value : int
        The argument: an int or numpy integer; a float (even ``2.0``) is a TypeError.
    name : str
        The parameter's name, for the messages.
    low, high : int or None
        Smallest and largest allowed value (None: no bound).

    Returns
    -------
    int
        ``int(value)``.

    Examples
    --------
    >>> integer(3, "n", 1)
    3
    >>> integer(0, "n", 1, 5)
    Traceback (most recent call last):
    ValueError: n=0 must be in 1..5
    """
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise TypeError(f"{name}={show(value)} must be an int")
    if (low is not None and value < low) or (high is not None and value > high):
        span = f">= {low}" if high is None else f"<= {high}" if low is None else \
            f"in {low}..{high}"
        raise ValueError(f"{name}={value!r} must be {span}")
    return int(value)


def flag(value: object, name: str) -> bool:
    """Return `value` as a bool after checking it is True or False (numpy's too).

    Parameters
    ----------
    value : bool
        The argument: a bool or numpy bool; an int, a str or None is a TypeError.
    name : str
        The parameter's name, for the messages.

    Returns
    -------
    bool
        ``bool(value)``.

    Examples
    --------
    >>> flag(True, "show")
    True
    >>> flag("no", "show")
    Traceback (most recent call last):
    TypeError: show='no' must be True or False
    """
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name}={show(value)} must be True or False")
    return bool(value)


def array(value: ArrayLike, name: str, *, dtype: type = float, finite: bool = True,
          ndim: int | None = None, min_size: int = 0) -> np.ndarray:
    """Return `value` as an array of `dtype` after checking it holds numbers.

    Parameters
    ----------
    value : array_like
        The argument; None, text, objects that do not convert or (for a real `dtype`)
        complex numbers are a TypeError, ragged nesting a ValueError.
    name : str
        The parameter's name, for the messages.
    dtype : {float, complex}
        The result's dtype.
    finite : bool
        Require every entry to be finite.
    ndim : int or None
        Required number of dimensions (None: any).
    min_size : int
        Smallest number of entries.

    Returns
    -------
    numpy.ndarray
        ``np.asarray(value, dtype=dtype)``.

    Examples
    --------
    >>> array([0, 1, 10], "omega", ndim=1, min_size=2)
    array([ 0.,  1., 10.])
    """
    must = f"must be an array of {'complex' if dtype is complex else 'real'} numbers"
    try:
        kind = "O" if value is None else np.asarray(value).dtype.kind
    except ValueError:  # ragged nesting
        raise ValueError(f"{name}={show(value)} is not a rectangular array") from None
    if value is None or kind in "USV" or (kind == "c" and dtype is not complex):
        raise TypeError(f"{name}={show(value)} {must}")
    try:
        a = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        raise TypeError(f"{name}={show(value)} {must}") from None
    if ndim is not None and a.ndim != ndim:
        raise ValueError(f"{name}={show(value)} must be {ndim}-d, got shape {a.shape}")
    if a.size < min_size:
        raise ValueError(f"{name}={show(value)} must have at least {min_size} entries")
    if finite and not np.all(np.isfinite(a)):
        raise ValueError(f"{name}={show(value)} must be finite")
    return a


def real_array(value: ArrayLike, name: str) -> np.ndarray:
    """Return `value` as a float array in which NaN and inf pass (a record, a signal).

    The same as ``array(value, name, finite=False)``.

    Parameters
    ----------
    value : array_like
        The argument (see :func:`array`); a scalar gives a 0-d array.
    name : str
        The parameter's name, for the messages.

    Returns
    -------
    numpy.ndarray
        ``np.asarray(value, dtype=float)``.

    Examples
    --------
    >>> real_array([1, float("nan")], "y")
    array([ 1., nan])
    """
    return array(value, name, finite=False)


def text(value: object, name: str, *, blank_ok: bool = True) -> str:
    """Return `value` after checking it is a str (and not blank unless `blank_ok`).

    Parameters
    ----------
    value : str
        The argument.
    name : str
        The parameter's name, for the messages.
    blank_ok : bool
        Let an empty or all-whitespace string pass.

    Returns
    -------
    str
        `value` itself.

    Examples
    --------
    >>> text("lab1", "lab", blank_ok=False)
    'lab1'
    >>> text(" ", "lab", blank_ok=False)
    Traceback (most recent call last):
    ValueError: lab=' ' must not be blank
    """
    if not isinstance(value, str):
        raise TypeError(f"{name}={show(value)} must be a str")
    if not blank_ok and not value.strip():
        raise ValueError(f"{name}={value!r} must not be blank")
    return value
