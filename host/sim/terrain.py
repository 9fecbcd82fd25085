"""The ground below the horizon: fields, roads and forest, seen through the haze.

A ray below the horizon meets the ground at the distance ``d`` where its depression ``delta``
equals ``h / d + d / (2 R)`` (flat ground on a sphere of radius R = 6371 km, the aircraft at height
``h``); rays above the dip ``sqrt(2 h / R)`` (1.0 degree at 1000 m) see the sky.  The ground is
a patchwork in ground coordinates: fields (cells of about 250 x 180 m, each its own reflectance),
forest (dark, with a crown texture of about 12 m), and roads (a grid every 1.2-1.5 km, 8 m wide,
brighter).  Its radiance is hazed with distance by Koschmieder's law towards the haze's radiance,
so near the horizon the ground fades into a bright band below a visible horizon line.

Radiances are relative to the clear sky's at the horizon.
"""

from __future__ import annotations

import numpy as np

from foveacl.sim.atmosphere import transmission

EARTH_RADIUS_M = 6_371_000.0
FIELD_CELL_M = (250.0, 180.0)
ROAD_SPACING_M, ROAD_WIDTH_M = (1200.0, 1500.0), 8.0
CROWN_M = 12.0
FOREST_FRACTION = 0.3
FIELD_REFLECTANCE = (0.38, 0.75)  # relative radiance range of fields
FOREST_REFLECTANCE, ROAD_REFLECTANCE = 0.26, 0.85
HAZE = 0.92
"""The haze's radiance below the horizon, relative to the sky just above it: the boundary-layer
haze below the aircraft is lit less than the sky above, so the horizon shows as a line."""


def dip_deg(altitude: float) -> float:
    """Depression of the visible horizon below the horizontal, degrees."""
    return float(np.degrees(np.sqrt(2 * altitude / EARTH_RADIUS_M)))


def ground_distance(depression_rad: np.ndarray, altitude: float) -> np.ndarray:
    """Distance (m) to where rays of ``depression_rad`` meet the ground; inf above the horizon."""
    dip = np.sqrt(2 * altitude / EARTH_RADIUS_M)
    below = depression_rad > dip
    root = np.sqrt(np.maximum(depression_rad**2 - dip**2, 0))
    with np.errstate(divide="ignore"):
        return np.where(below, EARTH_RADIUS_M * (depression_rad - root), np.inf)


def _hash(i: np.ndarray, j: np.ndarray, seed: int) -> np.ndarray:
    """A uniform 0..1 number per integer cell (i, j) and seed."""
    x = np.sin(i * 12.9898 + j * 78.233 + seed * 37.719) * 43758.5453
    return x - np.floor(x)


def ground_radiance(
    azimuth_deg: np.ndarray, elevation_deg: np.ndarray, altitude: float, visibility: float,
    seed: int,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Hazed ground radiance (relative to the horizon sky), and which rays meet the ground.

    Above the horizon the radiance is the haze's, and the mask is False.
    """
    distance = ground_distance(np.radians(-elevation_deg), altitude)
    ground = np.isfinite(distance)
    d = np.where(ground, distance, 0.0)
    azimuth = np.radians(azimuth_deg + 17.0)  # the fields' grid is not aligned with the flight
    x, y = d * np.cos(azimuth), d * np.sin(azimuth)
    i, j = np.floor(x / FIELD_CELL_M[0]), np.floor(y / FIELD_CELL_M[1])
    cell = _hash(i, j, seed)
    low, high = FIELD_REFLECTANCE
    reflectance = low + (high - low) * _hash(j, i, seed + 1)
    forest = cell < FOREST_FRACTION
    crowns = _hash(np.floor(x / CROWN_M), np.floor(y / CROWN_M), seed + 2)
    reflectance = np.where(forest, FOREST_REFLECTANCE * (0.7 + 0.6 * crowns), reflectance)
    for axis, spacing in zip((x, y), ROAD_SPACING_M, strict=True):
        road = np.abs((axis + spacing / 2) % spacing - spacing / 2) < ROAD_WIDTH_M / 2
        reflectance = np.where(road, ROAD_REFLECTANCE, reflectance)
    t = transmission(d, visibility)
    hazed = reflectance * t + HAZE * (1 - t)
    return np.where(ground, hazed, HAZE), ground
