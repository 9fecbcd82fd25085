"""A Cessna 172-class intruder, ray-cast into a camera with sub-pixel anti-aliasing.

The airframe is a few solids in its own axes (x forward, y right, z up, metres): a fuselage
ellipsoid 8.3 m long, 1.2 m wide and 1.5 m high, a high wing 11 m in span, 1.5 m in chord, a
horizontal tail 3.4 m wide and a vertical fin 1.5 m tall.  Each pixel near the intruder is split
into SUPERSAMPLE x SUPERSAMPLE rays; the fraction of rays that hit the airframe is the pixel's
coverage, so a 2000 m intruder (11 m span = 0.32 degrees) covers about 6 pixels at 0.05 degrees a
pixel and blends into the sky at its edges.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

SPAN, LENGTH = 11.0, 8.3
SUPERSAMPLE = 6

# axis-aligned boxes: centre (x, y, z) and half sizes, in the airframe's axes
BOXES = np.array(
    [
        [[0.6, 0.0, 0.75], [0.75, SPAN / 2, 0.12]],  # wing
        [[-3.6, 0.0, 0.1], [0.45, 1.7, 0.05]],  # horizontal tail
        [[-3.7, 0.0, 0.8], [0.5, 0.05, 0.75]],  # vertical fin
    ]
)
FUSELAGE = (np.array([0.0, 0.0, 0.0]), np.array([LENGTH / 2, 0.6, 0.75]))  # ellipsoid


def airframe_axes(velocity: np.ndarray) -> np.ndarray:
    """Rows: the airframe's x (along velocity), y and z axes in world axes, wings level."""
    forward = velocity / np.linalg.norm(velocity)
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(forward, up)
    if np.linalg.norm(right) < 1e-9:  # flying straight up or down
        right = np.array([0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    return np.stack([forward, right, np.cross(right, forward)])


def _hits(origins: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Which rays (in airframe axes) hit any solid."""
    hit = np.zeros(len(directions), bool)
    centre, half = FUSELAGE
    o, d = (origins - centre) / half, directions / half  # the ellipsoid as a unit sphere
    a, b = (d * d).sum(1), 2 * (o * d).sum(1)
    c = (o * o).sum(1) - 1
    disc = b * b - 4 * a * c
    hit |= (disc >= 0) & ((-b + np.sqrt(np.maximum(disc, 0))) > 0)
    for centre, half in BOXES:  # slab test
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (centre - half - origins) / directions
            t2 = (centre + half - origins) / directions
        near = np.nanmax(np.minimum(t1, t2), axis=1)
        far = np.nanmin(np.maximum(t1, t2), axis=1)
        hit |= (near <= far) & (far > 0)
    return hit


def coverage(
    position: np.ndarray,
    velocity: np.ndarray,
    unproject: Callable[[np.ndarray, np.ndarray], np.ndarray],
    window: tuple[int, int, int, int],
) -> np.ndarray:
    """Per-pixel coverage (0..1) of the airframe inside ``window`` = (x0, y0, x1, y1).

    ``unproject(u, v)`` gives the unit ray directions (N, 3), in world axes, of pixel
    coordinates; the intruder is at ``position`` flying along ``velocity``.
    """
    x0, y0, x1, y1 = window
    if x1 <= x0 or y1 <= y0:
        return np.zeros((max(y1 - y0, 0), max(x1 - x0, 0)))
    steps = (np.arange(SUPERSAMPLE) + 0.5) / SUPERSAMPLE
    us = (np.arange(x0, x1)[:, None] + steps[None, :]).ravel()
    vs = (np.arange(y0, y1)[:, None] + steps[None, :]).ravel()
    u, v = np.meshgrid(us, vs)
    directions = unproject(u.ravel(), v.ravel())
    axes = airframe_axes(velocity)
    origins = np.broadcast_to(-position @ axes.T, directions.shape)  # camera in airframe axes
    hit = _hits(np.ascontiguousarray(origins), directions @ axes.T)
    rows, cols = (y1 - y0), (x1 - x0)
    hit = hit.reshape(rows, SUPERSAMPLE, cols, SUPERSAMPLE)
    return hit.mean(axis=(1, 3))
