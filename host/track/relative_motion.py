"""A track's motion against its background: the evidence that tells an aircraft from a cloud's
fragment.

A fragment of a cloud's edge, a hole in a cloud or a wisp moves with its cloud; an aircraft on a
collision course holds its bearing, so it moves against a cloud that drifts behind it (wind,
and the parallax of the own aircraft's flight).  The camera's rotation moves both alike, so the
comparison needs no INS.  Each detection brings the background's motion around it
(:class:`~foveacl.detect.detection.BackgroundMotion`); :class:`RelativeMotion` gathers, over a
track's detections, the track's own angular velocity (a least-squares line through its
directions) and its background's (the mean of the measured rates), and tests whether they differ:

    z^2 = sum over azimuth, elevation of
          (v_track - v_background)^2 / (se_track^2 + se_background^2 + tolerance^2)

a chi-square with 2 degrees of freedom when the track moves with its background.  The standard
errors come from the scatter of the directions about their line (at least the measurement error)
and of the measured background rates about their mean; ``tolerance`` bounds what no number of
detections averages away: the probe's sub-pixel bias, and a fragment that slides along its cloud.

A detection whose own background is flat takes the motion of the textured backgrounds near it in
its frame (a wisp beside its cloud), and where there are none, the camera's own motion: that of
whatever lies at the sky's distance and holds its bearing (an isolated cloudlet on clear sky).
A track whose surroundings (:attr:`~foveacl.detect.detection.BackgroundMotion.surroundings`)
were clear for all but a share ``clear_surroundings`` of its detections is confirmed by its
detections alone.  Any other track that moves with its reference is confirmed only once it looms
(:mod:`foveacl.track.looming`): an aircraft on a collision course holds its bearing like the
clouds behind it, but grows.  An isolated cloudlet on clear sky also holds its bearing and
persists like a distant aircraft: ``clear_surroundings`` 0 asks every track for that evidence
(fewer false tracks, later confirmations: ``bench/evaluation/dev-sweeps.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from foveacl.detect.detection import Detection
from foveacl.frontend.rig import CameraRig
from foveacl.track.looming import Growth
from foveacl.track.params import TrackerParams


@dataclass
class RelativeMotion:
    """The directions of a track's detections and their backgrounds' rates.

    Parameters
    ----------
    measurement_sigma_deg : float
        Standard deviation of one direction per axis, degrees: the smallest scatter assumed.
    tolerance_deg_s : float
        The systematic error of a background rate per axis, deg/s.
    """

    measurement_sigma_deg: float
    tolerance_deg_s: float
    times: list[float] = field(default_factory=list)
    directions: list[tuple[float, float]] = field(default_factory=list)
    background_rates: list[tuple[float, float]] = field(default_factory=list)
    textured_times: list[float] = field(default_factory=list)
    measured: int = 0
    cluttered: int = 0

    def add(
        self,
        time: float,
        direction: tuple[float, float],
        rate: tuple[float, float] | None,
        cluttered: bool,
    ) -> None:
        """One detection at ``time`` (s) in ``direction`` (deg); ``rate``, the angular rate (deg/s)
        of its reference when its background was probed; ``cluttered`` when clouds or terrain
        were about it."""
        self.times.append(time)
        self.directions.append(direction)
        self.cluttered += cluttered
        if rate is not None:
            self.measured += 1
            self.background_rates.append(rate)
            self.textured_times.append(time)

    @property
    def cluttered_fraction(self) -> float:
        """The share of the probed detections that had clutter about them."""
        return self.cluttered / self.measured if self.measured else 0.0

    def chi2(self) -> float:
        """The z^2 of the module's text; 0 with fewer than three probed detections."""
        if len(self.background_rates) < 3:
            return 0.0
        track_rate, track_error = self._track_rate()
        rates = np.asarray(self.background_rates)
        background = rates.mean(axis=0)
        spread = rates.std(axis=0, ddof=1) / math.sqrt(len(rates))
        variance = track_error**2 + spread**2 + self.tolerance_deg_s**2
        return float((((track_rate - background) ** 2) / np.maximum(variance, 1e-12)).sum())

    def _track_rate(self) -> tuple[np.ndarray, np.ndarray]:
        """The track's angular velocity per axis (deg/s) and its standard error, by least squares
        over the detections since the first probed one."""
        start = self.textured_times[0]
        times = np.asarray([t for t in self.times if t >= start])
        directions = np.asarray(
            [d for t, d in zip(self.times, self.directions, strict=True) if t >= start]
        )
        centred = times - times.mean()
        spread = float((centred**2).sum())
        if len(times) < 3 or spread <= 0:
            return np.zeros(2), np.full(2, np.inf)
        slope = (centred[:, None] * (directions - directions.mean(axis=0))).sum(axis=0) / spread
        residuals = directions - directions.mean(axis=0) - centred[:, None] * slope
        scatter = np.sqrt((residuals**2).sum(axis=0) / (len(times) - 2))
        sigma = np.maximum(scatter, self.measurement_sigma_deg)
        return slope, sigma / math.sqrt(spread)


def may_confirm(
    relative: RelativeMotion,
    growth: Growth,
    lifelong_growth: float,
    params: TrackerParams,
    probed: bool,
) -> bool:
    """Whether a track may be confirmed as far as its background goes: clear surroundings
    (``clear_surroundings``), a motion against its reference (``against_background_chi2``), or a
    growth of its contrast (``min_growth`` per second in the window by ``growth_sigmas`` standard
    errors, and half ``min_growth`` over its life: ``lifelong_growth``).

    ``probed``: the detector reports backgrounds, so three of the track's detections must have
    been probed first.
    """
    if relative.measured < 3:
        return not probed
    if relative.cluttered_fraction < params.clear_surroundings:
        return True
    if len(relative.background_rates) >= params.against_background_hits and (
        relative.chi2() >= params.against_background_chi2
    ):
        return True
    return (
        growth.points >= params.growth_min_hits
        and growth.slope >= params.min_growth
        and growth.z >= params.growth_sigmas
        and lifelong_growth >= params.min_growth / 2
    )


def background_rates(
    detections: list[Detection], rig: CameraRig, fps: float, params: TrackerParams
) -> list[tuple[float, float] | None]:
    """The angular rate (deg/s) of each detection's reference: its background's own where that is
    textured (``background_texture``), else the median of the textured ones within
    ``background_radius`` pixels in this frame (a wisp on flat sky beside its cloud moves with
    that cloud), else the camera's (the sky's distance); None where its background was not
    probed."""
    rates = [_own_rate(d, rig, fps, params.background_texture) for d in detections]
    known = [(d.x, d.y, r) for d, r in zip(detections, rates, strict=True) if r is not None]
    xy = np.array([(x, y) for x, y, _rate in known]).reshape(-1, 2)
    values = np.array([rate for _x, _y, rate in known]).reshape(-1, 2)
    limit = params.background_radius**2
    for index, detection in enumerate(detections):
        if rates[index] is None and detection.background is not None:
            near = ((xy - (detection.x, detection.y)) ** 2).sum(axis=1) <= limit
            if near.any():
                rates[index] = tuple(float(v) for v in np.median(values[near], axis=0))
            else:
                motion = detection.background
                rates[index] = _rate(detection, rig, fps, motion.camera_dx, motion.camera_dy)
    return rates


def cluttered(detection: Detection, params: TrackerParams) -> bool:
    """Whether clouds or terrain were about a probed detection: its own background or its
    surroundings textured."""
    motion = detection.background
    return motion is not None and max(motion.texture, motion.surroundings) >= (
        params.background_texture
    )


def _own_rate(
    detection: Detection, rig: CameraRig, fps: float, texture: float
) -> tuple[float, float] | None:
    """The angular rate (deg/s) of a detection's background when it is textured, else None."""
    background = detection.background
    if background is None or not background.texture >= texture:
        return None
    return _rate(detection, rig, fps, background.dx, background.dy)


def _rate(
    detection: Detection, rig: CameraRig, fps: float, dx: float, dy: float
) -> tuple[float, float]:
    """The angular rate (deg/s) of a displacement (dx, dy) per frame at a detection's pixel."""
    (az0, az1), (el0, el1) = rig.to_angles(
        np.array([detection.x, detection.x + dx]), np.array([detection.y, detection.y + dy])
    )
    return (float(az1 - az0) * fps, float(el1 - el0) * fps)
