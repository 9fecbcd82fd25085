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


def window_sums(values: np.ndarray, y0: int, x0: int, rows: int, columns: int) -> np.ndarray:
    """Sums of the 4 x 4-tile windows whose top-left corners are (y0 .. y0+rows-1, x0 ..);
    tiles past the edge of ``values`` count zero.  From the block's integral image: four
    lookups a window, exact in int64."""
    block = values[y0 : y0 + rows + FOVEA_TILES - 1, x0 : x0 + columns + FOVEA_TILES - 1]
    integral = np.zeros((rows + FOVEA_TILES, columns + FOVEA_TILES), np.int64)
    integral[1 : block.shape[0] + 1, 1 : block.shape[1] + 1] = block.cumsum(0).cumsum(1)
    integral[block.shape[0] + 1 :, 1:] = integral[block.shape[0], 1:]
    integral[:, block.shape[1] + 1 :] = integral[:, block.shape[1], None]
    f = FOVEA_TILES
    return integral[f:, f:] - integral[:-f, f:] - integral[f:, :-f] + integral[:-f, :-f]


def place_foveas(
    tile_counts: np.ndarray, min_count: int = 1, limit: int | None = None
) -> Placement:
    """Cover every candidate tile of ``tile_counts`` with foveas (see the module docstring).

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
    uncovered = counts.copy()
    seeds = np.argwhere(counts > 0)
    order = np.lexsort((seeds[:, 1], seeds[:, 0], -counts[seeds[:, 0], seeds[:, 1]]))
    foveas, scores = [], []
    for ty, tx in seeds[order]:
        if limit is not None and len(foveas) >= limit:
            break
        if not uncovered[ty, tx]:
            continue
        # the fovea positions containing the seed, and what each would cover
        ys = np.arange(min(max(ty - FOVEA_TILES + 1, 0), last_y), min(ty, last_y) + 1)
        xs = np.arange(min(max(tx - FOVEA_TILES + 1, 0), last_x), min(tx, last_x) + 1)
        gained = window_sums(uncovered, ys[0], xs[0], len(ys), len(xs))
        offset = np.abs(ys[:, None] + 1.5 - ty) + np.abs(xs[None, :] + 1.5 - tx)  # halves
        key = gained * 64 - (offset * 2).astype(np.int64)  # most gained, then most central
        row, column = np.unravel_index(np.argmax(key), key.shape)  # first best: top, left
        y0, x0 = int(ys[row]), int(xs[column])
        uncovered[y0 : y0 + FOVEA_TILES, x0 : x0 + FOVEA_TILES] = 0
        foveas.append((x0 * TILE, y0 * TILE, FOVEA_TILES * TILE, FOVEA_TILES * TILE))
        scores.append(int(counts[y0 : y0 + FOVEA_TILES, x0 : x0 + FOVEA_TILES].sum()))
    if not foveas:
        return Placement(np.zeros((0, 4), np.int64), np.zeros(0, np.int64))
    ranked = np.argsort(-np.asarray(scores), kind="stable")
    return Placement(np.asarray(foveas, np.int64)[ranked], np.asarray(scores, np.int64)[ranked])
