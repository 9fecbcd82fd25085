"""Everything that flies in a physical scenario: the intruder and the distractors.

Each :class:`Flyer` has an airframe, a straight path, an attitude (the intruder's wobble, a
bird's wing beat), an intrinsic radiance and its ground-truth identity:

- the **intruder** (id 1, class 1, counted): on the encounter's collision course, its wings
  banking and its nose pitching in slow sinusoids (``wobble``: 4 and 1.5 degrees, periods 7 and
  5 s: an aircraft flown by hand in light turbulence);
- a **distant aircraft** (id 2, class 2, not counted, ``consider`` 0): a Cessna 8-11 km away, 1-3
  degrees above the horizon, crossing the view at 50-60 m/s: traffic that is no threat;
- **birds** (ids 3.., class 3, not counted): gulls 60-250 m away crossing at 8-15 m/s with 3-5 Hz
  wing beats, each in view for a few seconds.

Intrinsic radiances are relative to the clear sky at the horizon: :data:`DARK` (0.4, a dark or
shadowed airframe, or a bird against the sky) or :data:`LIT` (1.45, a white airframe in sunlight,
brighter than any sky but the sun's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foveacl.sim.aircraft import AIRFRAMES, Airframe, airframe_axes

DARK, LIT = 0.4, 1.45
INTRUDER, DISTANT, BIRD = 1, 2, 3  # ground-truth classes
WOBBLE_PERIODS_S = (7.0, 5.0)


@dataclass(frozen=True)
class Flyer:
    """One object in the air.

    Attributes
    ----------
    identity, klass : int
        Ground-truth id and class; ``counted`` False writes ``consider`` 0.
    airframe : Airframe
        Its shape.
    start : numpy.ndarray
        Position at t = 0 relative to the own aircraft (world axes of the encounter, m).
    velocity : numpy.ndarray
        Velocity relative to the own aircraft (m/s).
    heading_velocity : numpy.ndarray
        Its velocity over the air, along which its nose points.
    intrinsic : float
        Radiance relative to the horizon sky.
    counted : bool
        Whether it is the intruder that detection is scored on.
    wobble : tuple of float
        Bank and pitch amplitudes, degrees.
    flap_hz : float
        Wing-beat frequency (0: a fixed wing).
    phase : float
        Phase of the wobble or the wing beat, radians.
    """

    identity: int
    klass: int
    airframe: Airframe
    start: np.ndarray
    velocity: np.ndarray
    heading_velocity: np.ndarray
    intrinsic: float
    counted: bool
    wobble: tuple[float, float] = (0.0, 0.0)
    flap_hz: float = 0.0
    phase: float = 0.0

    def position(self, t: float) -> np.ndarray:
        """Position relative to the own aircraft at time ``t``."""
        return self.start + self.velocity * t

    def pose(self, t: float) -> tuple[np.ndarray, Airframe]:
        """Its axes (rows, in world axes) and airframe (wings beaten) at time ``t``."""
        bank = self.wobble[0] * math.sin(2 * math.pi * t / WOBBLE_PERIODS_S[0] + self.phase)
        pitch = self.wobble[1] * math.sin(2 * math.pi * t / WOBBLE_PERIODS_S[1] + 2 * self.phase)
        axes = airframe_axes(self.heading_velocity, bank, pitch)
        if not self.flap_hz:
            return axes, self.airframe
        beat = 0.55 + 0.45 * math.cos(2 * math.pi * self.flap_hz * t + self.phase)
        return axes, self.airframe.with_wings(beat)


def intruder(
    kind: str, lit: bool, start: np.ndarray, velocity: np.ndarray, airspeed: np.ndarray,
    rng: np.random.Generator,
) -> Flyer:  # fmt: skip
    """The intruder of airframe ``kind``: on the given path, wobbling."""
    return Flyer(
        1, INTRUDER, AIRFRAMES[kind], start, velocity, airspeed, LIT if lit else DARK, True,
        wobble=(4.0, 1.5), phase=float(rng.uniform(0, 2 * math.pi)),
    )  # fmt: skip


def _direction(azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    az, el = math.radians(azimuth_deg), math.radians(elevation_deg)
    return np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])


def distant_aircraft(
    rng: np.random.Generator, half_width_deg: float, duration_s: float, own_speed: float
) -> Flyer:
    """A Cessna far away crossing the view, in the middle of the view halfway through."""
    distance = rng.uniform(8000, 11000)
    azimuth = rng.uniform(-0.5, 0.5) * half_width_deg
    middle = distance * _direction(azimuth, rng.uniform(1.0, 3.0))
    across = np.array([-math.sin(math.radians(azimuth)), math.cos(math.radians(azimuth)), 0.0])
    airspeed = across * rng.choice([-1.0, 1.0]) * rng.uniform(50, 60)
    relative = airspeed - np.array([own_speed, 0.0, 0.0])
    return Flyer(
        2, DISTANT, AIRFRAMES["cessna"], middle - relative * duration_s / 2, relative, airspeed,
        DARK, False,
    )  # fmt: skip


def birds(
    rng: np.random.Generator, count: int, half_width_deg: float, duration_s: float
) -> list[Flyer]:
    """``count`` birds, each crossing the view at a random time of the sequence."""
    flock = []
    for n in range(count):
        distance = rng.uniform(60, 250)
        azimuth = rng.uniform(-0.7, 0.7) * half_width_deg
        crossing = rng.uniform(0.1, 0.9) * duration_s
        middle = distance * _direction(azimuth, rng.uniform(-8.0, 12.0))
        across = np.array(
            [
                -math.sin(math.radians(azimuth)),
                math.cos(math.radians(azimuth)),
                rng.uniform(-0.2, 0.2),
            ]
        )
        airspeed = across * rng.choice([-1.0, 1.0]) * rng.uniform(8, 15)
        # the bird's path is relative to the own aircraft: one that the flight path misses, seen
        # crossing, not approaching
        flock.append(
            Flyer(
                3 + n,
                BIRD,
                AIRFRAMES["bird"],
                middle - airspeed * crossing,
                airspeed,
                airspeed,
                DARK,
                False,
                flap_hz=float(rng.uniform(3, 5)),
                phase=float(rng.uniform(0, 2 * math.pi)),
            )
        )
    return flock
