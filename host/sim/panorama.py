"""The physical sky: clear-sky radiance, sun glare, terrain and cloud layers on an angle grid.

Everything is precomputed once per sequence on a grid of azimuth x elevation (``texel_deg``, the
camera's pixel) that covers the view over the whole sequence (shake, turns and the clouds' drift)
and is periodic in azimuth; a frame samples it at its pixels' angles (``cv2.remap``), so the sky
moves with the camera exactly as the intruder does.

- **Clear sky**: brightest at the horizon (:data:`HORIZON_DN` grey levels at the nominal exposure),
  falling to :data:`ZENITH_RATIO` of that with elevation (scale :data:`GRADIENT_DEG`), the
  aerial-perspective gradient of a clear sky away from the sun, brighter again near the sun
  (the aureole).
- **Sun glare** (the ``glare`` sky, the sun in view at 22 degrees elevation): the disc saturates
  the sensor; around it the lens's veiling glare, a core of 1 degree and a halo of 6 degrees.
- **Terrain** (:mod:`foveacl.sim.terrain`) below the visible horizon, or haze without it.
- **Clouds** (:mod:`foveacl.sim.clouds`), the layers of the sky's kind, painted far to near.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from foveacl.errors import InputValueError
from foveacl.sim.clouds import SKY_LAYERS, LayerTexture
from foveacl.sim.terrain import HAZE, ground_radiance

HORIZON_DN = 175.0
ZENITH_RATIO, GRADIENT_DEG = 0.63, 12.0
SUNS = {"glare": (10.0, 22.0)}
DEFAULT_SUN = (70.0, 40.0)  # azimuth, elevation (degrees): behind the camera's right shoulder
SUN_RADIUS_DEG = 0.27
GLARE = ((1.6, 1.0), (0.45, 6.0))  # (peak relative to the horizon sky, e-folding angle) per term
AUREOLE = (0.25, 25.0)
MARGIN_DEG = 2.0


def _sun_angle(azimuth: np.ndarray, elevation: np.ndarray, sun: tuple[float, float]) -> np.ndarray:
    """Angle (degrees) between directions and the sun."""
    az, el = np.radians(azimuth - sun[0]), np.radians(elevation)
    sun_el = math.radians(sun[1])
    cos = np.sin(el) * math.sin(sun_el) + np.cos(el) * math.cos(sun_el) * np.cos(az)
    return np.degrees(np.arccos(np.clip(cos, -1, 1)))


def clear_sky(
    azimuth: np.ndarray, elevation: np.ndarray, sun: tuple[float, float], glare: bool
) -> np.ndarray:
    """Clear-sky radiance relative to the horizon's, with the sun's aureole and, with ``glare``,
    the sun's disc and the lens's veiling glare."""
    height = np.maximum(elevation, 0.0)
    sky = ZENITH_RATIO + (1 - ZENITH_RATIO) * np.exp(-height / GRADIENT_DEG)
    angle = _sun_angle(azimuth, elevation, sun)
    sky = sky + AUREOLE[0] * np.exp(-angle / AUREOLE[1])
    if glare:
        for peak, scale in GLARE:
            sky = sky + peak * np.exp(-angle / scale)
        sky = np.where(angle < SUN_RADIUS_DEG, 50.0, sky)
    return sky


class PhysicalSky:
    """One sequence's sky of ``kind`` (a key of :data:`~foveacl.sim.clouds.SKY_LAYERS`).

    Parameters
    ----------
    kind : str
        The sky.
    terrain : bool
        Ground below the horizon (else haze).
    azimuth_range, elevation_range : tuple of float
        Degrees the camera's pixels take over the sequence.
    duration_s : float
        The sequence's length (for the clouds' drift).
    texel_deg : float
        The grid's resolution.
    seed : int
        The random fields' seed.
    visibility, altitude : float
        Metres: the haze over the terrain and the aircraft's height above it.
    """

    def __init__(
        self, kind: str, terrain: bool, azimuth_range: tuple[float, float],
        elevation_range: tuple[float, float], duration_s: float, texel_deg: float, seed: int,
        visibility: float, altitude: float,
    ) -> None:  # fmt: skip
        if kind not in SKY_LAYERS:
            raise InputValueError(f"sky: expected one of {', '.join(SKY_LAYERS)}, got {kind!r}")
        layers = SKY_LAYERS[kind]
        drift = max((abs(layer.drift_deg_s) for layer in layers), default=0.0) * duration_s
        self.texel = texel_deg
        self.azimuth0 = azimuth_range[0] - MARGIN_DEG - drift
        self.elevation0 = elevation_range[0] - MARGIN_DEG
        columns = math.ceil((azimuth_range[1] + MARGIN_DEG - self.azimuth0) / texel_deg)
        rows = math.ceil((elevation_range[1] + MARGIN_DEG - self.elevation0) / texel_deg)
        columns, rows = -(-columns // 16) * 16, -(-rows // 16) * 16  # FFT-friendly sizes
        # texel centres, supersampled 2 x 2 for the terrain's fine detail
        fine_az = self.azimuth0 + (np.arange(2 * columns) + 0.5) * texel_deg / 2
        fine_el = self.elevation0 + (np.arange(2 * rows) + 0.5) * texel_deg / 2
        azimuth, elevation = np.meshgrid(fine_az, fine_el)
        sun = SUNS.get(kind, DEFAULT_SUN)
        radiance = clear_sky(azimuth, elevation, sun, kind == "glare")
        below = elevation < 0
        if terrain:
            ground, hit = ground_radiance(azimuth, elevation, altitude, visibility, seed)
            radiance = np.where(hit, ground, radiance)
        else:
            radiance = np.where(below, HAZE + (1 - HAZE) * np.exp(elevation / 0.5), radiance)
        radiance = cv2.resize(radiance.astype(np.float32) * HORIZON_DN, (columns, rows),
                              interpolation=cv2.INTER_AREA)  # fmt: skip
        rng = np.random.default_rng([seed, 7])
        self.layers = [LayerTexture(layer, (rows, columns), texel_deg, rng) for layer in layers]
        texel_elevation = self.elevation0 + (np.arange(rows)[:, None] + 0.5) * texel_deg
        thresholds = [
            np.repeat(layer.threshold(texel_elevation) / layer.softness, columns, axis=1)
            for layer in layers
        ]
        channels = [radiance, *(t.astype(np.float32) for t in thresholds)]
        if len(channels) > 1:  # OpenCV samples 4 channels at once faster than 2 or 3
            channels += [np.zeros_like(radiance)] * (4 - len(channels))
        self.background = cv2.merge(channels)

    def paint(self, azimuth: np.ndarray, elevation: np.ndarray, t: float) -> np.ndarray:
        """Radiance (grey levels at the nominal exposure, float32) of pixels at the given angles
        (degrees) at time ``t`` (s)."""
        columns = (azimuth - np.float32(self.azimuth0)) * np.float32(1 / self.texel) - 0.5
        rows = (elevation - np.float32(self.elevation0)) * np.float32(1 / self.texel) - 0.5
        background = cv2.remap(self.background, columns, rows, cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_REPLICATE)  # fmt: skip
        if not self.layers:
            return background
        channels = cv2.split(background)
        sky = channels[0]
        for layer, threshold in zip(self.layers, channels[1:], strict=False):
            layer.composite(sky, columns, rows, threshold, t, HORIZON_DN)
        return sky
