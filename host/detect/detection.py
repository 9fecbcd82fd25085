"""What a detector reports for one object in one frame: the tracker's input."""

from __future__ import annotations

from dataclasses import dataclass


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
    """

    x: float
    y: float
    width: float
    height: float
    contrast: float
    score: float
