"""The motion rule on the host: how the background around a point moved between an earlier frame
and this one, by block matching, in NumPy.

The same rule, bit for bit, as ``kernels/dma/motion_probe.cl`` (whose header states it): the
CMO baseline uses this one on its host frames, and the validation suite checks the kernel
against it.  No OpenCL here.
"""

from __future__ import annotations

import numpy as np

from foveacl.machine.dimensions import MOTION_PATCH_RADIUS, MOTION_SEARCH

_SIDE = 2 * MOTION_SEARCH + 1
_SHIFTS = (
    np.stack(np.divmod(np.arange(_SIDE * _SIDE), _SIDE)[::-1], axis=1) - MOTION_SEARCH
)  # (sx, sy) in scan order: sy, then sx, each from -S
_OFFSETS = np.arange(-MOTION_PATCH_RADIUS, MOTION_PATCH_RADIUS + 1)
_U, _V = (grid.ravel() for grid in np.meshgrid(_OFFSETS, _OFFSETS))


def background_motion(
    now: np.ndarray, before: np.ndarray, probes: np.ndarray, prior: tuple[int, int] = (0, 0)
) -> np.ndarray:
    """Per probe (x, y, exclusion radius): the background's displacement (dx, dy) from ``before``
    to ``now``, the best match's mean absolute difference per pixel and the mean over every shift.

    Parameters
    ----------
    now, before : numpy.ndarray of uint8, (H, W)
    probes : numpy.ndarray, (P, 3)
    prior : (int, int)
        The displacement expected (the camera's motion): the search is about it.

    Returns
    -------
    numpy.ndarray of float32, (P, 4)
    """
    now, before = np.asarray(now, np.int32), np.asarray(before, np.int32)
    height, width = now.shape
    result = np.zeros((len(probes), 4), np.float32)
    for index, (x, y, excluded) in enumerate(np.asarray(probes, np.float32)):
        cx = int(np.floor(x + np.float32(0.5)))
        cy = int(np.floor(y + np.float32(0.5)))
        keep = (_U * _U + _V * _V).astype(np.float32) > np.float32(excluded) * np.float32(excluded)
        u, v = _U[keep], _V[keep]
        current = now[np.clip(cy + v, 0, height - 1), np.clip(cx + u, 0, width - 1)]
        rows = np.clip(cy + v[None, :] - prior[1] - _SHIFTS[:, 1:2], 0, height - 1)
        columns = np.clip(cx + u[None, :] - prior[0] - _SHIFTS[:, 0:1], 0, width - 1)
        sads = np.abs(current[None, :] - before[rows, columns]).sum(axis=1).astype(np.int64)
        result[index] = _refined(sads, len(u), prior)
    return result


def _refined(sads: np.ndarray, pixels: int, prior: tuple[int, int]) -> tuple[np.float32, ...]:
    """The best shift about ``prior``, refined per axis by the parabola through its neighbours,
    and the SADs per pixel, in the kernel's float32 order."""
    best = int(np.argmin(sads))  # the first of the smallest, in scan order
    bx, by = best % _SIDE, best // _SIDE
    dx = np.float32(prior[0] + bx - MOTION_SEARCH)
    dy = np.float32(prior[1] + by - MOTION_SEARCH)
    if 0 < bx < _SIDE - 1:
        dx = np.float32(dx + _vertex(sads[best - 1], sads[best], sads[best + 1]))
    if 0 < by < _SIDE - 1:
        dy = np.float32(dy + _vertex(sads[best - _SIDE], sads[best], sads[best + _SIDE]))
    count = np.float32(max(pixels, 1))
    mean = np.float32(sads.sum()) / np.float32(count * np.float32(_SIDE * _SIDE))
    return dx, dy, np.float32(sads[best]) / count, mean


def _vertex(a: int, b: int, c: int) -> np.float32:
    """The parabola's vertex offset, as ``motion_vertex`` in the kernel computes it."""
    a, b, c = np.float32(a), np.float32(b), np.float32(c)
    denominator = np.float32(np.float32(a - np.float32(2) * b) + c)
    if denominator <= 0:
        return np.float32(0)
    return np.float32(np.float32(np.float32(0.5) * np.float32(a - c)) / denominator)
