"""Fovea placement: from the 32 x 32 tile counts of a frame to 128 x 128 fovea rectangles.

This is the MicroBlaze's part of the preprocessor (paper section 5.2: the tile coordinates and
counts go to the soft core, which computes the foveas).  The rule, a greedy cover:

1. Candidate tiles are those with at least ``min_count`` candidate pixels.
2. Take the uncovered candidate tile with the most candidate pixels (ties: top to bottom, left
   to right).  Of the 4 x 4-tile positions that contain it, place the fovea where it covers the
   most candidate pixels still uncovered (ties: the tile nearest the fovea's centre), so that
   neighbouring candidates share a fovea where they fit.
3. Repeat until every candidate tile is covered.

A fovea's top-left corner lies on a 32-pixel boundary and the fovea lies inside the frame rounded
up to whole tiles; in a frame whose size is not a multiple of 32, or smaller than 128, a fovea at
the right or bottom edge reaches past the last pixels, which the DMA fills by replicating them.
Foveas are ranked by score, the candidate pixels inside them, highest first; a frame budget of K
foveas keeps the first K.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from foveacl.errors import InputValueError
from foveacl.machine.dimensions import FOVEA_TILES, TILE


@dataclass(frozen=True)
class Placement:
    """Foveas covering a frame's candidates, ranked.

    Attributes
    ----------
    foveas : numpy.ndarray of int, (K, 4)
        x, y, width, height of each fovea in pixels.
    scores : numpy.ndarray of int, (K,)
        Candidate pixels inside each fovea.
    """

    foveas: np.ndarray
    scores: np.ndarray

    def __len__(self) -> int:
        return len(self.foveas)

    def first(self, count: int) -> Placement:
        """The ``count`` highest-ranked foveas."""
        return Placement(self.foveas[:count], self.scores[:count])


def _window_sum(rows: list[list[int]], y: int, x: int) -> int:
    """The sum of the 4 x 4-tile window at (y, x) of ``rows``; tiles past the edge count zero."""
    return sum(sum(row[x : x + FOVEA_TILES]) for row in rows[y : y + FOVEA_TILES])


def _best_position(
    uncovered: list[list[int]], ty: int, tx: int, last_y: int, last_x: int
) -> tuple[int, int]:
    """Of the fovea positions (top-left tiles) that contain tile (ty, tx), the one that covers
    the most uncovered candidate pixels; ties: the one whose centre is nearest the tile (in
    half tiles, city-block), then the first from the top, then from the left."""
    ys = range(min(max(ty - FOVEA_TILES + 1, 0), last_y), min(ty, last_y) + 1)
    xs = range(min(max(tx - FOVEA_TILES + 1, 0), last_x), min(tx, last_x) + 1)
    # the tiles any of those positions covers (tiles past the edge are absent: they count zero)
    block = [row[xs[0] : xs[-1] + FOVEA_TILES] for row in uncovered[ys[0] : ys[-1] + FOVEA_TILES]]
    best, best_key = (ys[0], xs[0]), None
    for i, y in enumerate(ys):
        columns = [sum(column) for column in zip(*block[i : i + FOVEA_TILES], strict=True)]
        for j, x in enumerate(xs):
            offset = abs(2 * (y - ty) + FOVEA_TILES - 1) + abs(2 * (x - tx) + FOVEA_TILES - 1)
            key = (sum(columns[j : j + FOVEA_TILES]), -offset)
            if best_key is None or key > best_key:
                best, best_key = (y, x), key
    return best


def place_foveas(
    tile_counts: np.ndarray, min_count: int = 1, limit: int | None = None
) -> Placement:
    """Cover every candidate tile of ``tile_counts`` with foveas (see the module docstring).

    The cover works on Python lists: a frame places a few dozen foveas, each weighing at most
    16 positions of 16 tiles, where NumPy's cost per call would outweigh the arithmetic.

    Parameters
    ----------
    tile_counts : numpy.ndarray, (tiles_y, tiles_x)
        Candidate pixels per 32 x 32 tile.
    min_count : int
        Candidate pixels that make a tile a candidate.
    limit : int, optional
        Stop after placing this many foveas; the cover is greedy from the strongest candidate
        tile down, so a limit drops the weakest candidates.
    """
    if tile_counts.ndim != 2:
        raise InputValueError(f"tile_counts: expected a 2-D array, got shape {tile_counts.shape}")
    if min_count < 1:
        raise InputValueError(f"min_count: expected at least 1, got {min_count}")
    counts = np.where(tile_counts >= min_count, tile_counts, 0).astype(np.int64)
    tiles_y, tiles_x = counts.shape
    last_y, last_x = max(tiles_y - FOVEA_TILES, 0), max(tiles_x - FOVEA_TILES, 0)
    seeds = np.argwhere(counts > 0)
    order = np.lexsort((seeds[:, 1], seeds[:, 0], -counts[seeds[:, 0], seeds[:, 1]]))
    candidates, uncovered = counts.tolist(), counts.tolist()
    foveas, scores = [], []
    for ty, tx in seeds[order].tolist():
        if limit is not None and len(foveas) >= limit:
            break
        if not uncovered[ty][tx]:
            continue
        y0, x0 = _best_position(uncovered, ty, tx, last_y, last_x)
        for row in uncovered[y0 : y0 + FOVEA_TILES]:
            row[x0 : x0 + FOVEA_TILES] = [0] * len(row[x0 : x0 + FOVEA_TILES])
        foveas.append((x0 * TILE, y0 * TILE, FOVEA_TILES * TILE, FOVEA_TILES * TILE))
        scores.append(_window_sum(candidates, y0, x0))
    if not foveas:
        return Placement(np.zeros((0, 4), np.int64), np.zeros(0, np.int64))
    ranked = np.argsort(-np.asarray(scores), kind="stable")
    return Placement(np.asarray(foveas, np.int64)[ranked], np.asarray(scores, np.int64)[ranked])
