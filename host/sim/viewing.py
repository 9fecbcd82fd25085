"""The world azimuth and elevation of every pixel, for a camera attitude.

The exact angles are computed on a coarse grid of nodes, one at the centre of every
:data:`NODE_SPACING` x :data:`NODE_SPACING` block of pixels plus a ring beyond the image, and
interpolated bilinearly in between: the angles are smooth functions of the pixel, so the
interpolation is off by a few hundredths of a pixel, at a fraction of the cost of an arctangent per
pixel.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

NODE_SPACING = 16


def _weights(pixels: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Node positions (pixel coordinates, a node before the first pixel centre and one after the
    last), and per pixel centre the node before it and the weight of the node after it."""
    nodes = (np.arange(-(-pixels // NODE_SPACING) + 2) - 0.5) * NODE_SPACING
    centres = np.arange(pixels) + 0.5
    before = np.searchsorted(nodes, centres, side="right") - 1
    weight = (centres - nodes[before]) / NODE_SPACING
    return nodes, before, weight.astype(np.float32)


class PixelAngles:
    """Per-pixel world azimuth and elevation (degrees) of a camera, for any attitude.

    ``unproject(u, v, attitude)`` gives the unit world directions (N, 3) of pixel coordinates
    (``Camera.unproject``).
    """

    def __init__(self, width: int, height: int, unproject: Callable[..., np.ndarray]) -> None:
        u, self._left, self._column_weight = _weights(width)
        v, self._before, weight = _weights(height)
        self._u, self._v = (a.astype(np.float32) for a in np.meshgrid(u, v))
        self._weight = weight[:, None]
        self._unproject = unproject
        self._upper = np.empty((height, width), np.float32)

    def _fill(self, nodes: np.ndarray) -> np.ndarray:
        nodes = nodes.astype(np.float32)
        left, right = nodes[:, self._left], nodes[:, self._left + 1]
        along = left + (right - left) * self._column_weight  # linear along each node row
        lower = np.take(along, self._before, axis=0)
        upper = np.take(along, self._before + 1, axis=0, out=self._upper)
        upper -= lower
        upper *= self._weight
        lower += upper
        return lower

    def angles(self, attitude: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Azimuth (unwrapped about the image centre) and elevation, each (height, width)."""
        directions = self._unproject(self._u, self._v, attitude).reshape(*self._u.shape, 3)
        azimuth = np.degrees(np.arctan2(directions[..., 1], directions[..., 0]))
        centre = azimuth[azimuth.shape[0] // 2, azimuth.shape[1] // 2]
        azimuth = centre + (azimuth - centre + 180.0) % 360.0 - 180.0
        elevation = np.degrees(np.arcsin(np.clip(directions[..., 2], -1, 1)))
        return self._fill(azimuth), self._fill(elevation)
