"""Labelling of the fovea program's objects: every fovea's 8-connected components in one call.

The soft core's step 3 (:mod:`foveacl.detect.fovea`): each fovea's binary result is labelled on
its own, as the MicroBlaze reads one fovea's objects at a time.  :func:`label_foveas` labels every
fovea that holds an object in one call on a stack of them, two black rows apart, which gives each
fovea's labels, statistics and centroids exactly, and lets OpenCV spread one large image over its
threads.  The gain is small: OpenCV's labelling with statistics costs about 8 ns a pixel (130 us
a fovea), in one call or many.  On 45 foveas with objects: 3.9 ms stacked against 4.2 ms one call
a fovea on 2 threads, 6.2 ms against 6.0 ms on one.  Labelling only the pixels near objects is
what would cut it.
"""

from __future__ import annotations

import cv2
import numpy as np

from foveacl.errors import InputValueError

GAP_ROWS = 2
"""Black rows between stacked foveas: one keeps 8-connected objects apart; two keep every fovea
on an even row, as alone, since OpenCV's labelling scans 2 x 2 blocks."""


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
        Per object: its centroid (x, y) in its fovea's pixels.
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
    busy = np.flatnonzero(objects.any(axis=(1, 2)))
    if not len(busy):
        return np.zeros((0, 5), np.int32), np.zeros((0, 2)), np.zeros(0, np.intp)
    rows, columns = objects.shape[1:]
    pitch = rows + GAP_ROWS
    stack = np.zeros((len(busy), pitch, columns), np.uint8)
    stack[:, :rows] = objects[busy] != 0
    _count, _labels, stats, centroids = cv2.connectedComponentsWithStats(
        stack.reshape(-1, columns), connectivity=8
    )
    stats, centroids = stats[1:], centroids[1:]  # label 0 is the background
    top = stats[:, 1] // pitch * pitch
    area = stats[:, 4]
    # each object's sum of rows as the stack has it, less its fovea's rows above: exact integers
    centroids[:, 1] = (np.rint(centroids[:, 1] * area) - top * area) / area
    stats[:, 1] -= top
    return stats, centroids, busy[top // pitch]
