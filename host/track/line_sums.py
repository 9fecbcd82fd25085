"""Running sums of a track's points for a least-squares line, without keeping the points.

A track's looming over its whole life (:mod:`foveacl.track.looming`) and its angular velocity
against its background (:mod:`foveacl.track.relative_motion`) are lines fitted to every one of its
detections; :class:`LineSums` keeps what those fits need, so that each detection costs the same
however long the track lives.
"""

from __future__ import annotations

from collections.abc import Sequence


class LineSums:
    """Sums of points ``(t, y_1 .. y_k)`` for the least-squares line of each ``y`` against ``t``.

    The sums are Python floats: a track adds one point a frame and asks for its line as often,
    and for a few channels plain float arithmetic costs a fraction of NumPy's calls on small
    arrays (the same IEEE double operations, so the same results).

    Parameters
    ----------
    channels : int
        ``k``, the values per point.
    """

    def __init__(self, channels: int) -> None:
        self.n = 0.0
        self.sum_t = 0.0
        self.sum_tt = 0.0
        self.sum_y = [0.0] * channels
        self.sum_ty = [0.0] * channels
        self.sum_yy = [0.0] * channels

    def add(self, t: float, values: Sequence[float]) -> None:
        """One point: time (or any abscissa) ``t`` and its ``channels`` values."""
        self.n += 1.0
        self.sum_t += t
        self.sum_tt += t * t
        for channel, value in enumerate(values):
            self.sum_y[channel] += value
            self.sum_ty[channel] += t * value
            self.sum_yy[channel] += value * value

    @property
    def count(self) -> int:
        """The points added."""
        return int(self.n)

    def spread(self) -> float:
        """The sum of squared deviations of ``t`` from its mean (0 without points)."""
        n, st = self.n, self.sum_t
        return float(self.sum_tt - st * st / n) if n else 0.0

    def covariance(self) -> tuple[float, ...]:
        """Per channel, the sum of the products of the deviations of ``t`` and ``y``."""
        n, st = self.n, self.sum_t
        return tuple(sty - st * sy / n for sy, sty in zip(self.sum_y, self.sum_ty, strict=True))

    def slope(self) -> tuple[float, ...]:
        """Per channel, the least-squares slope of ``y`` against ``t``; the caller makes sure that
        :meth:`spread` is positive."""
        spread = self.spread()
        return tuple(covariance / spread for covariance in self.covariance())

    def residual_sum(self) -> tuple[float, ...]:
        """Per channel, the sum of squared residuals about the line (at least 0)."""
        n, spread = self.n, self.spread()
        return tuple(
            max(syy - sy * sy / n - covariance / spread * covariance, 0.0)
            for sy, syy, covariance in zip(self.sum_y, self.sum_yy, self.covariance(), strict=True)
        )
