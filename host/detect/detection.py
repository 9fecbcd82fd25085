"""What a detector reports for one object in one frame: the tracker's input."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class BackgroundMotion:
    """How the background around a detection moved (the background-motion probe).

    Attributes
    ----------
    dx, dy : float
        The background's displacement per frame, pixels (x right, y down), averaged over the
        frames between the earlier frame it was compared with and this one.
    texture : float
        How well that is defined: the mean absolute difference of the background over every
        shift searched, minus that of the best shift, over that of the best shift (what noise and
        change leave; :func:`foveacl.detect.background.texture`).  Flat sky gives about 0.5 (no
        shift matches much better than another); clouds and terrain 1 to 5.
    camera_dx, camera_dy : float
        The camera's own displacement per frame over the same frames, pixels
        (:class:`~foveacl.frontend.ego_motion.EgoMotion`): how a point at the sky's distance that
        holds its bearing moves in the frame.  0 when the detector does not measure it.
    surroundings : float
        The highest texture of the camera-motion grid's probes within one grid spacing: clouds,
        terrain or the horizon nearby (1 and more), or clear sky about the detection (under 1).
        0 when the detector does not measure it.
    """

    dx: float
    dy: float
    texture: float
    camera_dx: float = 0.0
    camera_dy: float = 0.0
    surroundings: float = 0.0


@dataclass(frozen=True)
class Detection:
    """One detected object in one frame.

    Attributes
    ----------
    x, y : float
        Centre of the object in frame pixels (x to the right, y down; a mosaic's pixels for a rig).
    width, height : float
        Its bounding box in pixels (at least 1).
    contrast : float
        Object minus local background in gray levels: negative for a dark object, positive for a
        bright one.
    score : float
        The detector's confidence, higher is more likely an aircraft (any positive scale).
    background : BackgroundMotion or None
        How the background around it moved, when the detector compared this frame with an
        earlier one.
    ring_deviation : float or None
        The standard deviation of the background on a ring about the object, gray levels, where
        the detector measures one (the fovea detector's cloud-edge ring; None for CMO): the
        scale of the noise on ``contrast``, which the tracker's growth test compares the
        contrast's scatter with.
    """

    x: float
    y: float
    width: float
    height: float
    contrast: float
    score: float
    background: BackgroundMotion | None = None
    ring_deviation: float | None = None


def exclusion_radius(detection: Detection) -> float:
    """The radius around a detection that its background leaves out: the object and a margin."""
    return math.hypot(detection.width, detection.height) / 2 + 2.0
