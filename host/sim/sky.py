"""Backgrounds, painted per pixel direction so that camera shake moves sky and intruder together.

Every pixel's ray gives its azimuth and elevation; the sky is a function of those two angles:

``clear``     a brightness gradient from the zenith to a hazy horizon
``cumulus``   clear sky with scattered, bright, hard-edged cumulus
``overcast``  a nearly uniform grey deck with faint texture
``broken``    two layers of cloud covering most of the sky, many edges
``glare``     clear sky with the sun's glare near the top of the view

Clouds are smooth random textures on an (azimuth, elevation) grid of 0.05 degrees; they drift in
azimuth and evolve (two textures cross-fade) from frame to frame.  With ``terrain`` the ground
below the horizon is a dark, textured band.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from foveacl.errors import InputValueError

SKIES = ("clear", "cumulus", "overcast", "broken", "glare")
TEXTURE_DEG = 0.05  # texture resolution
SUN = np.array([np.cos(np.radians(25)) * np.cos(np.radians(15)),
                np.cos(np.radians(25)) * np.sin(np.radians(15)),
                np.sin(np.radians(25))])  # fmt: skip


def _texture(rng: np.random.Generator, shape: tuple[int, int], sigma: float) -> np.ndarray:
    """Smooth noise of unit variance; wide blurs are made at a coarser grid and enlarged."""
    factor = max(1, int(sigma // 4))
    coarse = (max(shape[0] // factor, 1), max(shape[1] // factor, 1))
    field = cv2.GaussianBlur(rng.random(coarse).astype(np.float32), (0, 0), sigma / factor)
    field = cv2.resize(field, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC)
    return (field - field.mean()) / (field.std() + 1e-6)


@dataclass
class Sky:
    """A sky of one kind over an azimuth-elevation window, for one encounter."""

    kind: str
    azimuth_range: tuple[float, float]
    elevation_range: tuple[float, float]
    seed: int
    terrain: bool = False
    drift_deg_per_s: float = 0.15

    def __post_init__(self) -> None:
        if self.kind not in SKIES:
            raise InputValueError(f"sky: expected one of {', '.join(SKIES)}, got {self.kind!r}")
        rng = np.random.default_rng(self.seed)
        margin = 40.0  # degrees of drift and shake
        self.az0 = self.azimuth_range[0] - margin
        self.el0 = self.elevation_range[0] - 10.0
        width = int((self.azimuth_range[1] - self.az0 + margin) / TEXTURE_DEG)
        height = int((self.elevation_range[1] - self.el0 + 10.0) / TEXTURE_DEG)
        shape = (height, width)
        self.textures = [_texture(rng, shape, 60.0) + 0.5 * _texture(rng, shape, 15.0)
                         for _ in range(2)]  # fmt: skip
        self.fine = _texture(rng, shape, 4.0)

    def _sample(self, texture: np.ndarray, azimuth: np.ndarray, elevation: np.ndarray):
        map_x = ((azimuth - self.az0) / TEXTURE_DEG).astype(np.float32)
        map_y = ((elevation - self.el0) / TEXTURE_DEG).astype(np.float32)
        return cv2.remap(texture, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)

    def paint(self, directions: np.ndarray, t: float) -> np.ndarray:
        """Sky brightness (0..255, float32) for unit ray directions (H, W, 3) at time t."""
        azimuth = np.degrees(np.arctan2(directions[..., 1], directions[..., 0]))
        elevation = np.degrees(np.arcsin(np.clip(directions[..., 2], -1, 1)))
        height = np.clip(elevation / 60.0, 0, 1)
        sky = 205.0 - 70.0 * np.sqrt(height) + 25.0 * np.exp(-np.abs(elevation) / 3.0)  # haze
        drifted = azimuth + self.drift_deg_per_s * t
        mix = 0.5 + 0.5 * np.sin(t / 20.0)  # slow evolution
        field = (1 - mix) * self._sample(self.textures[0], drifted, elevation) + mix * self._sample(
            self.textures[1], drifted, elevation
        )
        if self.kind in ("cumulus", "broken"):
            threshold = 0.9 if self.kind == "cumulus" else -0.3
            cover = np.clip((field - threshold) / 0.08, 0, 1)  # hard edges
            shade = 235.0 + 8.0 * self._sample(self.fine, drifted, elevation) - 20 * (1 - height)
            sky = sky * (1 - cover) + shade * cover
        elif self.kind == "overcast":
            sky = 172.0 + 4.0 * field + 2.0 * self._sample(self.fine, drifted, elevation)
        elif self.kind == "glare":
            glow = np.clip(directions @ SUN, 0, 1) ** 40
            sky = np.minimum(sky + 90.0 * glow, 255.0)
        if self.terrain:
            ground = 85.0 + 12.0 * self._sample(self.fine, azimuth, elevation)
            below = np.clip(-elevation / 0.2, 0, 1)
            sky = sky * (1 - below) + ground * below
        return sky.astype(np.float32)
