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


def _window_sums(counts: np.ndarray, last_y: int, last_x: int) -> list[list[int]]:
    """The sum of ``counts`` under each fovea position (top-left tile, 0 .. last_y and
    0 .. last_x): a 4 x 4-tile window, tiles past the edge counting zero."""
    f = FOVEA_TILES
    padded = np.zeros((counts.shape[0] + f, counts.shape[1] + f), np.int64)
    padded[1 : counts.shape[0] + 1, 1 : counts.shape[1] + 1] = counts
    table = padded.cumsum(axis=0).cumsum(axis=1)  # table[y, x]: the sum above and left of (y, x)
    y, x = last_y + 1, last_x + 1
    sums = table[f : f + y, f : f + x] - table[:y, f : f + x] - table[f : f + y, :x] + table[:y, :x]
    return sums.tolist()


def _best_position(
    windows: list[list[int]], ty: int, tx: int, last_y: int, last_x: int
) -> tuple[int, int]:
    """Of the fovea positions (top-left tiles) that contain tile (ty, tx), the one whose window
    sum in ``windows`` (the uncovered candidate pixels it covers) is largest; ties: the one whose
    centre is nearest the tile (in half tiles, city-block), then the first from the top, then
    from the left."""
    best, best_key = (0, 0), None
    for y in range(min(max(ty - FOVEA_TILES + 1, 0), last_y), min(ty, last_y) + 1):
        row, dy = windows[y], abs(2 * (y - ty) + FOVEA_TILES - 1)
        for x in range(min(max(tx - FOVEA_TILES + 1, 0), last_x), min(tx, last_x) + 1):
            key = (row[x], -dy - abs(2 * (x - tx) + FOVEA_TILES - 1))
            if best_key is None or key > best_key:
                best, best_key = (y, x), key
    return best


def _cover(
    uncovered: list[list[int]], windows: list[list[int]], y0: int, x0: int, last: tuple[int, int]
) -> None:
    """Mark the fovea at (y0, x0) covered: its tiles' counts leave ``uncovered`` and every
    window sum of ``windows`` that held them."""
    last_y, last_x = last
    for ty in range(y0, min(y0 + FOVEA_TILES, len(uncovered))):
        row = uncovered[ty]
        for tx in range(x0, min(x0 + FOVEA_TILES, len(row))):
            count = row[tx]
            if not count:
                continue
            row[tx] = 0
            for y in range(max(ty - FOVEA_TILES + 1, 0), min(ty, last_y) + 1):
                window_row = windows[y]
                for x in range(max(tx - FOVEA_TILES + 1, 0), min(tx, last_x) + 1):
                    window_row[x] -= count


def place_foveas(
    tile_counts: np.ndarray, min_count: int = 1, limit: int | None = None
) -> Placement:
    """Cover every candidate tile of ``tile_counts`` with foveas (see the module docstring).

    The cover works on Python lists: a frame places a few dozen foveas, each weighing at most
    16 positions, where NumPy's cost per call would outweigh the arithmetic.  The window sums of
    every position are made once (a summed-area table) and kept as tiles are covered: a covered
    candidate tile leaves the 16 windows that hold it.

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
    last = last_y, last_x = max(tiles_y - FOVEA_TILES, 0), max(tiles_x - FOVEA_TILES, 0)
    seeds = np.argwhere(counts > 0)
    order = np.lexsort((seeds[:, 1], seeds[:, 0], -counts[seeds[:, 0], seeds[:, 1]]))
    uncovered = counts.tolist()
    scores_of = _window_sums(counts, last_y, last_x)  # the candidate pixels under each position
    windows = [list(row) for row in scores_of]  # the uncovered ones
    foveas, scores = [], []
    for ty, tx in seeds[order].tolist():
        if limit is not None and len(foveas) >= limit:
            break
        if not uncovered[ty][tx]:
            continue
        y0, x0 = _best_position(windows, ty, tx, last_y, last_x)
        _cover(uncovered, windows, y0, x0, last)
        foveas.append((x0 * TILE, y0 * TILE, FOVEA_TILES * TILE, FOVEA_TILES * TILE))
        scores.append(scores_of[y0][x0])
    if not foveas:
        return Placement(np.zeros((0, 4), np.int64), np.zeros(0, np.int64))
    ranked = np.argsort(-np.asarray(scores), kind="stable")
    return Placement(np.asarray(foveas, np.int64)[ranked], np.asarray(scores, np.int64)[ranked])
