"""Labelling of the fovea program's objects: every fovea's 8-connected components in one call.

The soft core's step 3 (:mod:`foveacl.detect.fovea`): each fovea's binary result is labelled on
its own, as the MicroBlaze reads one fovea's objects at a time.  :func:`label_foveas` gives what
``cv2.connectedComponentsWithStats`` gives fovea by fovea (statistics, centroids and label order,
exactly) from one call of ``cv2.connectedComponents`` on a stack of only the rows that hold
object pixels, and the statistics in NumPy from the object pixels alone.

Why: the fovea program leaves a few thousand object pixels in 24 to 36 foveas of 16,384 pixels
each, on about four rows in ten.  OpenCV's labelling with statistics updates the background's
statistics at every pixel, about 8 ns a pixel (130 us a fovea); labels alone cost a fifth of
that.  On the 12 mosaic frames of ``bench/test_pipeline_bench.py`` (one run, 2 cores), the
labelling stage took 3.3 ms a frame when every busy fovea was stacked whole and labelled with
statistics, and 1.2 ms as it is now.
"""

from __future__ import annotations

from typing import NamedTuple

import cv2
import numpy as np

from foveacl.errors import InputValueError

GAP_ROWS = 1
"""Black rows at least between two runs of busy rows in the stack: one keeps 8-connected objects
apart."""


class StackRuns(NamedTuple):
    """The runs of busy rows of foveas, and where each goes in the labelling's stack.

    Attributes
    ----------
    first : numpy.ndarray of intp
        Each run's first row, counted over the foveas (fovea index x rows + row).
    shift : numpy.ndarray of int64
        Per run: its first row in the stack minus its row in its fovea.
    of_row : numpy.ndarray of intp
        Per row of the foveas: the run it is in (the last run before it, for an empty row).
    of_stack_row : numpy.ndarray of intp
        Per row of the stack: the run it holds (the last run above it, for a black row).
    """

    first: np.ndarray
    shift: np.ndarray
    of_row: np.ndarray
    of_stack_row: np.ndarray


def stack_runs(busy: np.ndarray, rows: int) -> StackRuns:
    """Where the runs of ``busy`` rows go in the labelling's stack.

    Each run starts on a stack row of the same parity as its first row in its fovea (OpenCV's
    labelling scans 2 x 2 blocks, so every object keeps its blocks and the objects their order),
    at least ``GAP_ROWS`` black rows after the run above it.

    Parameters
    ----------
    busy : numpy.ndarray of bool, (N * rows,)
        Per row of N foveas of ``rows`` rows, fovea by fovea: whether it holds an object pixel.
    rows : int
        Rows of a fovea.
    """
    fovea_row = np.arange(len(busy)) % rows
    continued = np.concatenate(([False], busy[:-1])) & (fovea_row > 0)
    continues = np.concatenate((busy[1:], [False])) & (fovea_row < rows - 1)
    starts = busy & ~continued
    first = np.flatnonzero(starts)
    length = np.flatnonzero(busy & ~continues) + 1 - first
    parity = first % rows % 2
    # each run's slot in the stack: a row to keep its parity, its rows, the black rows after
    # them, to an even count so that the next slot starts on an even row
    slot = parity + length + GAP_ROWS
    slot += slot % 2
    top = np.concatenate(([0], np.cumsum(slot)[:-1])) + parity
    return StackRuns(
        first=first,
        shift=top - first % rows,
        of_row=np.cumsum(starts) - 1,
        of_stack_row=np.repeat(np.arange(len(slot)), slot),
    )


def label_foveas(objects: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 8-connected objects of every fovea, as one call of
    ``cv2.connectedComponentsWithStats`` a fovea gives them.

    Parameters
    ----------
    objects : numpy.ndarray, (N, H, W), bool or uint8
        The foveas' binary results; nonzero is an object pixel.

    Returns
    -------
    stats : numpy.ndarray of int32, (K, 5)
        Per object: x, y, width, height and area, in its fovea's pixels.
    centroids : numpy.ndarray of float64, (K, 2)
        Per object: its centroid (x, y) in its fovea's pixels (the sums of its columns and rows
        over its area, as OpenCV divides them).
    fovea : numpy.ndarray of intp, (K,)
        Per object: the index of its fovea.  Objects come fovea by fovea, each fovea's in
        OpenCV's label order.

    Raises
    ------
    ValueError
        ``objects`` not three-dimensional.
    """
    objects = np.asarray(objects)
    if objects.ndim != 3:
        raise InputValueError(f"objects: expected shape (N, H, W), got {objects.shape}")
    _foveas, rows, columns = objects.shape
    rows_of = objects.astype(bool, copy=False).reshape(-1, columns)  # fovea by fovea
    busy = rows_of.any(axis=1)
    if not busy.any():
        return np.zeros((0, 5), np.int32), np.zeros((0, 2)), np.zeros(0, np.intp)
    runs = stack_runs(busy, rows)
    busy_rows = np.flatnonzero(busy)
    stack = np.zeros((len(runs.of_stack_row), columns), bool)
    stack[runs.shift[runs.of_row[busy_rows]] + busy_rows % rows] = rows_of[busy_rows]
    count, labels = cv2.connectedComponents(stack.view(np.uint8), connectivity=8, ltype=cv2.CV_32S)
    pixels = np.flatnonzero(stack)  # on bool, a tenth of np.nonzero's time on the 2-D stack
    stack_y, x = np.divmod(pixels, columns)
    run = runs.of_stack_row[stack_y]
    label = labels.ravel()[pixels] - 1
    stats, centroids, pixel = _statistics(label, count - 1, x, stack_y - runs.shift[run])
    return stats, centroids, runs.first[run[pixel]] // rows


def _statistics(
    label: np.ndarray, count: int, x: np.ndarray, y: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """OpenCV's statistics and centroids of ``count`` labels from their pixels.

    Parameters
    ----------
    label : numpy.ndarray of int, (P,)
        Each object pixel's label, 0 .. count - 1, every one present.
    count : int
    x, y : numpy.ndarray of int, (P,)
        Each object pixel's column and row.

    Returns
    -------
    stats : numpy.ndarray of int32, (count, 5)
        x, y, width, height and area.
    centroids : numpy.ndarray of float64, (count, 2)
        The sums of the columns and of the rows, exact in float64, over the area: OpenCV's
        division.
    pixel : numpy.ndarray of intp, (count,)
        The index of one pixel of each label.
    """
    order = np.argsort(label, kind="stable")
    area = np.bincount(label, minlength=count)
    starts = np.concatenate(([0], np.cumsum(area)[:-1]))
    xs, ys = x[order], y[order]
    left, top = np.minimum.reduceat(xs, starts), np.minimum.reduceat(ys, starts)
    right, bottom = np.maximum.reduceat(xs, starts), np.maximum.reduceat(ys, starts)
    stats = np.column_stack([left, top, right - left + 1, bottom - top + 1, area]).astype(np.int32)
    sums = np.column_stack([np.bincount(label, x, count), np.bincount(label, y, count)])
    return stats, sums / area[:, None], order[starts]
