"""The reference of every op: OpenCV (scikit-image for reconstruction) applied fovea by fovea.

These functions define what the kernels must compute; the validation suite, the ops table and the
benchmarks compare against them.  Inputs are numpy stacks (N, 128, 128): float32 for gray, bool for
binary.
"""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np
from foveacl.machine.dimensions import EDGE_MASKS, LAPLACIAN, RING_COS, RING_POINTS, RING_SIN
from skimage.morphology import reconstruction

SQUARE = np.ones((3, 3), np.uint8)
CROSS = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
RING = np.array([[1, 1, 1], [1, 0, 1], [1, 1, 1]], np.float32)


def per_fovea(function: Callable[..., np.ndarray], *stacks: np.ndarray) -> np.ndarray:
    """Apply a single-fovea function to each fovea of equally long stacks."""
    return np.stack([function(*foveas) for foveas in zip(*stacks, strict=True)])


def local_average(x: np.ndarray) -> np.ndarray:
    return per_fovea(lambda f: cv2.blur(f, (3, 3), borderType=cv2.BORDER_REPLICATE), x)


def laplacian(x: np.ndarray) -> np.ndarray:
    return per_fovea(lambda f: cv2.filter2D(f, -1, LAPLACIAN, borderType=cv2.BORDER_REPLICATE), x)


def diffusion(x: np.ndarray, steps: int = 1, rate: float = 0.25) -> np.ndarray:
    for _ in range(steps):
        x = x + np.float32(rate) * laplacian(x)
    return x


def edge(x: np.ndarray, orientation: int) -> np.ndarray:
    mask = EDGE_MASKS[orientation]
    return per_fovea(lambda f: cv2.filter2D(f, -1, mask, borderType=cv2.BORDER_REPLICATE), x)


def threshold(x: np.ndarray, level: float | np.ndarray) -> np.ndarray:
    return x > level


def erode(x: np.ndarray, cross: bool = False) -> np.ndarray:
    element = CROSS if cross else SQUARE
    return per_fovea(lambda f: cv2.erode(f.view(np.uint8), element), x).view(np.bool_)


def dilate(x: np.ndarray, cross: bool = False) -> np.ndarray:
    element = CROSS if cross else SQUARE
    return per_fovea(lambda f: cv2.dilate(f.view(np.uint8), element), x).view(np.bool_)


def remove_single_pixels(x: np.ndarray) -> np.ndarray:
    def one(f: np.ndarray) -> np.ndarray:
        neighbours = cv2.filter2D(f.astype(np.float32), -1, RING, borderType=cv2.BORDER_CONSTANT)
        return f & (neighbours > 0)

    return per_fovea(one, x)


def reconstruct(marker: np.ndarray, mask: np.ndarray) -> np.ndarray:
    def one(seed: np.ndarray, limit: np.ndarray) -> np.ndarray:
        return reconstruction((seed & limit).astype(np.uint8), limit.astype(np.uint8)) > 0

    return per_fovea(one, marker, mask)


def reconstruction_iterations(marker: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Parallel (dilate, AND mask) steps each fovea needs until the change flag clears.

    That is how many binary ops the FPGA spends on a reconstruction: the steps that change
    something, plus the one that confirms no change.
    """

    def one(seed: np.ndarray, limit: np.ndarray) -> int:
        current, limit8, steps = (seed & limit).view(np.uint8), limit.view(np.uint8), 1
        while True:
            grown = cv2.dilate(current, SQUARE) & limit8
            if np.array_equal(grown, current):
                return steps
            current, steps = grown, steps + 1

    return np.array([one(s, m) for s, m in zip(marker, mask, strict=True)])


def ring_probe(frame: np.ndarray, probes: np.ndarray) -> np.ndarray:
    """The circle statistics of ``kernels/dma/ring_probe.cl``, in the kernel's float32 order."""
    cos, sin = RING_COS, RING_SIN
    frame = np.asarray(frame).astype(np.float32)

    def pixel(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        column = np.clip(np.floor(u + np.float32(0.5)).astype(int), 0, frame.shape[1] - 1)
        row = np.clip(np.floor(v + np.float32(0.5)).astype(int), 0, frame.shape[0] - 1)
        return frame[row, column]

    result = np.zeros((len(probes), 4), np.float32)
    offsets = np.arange(-1, 2, dtype=np.float32)
    for index, (cx, cy, radius) in enumerate(np.asarray(probes, np.float32)):
        ring = pixel(cx + radius * cos, cy - radius * sin)
        total = np.float32(0)
        for value in ring:  # sequential float32 sums, as the kernel adds
            total = np.float32(total + value)
        mean = np.float32(total / np.float32(RING_POINTS))
        squares = np.float32(0)
        for value in ring:
            deviation = np.float32(value - mean)
            squares = np.float32(squares + np.float32(deviation * deviation))
        centre = pixel(cx + offsets[None, :], cy + offsets[:, None])
        deviation = np.sqrt(squares / np.float32(RING_POINTS))
        result[index] = (mean, deviation, centre.min(), centre.max())
    return result
