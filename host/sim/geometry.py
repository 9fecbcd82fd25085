"""Encounter geometry: own aircraft straight and level, an intruder on a collision course.

Frame of reference: the own aircraft's body axes, x forward, y to the right, z up, metres; the
camera looks along +x.  Every geometry puts the intruder on a collision course: its bearing from
the own aircraft stays constant while the range closes at ``closing_speed`` (the case a pilot
finds hardest, and the one that matters), so the time to collision is range / closing speed.

Geometries (the intruder's direction as seen from the own aircraft):

``headon``            straight ahead, level
``crossing-left``     18 degrees to the left, level
``crossing-right``    18 degrees to the right, level
``converging-above``  10 degrees to the right, 4 degrees above
``converging-below``  10 degrees to the left, 4 degrees below
``overtaking``        3 degrees to the right, level, the intruder flying the same way, slower
``headon-above``      straight ahead, 3 degrees above (against the clouds, not the horizon)
``crossing-above``    15 degrees to the left, 6 degrees above

All bearings lie inside one camera of the paper's rig (48 x 64 degrees).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foveacl.errors import InputValueError

GEOMETRIES = {
    "headon": (0.0, 0.0),
    "crossing-left": (-18.0, 0.0),
    "crossing-right": (18.0, 0.0),
    "converging-above": (10.0, 4.0),
    "converging-below": (-10.0, -4.0),
    "overtaking": (3.0, 0.0),
    "headon-above": (0.0, 3.0),
    "crossing-above": (-15.0, 6.0),
}
"""Bearing (azimuth, elevation) of the intruder in degrees, per geometry."""


@dataclass(frozen=True)
class Encounter:
    """One encounter.

    Attributes
    ----------
    geometry : str
        A key of :data:`GEOMETRIES`.
    start_range : float
        Range at the first frame, m.
    closing_speed : float
        m/s (up to 100 for the paper's traffic).
    own_speed : float
        Own airspeed, m/s; the intruder's velocity is own velocity minus the closing velocity.
    """

    geometry: str = "headon"
    start_range: float = 3200.0
    closing_speed: float = 100.0
    own_speed: float = 40.0

    def __post_init__(self) -> None:
        if self.geometry not in GEOMETRIES:
            raise InputValueError(
                f"geometry: expected one of {', '.join(GEOMETRIES)}, got {self.geometry!r}"
            )
        if self.start_range <= 0 or self.closing_speed <= 0 or self.own_speed < 0:
            raise InputValueError("encounter: ranges and speeds must be positive")

    @property
    def bearing(self) -> np.ndarray:
        """Unit vector from the own aircraft towards the intruder."""
        azimuth, elevation = (math.radians(a) for a in GEOMETRIES[self.geometry])
        return np.array(
            [
                math.cos(elevation) * math.cos(azimuth),
                math.cos(elevation) * math.sin(azimuth),
                math.sin(elevation),
            ]
        )

    def position(self, t: float) -> np.ndarray:
        """The intruder's position relative to the own aircraft at time t (s)."""
        return self.bearing * (self.start_range - self.closing_speed * t)

    def intruder_velocity(self) -> np.ndarray:
        """The intruder's velocity over the air, in the own body axes (m/s)."""
        own = np.array([self.own_speed, 0.0, 0.0])
        return own - self.bearing * self.closing_speed

    def duration_to(self, end_range: float) -> float:
        """Seconds until the range is ``end_range``."""
        return (self.start_range - end_range) / self.closing_speed
