"""The own aircraft's attitude per frame: airframe shake and, optionally, turns.

Shake: yaw, pitch and roll each follow an Ornstein-Uhlenbeck process (time constant 0.5 s,
0.03 degrees standard deviation), the small fast rotations of an airframe in light turbulence.

Turns (:class:`Turn`) add a yaw on top: a constant rate (``period_s`` None) or a weave whose
rate swings sinusoidally between ``+rate`` and ``-rate`` with period ``period_s`` (heading
``rate * period / (2 pi) * sin(2 pi t / period)``).  General-aviation turns are 0-3 degrees/s (a
standard-rate turn is 3 degrees/s).  The turn is a heading change of the camera with the wings held
level: the encounter's geometry is flown in a frame that does not turn, so the intruder keeps its
bearing over the ground while it sweeps across the image, as it does for a real camera whose
images are compensated with the INS record.  Both go into ``meta.json`` as the per-frame
attitude (the INS record).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from foveacl.errors import InputValueError

SHAKE_TAU_S, SHAKE_SIGMA_DEG = 0.5, 0.03


@dataclass(frozen=True)
class Turn:
    """A yaw motion of the own aircraft.

    Attributes
    ----------
    rate_deg_s : float
        Constant yaw rate, or the weave's peak yaw rate, degrees/s (0-3 for general aviation).
    period_s : float or None
        None: a constant-rate turn; otherwise the weave's period, s.
    """

    rate_deg_s: float = 0.0
    period_s: float | None = None

    def __post_init__(self) -> None:
        if abs(self.rate_deg_s) > 10 or (self.period_s is not None and self.period_s <= 0):
            raise InputValueError(
                f"turn: expected a yaw rate within +-10 degrees/s and a positive period, got "
                f"{self.rate_deg_s} and {self.period_s}"
            )

    def heading(self, t: np.ndarray) -> np.ndarray:
        """Heading change (degrees) at times ``t`` (s)."""
        if self.period_s is None:
            return self.rate_deg_s * t
        omega = 2 * math.pi / self.period_s
        return self.rate_deg_s / omega * np.sin(omega * t)

    def yaw_rate(self, t: np.ndarray) -> np.ndarray:
        """Yaw rate (degrees/s) at times ``t`` (s)."""
        if self.period_s is None:
            return np.full(np.shape(t), self.rate_deg_s)
        return self.rate_deg_s * np.cos(2 * math.pi / self.period_s * t)


def shake(rng: np.random.Generator, frames: int, fps: float) -> np.ndarray:
    """Yaw, pitch, roll per frame (degrees), (frames, 3): the Ornstein-Uhlenbeck shake."""
    decay = math.exp(-1.0 / (fps * SHAKE_TAU_S))
    attitude = np.zeros((frames, 3))
    for k in range(1, frames):
        attitude[k] = decay * attitude[k - 1] + SHAKE_SIGMA_DEG * math.sqrt(
            1 - decay**2
        ) * rng.normal(size=3)
    return attitude


def attitudes(rng: np.random.Generator, frames: int, fps: float, turn: Turn) -> np.ndarray:
    """Yaw, pitch, roll per frame (degrees): the shake with the turn's heading added to yaw."""
    attitude = shake(rng, frames, fps)
    attitude[:, 0] += turn.heading(np.arange(frames) / fps)
    return attitude
