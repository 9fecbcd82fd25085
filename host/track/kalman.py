"""Constant-velocity Kalman filters in azimuth and elevation: one row of a bank per track.

Each filter's state is ``[azimuth, elevation, azimuth_rate, elevation_rate]`` (degrees, deg/s),
driven by white-noise angular acceleration of spectral density ``q`` per axis; each measurement
is a direction (azimuth, elevation) with the variance ``r`` per axis.  The model and its noise
levels are described in :mod:`foveacl.track.tracker`.

The two axes share their dynamics, their noise and their times, and a filter starts with the same
variances on both and no correlation between them, so its 4 x 4 covariance is two copies of one
2 x 2 block ``[[p, c], [c, v]]`` (position variance, position-rate covariance, rate variance) and
stays so.  :class:`KalmanBank` keeps that block per filter, three numbers, and steps every
filter of the tracker at once with the closed forms of the equations:

    predict by dt:  p += 2 c dt + v dt^2 + q dt^3 / 3,  c += v dt + q dt^2 / 2,  v += q dt
    update:         s = p + r (the innovation's variance per axis), gains k = p / s, l = c / s;
                    Joseph form: p' = (1 - k)^2 p + k^2 r,  c' = (1 - k)(c - l p) + k l r,
                    v' = v - 2 l c + l^2 p + l^2 r

The Joseph form keeps the block symmetric and positive however the rounding goes.  The squared
Mahalanobis distance of a measured direction is its squared distance from the prediction over
``s``.
"""

from __future__ import annotations

import numpy as np


class KalmanBank:
    """Constant-velocity Kalman filters on ``[azimuth, elevation, azimuth_rate,
    elevation_rate]``, one row each.

    Parameters
    ----------
    measurement_variance : float
        ``r``: variance of a measured direction per axis, deg^2; also a new filter's position
        variance.
    rate_sigma : float
        Standard deviation of a new filter's rates (which start at 0), deg/s.
    process_noise : float
        ``q``: spectral density of the white-noise acceleration per axis, deg^2/s^3.

    Attributes
    ----------
    state : numpy.ndarray
        ``(n, 4)``: each filter's azimuth, elevation (degrees) and their rates (deg/s).
    blocks : numpy.ndarray
        ``(n, 3)``: each filter's position variance, position-rate covariance and rate variance
        per axis (deg^2, deg^2/s, deg^2/s^2).
    """

    def __init__(
        self, measurement_variance: float, rate_sigma: float, process_noise: float
    ) -> None:
        self.measurement_variance = float(measurement_variance)
        self.rate_variance = float(rate_sigma) ** 2
        self.process_noise = float(process_noise)
        self.state = np.zeros((0, 4))
        self.blocks = np.zeros((0, 3))

    def __len__(self) -> int:
        return len(self.state)

    def add(self, positions: np.ndarray) -> np.ndarray:
        """New filters at measured directions ``(m, 2)``, degrees, rates 0; returns their rows."""
        positions = np.asarray(positions, float).reshape(-1, 2)
        first = len(self)
        fresh = np.zeros((len(positions), 4))
        fresh[:, :2] = positions
        block = np.array([self.measurement_variance, 0.0, self.rate_variance])
        self.state = np.concatenate([self.state, fresh])
        self.blocks = np.concatenate([self.blocks, np.broadcast_to(block, (len(positions), 3))])
        return np.arange(first, len(self))

    def keep(self, rows: np.ndarray) -> None:
        """Keep only the filters of ``rows``, in that order: row ``i`` becomes ``rows[i]``'s."""
        rows = np.asarray(rows, np.intp)
        self.state = self.state[rows]
        self.blocks = self.blocks[rows]

    def predict(self, dt: float) -> None:
        """Advance every filter by ``dt`` seconds."""
        q = self.process_noise
        self.state[:, :2] += self.state[:, 2:] * dt
        p, c, v = self.blocks.T
        self.blocks = np.stack(
            [
                p + 2 * c * dt + v * dt**2 + q * dt**3 / 3,
                c + v * dt + q * dt**2 / 2,
                v + q * dt,
            ],
            axis=1,
        )

    def innovation_variance(self, rows: np.ndarray) -> np.ndarray:
        """``s`` per axis, deg^2, of the next measurement's innovation of the filters of
        ``rows``."""
        return self.blocks[np.asarray(rows, np.intp), 0] + self.measurement_variance

    def mahalanobis2(self, rows: np.ndarray, positions: np.ndarray) -> np.ndarray:
        """Squared Mahalanobis distances ``(len(rows), m)`` of measured directions ``(m, 2)``
        from the prediction of each filter of ``rows``: the tracker's gating of every track
        against every detection at once."""
        rows = np.asarray(rows, np.intp)
        positions = np.asarray(positions, float).reshape(-1, 2)
        predicted = self.state[rows, :2]
        dx = positions[None, :, 0] - predicted[:, None, 0]
        dy = positions[None, :, 1] - predicted[:, None, 1]
        return (dx * dx + dy * dy) / self.innovation_variance(rows)[:, None]

    def update(self, rows: np.ndarray, positions: np.ndarray) -> None:
        """Correct the filters of ``rows`` (distinct) with their measured directions
        ``(len(rows), 2)``, degrees."""
        rows = np.asarray(rows, np.intp)
        if not len(rows):
            return
        r = self.measurement_variance
        p, c, v = self.blocks[rows].T
        s = p + r
        k, gain_rate = p / s, c / s
        innovation = np.asarray(positions, float).reshape(-1, 2) - self.state[rows, :2]
        self.state[rows, :2] += k[:, None] * innovation
        self.state[rows, 2:] += gain_rate[:, None] * innovation
        kept = 1 - k
        self.blocks[rows] = np.stack(
            [
                kept * kept * p + k * k * r,
                kept * (c - gain_rate * p) + k * gain_rate * r,
                v - 2 * gain_rate * c + gain_rate * gain_rate * s,
            ],
            axis=1,
        )
