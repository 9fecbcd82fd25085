"""Airframes ray-cast into a camera with sub-pixel anti-aliasing.

An airframe is a few solids in its own axes (x forward, y right, z up, metres): ellipsoids
(fuselage, engine nacelles) and boxes (wings, tail).  Each pixel near it is split into
SUPERSAMPLE x SUPERSAMPLE rays; the fraction of rays that hit the airframe is the pixel's coverage,
so a 2000 m Cessna (11 m span = 0.32 degrees) covers about 6 pixels at 0.05 degrees a pixel and
blends into the sky at its edges.

:data:`AIRFRAMES`, after the types' published dimensions:

``cessna``  Cessna 172 class: 11 m high wing, 8.3 m fuselage (the default intruder)
``glider``  a 15 m class sailplane: 15 m span, 0.9 m chord (aspect ratio 17), slender
            7.2 m fuselage, T-tail
``twin``    a light twin (Piper Seneca / Beech Baron class): 13 m low wing, two engine
            nacelles, 9.8 m fuselage
``bird``    a gull-sized bird, 0.7 m wingspan (a distractor)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

SUPERSAMPLE = 6


@dataclass(frozen=True)
class Airframe:
    """Solids in the airframe's axes.

    Attributes
    ----------
    span : float
        Wingspan, m (the angular size written to meta.json is this span's angle).
    ellipsoids : numpy.ndarray
        (N, 2, 3): centre and semi-axes of each ellipsoid.
    boxes : numpy.ndarray
        (M, 2, 3): centre and half sizes of each axis-aligned box.
    """

    span: float
    ellipsoids: np.ndarray
    boxes: np.ndarray

    def with_wings(self, fraction: float) -> Airframe:
        """The airframe with its wing boxes (the first box) ``fraction`` of their span: a bird's
        wing beat seen from the side."""
        boxes = self.boxes.copy()
        boxes[0, 1, 1] *= fraction
        return Airframe(self.span, self.ellipsoids, boxes)


def _solids(rows: list) -> np.ndarray:
    return np.array(rows, dtype=float).reshape(-1, 2, 3)


CESSNA = Airframe(
    11.0,
    _solids([[[0.0, 0.0, 0.0], [4.15, 0.6, 0.75]]]),
    _solids(
        [
            [[0.6, 0.0, 0.75], [0.75, 5.5, 0.12]],  # high wing
            [[-3.6, 0.0, 0.1], [0.45, 1.7, 0.05]],  # horizontal tail
            [[-3.7, 0.0, 0.8], [0.5, 0.05, 0.75]],  # vertical fin
        ]
    ),
)
AIRFRAMES = {
    "cessna": CESSNA,
    "glider": Airframe(
        15.0,
        _solids([[[0.5, 0.0, 0.0], [3.6, 0.35, 0.45]]]),
        _solids(
            [
                [[0.8, 0.0, 0.3], [0.45, 7.5, 0.07]],  # wing, aspect ratio 17
                [[-3.3, 0.0, 0.6], [0.4, 0.04, 0.65]],  # fin
                [[-3.5, 0.0, 1.2], [0.3, 1.4, 0.04]],  # T-tail
            ]
        ),
    ),
    "twin": Airframe(
        13.0,
        _solids(
            [
                [[0.0, 0.0, 0.0], [4.9, 0.65, 0.75]],  # fuselage
                [[1.2, -2.3, -0.2], [1.6, 0.45, 0.45]],  # nacelles
                [[1.2, 2.3, -0.2], [1.6, 0.45, 0.45]],
            ]
        ),
        _solids(
            [
                [[0.8, 0.0, -0.35], [0.85, 6.5, 0.14]],  # low wing
                [[-4.3, 0.0, 0.15], [0.5, 2.2, 0.06]],  # horizontal tail
                [[-4.4, 0.0, 0.9], [0.6, 0.05, 0.85]],  # fin
            ]
        ),
    ),
    "bird": Airframe(
        0.7,
        _solids([[[0.0, 0.0, 0.0], [0.2, 0.06, 0.06]]]),
        _solids([[[0.02, 0.0, 0.0], [0.08, 0.35, 0.01]]]),
    ),
}
"""The airframes by name."""

SPAN, LENGTH = CESSNA.span, 8.3  # the default intruder's


def airframe_axes(
    velocity: np.ndarray, bank_deg: float = 0.0, pitch_deg: float = 0.0
) -> np.ndarray:
    """Rows: the airframe's x (along velocity), y and z axes in world axes.

    ``bank_deg`` rolls the airframe about its x axis (right wing down), ``pitch_deg`` raises the
    nose above the flight path; both 0: wings level along the velocity.
    """
    forward = velocity / np.linalg.norm(velocity)
    up = np.array([0.0, 0.0, 1.0])
    right = np.cross(forward, up)
    if np.linalg.norm(right) < 1e-9:  # flying straight up or down
        right = np.array([0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    axes = np.stack([forward, right, np.cross(right, forward)])
    if bank_deg or pitch_deg:
        b, p = math.radians(bank_deg), math.radians(pitch_deg)
        roll = np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]])
        nose = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
        axes = nose @ roll @ axes
    return axes


def _hits(origins: np.ndarray, directions: np.ndarray, airframe: Airframe) -> np.ndarray:
    """Which rays (in airframe axes) hit any solid."""
    hit = np.zeros(len(directions), bool)
    for centre, half in airframe.ellipsoids:
        o, d = (origins - centre) / half, directions / half  # the ellipsoid as a unit sphere
        a, b = (d * d).sum(1), 2 * (o * d).sum(1)
        c = (o * o).sum(1) - 1
        disc = b * b - 4 * a * c
        hit |= (disc >= 0) & ((-b + np.sqrt(np.maximum(disc, 0))) > 0)
    for centre, half in airframe.boxes:  # slab test
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (centre - half - origins) / directions
            t2 = (centre + half - origins) / directions
        near = np.nanmax(np.minimum(t1, t2), axis=1)
        far = np.nanmin(np.maximum(t1, t2), axis=1)
        hit |= (near <= far) & (far > 0)
    return hit


def coverage(
    position: np.ndarray,
    axes: np.ndarray,
    unproject: Callable[[np.ndarray, np.ndarray], np.ndarray],
    window: tuple[int, int, int, int],
    airframe: Airframe = CESSNA,
) -> np.ndarray:
    """Per-pixel coverage (0..1) of the airframe inside ``window`` = (x0, y0, x1, y1).

    ``unproject(u, v)`` gives the unit ray directions (N, 3), in world axes, of pixel
    coordinates; the airframe is at ``position`` with its axes ``axes`` (rows, in world axes, as
    :func:`airframe_axes` gives them).
    """
    x0, y0, x1, y1 = window
    if x1 <= x0 or y1 <= y0:
        return np.zeros((max(y1 - y0, 0), max(x1 - x0, 0)))
    steps = (np.arange(SUPERSAMPLE) + 0.5) / SUPERSAMPLE
    us = (np.arange(x0, x1)[:, None] + steps[None, :]).ravel()
    vs = (np.arange(y0, y1)[:, None] + steps[None, :]).ravel()
    u, v = np.meshgrid(us, vs)
    directions = unproject(u.ravel(), v.ravel())
    origins = np.broadcast_to(-position @ axes.T, directions.shape)  # camera in airframe axes
    hit = _hits(np.ascontiguousarray(origins), directions @ axes.T, airframe)
    rows, cols = (y1 - y0), (x1 - x0)
    hit = hit.reshape(rows, SUPERSAMPLE, cols, SUPERSAMPLE)
    return hit.mean(axis=(1, 3))
