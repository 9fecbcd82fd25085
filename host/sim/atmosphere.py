"""Atmospheric extinction: Koschmieder's law for an object's contrast against the sky.

Light from an object at range ``R`` is attenuated by ``t = exp(-sigma R)`` and the air along the
line of sight adds the background's radiance in proportion ``1 - t`` (airlight), so

    apparent = intrinsic * t + background * (1 - t).

The meteorological visibility ``V`` is where a black object's contrast has fallen to the 2%
threshold of the eye, ``sigma = -ln(0.02) / V = 3.912 / V`` (H. Koschmieder, "Theorie der
horizontalen Sichtweite", Beitr. Phys. freien Atm. 12, 1924; WMO Guide to Instruments and Methods
of Observation, No. 8).  A contrast therefore fades as ``exp(-3.912 R / V)``: at 20 km visibility an
intruder at 8 km keeps 21% of its contrast, at 10 km visibility 4%.
"""

from __future__ import annotations

import numpy as np

KOSCHMIEDER = -np.log(0.02)  # 3.912: the 2% contrast threshold
DEFAULT_VISIBILITY_M = 20_000.0
"""Default meteorological visibility, m (a clear day; settable 5-50 km)."""


def transmission(distance: float | np.ndarray, visibility: float) -> float | np.ndarray:
    """Fraction ``t = exp(-3.912 R / V)`` of an object's light that reaches the camera."""
    return np.exp(-KOSCHMIEDER * np.asarray(distance) / visibility)


def apparent(
    intrinsic: float | np.ndarray, background: np.ndarray, distance: float, visibility: float
) -> np.ndarray:
    """The object's apparent radiance in front of ``background`` at ``distance``."""
    t = transmission(distance, visibility)
    return intrinsic * t + background * (1 - t)
