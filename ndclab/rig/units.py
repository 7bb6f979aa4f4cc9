"""Angle units of the ECP Model 205: encoder counts, radians and degrees."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ndclab.validate import real_array as _real_array

__all__ = ["COUNTS_PER_REV", "counts_to_rad", "rad_to_counts", "counts_to_deg", "deg_to_counts"]

#: Encoder resolution, from ECP manual ch. 6i ("1 revolution = 2 pi radians = 360 degrees
#: = 16,000 encoder counts").
COUNTS_PER_REV = 16000


def counts_to_rad(counts: ArrayLike) -> np.ndarray | float:
    """Convert encoder counts to radians.

    Parameters
    ----------
    counts : ArrayLike
        Encoder positions in counts (16,000 counts per revolution), scalar or array.

    Returns
    -------
    np.ndarray or float
        The angles in radians, a float array of the shape of `counts` (0-d for a scalar).

    Examples
    --------
    >>> round(float(counts_to_rad(16000)), 6)
    6.283185
    """
    return _real_array(counts, "counts") * (2.0 * np.pi / COUNTS_PER_REV)


def rad_to_counts(rad: ArrayLike) -> np.ndarray | float:
    """Convert radians to encoder counts.

    Parameters
    ----------
    rad : ArrayLike
        Angles in radians, scalar or array.

    Returns
    -------
    np.ndarray or float
        The positions in encoder counts (not rounded), a float array of the shape of `rad`
        (0-d for a scalar).

    Examples
    --------
    >>> float(rad_to_counts(np.pi))
    8000.0
    """
    return _real_array(rad, "rad") * (COUNTS_PER_REV / (2.0 * np.pi))


def counts_to_deg(counts: ArrayLike) -> np.ndarray | float:
    """Convert encoder counts to degrees.

    Parameters
    ----------
    counts : ArrayLike
        Encoder positions in counts (16,000 counts per revolution), scalar or array.

    Returns
    -------
    np.ndarray or float
        The angles in degrees, a float array of the shape of `counts` (0-d for a scalar).

    Examples
    --------
    >>> counts_to_deg([4000, 16000]).tolist()
    [90.0, 360.0]
    """
    return _real_array(counts, "counts") * (360.0 / COUNTS_PER_REV)


def deg_to_counts(deg: ArrayLike) -> np.ndarray | float:
    """Convert degrees to encoder counts.

    Parameters
    ----------
    deg : ArrayLike
        Angles in degrees, scalar or array.

    Returns
    -------
    np.ndarray or float
        The positions in encoder counts (not rounded), a float array of the shape of `deg`
        (0-d for a scalar).

    Examples
    --------
    >>> float(deg_to_counts(90.0))
    4000.0
    """
    return _real_array(deg, "deg") * (COUNTS_PER_REV / 360.0)
