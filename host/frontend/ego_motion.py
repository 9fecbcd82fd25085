"""The camera's own motion from frame to frame, from the frames themselves.

The own aircraft's turns (up to a standard rate, 3 degrees a second: 3 pixels a frame at 0.05
degrees a pixel and 20 Hz) and the airframe's shake move the whole view.  :class:`EgoMotion`
measures that displacement from frame to frame as the median over a grid of motion probes
(``kernels/dma/motion_probe.cl``, each against the previous frame, searched about the last
frame's displacement) whose background is textured: clouds, the horizon, terrain.  On a flat sky
nothing moves that could be measured, and the estimate keeps the last one.

Its uses: the prior about which the background of each detection is searched a few frames back
(so that a turn does not run the probe out of its search range), and the camera's part of a
track's motion.  An INS gives the same more directly; this needs none.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from foveacl.errors import InputValueError

GRID_PROBES = 48
"""Probes of the grid: 6 x 8 on one of the paper's 960 x 1280 cameras, 160 pixels apart; a
larger frame (the mosaic) spreads as many further apart."""

MIN_TEXTURED = 3
"""Fewest textured probes from which a frame's displacement is measured."""


def grid_spacing(width: int, height: int, count: int = GRID_PROBES) -> float:
    """The side of the square cells, pixels, of which about ``count`` tile the frame."""
    return max(math.sqrt(width * height / count), 1.0)


def probe_grid(width: int, height: int, count: int = GRID_PROBES) -> np.ndarray:
    """About ``count`` probes (x, y, 0) at the centres of square cells that tile the frame."""
    if count < 1:
        raise InputValueError(f"count: expected at least one probe, got {count}")
    spacing = grid_spacing(width, height, count)
    xs = np.arange(spacing / 2, width, spacing)
    ys = np.arange(spacing / 2, height, spacing)
    grid = np.array([(x, y, 0.0) for y in ys for x in xs], np.float32)
    return grid.reshape(-1, 3) if len(grid) else np.array([[width / 2, height / 2, 0]], np.float32)


KEPT_FRAMES = 64
"""Frames whose displacements are kept for :meth:`EgoMotion.between` (more than any detector
looks back)."""

NOISE_FLOOR = 1.0
"""Gray levels a pixel below which the best match's difference counts as this much (8-bit
quantisation): the texture of a perfect match stays finite."""


def texture_of(motions: np.ndarray) -> np.ndarray:
    """The texture of probe results (dx, dy, best, mean): how much better the best shift matches
    than shifts do on average, in units of what is left at the best (noise, JPEG, the scene's
    change); about 0.5 on flat sky, 1 to 5 on clouds and terrain."""
    return (motions[:, 3] - motions[:, 2]) / np.maximum(motions[:, 2], NOISE_FLOOR)


@dataclass
class EgoMotion:
    """The camera's displacement per frame, frame after frame.

    Parameters
    ----------
    width, height : int
        Frame size.
    min_texture : float
        Texture (:func:`texture_of`) from which a probe's displacement counts.

    Attributes
    ----------
    probes : numpy.ndarray, (P, 3)
        The grid.
    spacing : float
        Its cells' side, pixels.
    textures : numpy.ndarray, (P,)
        The texture of each probe in the last frame.
    last : (float, float)
        The latest displacement measured, pixels a frame (x right, y down).
    """

    width: int
    height: int
    min_texture: float = 1.0
    probes: np.ndarray = field(init=False)
    spacing: float = field(init=False)
    textures: np.ndarray = field(init=False, repr=False)
    last: tuple[float, float] = (0.0, 0.0)
    _per_frame: dict[int, tuple[float, float]] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self.probes = probe_grid(self.width, self.height)
        self.spacing = grid_spacing(self.width, self.height)
        self.textures = np.zeros(len(self.probes), np.float32)

    def prior(self, frames_apart: int = 1) -> tuple[int, int]:
        """The displacement to search about ``frames_apart`` frames on: the last one's, rounded."""
        return (
            math.floor(self.last[0] * frames_apart + 0.5),
            math.floor(self.last[1] * frames_apart + 0.5),
        )

    def update(self, number: int, motions: np.ndarray, frames_apart: int) -> bool:
        """Take the grid's probe results for frame ``number`` against the frame ``frames_apart``
        before; return whether the frame's displacement could be measured."""
        self.textures = texture_of(motions)
        textured = self.textures >= self.min_texture
        measured = int(textured.sum()) >= MIN_TEXTURED
        if measured:
            shift = np.median(motions[textured, :2], axis=0) / frames_apart
            self.last = (float(shift[0]), float(shift[1]))
        self._per_frame[number] = self.last
        for old in [n for n in self._per_frame if n < number - KEPT_FRAMES]:
            del self._per_frame[old]
        return measured

    def displacement(self, then: int, now: int) -> tuple[float, float]:
        """The camera's displacement from frame ``then`` to frame ``now``, pixels: the sum of the
        frames' displacements (the last one for frames not measured)."""
        steps = [self._per_frame.get(n, self.last) for n in range(then + 1, now + 1)]
        total = np.sum(steps, axis=0) if steps else np.zeros(2)
        return float(total[0]), float(total[1])

    def between(self, then: int, now: int) -> tuple[int, int]:
        """:meth:`displacement`, rounded to pixels (the probe's prior)."""
        dx, dy = self.displacement(then, now)
        return math.floor(dx + 0.5), math.floor(dy + 0.5)

    def surroundings(self, points: np.ndarray) -> np.ndarray:
        """Per point (x, y): the highest texture of the last frame's grid probes within one grid
        spacing; 0 before any frame."""
        points = np.asarray(points, np.float64).reshape(-1, 2)
        distance2 = ((points[:, None, :] - self.probes[None, :, :2]) ** 2).sum(axis=2)
        near = distance2 <= self.spacing**2
        return np.where(near, self.textures[None, :], 0.0).max(axis=1, initial=0.0)
