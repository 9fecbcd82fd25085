"""A scenario: everything that defines one rendered sequence.

Without ``physics`` a scenario renders as the simulator always did (:mod:`foveacl.sim.sequence`:
smooth clouds, a fixed contrast, Gaussian noise); with it, through the physical renderer
(:mod:`foveacl.sim.physical`), where ``sky`` names one of
:data:`~foveacl.sim.clouds.SKY_LAYERS` and ``jpeg_quality`` gives way to the sensor's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from foveacl.sim.camera import Camera
from foveacl.sim.geometry import Encounter
from foveacl.sim.physics import Physics


@dataclass(frozen=True)
class Scenario:
    """Everything that defines a sequence.

    Attributes
    ----------
    encounter : Encounter
        The geometry (for an empty sky, only its duration and the own speed count).
    sky : str
        The background.
    seed : int
        Every random choice.
    camera : Camera
        The camera.
    fps : float
        Frame rate.
    frames : int or None
        Frame count; None: from the start range to ``end_range``.
    end_range : float
        Range of the last frame, m.
    terrain : bool
        Ground below the horizon.
    jpeg_quality : int or None
        Plain renderer only: JPEG compression.
    physics : Physics or None
        The physical effects; None: the plain renderer.
    """

    encounter: Encounter
    sky: str = "cumulus"
    seed: int = 0
    camera: Camera = field(default_factory=Camera)
    fps: float = 20.0
    frames: int | None = None
    end_range: float = 450.0
    terrain: bool = False
    jpeg_quality: int | None = None
    physics: Physics | None = None

    @property
    def frame_count(self) -> int:
        """Frames in the sequence."""
        if self.frames is not None:
            return self.frames
        # enough frames that the last one is at or inside end_range
        return math.ceil(self.encounter.duration_to(self.end_range) * self.fps - 1e-9) + 1
