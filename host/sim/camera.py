"""The camera: a forward-looking pinhole, and the attitude rotation of the own aircraft.

Default: one of the paper's 1.2 MP cameras, portrait, 960 x 1280 pixels at 0.05 degrees a pixel at
the centre (48 x 64 degrees), looking along the own aircraft's x axis.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Camera:
    """A forward-looking pinhole camera."""

    width: int = 960
    height: int = 1280
    deg_per_px: float = 0.05

    @property
    def focal(self) -> float:
        """Focal length in pixels."""
        return 1.0 / math.tan(math.radians(self.deg_per_px))

    @functools.cached_property
    def _pixel_rays(self) -> np.ndarray:
        """Unit directions of every pixel centre in camera axes, (H * W, 3)."""
        u = np.arange(self.width, dtype=np.float32) + 0.5
        v = np.arange(self.height, dtype=np.float32) + 0.5
        uu, vv = np.meshgrid(u, v)
        return self.unproject(uu, vv, np.eye(3, dtype=np.float32))

    def rays(self, attitude: np.ndarray) -> np.ndarray:
        """Unit directions (H, W, 3) in world axes of every pixel centre."""
        rotated = self._pixel_rays @ attitude.astype(np.float32)
        return rotated.reshape(self.height, self.width, 3)

    def unproject(self, u: np.ndarray, v: np.ndarray, attitude: np.ndarray) -> np.ndarray:
        """Unit directions (N, 3) in world axes of pixel coordinates ``u``, ``v``."""
        camera = np.stack(
            [np.full(np.shape(u), self.focal, np.float32), u - self.width / 2,
             self.height / 2 - v], axis=-1,
        ).reshape(-1, 3)  # fmt: skip
        camera /= np.linalg.norm(camera, axis=1, keepdims=True)
        return camera @ attitude  # camera axes to world axes

    def project(self, point: np.ndarray, attitude: np.ndarray) -> tuple[float, float]:
        """Pixel coordinates (u, v) of a world point in front of the camera."""
        x, y, z = attitude @ point
        return self.width / 2 + self.focal * y / x, self.height / 2 - self.focal * z / x

    @property
    def half_angles(self) -> tuple[float, float]:
        """Half the field of view across and along (degrees)."""
        return (
            math.degrees(math.atan(self.width / 2 / self.focal)),
            math.degrees(math.atan(self.height / 2 / self.focal)),
        )


def rotation(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """World-to-camera rotation for attitude angles in degrees."""
    y, p, r = (math.radians(a) for a in (yaw, pitch, roll))
    rz = np.array([[math.cos(y), math.sin(y), 0], [-math.sin(y), math.cos(y), 0], [0, 0, 1]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rx = np.array([[1, 0, 0], [0, math.cos(r), math.sin(r)], [0, -math.sin(r), math.cos(r)]])
    return rx @ ry @ rz
