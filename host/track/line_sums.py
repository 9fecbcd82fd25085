"""Running sums of a track's points for a least-squares line, without keeping the points.

A track's looming over its whole life (:mod:`foveacl.track.looming`) and its angular velocity
against its background (:mod:`foveacl.track.relative_motion`) are lines fitted to every one of its
detections; :class:`LineSums` keeps what those fits need, so that each detection costs the same
however long the track lives.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


class LineSums:
    """Sums of points ``(t, y_1 .. y_k)`` for the least-squares line of each ``y`` against ``t``.

    Parameters
    ----------
    channels : int
        ``k``, the values per point.
    """

    def __init__(self, channels: int) -> None:
        self.channels = channels
        self.sums = np.zeros(3 + 3 * channels)
        """n, sum t, sum t^2; then per channel the sums of y, of t y and of y^2."""

    def add(self, t: float, values: Sequence[float]) -> None:
        """One point: time (or any abscissa) ``t`` and its ``channels`` values."""
        self.sums += (
            1.0, t, t * t, *values, *(t * value for value in values),
            *(value * value for value in values),
        )  # fmt: skip

    @property
    def count(self) -> int:
        """The points added."""
        return int(self.sums[0])

    def spread(self) -> float:
        """The sum of squared deviations of ``t`` from its mean (0 without points)."""
        n, st, stt = self.sums[:3]
        return float(stt - st * st / n) if n else 0.0

    def covariance(self) -> np.ndarray:
        """Per channel, the sum of the products of the deviations of ``t`` and ``y``."""
        n, st = self.sums[:2]
        k = self.channels
        return self.sums[3 + k : 3 + 2 * k] - st * self.sums[3 : 3 + k] / n

    def slope(self) -> np.ndarray:
        """Per channel, the least-squares slope of ``y`` against ``t``; the caller makes sure that
        :meth:`spread` is positive."""
        return self.covariance() / self.spread()

    def residual_sum(self) -> np.ndarray:
        """Per channel, the sum of squared residuals about the line (at least 0)."""
        n = self.sums[0]
        k = self.channels
        sy, syy = self.sums[3 : 3 + k], self.sums[3 + 2 * k :]
        covariance = self.covariance()
        return np.maximum(syy - sy * sy / n - covariance / self.spread() * covariance, 0.0)
