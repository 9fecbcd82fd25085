"""Multi-target tracking in azimuth and elevation, and time to collision from angular growth.

The paper's control loop (Fig. 2) passes the detector's objects through *Data Association &
Tracking* to *Motion Prediction* and *Collision Risk Estimation & Decision*.  This module is the
tracking block: :class:`Tracker` takes each frame's :class:`~foveacl.detect.detection.Detection`
list and returns one :class:`TrackReport` per confirmed track, which is what a collision-avoidance
module consumes.  Tracking also carries an aircraft through frames where the detector loses it,
such as an intruder in front of a cloud edge, where the post-processing rejects it (paper, section
4.3).

What collision avoidance gets per confirmed track and frame is a
:class:`~foveacl.track.report.TrackReport` (its module documents the interface).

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

Track life: a tentative track needs ``confirm_hits`` detections within its first
``confirm_window`` frames, and is dropped as soon as it no longer can have them.  It is confirmed
once it also shows the evidence of :func:`~foveacl.track.relative_motion.may_confirm`: motion
against its background, or growth (looming); until then it waits, up to ``max_pending_frames``,
while it keeps ``confirm_hits`` detections in every ``confirm_window`` frames.  A confirmed track
coasts through up to ``max_coast`` consecutive frames without a detection and ends at the next
one, or once predicted out of the rig's frame (a bird leaving the view is not reported beyond
its edge).  A frame number skipped in :meth:`Tracker.update` is a frame without detections.

Time to collision: at a constant closing speed ``v`` an object of size ``L`` at range ``R`` spans
``theta ~ L / R``, so ``1 / theta = (R0 - v t) / L`` is linear in time and the time to collision
``R / v`` is ``(1 / theta) / (-d(1 / theta) / dt)``.
:func:`~foveacl.track.approach.fit_approach` fits that line to the sizes measured in the last
``ttc_window_s`` seconds.  Box sizes are integers, so a measured size has a roughly constant error
in pixels.  The fit starts from the Theil-Sen line (the median of the pairwise slopes), then refits
by weighted least squares, weighting each point by the fitted ``theta**4`` (the inverse variance of
``1 / theta``) and leaving out points beyond
:data:`~foveacl.track.approach.OUTLIER_SIGMAS` robust standard deviations (boxes merged with a
cloud's edge).  The time to collision's standard deviation comes from the residuals by the delta
method, inflated for their correlation from frame to frame (the sub-pixel position, hence the
quantization error, changes slowly).  The root mean square of width and height is the size because
it is as smooth as their geometric mean for a square box and nearly as smooth as the longer side
for a slender one (a head-on aircraft's wings).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from numbers import Integral, Real

import numpy as np
from scipy.optimize import linear_sum_assignment

from foveacl.detect.detection import Detection
from foveacl.errors import InputTypeError, InputValueError
from foveacl.frontend.rig import CameraRig
from foveacl.track.approach import fit_approach
from foveacl.track.detection_checks import check_detections
from foveacl.track.kalman import KalmanBank
from foveacl.track.looming import Looming
from foveacl.track.params import TrackerParams
from foveacl.track.relative_motion import (
    BackgroundRate,
    RelativeMotion,
    background_rates,
    cluttered,
    may_confirm,
    textured,
)
from foveacl.track.report import TrackReport

_UNASSIGNABLE = 1e12
"""Cost of a pair outside the gate, so that the assignment never prefers one."""


class _Track:
    """One track's row in the tracker's :class:`~foveacl.track.kalman.KalmanBank`, its counts
    and recent sizes."""

    def __init__(
        self, frame: int, time: float, row: int, position: np.ndarray, detection: Detection,
        size: float, params: TrackerParams, background_rate: BackgroundRate | None,
    ) -> None:  # fmt: skip
        self.row = row
        self.first_frame = frame
        self.track_id = 0  # 0 while tentative
        self.hits = 0
        self.misses = 0
        self.recent: deque[bool] = deque(maxlen=params.confirm_window)
        self.sizes: deque[tuple[float, float]] = deque()
        self.relative = RelativeMotion(
            params.measurement_sigma_deg, params.background_rate_tolerance
        )
        self.looming = Looming(params.growth_window_s)
        self.params = params
        self.hit(time, position, detection, size, background_rate)

    def hit(
        self, time: float, position: np.ndarray, detection: Detection, size: float,
        background_rate: BackgroundRate | None,
    ) -> None:  # fmt: skip
        """A detection of the track, its first or one assigned to it (the tracker's bank
        updates its filter)."""
        self.detection = detection
        self.hits += 1
        self.misses = 0
        self.recent.append(True)
        self.sizes.append((time, size))
        self.looming.add(time, detection.contrast, detection.ring_deviation)
        self.relative.add(
            time, (float(position[0]), float(position[1])), background_rate,
            cluttered(detection, self.params), textured(detection, self.params),
        )  # fmt: skip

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
        if not isinstance(fps, Real) or isinstance(fps, bool):
            raise InputTypeError(f"fps: expected a positive frame rate, got {fps!r}")
        if not 0 < fps < math.inf:
            raise InputValueError(f"fps: expected a positive frame rate, got {fps!r}")
        if params is not None and not isinstance(params, TrackerParams):
            raise InputTypeError(f"params: expected TrackerParams, got {type(params).__name__}")
        self.rig = rig
        self.fps = float(fps)
        self.params = own = params or TrackerParams()
        self._tracks: list[_Track] = []
        self._filters = KalmanBank(
            own.measurement_variance, own.initial_rate_sigma, own.process_noise
        )
        self._last_frame = 0
        self._next_id = 1
        self._probed_backgrounds = False  # the detector reports its backgrounds' motion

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
        check_detections(detections)
        self._probed_backgrounds |= any(d.background is not None for d in detections)
        for skipped in range(self._last_frame + 1, frame):
            if not self._tracks:
                break
            self._step(skipped, [])
        self._last_frame = int(frame)
        return self._step(int(frame), detections)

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
        cost = self._filters.mahalanobis2([track.row for track in tracks], positions[free])
        cost[cost > self.params.gate] = _UNASSIGNABLE
        rows, columns = linear_sum_assignment(cost)
        return [
            (tracks[r], free[c]) for r, c in zip(rows, columns, strict=True)
            if cost[r, c] < _UNASSIGNABLE
        ]  # fmt: skip

    def _step(self, frame: int, detections: list[Detection]) -> list[TrackReport]:
        """Predict, associate, update and age the tracks by one frame; report the confirmed ones."""
        time = frame / self.fps
        self._filters.predict(1.0 / self.fps)
        positions = self._directions(detections)
        rates = background_rates(detections, self.rig, self.fps, self.params)
        updated, free = self._associate(time, detections, positions, rates)
        survivors = []
        for track in self._tracks:
            if id(track) not in updated:
                track.miss()
            if self._survives(track, frame):
                survivors.append(track)
        self._filters.keep([track.row for track in survivors])
        for row, track in enumerate(survivors):
            track.row = row
        rows = self._filters.add(positions[free])
        survivors += [
            self._start(frame, time, row, detections[i], positions[i], rates[i])
            for row, i in zip(rows.tolist(), free, strict=True)
        ]
        self._tracks = survivors
        confirmed = sorted((t for t in survivors if t.track_id), key=lambda t: t.track_id)
        return [self._report(track, frame, time) for track in confirmed]

    def _directions(self, detections: list[Detection]) -> np.ndarray:
        """Directions (n, 2) of the detections' centres: azimuth and elevation, degrees."""
        azimuth, elevation = self.rig.to_angles(
            np.array([d.x for d in detections], float), np.array([d.y for d in detections], float)
        )
        return np.stack([azimuth, elevation], axis=1).reshape(-1, 2)

    def _associate(
        self,
        time: float,
        detections: list[Detection],
        positions: np.ndarray,
        rates: list[BackgroundRate | None],
    ) -> tuple[set[int], list[int]]:
        """Update the tracks with the detections assigned to them, the confirmed tracks first.

        Returns the ``id`` of every track updated and the indices of the detections left over.
        """
        free = list(range(len(detections)))
        updated: set[int] = set()
        confirmed = [t for t in self._tracks if t.track_id]
        tentative = [t for t in self._tracks if not t.track_id]
        for group in (confirmed, tentative):
            pairs = self._assign(group, positions, free)
            for track, index in pairs:
                detection = detections[index]
                track.hit(time, positions[index], detection, self._size(detection), rates[index])
                updated.add(id(track))
                free.remove(index)
            self._filters.update(
                [track.row for track, _ in pairs], positions[[index for _, index in pairs]]
            )
        return updated, free

    def _survives(self, track: _Track, frame: int) -> bool:
        """Whether ``track`` lives on after ``frame``; confirms a tentative one with enough hits
        and motion against its background or growth."""
        params = self.params
        if track.track_id:
            return track.misses <= params.max_coast and (not track.misses or self._in_view(track))
        age = frame - track.first_frame + 1
        if age <= params.confirm_window:
            if track.hits + params.confirm_window - age < params.confirm_hits:
                return False  # can no longer be confirmed
        elif sum(track.recent) < params.confirm_hits or age > params.max_pending_frames:
            return False  # waited for the background test, and lost the detections or the time
        if track.hits >= params.confirm_hits and may_confirm(
            track.relative, track.looming, params, self._probed_backgrounds
        ):
            self._confirm(track)
        return True

    def _in_view(self, track: _Track) -> bool:
        """Whether ``track``'s predicted direction lies in the rig's frame."""
        x, y = self.rig.to_pixels(*self._filters.state[track.row, :2])
        return -0.5 <= x < self.rig.mosaic_width - 0.5 and -0.5 <= y < self.rig.mosaic_height - 0.5

    def _start(
        self,
        frame: int,
        time: float,
        row: int,
        detection: Detection,
        position: np.ndarray,
        background_rate: BackgroundRate | None,
    ) -> _Track:
        """A new track at a detection that no track took, its filter at ``row`` of the bank;
        confirmed at once with 1-of-N."""
        track = _Track(
            frame, time, row, position, detection, self._size(detection), self.params,
            background_rate,
        )  # fmt: skip
        if self.params.confirm_hits == 1:
            self._confirm(track)
        return track

    def _confirm(self, track: _Track) -> None:
        """Give ``track`` the next track id."""
        track.track_id = self._next_id
        self._next_id += 1

    def _report(self, track: _Track, frame: int, time: float) -> TrackReport:
        """What collision avoidance gets of a confirmed ``track`` in ``frame`` at ``time`` (s)."""
        sizes = track.sizes
        while sizes and sizes[0][0] <= time - self.params.ttc_window_s:
            sizes.popleft()
        times, values = zip(*sizes, strict=True) if sizes else ((), ())
        fit = fit_approach(times, values, time, self.params.ttc_min_points)
        if not sizes:  # coasting past the window: the last size
            fit = fit._replace(angular_size=self._size(track.detection))
        state = self._filters.state[track.row]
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
