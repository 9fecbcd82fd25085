"""The reference of every op: OpenCV (scikit-image for reconstruction) applied fovea by fovea.

These functions define what the kernels must compute; the validation suite, the ops table and the
benchmarks compare against them.  Inputs are numpy stacks (N, 128, 128): float32 for gray, bool for
binary.
"""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np
from skimage.morphology import reconstruction

from host.gray import EDGE_KERNELS, LAPLACIAN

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
    mask = EDGE_KERNELS[orientation]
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
