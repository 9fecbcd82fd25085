"""Multi-target tracking in azimuth and elevation, and time to collision from angular growth.

The paper's control loop (Fig. 2) passes the detector's objects through *Data Association &
Tracking* to *Motion Prediction* and *Collision Risk Estimation & Decision*.  This module is the
tracking block: :class:`Tracker` takes each frame's :class:`~foveacl.detect.detection.Detection`
list and returns one :class:`TrackReport` per confirmed track, which is what a collision-avoidance
module consumes.  Tracking also carries an aircraft through frames where the detector loses it,
such as an intruder in front of a cloud edge, where the post-processing rejects it (paper, section
4.3).

Collision-avoidance interface
-----------------------------
Angles are those of :class:`~foveacl.frontend.rig.CameraRig`: azimuth in degrees, 0 at the mosaic's
centre and positive to the right; elevation in degrees, 0 at its middle row and positive up.  Rates
are degrees per second with the same signs.  Times are seconds, ``frame / fps``.  Per frame and
confirmed track a :class:`TrackReport` gives:

``track_id``
    Positive and unique, handed out in order of confirmation (1, 2, 3, ...) and kept while the
    track coasts.
``frame``, ``coasting``
    The frame, and whether the track had no detection in it (its position is then predicted).
``x``, ``y``, ``width``, ``height``
    A pixel box in the rig's mosaic (x right, y down): the detection's box when the track was
    updated; when coasting, the predicted position with the last detection's size.
``confidence``
    The fraction of the last ``confirm_window`` frames that had a detection, 0 to 1.
``azimuth``, ``elevation``, ``azimuth_rate``, ``elevation_rate``
    The Kalman filter's direction and its rate of change (deg, deg/s): the filtered estimate when
    updated, the prediction when coasting.
``angular_size``, ``angular_growth``
    The intruder's angular size (deg), the root mean square of the box's width and height in
    degrees, and its rate of growth (deg/s, positive while approaching), both from the fit
    below at the frame's time.  Before the fit has enough points the size is the last
    measurement's and the growth NaN.
``time_to_collision``, ``time_to_collision_sigma``
    Seconds to collision at the frame's time from the angular growth, and the estimate's standard
    deviation; NaN and inf when it cannot be estimated (too few sizes in the window, or the size
    not growing by more than one standard deviation of its growth).  It assumes a constant closing
    speed, and that the intruder is on a collision course, which a constant bearing (rates near 0)
    indicates; a false track on a fixed point of the sky (a cloud's corner) has no growth, so no
    time to collision.
``hits``, ``age``
    Detections assigned to the track so far, and frames since its first detection (inclusive).

Model
-----
Each track has a constant-velocity Kalman filter on ``[azimuth, elevation, azimuth_rate,
elevation_rate]`` with white-noise acceleration of spectral density ``process_noise``
(deg^2/s^3).  A detection measures the direction with the variance ``measurement_sigma_deg**2 +
shake_sigma_deg**2``: the detector's centroid error plus the airframe's shake, which moves every
object in the frame (the simulator's shake: 0.03 degrees standard deviation, 0.5 s time constant),
taken as white noise.  Directions are the rig's, not compensated by the INS (Fig. 2 joins that in
at this block): the own aircraft's turns beyond the shake look like the intruder's motion.
A new track starts at its first detection with rate 0 and the standard deviation
``initial_rate_sigma``.

Association per frame: detections are gated by the squared Mahalanobis distance of the innovation
(``gate``, a chi-square threshold with 2 degrees of freedom), then assigned by
``scipy.optimize.linear_sum_assignment`` on that distance, first to the confirmed tracks, then what
is left to the tentative ones, so that clutter's tentative tracks never take a confirmed track's
detection.  Every detection left over starts a tentative track.

Track life: a tentative track is confirmed once it has ``confirm_hits`` detections within its
first ``confirm_window`` frames, and dropped as soon as it no longer can.  A confirmed track
coasts through up to ``max_coast`` consecutive frames without a detection and ends at the next
one.  A frame number skipped in :meth:`Tracker.update` is a frame without detections.

Time to collision: at a constant closing speed ``v`` an object of size ``L`` at range ``R`` spans
``theta ~ L / R``, so ``1 / theta = (R0 - v t) / L`` is linear in time and the time to collision
``R / v`` is ``(1 / theta) / (-d(1 / theta) / dt)``.  :func:`fit_approach` fits that line to the
sizes measured in the last ``ttc_window_s`` seconds.  Box sizes are integers, so a measured size
has a roughly constant error in pixels.  The fit starts from the Theil-Sen line (the median of the
pairwise slopes), then refits by weighted least squares, weighting each point by the fitted
``theta**4`` (the inverse variance of ``1 / theta``) and leaving out points beyond
``OUTLIER_SIGMAS`` robust standard deviations (boxes merged with a cloud's edge).  The time to
collision's standard deviation comes from the residuals by the delta method, inflated for their
correlation from frame to frame (the sub-pixel position, hence the quantization error, changes
slowly).  The root mean square of width and height is the
size because it is as smooth as their geometric mean for a square box and nearly as smooth as the
longer side for a slender one (a head-on aircraft's wings).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, fields
from numbers import Integral, Real
from typing import NamedTuple

import numpy as np
from scipy.optimize import linear_sum_assignment

from foveacl.detect.detection import Detection
from foveacl.errors import InputTypeError, InputValueError
from foveacl.frontend.rig import CameraRig

OUTLIER_SIGMAS = 3.5
"""Residuals beyond this many robust standard deviations (1.4826 MAD) leave the size fit."""

_UNASSIGNABLE = 1e12
"""Cost of a pair outside the gate, so that the assignment never prefers one."""


@dataclass(frozen=True)
class TrackerParams:
    """Tunable parameters of :class:`Tracker`; the defaults suit a 20 Hz camera on a small UAV.

    Attributes
    ----------
    confirm_hits, confirm_window : int
        M-of-N confirmation: a tentative track needs ``confirm_hits`` detections (its first one
        included) within its first ``confirm_window`` frames.  4 of 6 (0.3 s at 20 Hz) confirms a
        target detected in two thirds of the frames, yet random clutter almost never.
    max_coast : int
        Consecutive frames without a detection that a confirmed track survives: 10 frames, 0.5 s
        at 20 Hz, carries an aircraft across a cloud edge.
    gate : float
        Largest squared Mahalanobis distance of a detection from a track's prediction: 9.21 is the
        99% point of the chi-square distribution with 2 degrees of freedom.
    measurement_sigma_deg : float
        Standard deviation of a detection's centre per axis, degrees (1 pixel at 0.05 deg/px).
    shake_sigma_deg : float
        Standard deviation of the camera's shake per axis, degrees, added to the measurement
        variance.
    process_noise : float
        Spectral density of the angular acceleration, deg^2/s^3: 1 lets the rate wander by 1
        deg/s in a second, which holds traffic passing 200 m off at 100 m/s (up to 30 deg/s) on
        one track.
    initial_rate_sigma : float
        Standard deviation of a new track's angular rate, deg/s: 10 gates a second detection up
        to about 30 deg/s away (traffic passing 200 m off at 100 m/s) and still keeps clutter out.
    ttc_window_s : float
        Seconds of recent sizes that the time-to-collision fit uses.
    ttc_min_points : int
        Fewest sizes in that window for a fit (at least 3).
    size_bias_px : float
        Pixels by which the detector's boxes exceed the object on average, taken off width and
        height before the size: 0 for boxes of the pixels at least half covered, about 0.9 for the
        simulator's ground truth (pixels covered by at least 5%).
    """

    confirm_hits: int = 4
    confirm_window: int = 6
    max_coast: int = 10
    gate: float = 9.21
    measurement_sigma_deg: float = 0.05
    shake_sigma_deg: float = 0.03
    process_noise: float = 1.0
    initial_rate_sigma: float = 10.0
    ttc_window_s: float = 3.0
    ttc_min_points: int = 10
    size_bias_px: float = 0.0

    def __post_init__(self) -> None:
        for field in fields(self):
            value = getattr(self, field.name)
            if field.type == "int":
                if not isinstance(value, Integral) or isinstance(value, bool):
                    raise InputValueError(f"{field.name}: expected an integer, got {value!r}")
            elif not isinstance(value, Real) or isinstance(value, bool) or not math.isfinite(value):
                raise InputValueError(f"{field.name}: expected a finite number, got {value!r}")
        for name in ("confirm_hits", "confirm_window", "gate", "measurement_sigma_deg"):
            if getattr(self, name) <= 0:
                raise InputValueError(
                    f"{name}: expected a positive value, got {getattr(self, name)}"
                )
        for name in ("max_coast", "shake_sigma_deg", "process_noise", "initial_rate_sigma"):
            if getattr(self, name) < 0:
                raise InputValueError(f"{name}: expected a value >= 0, got {getattr(self, name)}")
        if self.confirm_hits > self.confirm_window:
            raise InputValueError(
                f"confirm_hits: expected at most confirm_window ({self.confirm_window}), "
                f"got {self.confirm_hits}"
            )
        if self.ttc_window_s <= 0:
            raise InputValueError(
                f"ttc_window_s: expected a positive value, got {self.ttc_window_s}"
            )
        if self.ttc_min_points < 3:
            raise InputValueError(f"ttc_min_points: expected at least 3, got {self.ttc_min_points}")
        if not 0 <= self.size_bias_px < 1:
            raise InputValueError(f"size_bias_px: expected 0 <= value < 1, got {self.size_bias_px}")

    @property
    def measurement_variance(self) -> float:
        """Variance of a detection's direction per axis, deg^2 (centroid error plus shake)."""
        return self.measurement_sigma_deg**2 + self.shake_sigma_deg**2


@dataclass(frozen=True)
class TrackReport:
    """One confirmed track in one frame: what collision avoidance gets (see the module's text)."""

    track_id: int
    frame: int
    coasting: bool
    x: float
    y: float
    width: float
    height: float
    confidence: float
    azimuth: float
    elevation: float
    azimuth_rate: float
    elevation_rate: float
    angular_size: float
    angular_growth: float
    time_to_collision: float
    time_to_collision_sigma: float
    hits: int
    age: int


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
        transition = np.eye(4)
        transition[0, 2] = transition[1, 3] = dt
        q = self.process_noise
        noise = np.zeros((4, 4))
        noise[[0, 1], [0, 1]] = q * dt**3 / 3
        noise[[0, 1, 2, 3], [2, 3, 0, 1]] = q * dt**2 / 2
        noise[[2, 3], [2, 3]] = q * dt
        self.state = transition @ self.state
        self.covariance = transition @ self.covariance @ transition.T + noise

    def innovation_covariance(self) -> np.ndarray:
        """Covariance (2, 2) of the next measurement's innovation, deg^2."""
        return self.covariance[:2, :2] + self.measurement_covariance

    def mahalanobis2(self, positions: np.ndarray) -> np.ndarray:
        """Squared Mahalanobis distances (n,) of measured directions (n, 2) from the prediction."""
        innovations = np.asarray(positions, float).reshape(-1, 2) - self.state[:2]
        solved = np.linalg.solve(self.innovation_covariance(), innovations.T)
        return np.einsum("ij,ji->i", innovations, solved)

    def update(self, position: Sequence[float] | np.ndarray) -> None:
        """Correct the state with a measured direction (2,), degrees."""
        innovation = np.asarray(position, float) - self.state[:2]
        gain = np.linalg.solve(self.innovation_covariance(), self.covariance[:2, :]).T
        self.state = self.state + gain @ innovation
        joseph = np.eye(4) - gain @ self._H  # Joseph form: stays symmetric and positive
        self.covariance = (
            joseph @ self.covariance @ joseph.T + gain @ self.measurement_covariance @ gain.T
        )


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

    Fits ``1 / size = a + b (t - now)`` by weighted least squares (see the module's text): the
    size at ``now`` is ``1 / a``, its growth ``-b / a**2`` and the time to collision ``-a / b``.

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


class _Track:
    """One track's filter, counts and recent sizes."""

    def __init__(
        self, frame: int, time: float, position: np.ndarray, detection: Detection,
        size: float, params: TrackerParams,
    ) -> None:  # fmt: skip
        self.filter = KalmanFilter(
            position, params.measurement_variance, params.initial_rate_sigma, params.process_noise
        )
        self.first_frame = frame
        self.track_id = 0  # 0 while tentative
        self.hits = 0
        self.misses = 0
        self.recent: deque[bool] = deque(maxlen=params.confirm_window)
        self.sizes: deque[tuple[float, float]] = deque()
        self.detection = detection
        self._record(time, detection, size)

    def _record(self, time: float, detection: Detection, size: float) -> None:
        self.detection = detection
        self.hits += 1
        self.misses = 0
        self.recent.append(True)
        self.sizes.append((time, size))

    def hit(self, time: float, position: np.ndarray, detection: Detection, size: float) -> None:
        self.filter.update(position)
        self._record(time, detection, size)

    def miss(self) -> None:
        self.misses += 1
        self.recent.append(False)


class Tracker:
    """Multi-target tracker of detections in azimuth and elevation (see the module's text).

    Parameters
    ----------
    rig : CameraRig
        Maps the detections' pixels to directions.
    fps : float
        Frames per second.
    params : TrackerParams, optional
        Tunable parameters; the defaults when omitted.

    Raises
    ------
    ValueError
        A frame rate that is not a positive finite number.
    """

    def __init__(self, rig: CameraRig, fps: float, params: TrackerParams | None = None) -> None:
        if not isinstance(fps, Real) or isinstance(fps, bool) or not 0 < fps < math.inf:
            raise InputTypeError(f"fps: expected a positive frame rate, got {fps!r}")
        if params is not None and not isinstance(params, TrackerParams):
            raise InputTypeError(f"params: expected TrackerParams, got {type(params).__name__}")
        self.rig = rig
        self.fps = float(fps)
        self.params = params or TrackerParams()
        self._tracks: list[_Track] = []
        self._last_frame = 0
        self._next_id = 1

    def update(self, frame: int, detections: Sequence[Detection]) -> list[TrackReport]:
        """Take one frame's detections; return the confirmed tracks of that frame.

        Parameters
        ----------
        frame : int
            The frame number, from 1 and increasing; skipped numbers are frames without
            detections.
        detections : sequence of Detection
            The frame's detections.

        Returns
        -------
        list of TrackReport
            The confirmed tracks, updated or coasting, in order of ``track_id``.

        Raises
        ------
        ValueError
            A frame number that is not an integer above the previous one, or a detection with a
            value that is not finite or a box under 1 pixel.
        """
        if not isinstance(frame, Integral) or isinstance(frame, bool) or frame <= self._last_frame:
            raise InputValueError(
                f"frame: expected an integer above the previous frame {self._last_frame}, "
                f"got {frame!r}"
            )
        detections = list(detections)
        self._check(detections)
        for skipped in range(self._last_frame + 1, frame):
            if not self._tracks:
                break
            self._step(skipped, [])
        self._last_frame = int(frame)
        return self._step(int(frame), detections)

    @staticmethod
    def _check(detections: list[Detection]) -> None:
        for index, detection in enumerate(detections):
            if not isinstance(detection, Detection):
                raise InputTypeError(
                    f"detections[{index}]: expected a Detection, got {type(detection).__name__}"
                )
            for field in fields(Detection):
                value = getattr(detection, field.name)
                if not isinstance(value, Real) or not math.isfinite(value):
                    raise InputValueError(
                        f"detections[{index}].{field.name}: expected a finite number, got {value!r}"
                    )
            if detection.width < 1 or detection.height < 1:
                raise InputValueError(
                    f"detections[{index}]: expected a box of at least 1 x 1 pixels, got "
                    f"{detection.width} x {detection.height}"
                )

    def _size(self, detection: Detection) -> float:
        """Angular size of a detection's box, degrees: the RMS of its width and height."""
        dx, dy = self.rig.deg_per_px
        bias = self.params.size_bias_px
        width, height = (detection.width - bias) * dx, (detection.height - bias) * dy
        return math.sqrt((width**2 + height**2) / 2)

    def _assign(
        self, tracks: list[_Track], positions: np.ndarray, free: list[int]
    ) -> list[tuple[_Track, int]]:
        """Gated minimum-cost pairs of ``tracks`` and the detections ``free`` (indices)."""
        if not tracks or not free:
            return []
        cost = np.stack([track.filter.mahalanobis2(positions[free]) for track in tracks])
        cost[cost > self.params.gate] = _UNASSIGNABLE
        rows, columns = linear_sum_assignment(cost)
        return [
            (tracks[r], free[c]) for r, c in zip(rows, columns, strict=True)
            if cost[r, c] < _UNASSIGNABLE
        ]  # fmt: skip

    def _step(self, frame: int, detections: list[Detection]) -> list[TrackReport]:
        params, time = self.params, frame / self.fps
        for track in self._tracks:
            track.filter.predict(1.0 / self.fps)
        azimuth, elevation = self.rig.to_angles(
            np.array([d.x for d in detections], float), np.array([d.y for d in detections], float)
        )
        positions = np.stack([azimuth, elevation], axis=1).reshape(-1, 2)
        free = list(range(len(detections)))
        updated: set[int] = set()
        confirmed = [t for t in self._tracks if t.track_id]
        tentative = [t for t in self._tracks if not t.track_id]
        for group in (confirmed, tentative):
            for track, index in self._assign(group, positions, free):
                detection = detections[index]
                track.hit(time, positions[index], detection, self._size(detection))
                updated.add(id(track))
                free.remove(index)
        survivors = []
        for track in self._tracks:
            if id(track) not in updated:
                track.miss()
            age = frame - track.first_frame + 1
            if not track.track_id:
                if track.hits + params.confirm_window - age < params.confirm_hits:
                    continue  # can no longer be confirmed
                if track.hits >= params.confirm_hits:
                    track.track_id = self._next_id
                    self._next_id += 1
            elif track.misses > params.max_coast:
                continue
            survivors.append(track)
        for index in free:
            detection = detections[index]
            track = _Track(frame, time, positions[index], detection, self._size(detection), params)
            if params.confirm_hits == 1:
                track.track_id = self._next_id
                self._next_id += 1
            survivors.append(track)
        self._tracks = survivors
        confirmed = sorted((t for t in survivors if t.track_id), key=lambda t: t.track_id)
        return [self._report(track, frame, time) for track in confirmed]

    def _report(self, track: _Track, frame: int, time: float) -> TrackReport:
        sizes = track.sizes
        while sizes and sizes[0][0] <= time - self.params.ttc_window_s:
            sizes.popleft()
        times, values = zip(*sizes, strict=True) if sizes else ((), ())
        fit = fit_approach(times, values, time, self.params.ttc_min_points)
        if not sizes:  # coasting past the window: the last size
            fit = fit._replace(angular_size=self._size(track.detection))
        state = track.filter.state
        coasting = track.misses > 0
        detection = track.detection
        if coasting:
            x, y = (float(v) for v in self.rig.to_pixels(state[0], state[1]))
        else:
            x, y = detection.x, detection.y
        return TrackReport(
            track_id=track.track_id,
            frame=frame,
            coasting=coasting,
            x=float(x),
            y=float(y),
            width=float(detection.width),
            height=float(detection.height),
            confidence=sum(track.recent) / self.params.confirm_window,
            azimuth=float(state[0]),
            elevation=float(state[1]),
            azimuth_rate=float(state[2]),
            elevation_rate=float(state[3]),
            angular_size=float(fit.angular_size),
            angular_growth=float(fit.angular_growth),
            time_to_collision=float(fit.time_to_collision),
            time_to_collision_sigma=float(fit.time_to_collision_sigma),
            hits=track.hits,
            age=frame - track.first_frame + 1,
        )
