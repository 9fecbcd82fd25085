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
Motion against the camera confirms a track only where at most a share ``camera_motion_share``
(default 1: any) of its probed detections took it as their reference: a wisp drifts with the
wind, and a low overcast deck's features move by the wind and the own aircraft's parallax,
against the camera as a crossing aircraft would, but so does an intruder against the drift of
the clouds from which the camera's motion was measured.
A track whose surroundings (:attr:`~foveacl.detect.detection.BackgroundMotion.surroundings`)
were clear for all but a share ``clear_surroundings`` of its detections is confirmed by its
detections alone.  Any other track that moves with its reference is confirmed only once it looms
(:mod:`foveacl.track.looming`): an aircraft on a collision course holds its bearing like the
clouds behind it, but grows.  An isolated cloudlet on clear sky also holds its bearing and
persists like a distant aircraft: ``clear_surroundings`` 0 asks every track for that evidence
(fewer false tracks, later confirmations: ``bench/evaluation/dev-sweeps.md``).  In front of
texture (a track whose own background was textured in a share ``textured_growth_share`` of its
probed detections) growth must be the stronger, ``textured_growth_sigmas``, by default infinite:
there the ring contrast follows the cloud behind the object as much as the object, so such a
track is confirmed only by its motion against that background, and that motion must reach the
stronger chi-square ``textured_motion_chi2``: terrain's features slide by the own aircraft's
parallax at their own depths, and a cloud's edge evolves, so the texture beside an object is a
looser reference than the sky's.  Among clutter (a track with
clouds or terrain about it in a share ``cluttered_growth_share`` of its probed detections) growth
must reach ``cluttered_growth_sigmas``: small sunlit puffs and wisps form and brighten beside a
cloud's edge, so the evidence asked rises with the clutter about a track.  Nor does a growth
confirm that bends down against an approach (``growth_curvature_sigmas``) or whose contrast
scatters by more than ``growth_scatter`` ring deviations (:meth:`Looming.scatter`): an aircraft's
contrast varies by the sensor's noise about its looming curve, a fragment's by its changing
shape.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from foveacl.detect.detection import Detection
from foveacl.frontend.rig import CameraRig
from foveacl.track.line_sums import LineSums
from foveacl.track.looming import Looming
from foveacl.track.params import TrackerParams


class BackgroundRate(NamedTuple):
    """The angular rate (deg/s) of a detection's reference, and whether that is the camera's own
    motion (no textured background behind it or near it in its frame)."""

    azimuth: float
    elevation: float
    camera: bool = False


@dataclass
class RelativeMotion:
    """Running sums of a track's directions and its backgrounds' rates, from its first probed
    detection on (times and directions relative to that one's, for precision).

    Parameters
    ----------
    measurement_sigma_deg : float
        Standard deviation of one direction per axis, degrees: the smallest scatter assumed.
    tolerance_deg_s : float
        The systematic error of a background rate per axis, deg/s.
    """

    measurement_sigma_deg: float
    tolerance_deg_s: float
    measured: int = 0
    cluttered: int = 0
    textured: int = 0
    camera_referenced: int = 0
    origin: tuple[float, float, float] | None = None
    """Time and direction of the first probed detection."""
    directions: LineSums = field(default_factory=lambda: LineSums(2))
    """The detections' (t, azimuth, elevation) since the first probed one, relative to it."""
    rate_sums: list[float] = field(default_factory=lambda: [0.0] * 4)
    """Per axis the sum of the rates, then of their squares (Python floats, as
    :class:`~foveacl.track.line_sums.LineSums`)."""

    def add(
        self,
        time: float,
        direction: tuple[float, float],
        rate: BackgroundRate | None,
        cluttered: bool,
        textured: bool,
    ) -> None:
        """One detection at ``time`` (s) in ``direction`` (deg); ``rate``, the angular rate (deg/s)
        of its reference when its background was probed; ``cluttered`` when clouds or terrain
        were about it, ``textured`` when they were behind it."""
        self.cluttered += cluttered
        self.textured += textured
        if rate is not None:
            self.measured += 1
            self.camera_referenced += rate.camera
            sums = self.rate_sums
            for index, value in enumerate((rate[0], rate[1], rate[0] ** 2, rate[1] ** 2)):
                sums[index] += value
            if self.origin is None:
                self.origin = (time, *direction)
        if self.origin is not None:
            t0, azimuth, elevation = self.origin
            self.directions.add(time - t0, (direction[0] - azimuth, direction[1] - elevation))

    @property
    def cluttered_fraction(self) -> float:
        """The share of the probed detections that had clutter about them."""
        return self.cluttered / self.measured if self.measured else 0.0

    @property
    def textured_fraction(self) -> float:
        """The share of the probed detections whose own background was textured."""
        return self.textured / self.measured if self.measured else 0.0

    @property
    def camera_fraction(self) -> float:
        """The share of the probed detections whose reference was the camera's own motion."""
        return self.camera_referenced / self.measured if self.measured else 0.0

    def chi2(self) -> float:
        """The z^2 of the module's text; 0 with fewer than three probed detections."""
        n = self.measured
        if n < 3:
            return 0.0
        track_rate, track_error = self._track_rate()
        tolerance = self.tolerance_deg_s**2
        total = 0.0
        for axis in range(2):
            background = self.rate_sums[axis] / n
            variance_of_rates = max(self.rate_sums[2 + axis] - n * (background * background), 0.0)
            spread = math.sqrt(variance_of_rates / (n - 1) / n)
            error = track_error[axis]
            variance = error * error + spread * spread + tolerance
            difference = track_rate[axis] - background
            total += difference * difference / max(variance, 1e-12)
        return total

    def _track_rate(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The track's angular velocity per axis (deg/s) and its standard error, by least squares
        over the detections since the first probed one."""
        line = self.directions
        n, spread = line.count, line.spread()
        if n < 3 or spread <= 1e-12:
            return (0.0, 0.0), (math.inf, math.inf)
        root = math.sqrt(spread)
        errors = tuple(
            max(math.sqrt(residual / (n - 2)), self.measurement_sigma_deg) / root
            for residual in line.residual_sum()
        )
        return line.slope(), errors


def may_confirm(
    relative: RelativeMotion, looming: Looming, params: TrackerParams, probed: bool
) -> bool:
    """Whether a track may be confirmed as far as its background goes: clear surroundings
    (``clear_surroundings``), a motion against its reference (``against_background_chi2``, in
    front of texture ``textured_motion_chi2`` where that is the stronger), or a
    growth of its contrast (``min_growth`` per second in the window by ``growth_sigmas`` standard
    errors, half ``min_growth`` over its life, :meth:`Looming.lifelong_slope`, no bend down
    against an approach by ``growth_curvature_sigmas``, :meth:`Looming.curvature`, and no more
    scatter about it than ``growth_scatter`` ring deviations, :meth:`Looming.scatter`).

    ``probed``: the detector reports backgrounds, so three of the track's detections must have
    been probed first.  The cheap tests come first: most candidates fail one of them.
    """
    if relative.measured < 3:
        return not probed
    if relative.cluttered_fraction < params.clear_surroundings:
        return True
    in_front_of_texture = relative.textured_fraction >= params.textured_growth_share
    if (
        relative.measured >= params.against_background_hits
        and relative.camera_fraction <= params.camera_motion_share
        and relative.chi2() >= _motion_chi2(params, in_front_of_texture)
    ):
        return True
    return _looms(relative, looming, params, in_front_of_texture)


def _looms(
    relative: RelativeMotion, looming: Looming, params: TrackerParams, in_front_of_texture: bool
) -> bool:
    """The growth tests of :func:`may_confirm`, the cheap ones first."""
    if len(looming.samples) < params.growth_min_hits:
        return False
    if looming.lifelong_slope() < params.min_growth / 2:
        return False
    growth = looming.growth()
    sigmas = params.growth_sigmas
    if relative.cluttered_fraction >= params.cluttered_growth_share:
        sigmas = max(sigmas, params.cluttered_growth_sigmas)  # among clutter: the stronger
    if in_front_of_texture:
        sigmas = max(sigmas, params.textured_growth_sigmas)  # in front of texture: the stronger
    if growth.slope < params.min_growth or growth.z < sigmas:
        return False
    if params.growth_scatter < math.inf:
        scatter = looming.scatter()
        if scatter is not None and scatter > params.growth_scatter:
            return False
    if params.growth_curvature_sigmas == math.inf:
        return True  # the bend test off: no parabola to fit
    return not looming.curvature().below_looming(growth.slope, params.growth_curvature_sigmas)


def _motion_chi2(params: TrackerParams, in_front_of_texture: bool) -> float:
    """The chi-square that motion against the reference must reach: ``against_background_chi2``,
    in front of texture ``textured_motion_chi2`` where that is the stronger."""
    if in_front_of_texture:
        return max(params.against_background_chi2, params.textured_motion_chi2)
    return params.against_background_chi2


def background_rates(
    detections: list[Detection], rig: CameraRig, fps: float, params: TrackerParams
) -> list[BackgroundRate | None]:
    """The angular rate (deg/s) of each detection's reference: its background's own where that is
    textured (``background_texture``), else the median of the textured ones within
    ``background_radius`` pixels in this frame (a wisp on flat sky beside its cloud moves with
    that cloud), else the camera's (the sky's distance); None where its background was not
    probed.  Every detection's rates come from one pass over the frame's detections."""
    probed = [index for index, d in enumerate(detections) if d.background is not None]
    rates: list[BackgroundRate | None] = [None] * len(detections)
    if not probed:
        return rates
    motions = [detections[index].background for index in probed]
    xy = np.array([(detections[index].x, detections[index].y) for index in probed], float)
    own = np.array([(m.dx, m.dy) for m in motions], float)
    camera = np.array([(m.camera_dx, m.camera_dy) for m in motions], float)
    own_textured = np.array([textured(detections[index], params) for index in probed])
    own_rates = _rates(xy, own, rig, fps)
    known_xy, known = xy[own_textured], own_rates[own_textured]
    limit = params.background_radius**2
    camera_rates = _rates(xy, camera, rig, fps)
    for row, index in enumerate(probed):
        if own_textured[row]:
            rates[index] = BackgroundRate(float(own_rates[row, 0]), float(own_rates[row, 1]))
            continue
        near = ((known_xy - xy[row]) ** 2).sum(axis=1) <= limit
        if near.any():
            rates[index] = BackgroundRate(_median(known[near, 0]), _median(known[near, 1]))
        else:
            rates[index] = BackgroundRate(
                float(camera_rates[row, 0]), float(camera_rates[row, 1]), camera=True
            )
    return rates


def _median(values: np.ndarray) -> float:
    """The median of a few values, as ``numpy.median`` gives it (the middle one, or the mean of
    the middle two: their sum halved), NaN where one is, without its cost per call."""
    ordered = sorted(values.tolist())
    if any(map(math.isnan, ordered)):
        return math.nan  # as numpy.median: NaN in, NaN out
    middle = len(ordered) // 2
    if len(ordered) % 2:
        return ordered[middle]
    return (ordered[middle - 1] + ordered[middle]) / 2


def _rates(xy: np.ndarray, shifts: np.ndarray, rig: CameraRig, fps: float) -> np.ndarray:
    """The angular rates (n, 2), deg/s, of displacements ``shifts`` (n, 2) per frame at the
    pixels ``xy`` (n, 2)."""
    moved = xy + shifts
    start = rig.to_angles(xy[:, 0], xy[:, 1])
    end = rig.to_angles(moved[:, 0], moved[:, 1])
    return np.stack([(end[0] - start[0]) * fps, (end[1] - start[1]) * fps], axis=1)


def textured(detection: Detection, params: TrackerParams) -> bool:
    """Whether a probed detection's own background was textured: cloud or terrain behind it."""
    motion = detection.background
    return motion is not None and motion.texture >= params.background_texture


def cluttered(detection: Detection, params: TrackerParams) -> bool:
    """Whether clouds or terrain were about a probed detection: its own background or its
    surroundings textured."""
    motion = detection.background
    return motion is not None and max(motion.texture, motion.surroundings) >= (
        params.background_texture
    )
