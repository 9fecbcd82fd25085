"""What the tracker reports of a confirmed track in one frame: the collision-avoidance interface.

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
    of :mod:`foveacl.track.tracker` at the frame's time.  Before the fit has enough points the size
    is the last measurement's and the growth NaN.
``time_to_collision``, ``time_to_collision_sigma``
    Seconds to collision at the frame's time from the angular growth, and the estimate's standard
    deviation; NaN and inf when it cannot be estimated (too few sizes in the window, or the size
    not growing by more than one standard deviation of its growth).  It assumes a constant closing
    speed, and that the intruder is on a collision course, which a constant bearing (rates near 0)
    indicates; a false track on a fixed point of the sky (a cloud's corner) has no growth, so no
    time to collision.
``hits``, ``age``
    Detections assigned to the track so far, and frames since its first detection (inclusive).
"""

from __future__ import annotations

from dataclasses import dataclass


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
