"""A constant-velocity Kalman filter in azimuth and elevation: one per track of the tracker.

The state is ``[azimuth, elevation, azimuth_rate, elevation_rate]`` (degrees, deg/s), driven by
white-noise angular acceleration; each measurement is a direction (azimuth, elevation).  The model
and its noise levels are described in :mod:`foveacl.track.tracker`.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np


class KalmanFilter:
    """Constant-velocity Kalman filter on ``[azimuth, elevation, azimuth_rate, elevation_rate]``.

    Parameters
    ----------
    position : (2,) array_like
        The first measured direction, degrees.
    measurement_variance : float
        Variance of a measured direction per axis, deg^2; also the initial position variance.
    rate_sigma : float
        Initial standard deviation of the rates (which start at 0), deg/s.
    process_noise : float
        Spectral density of the white-noise acceleration per axis, deg^2/s^3.
    """

    _H = np.eye(2, 4)
    _I = np.eye(4)

    def __init__(
        self,
        position: Sequence[float] | np.ndarray,
        measurement_variance: float,
        rate_sigma: float,
        process_noise: float,
    ) -> None:
        self.state = np.array([*np.asarray(position, float), 0.0, 0.0])
        self.covariance = np.diag([measurement_variance] * 2 + [rate_sigma**2] * 2)
        self.measurement_covariance = measurement_variance * np.eye(2)
        self.process_noise = process_noise

    def predict(self, dt: float) -> None:
        """Advance the state by ``dt`` seconds."""
        transition, noise = _motion_model(float(dt), float(self.process_noise))
        self.state = transition @ self.state
        self.covariance = transition @ self.covariance @ transition.T + noise

    def innovation_covariance(self) -> np.ndarray:
        """Covariance (2, 2) of the next measurement's innovation, deg^2."""
        return self.covariance[:2, :2] + self.measurement_covariance

    def mahalanobis2(self, positions: np.ndarray) -> np.ndarray:
        """Squared Mahalanobis distances (n,) of measured directions (n, 2) from the prediction."""
        return mahalanobis2_each([self], positions)[0]

    def update(self, position: Sequence[float] | np.ndarray) -> None:
        """Correct the state with a measured direction (2,), degrees."""
        innovation = np.asarray(position, float) - self.state[:2]
        gain = np.linalg.solve(self.innovation_covariance(), self.covariance[:2, :]).T
        self.state = self.state + gain @ innovation
        joseph = self._I - gain @ self._H  # Joseph form: stays symmetric and positive
        self.covariance = (
            joseph @ self.covariance @ joseph.T + gain @ self.measurement_covariance @ gain.T
        )


def mahalanobis2_each(filters: Sequence[KalmanFilter], positions: np.ndarray) -> np.ndarray:
    """Squared Mahalanobis distances (T, n) of measured directions (n, 2) from the prediction of
    each of ``filters`` (T): the tracker's gating of every track against every detection at once,
    by the closed-form inverse of each 2 x 2 innovation covariance."""
    positions = np.asarray(positions, float).reshape(-1, 2)
    predicted = np.array([f.state[:2] for f in filters]).reshape(-1, 2)
    s = np.array([f.innovation_covariance() for f in filters]).reshape(-1, 2, 2)
    a, b, c, d = s[:, 0, 0], s[:, 0, 1], s[:, 1, 0], s[:, 1, 1]
    determinant = a * d - b * c
    dx = positions[None, :, 0] - predicted[:, None, 0]
    dy = positions[None, :, 1] - predicted[:, None, 1]
    weighted = d[:, None] * dx * dx - (b + c)[:, None] * dx * dy + a[:, None] * dy * dy
    return weighted / determinant[:, None]


@lru_cache(maxsize=16)
def _motion_model(dt: float, process_noise: float) -> tuple[np.ndarray, np.ndarray]:
    """The transition (4, 4) and process-noise covariance (4, 4) of a step of ``dt`` seconds."""
    transition = np.eye(4)
    transition[0, 2] = transition[1, 3] = dt
    q = process_noise
    noise = np.zeros((4, 4))
    noise[[0, 1], [0, 1]] = q * dt**3 / 3
    noise[[0, 1, 2, 3], [2, 3, 0, 1]] = q * dt**2 / 2
    noise[[2, 3], [2, 3]] = q * dt
    transition.flags.writeable = noise.flags.writeable = False
    return transition, noise
