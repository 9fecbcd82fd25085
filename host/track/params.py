"""The tracker's tunable parameters, checked when constructed.

What each parameter does, and why its default suits a 20 Hz camera on a small UAV, is in
:class:`TrackerParams`; the model they tune is described in :mod:`foveacl.track.tracker`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from numbers import Integral, Real

from foveacl.errors import InputValueError


def _check_number(name: str, value: object, integer: bool) -> None:
    """Raise InputValueError unless ``value`` is an integer if ``integer``, else a finite number.

    A bool is neither.
    """
    if integer:
        if not isinstance(value, Integral) or isinstance(value, bool):
            raise InputValueError(f"{name}: expected an integer, got {value!r}")
    elif not isinstance(value, Real) or isinstance(value, bool) or not math.isfinite(value):
        raise InputValueError(f"{name}: expected a finite number, got {value!r}")


_MAY_BE_INFINITE = (
    "background_texture",
    "textured_growth_sigmas",
    "textured_motion_chi2",
    "growth_curvature_sigmas",
    "growth_scatter",
)
"""Fields for which ``inf`` turns a test off (no background counts as textured; no growth, and
no motion, in front of texture confirms; no bend of the growth, nor its scatter, vetoes it)."""


@dataclass(frozen=True)
class TrackerParams:
    """Tunable parameters of :class:`~foveacl.track.tracker.Tracker`.

    The defaults suit a 20 Hz camera on a small UAV.

    Attributes
    ----------
    confirm_hits, confirm_window : int
        M-of-N confirmation: a tentative track needs ``confirm_hits`` detections (its first one
        included) within its first ``confirm_window`` frames.  4 of 6 (0.3 s at 20 Hz) confirms a
        target detected in two thirds of the frames, yet random clutter almost never.
    max_coast : int
        Consecutive frames without a detection that a confirmed track survives: 10 frames, 0.5 s
        at 20 Hz, carries an aircraft across a cloud edge.  A track predicted out of the rig's
        frame ends at once.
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
    background_texture : float
        The background-motion probe's texture (:class:`~foveacl.detect.detection.BackgroundMotion`)
        from which a detection's background counts as textured, its motion defined (cloud,
        terrain): 1, twice flat sky's; ``inf`` turns the background test off.
    against_background_chi2 : float
        A track is confirmed by its motion once that differs from its background's by this
        chi-square (2 degrees of freedom): a cloud's fragment moves with its cloud
        (:mod:`foveacl.track.relative_motion`).  64 (8 standard errors): a fragment's centroid
        wanders as its cloud evolves, and thousands of candidates are tested every frame.
    against_background_hits : int
        Fewest detections on which that test is taken: 40, 2 s at 20 Hz.
    textured_motion_chi2 : float
        The chi-square that a track in front of texture (``textured_growth_share`` of its probed
        detections with a textured background of their own) must reach instead, where that is the
        stronger test.  There the reference is the texture's own motion, measured beside the
        object, and terrain and a cloud's evolving edge do not move as one: features at other
        depths slide by the own aircraft's parallax, and an edge's centroid wanders as it
        evolves.  Such a track is tested every frame for up to ``max_pending_frames``, so a
        chi-square that wanders below ``against_background_chi2`` crosses it in the end.
        The rate tolerance (``background_rate_tolerance``, 0.05 deg/s) caps a track's
        chi-square at ``(rate / 0.05)^2``: 64 needs a relative rate above 0.4 deg/s, 256 (the
        default, 16 standard errors) above 0.8 deg/s.  On dev (24 encounters, 17,910
        frames) 2 of foveacl's 9 false tracks were confirmed by motion in front of texture, at
        chi-square 64 and 65 after 68 and 187 detections, and no intruder was: 96 to ``inf``
        took foveacl's false tracks from 9 to 7, and CMO's through the same tracker from 7 to
        3 at 128, to 1 at 192 to 512 and to 0 at ``inf``, both with the same intruders
        confirmed at the same ranges (``bench/evaluation/dev-sweeps.md``); on ``test``
        CMO's from 7 to 0, on ``empty`` foveacl's from 8 to 6, with the same encounters
        (``bench/RESULTS.md``).  The cost: an aircraft in front of texture that moves against
        it by less than 0.8 deg/s (a collision course holds its bearing, and near the
        direction of flight the terrain slides slowly) is not confirmed while it stays there,
        since growth is not evidence in front of texture (``textured_growth_sigmas``).
        ``against_background_chi2`` turns it off; ``inf`` confirms no track in front of
        texture by its motion.
    camera_motion_share : float
        The largest share of a track's probed detections whose reference was the camera's own
        motion (no textured background behind them or near them) for which motion against the
        reference confirms it.  1, the default, sets no limit.  0 takes only a real background,
        the object's own or its neighbours', as evidence: against the camera a wisp beside a
        cloud drifts with the wind, and a feature of a low overcast deck moves by the wind and
        the parallax of the own aircraft's flight, as a crossing aircraft would.  On dev, 0 took
        5 false tracks of 34 and no intruder; but the demo's head-on intruder over drifting
        cumulus (the plain renderer) is confirmed by its motion against the camera at 2,490 m,
        and with 0 only at 1,010 m (``bench/evaluation/dev-sweeps.md``).  Most of the tracks it
        took off on dev turned out to be on crossing birds and distant aircraft, counted false
        for their coasting past the frame's edge, which now ends a track.
    background_radius : float
        A detection whose own background is flat takes the background motion of the textured
        ones within this many pixels in its frame (a wisp beside its cloud), 64 by default.
    background_rate_tolerance : float
        Systematic error of a measured background rate per axis, deg/s, that the test allows
        for: 0.05 deg/s is a pixel a second at 0.05 deg a pixel, twice the probe's sub-pixel
        bias over its 4 frames.
    growth_window_s : float
        Seconds of a track's recent contrasts that its growth is fitted to
        (:mod:`foveacl.track.looming`): 8.
    growth_min_hits : int
        Fewest detections in that window for the growth to count: 40, 2 s at 20 Hz (60 confirmed
        3 of 24 dev encounters fewer, for 6 fewer false tracks in 17,910 frames).
    min_growth : float
        Growth of ``ln|contrast|`` per second from which a track that holds its bearing with its
        background is confirmed as approaching: 0.10, ``2 / tau + 3.912 v / V`` for a time to
        collision ``tau`` of 25 s (the paper's 20 s of warning, and a margin) at the paper's
        closing speed ``v`` of 100 m/s through the default visibility ``V`` of 20 km (the
        atmosphere's part, :mod:`~foveacl.track.looming`, 0.02); over the track's whole life it
        must have grown by at least half that
        (:meth:`~foveacl.track.looming.Looming.lifelong_slope`).  On dev, 0.08 (the same 25 s
        without the atmosphere) confirmed 27 false tracks, 0.10 21, 0.12 (20 s) 17 and 0.14 14,
        the same 9 intruders at the same ranges up to 0.12 and later at 0.14
        (``bench/evaluation/dev-sweeps.md``).  It sets the growth test's reach: an aircraft
        closing at 100 m/s that the front end sees in every frame from 4 km is confirmed at
        about 2 km on clear sky and 1.8 km among clutter, once its growth has also reached
        ``growth_sigmas`` (``validation/test_looming.py``).
    growth_sigmas : float
        Standard errors by which that growth must exceed 0: 7.  Every tentative track is tested
        every frame for up to ``max_pending_frames``, so a persistent cloudlet's growth, which
        wanders about 0, crosses a threshold in the end: at 5 the false tracks by growth crossed
        it at z 5.0 to 5.7 after 40 to 180 detections.  On dev, 7 took the false tracks from 34
        to 27 and kept the 9 intruders confirmed, each 20 to 90 m later
        (``bench/evaluation/dev-sweeps.md``).
    textured_growth_share, textured_growth_sigmas : float
        A track at least ``textured_growth_share`` of whose probed detections had a textured
        background of their own (``background_texture``: the object seen against cloud or
        terrain) must grow by ``textured_growth_sigmas`` standard errors where that is the
        stronger test.  In front of texture the ring contrast follows the texture behind the
        object as much as the object: a cloud's fragment that brightens as its cloud evolves
        grows like an approaching aircraft.  ``inf`` confirms no track in front of texture by
        its growth.  The defaults, 0.5 and ``inf``, halved the false tracks on dev (66 to 34 in
        17,910 frames) for one encounter of 24 fewer: a Cessna seen against a cloud deck, which
        12 standard errors keep, at 52 false tracks (``bench/evaluation/dev-sweeps.md``); on
        ``test`` and ``empty`` they cut them from 54 to 33 and 50 to 31 (``bench/RESULTS.md``).
        1.0 and ``growth_sigmas`` leave the growth test as it is elsewhere.
    cluttered_growth_share, cluttered_growth_sigmas : float
        A track at least ``cluttered_growth_share`` of whose probed detections had clutter about
        them (their own background or their surroundings textured: cloud edges, terrain) must
        grow by ``cluttered_growth_sigmas`` standard errors where that is the stronger test.
        Clutter sets the rate of false alarms: beside a cloud's edge, small sunlit puffs and
        wisps form and brighten, and many of them are tested every frame, so the evidence asked
        of a track rises with the clutter about it, as a CFAR detector's threshold does.  On dev
        every track confirmed by growth away from an intruder was bright, 10 of 13 with clutter
        about 86-100% of their detections; 0.75 and 10 took the false tracks from 15 to 13 in
        17,910 frames, the same 9 intruders confirmed at the same ranges, and 12 took 4 off for an
        intruder lost (``bench/evaluation/dev-sweeps.md``); on ``test`` and ``empty`` they went
        from 20 to 18 and 11 to 9 (``bench/RESULTS.md``).  ``growth_sigmas`` (7) turns it off.
    growth_curvature_sigmas : float
        A growth that passes those tests still does not confirm where it bends down against an
        approach: the bend of ``ln|contrast|`` in the window more than this many standard errors
        below a looming point target's, half the square of its slope
        (:meth:`~foveacl.track.looming.Curvature.below_looming`).  At a constant closing speed
        an approach only steepens; a cloud's fragment that brightens as it forms, or as a gap
        opens beside it, levels off.  On dev (24 encounters, 17,910 frames) 2 took no false track
        off, 1 took them from 13 to 9, 0.5 to 8, all three with the same 9 intruders at the same
        ranges, and 0 to 7 for an intruder lost; CMO's through the same tracker stayed at 7 with
        the same 5 intruders.  1, the default, leaves that margin; the aircraft tracked from far
        (``validation/test_looming.py``) is confirmed at the same ranges, and a noisy approach
        from 2 km at the same frame in most noise draws, up to a second later in the others
        (``bench/evaluation/dev-sweeps.md``).  On ``test`` it took foveacl's false tracks from 18
        to 13 and cost each detector one encounter: a lit glider under overcast whose contrast
        rose from 18 to 35 gray levels within 2 s at 800 m and slowed (its attitude), 2 standard
        errors below an approach's bend, and for CMO a crossing Cessna near its closest approach,
        where the range rate, and with it the growth, falls; ``empty`` 9 to 8
        (``bench/RESULTS.md``).  ``inf`` turns it off.
    growth_scatter : float
        Nor does a growth whose contrasts scatter about it by more than this many ring
        deviations (:meth:`~foveacl.track.looming.Looming.scatter`: the standard deviation of
        ``|contrast|`` from one detection to the next in the window, from its second
        differences, over the window's median ring deviation), where the detector reports ring
        deviations (foveacl's does; CMO's response has none, so its tracks are not tested).
        An unresolved aircraft's contrast is its looming curve plus the sensor's noise on its
        core and its ring's mean, about one ring deviation; a cloud's fragment's follows its
        shape and the texture behind it as they evolve, by more.  On dev
        (24 encounters, 17,910 frames), at confirmation without the test, the intruders'
        scatter was 0.87 to 1.57 ring deviations (median 1.06), that of the false tracks
        confirmed by growth 1.45 to 2.93 (median 2.29); 2.5 took the false tracks from 7 to 6,
        2 to 3, 1.75 to 2, all three with the same 9 intruders at the same ranges, and 1.5 to
        1 with the median first range 1,037 to 999 m.  2, the default, keeps a margin above
        the intruders' (``bench/evaluation/dev-sweeps.md``).  On ``test`` it took foveacl's
        false tracks from 13 to 7 and on ``empty`` from 6 to 4, every encounter confirmed at
        the range it was before (``bench/RESULTS.md``).  ``inf`` turns it off.
    clear_surroundings : float
        A track fewer than this share of whose detections had clutter about them is confirmed
        by its detections alone (M-of-N).  0, the default, asks every track for motion against
        its background or growth: an isolated cloudlet, a glare artefact or a bird's speck on
        clear sky persists and holds its bearing like a distant aircraft, and on dev this rule
        alone confirmed hundreds of them (``bench/evaluation/dev-sweeps.md``).  0.5 confirms a
        track on clear sky within ``confirm_window`` frames.
    max_pending_frames : int
        Frames a track may wait for those tests, while it keeps ``confirm_hits`` detections in
        every ``confirm_window`` frames, before it is dropped: 600, 30 s at 20 Hz (an aircraft
        seen at 6 km and closing at 100 m/s reaches 3 km in that time).

    Raises
    ------
    ValueError
        A field of the wrong type (a count that is not an integer, a value that is not a finite
        number) or out of its range.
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
    background_texture: float = 1.0
    against_background_chi2: float = 64.0
    against_background_hits: int = 40
    textured_motion_chi2: float = 256.0
    camera_motion_share: float = 1.0
    background_rate_tolerance: float = 0.05
    background_radius: float = 64.0
    growth_window_s: float = 8.0
    growth_min_hits: int = 40
    min_growth: float = 0.10
    growth_sigmas: float = 7.0
    textured_growth_share: float = 0.5
    textured_growth_sigmas: float = math.inf
    cluttered_growth_share: float = 0.75
    cluttered_growth_sigmas: float = 10.0
    growth_curvature_sigmas: float = 1.0
    growth_scatter: float = 2.0
    clear_surroundings: float = 0.0
    max_pending_frames: int = 600

    def __post_init__(self) -> None:
        for field in fields(self):
            if field.name in _MAY_BE_INFINITE and getattr(self, field.name) == math.inf:
                continue  # inf: that test is off
            _check_number(field.name, getattr(self, field.name), integer=field.type == "int")
        for name in ("confirm_hits", "confirm_window", "gate", "measurement_sigma_deg"):
            self._require(name, getattr(self, name) > 0, "a positive value")
        for name in ("max_coast", "shake_sigma_deg", "process_noise", "initial_rate_sigma"):
            self._require(name, getattr(self, name) >= 0, "a value >= 0")
        self._require(
            "confirm_hits",
            self.confirm_hits <= self.confirm_window,
            f"at most confirm_window ({self.confirm_window})",
        )
        self._require("ttc_window_s", self.ttc_window_s > 0, "a positive value")
        self._require("ttc_min_points", self.ttc_min_points >= 3, "at least 3")
        self._require("size_bias_px", 0 <= self.size_bias_px < 1, "0 <= value < 1")
        for name in (
            "background_texture", "against_background_chi2", "textured_motion_chi2",
            "background_rate_tolerance", "background_radius",
        ):  # fmt: skip
            self._require(name, getattr(self, name) >= 0, "a value >= 0")
        self._require("against_background_hits", self.against_background_hits >= 3, "at least 3")
        self._require("growth_window_s", self.growth_window_s > 0, "a positive value")
        self._require("growth_min_hits", self.growth_min_hits >= 4, "at least 4")
        for name in (
            "min_growth", "growth_sigmas", "textured_growth_sigmas", "cluttered_growth_sigmas",
            "growth_curvature_sigmas", "growth_scatter", "clear_surroundings",
        ):  # fmt: skip
            self._require(name, getattr(self, name) >= 0, "a value >= 0")
        for name in ("textured_growth_share", "cluttered_growth_share", "camera_motion_share"):
            self._require(name, 0 <= getattr(self, name) <= 1, "0 <= value <= 1")
        self._require(
            "max_pending_frames",
            self.max_pending_frames >= self.confirm_window,
            f"at least confirm_window ({self.confirm_window})",
        )

    def _require(self, name: str, holds: bool, expected: str) -> None:
        """Unless ``holds``, reject field ``name`` as not ``expected`` (InputValueError)."""
        if not holds:
            raise InputValueError(f"{name}: expected {expected}, got {getattr(self, name)}")

    @property
    def measurement_variance(self) -> float:
        """Variance of a detection's direction per axis, deg^2 (centroid error plus shake)."""
        return self.measurement_sigma_deg**2 + self.shake_sigma_deg**2
