"""Finite domains of saturations and the sectors they imply (O'Brien & O'Brien 2019, §5).

A saturation at ``L`` stays in the sector ``[k, 1]`` for inputs ``|y| <= L / k``: the finite
domain on which the multivariable circle criterion of :mod:`ndclab.nonlinear.absstab` holds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ndclab import validate

__all__ = ["FiniteDomainResult", "finite_domain", "sector_from_saturation"]
@dataclass(frozen=True)
class FiniteDomainResult:
    """Input domain on which saturating NDC paths stay inside their lower sector bounds.

    Attributes
    ----------
    limits : ndarray
        Saturation limits of the paths.
    lower_bounds : ndarray
        Lower sector bounds (the corresponding diagonal entries of Kmin).
    domains : ndarray
        limits / lower_bounds: |u| up to which each saturation stays in [k_lower, 1].
    domain : float
        The smallest of `domains`: the absolutely stable domain of the loop.
    ratios : ndarray
        domains / actuator_range.
    ratio : float
        domain / actuator_range.
    actuator_range : float
        Actuator limit (0.2 V in the paper).
    """

    limits: np.ndarray
    lower_bounds: np.ndarray
    domains: np.ndarray
    domain: float
    ratios: np.ndarray
    ratio: float
    actuator_range: float


def finite_domain(saturation_limits: ArrayLike, sector_lower_bounds: ArrayLike, *,
                  actuator_range: float = 0.2) -> FiniteDomainResult:
    """Domain |u| <= L/k on which a unit-slope saturation of limit L lies in the sector [k, 1].

    sat(u)/u = L/|u| >= k exactly when |u| <= L/k. O'Brien & O'Brien 2019: sector 1 has
    Kmin(2,2) = 0.9 for B11 (limit 0.0055), so 0.0055/0.9 = 0.0061, about 3 % of the
    +-0.2 V actuator range (§6.6.1); sector 3 has Kmin(5,5) = 0.84 for B14 (limit 0.003),
    so 0.003/0.84 = 0.00357, about 2 % (exactly 1.8 %, §6.7.1).

    Parameters
    ----------
    saturation_limits : array_like
        Positive limits L of the unit-slope saturations, 1-D, shape (n_paths,).
    sector_lower_bounds : array_like
        Lower sector bounds k in (0, 1] of the same paths, shape (n_paths,).
    actuator_range : float
        Actuator limit used to express the domains as ratios (0.2 V in the paper).

    Returns
    -------
    FiniteDomainResult
        Per-path domains L/k, the smallest one and their ratios to `actuator_range`.

    Examples
    --------
    >>> r = finite_domain([0.0055], [0.9])
    >>> round(r.domain, 4), round(100 * r.ratio, 1)
    (0.0061, 3.1)
    """
    L = np.atleast_1d(validate.array(saturation_limits, "saturation_limits", finite=False))
    k = np.atleast_1d(validate.array(sector_lower_bounds, "sector_lower_bounds", finite=False))
    if L.shape != k.shape or L.ndim != 1:
        raise ValueError(f"saturation_limits (shape {L.shape}) and sector_lower_bounds "
                         f"(shape {k.shape}) must be 1-D of equal length")
    if L.size == 0:
        raise ValueError(f"{saturation_limits=} must not be empty")
    if np.any(~np.isfinite(L)) or np.any(L <= 0):
        raise ValueError(f"saturation_limits={L.tolist()} must be positive")
    if np.any(~(k > 0)) or np.any(k > 1):
        raise ValueError(f"sector_lower_bounds={k.tolist()} must lie in (0, 1]")
    validate.real(actuator_range, "actuator_range", ">0")
    d = L / k
    return FiniteDomainResult(limits=L, lower_bounds=k, domains=d, domain=float(d.min()),
                              ratios=d / actuator_range, ratio=float(d.min() / actuator_range),
                              actuator_range=float(actuator_range))


def sector_from_saturation(limit: float, domain: float) -> float:
    """Lower sector bound of a unit-slope saturation over |u| <= domain: min(1, limit/domain).

    Paper §6.6.2: B11 (limit 0.0055) over the actuator range +-0.2 lies in [0.0275, 1].

    Parameters
    ----------
    limit : float
        Saturation limit, positive.
    domain : float
        Half-width of the input range |u| <= domain, positive.

    Returns
    -------
    float
        The lower sector bound min(1, limit/domain) (the upper bound is 1).

    Examples
    --------
    >>> round(sector_from_saturation(0.0055, 0.2), 4)
    0.0275
    """
    validate.real(limit, "limit", ">0")
    validate.real(domain, "domain", ">0")
    return float(min(1.0, limit / domain))
