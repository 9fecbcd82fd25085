"""Angular size, its growth and the time to collision from the sizes of an approaching intruder.

At a constant closing speed the inverse of the angular size falls linearly in time, reaching zero
at collision; :func:`fit_approach` fits that line robustly to recent sizes and reads the time to
collision and its standard deviation off it.  The method is described in
:mod:`foveacl.track.tracker` (section *Time to collision*).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

OUTLIER_SIGMAS = 3.5
"""Residuals beyond this many robust standard deviations (1.4826 MAD) leave the size fit."""


class ApproachFit(NamedTuple):
    """Angular size and time to collision at one time, from :func:`fit_approach`."""

    angular_size: float
    """Degrees."""
    angular_growth: float
    """Degrees per second; NaN without a fit."""
    time_to_collision: float
    """Seconds; NaN when not estimable."""
    time_to_collision_sigma: float
    """Seconds; inf when not estimable."""


def _weighted_line(
    t: np.ndarray, u: np.ndarray, weights: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weighted least-squares line ``u = a + b t``: coefficients, ``(X'WX)^-1`` and residuals."""
    design = np.stack([np.ones_like(t), t], axis=1)
    normal = design.T @ (weights[:, None] * design)
    inverse = np.linalg.inv(normal)
    coefficients = inverse @ (design.T @ (weights * u))
    return coefficients, inverse, u - design @ coefficients


def fit_approach(
    times: Sequence[float] | np.ndarray,
    sizes: Sequence[float] | np.ndarray,
    now: float,
    min_points: int = 10,
) -> ApproachFit:
    """Angular size, growth and time to collision at ``now`` from measured angular sizes.

    Fits ``1 / size = a + b (t - now)`` by weighted least squares (see
    :mod:`foveacl.track.tracker`): the size at ``now`` is ``1 / a``, its growth ``-b / a**2`` and
    the time to collision ``-a / b``.

    Parameters
    ----------
    times : (n,) array_like
        Times of the measurements, seconds.
    sizes : (n,) array_like
        Measured angular sizes, degrees (positive).
    now : float
        The time to evaluate at, seconds.
    min_points : int
        Fewest measurements for a fit (at least 3).

    Returns
    -------
    ApproachFit
        With fewer than ``min_points`` measurements, or a fitted size that is not positive, the
        last measured size, growth NaN.  The time to collision is NaN with sigma inf then, and
        also when the size is not growing: a fitted growth not above its standard deviation.
    """
    t = np.asarray(times, float) - now
    theta = np.asarray(sizes, float)
    last = float(theta[-1]) if len(theta) else math.nan
    unknown = ApproachFit(last, math.nan, math.nan, math.inf)
    if len(t) < max(min_points, 3):
        return unknown
    u = 1.0 / theta
    # start from the Theil-Sen line (the median of pairwise slopes), which outliers barely move
    first, second = np.triu_indices(len(t), 1)
    apart = t[second] != t[first]
    if not apart.any():
        return unknown
    first, second = first[apart], second[apart]
    slope = float(np.median((u[second] - u[first]) / (t[second] - t[first])))
    fitted = np.median(u - slope * t) + slope * t
    for _ in range(3):  # weight by the fitted sizes, drop outliers, refit
        if np.any(fitted <= 0):
            return unknown
        weights = fitted**-4.0  # var(1 / theta) ~ var(theta) / theta**4, theta's error constant
        scaled = (u - fitted) * np.sqrt(weights)
        spread = 1.4826 * np.median(np.abs(scaled))
        keep = np.abs(scaled) <= OUTLIER_SIGMAS * spread if spread > 0 else np.ones(len(t), bool)
        if keep.sum() < max(min_points, 3) or np.ptp(t[keep]) == 0:
            return unknown
        coefficients, inverse, residuals = _weighted_line(t[keep], u[keep], weights[keep])
        fitted = coefficients[0] + coefficients[1] * t
    a, b = coefficients
    if a <= 0:
        return unknown
    scaled = residuals * np.sqrt(weights[keep])
    variance = float(scaled @ scaled) / (len(scaled) - 2)
    # residuals correlated from frame to frame carry fewer independent points: AR(1) inflation
    if len(scaled) > 3 and scaled @ scaled > 0:
        rho = float(np.clip(scaled[1:] @ scaled[:-1] / (scaled @ scaled), 0.0, 0.9))
        variance *= (1 + rho) / (1 - rho)
    covariance = variance * inverse
    size, growth = 1.0 / a, -b / a**2
    resolution = 1e-9 * a / float(np.ptp(t[keep]))  # the slope's rounding error
    if -b <= max(math.sqrt(covariance[1, 1]), resolution):  # not growing significantly
        return ApproachFit(size, growth, math.nan, math.inf)
    gradient = np.array([-1.0 / b, a / b**2])  # of -a / b with respect to (a, b)
    sigma = math.sqrt(max(float(gradient @ covariance @ gradient), 0.0))
    return ApproachFit(size, growth, -a / b, sigma)
