"""Global adaptation of the preprocessor's threshold constant g (paper section 4.3, Fig. 7).

The law, applied after every frame to the number n of candidate locations (the foveas needed to
cover every candidate):

- n inside the band [low, high]: g stays;
- n > high: g rises by the step; n < low: g falls by the step;
- the step doubles while the count stays out of the band on the same side, and halves when it
  crosses to the other side (a bracketing search), from ``initial_step`` and within
  [``min_step``, ``max_step``]; g stays within [``g_min``, ``g_max``].

From a wrong start the count enters the band within a few frames, as the paper's Fig. 7 shows,
and then g moves only when the scene pushes the count out again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from foveacl.errors import InputValueError


@dataclass
class GlobalAdaptation:
    """The feedback law on g; :meth:`update` takes a frame's count and returns the next g.

    Attributes
    ----------
    g : float
        The current global constant.
    low, high : int
        The target band of candidate locations per frame (default at most 10, at least 1).
    """

    g: float
    low: int = 1
    high: int = 10
    initial_step: float = 32.0
    min_step: float = 1.0
    max_step: float = 4096.0
    g_min: float = 0.0
    g_max: float = 72.0 * 255.0

    def __post_init__(self) -> None:
        for name in ("g", "initial_step", "min_step", "max_step", "g_min", "g_max"):
            value = getattr(self, name)
            if not math.isfinite(value):
                raise InputValueError(f"{name}: expected a finite number, got {value}")
        if not 0 <= self.low <= self.high:
            raise InputValueError(f"band: expected 0 <= low <= high, got [{self.low}, {self.high}]")
        self.step = self.initial_step
        self.direction = 0

    def update(self, count: int) -> float:
        """Adapt g to the candidate count of the frame just processed; return the new g."""
        direction = 1 if count > self.high else -1 if count < self.low else 0
        if direction:
            if self.direction and direction != self.direction:
                self.step = max(self.step / 2, self.min_step)
            elif self.direction == direction:
                self.step = min(self.step * 2, self.max_step)
            self.g = min(max(self.g + direction * self.step, self.g_min), self.g_max)
            self.direction = direction
        return self.g
