"""The reference of every processing element: OpenCV (scikit-image for reconstruction) or NumPy.

These functions define what the kernels must compute; the op registry
(:mod:`foveacl.ops.registry`) names one per PE, and the validation suite, the op table and the
benchmarks compare against them.  The ``fovea_*`` functions take one fovea (2-D: float32 for gray,
bool for binary) and return one; the others apply them to stacks (N, 128, 128).

The masks come from :mod:`foveacl.machine.dimensions`, the same source the kernels are built
from, never from the code under test.
"""

from __future__ import annotations

from collections.abc import Callable

import cv2
import numpy as np
from skimage.morphology import reconstruction

from foveacl.machine.dimensions import (
    EDGE_MASKS,
    LAPLACIAN,
    RING_COS,
    RING_POINTS,
    RING_SIN,
)

SQUARE = np.ones((3, 3), np.uint8)
CROSS = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
RING = np.array([[1, 1, 1], [1, 0, 1], [1, 1, 1]], np.float32)


def per_fovea(function: Callable[..., np.ndarray], *stacks: np.ndarray) -> np.ndarray:
    """Apply a single-fovea function to each fovea of equally long stacks."""
    return np.stack([function(*foveas) for foveas in zip(*stacks, strict=True)])


# ---- one fovea ---------------------------------------------------------------------------------


def fovea_local_average(f: np.ndarray) -> np.ndarray:
    return cv2.blur(f, (3, 3), borderType=cv2.BORDER_REPLICATE)


def fovea_diffusion(f: np.ndarray, rate: float) -> np.ndarray:
    return f + np.float32(rate) * cv2.filter2D(f, -1, LAPLACIAN, borderType=cv2.BORDER_REPLICATE)


def fovea_edge(f: np.ndarray, orientation: float) -> np.ndarray:
    mask = EDGE_MASKS[int(orientation)]
    return cv2.filter2D(f, -1, mask, borderType=cv2.BORDER_REPLICATE)


def fovea_threshold(f: np.ndarray, level: float | np.ndarray) -> np.ndarray:
    return f > np.float32(level) if np.isscalar(level) else f > level


def fovea_add(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return cv2.add(a, b)


def fovea_sub(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return cv2.subtract(a, b)


def fovea_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return cv2.multiply(a, b)


def fovea_abs(a: np.ndarray) -> np.ndarray:
    return cv2.absdiff(a, 0.0)


def fovea_add_imm(a: np.ndarray, value: float) -> np.ndarray:
    return a + np.float32(value)


def fovea_sub_imm(a: np.ndarray, value: float) -> np.ndarray:
    return a - np.float32(value)


def fovea_mul_imm(a: np.ndarray, value: float) -> np.ndarray:
    return a * np.float32(value)


def _u8(f: np.ndarray) -> np.ndarray:
    return f.view(np.uint8)


def fovea_erode(f: np.ndarray) -> np.ndarray:
    return cv2.erode(_u8(f), SQUARE).view(np.bool_)


def fovea_erode_cross(f: np.ndarray) -> np.ndarray:
    return cv2.erode(_u8(f), CROSS).view(np.bool_)


def fovea_dilate(f: np.ndarray) -> np.ndarray:
    return cv2.dilate(_u8(f), SQUARE).view(np.bool_)


def fovea_dilate_cross(f: np.ndarray) -> np.ndarray:
    return cv2.dilate(_u8(f), CROSS).view(np.bool_)


def fovea_remove_single_pixels(f: np.ndarray) -> np.ndarray:
    neighbours = cv2.filter2D(_u8(f), -1, RING, borderType=cv2.BORDER_CONSTANT)
    return f & (neighbours > 0)


def fovea_reconstruct(marker: np.ndarray, mask: np.ndarray) -> np.ndarray:
    seed, limit = _u8(marker & mask), _u8(mask)
    return reconstruction(seed, limit) > 0


def fovea_and(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return cv2.bitwise_and(_u8(a), _u8(b)).view(np.bool_)


def fovea_or(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return cv2.bitwise_or(_u8(a), _u8(b)).view(np.bool_)


def fovea_xor(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return cv2.bitwise_xor(_u8(a), _u8(b)).view(np.bool_)


def fovea_not(a: np.ndarray) -> np.ndarray:
    return ~a


# ---- stacks ------------------------------------------------------------------------------------


def local_average(x: np.ndarray) -> np.ndarray:
    return per_fovea(fovea_local_average, x)


def laplacian(x: np.ndarray) -> np.ndarray:
    return per_fovea(lambda f: cv2.filter2D(f, -1, LAPLACIAN, borderType=cv2.BORDER_REPLICATE), x)


def diffusion(x: np.ndarray, steps: int = 1, rate: float = 0.25) -> np.ndarray:
    for _ in range(steps):
        x = per_fovea(lambda f, r=rate: fovea_diffusion(f, r), x)
    return x


def edge(x: np.ndarray, orientation: int) -> np.ndarray:
    return per_fovea(lambda f: fovea_edge(f, orientation), x)


def threshold(x: np.ndarray, level: float | np.ndarray) -> np.ndarray:
    return x > level


def erode(x: np.ndarray, cross: bool = False) -> np.ndarray:
    return per_fovea(fovea_erode_cross if cross else fovea_erode, x)


def dilate(x: np.ndarray, cross: bool = False) -> np.ndarray:
    return per_fovea(fovea_dilate_cross if cross else fovea_dilate, x)


def remove_single_pixels(x: np.ndarray) -> np.ndarray:
    return per_fovea(fovea_remove_single_pixels, x)


def reconstruct(marker: np.ndarray, mask: np.ndarray) -> np.ndarray:
    return per_fovea(fovea_reconstruct, marker, mask)


def reconstruction_iterations(marker: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Parallel (dilate, AND mask) steps each fovea needs until the change flag clears.

    That is how many binary ops the FPGA spends on a reconstruction: the steps that change
    something, plus the one that confirms no change.
    """

    def one(seed: np.ndarray, limit: np.ndarray) -> int:
        current, limit8, steps = _u8(seed & limit), _u8(limit), 1
        while True:
            grown = cv2.dilate(current, SQUARE) & limit8
            if np.array_equal(grown, current):
                return steps
            current, steps = grown, steps + 1

    return np.array([one(s, m) for s, m in zip(marker, mask, strict=True)])


def ring_probe(frame: np.ndarray, probes: np.ndarray) -> np.ndarray:
    """The circle statistics of ``kernels/dma/ring_probe.cl``, in the kernel's float32 order."""
    frame = np.asarray(frame).astype(np.float32)

    def pixel(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        column = np.clip(np.floor(u + np.float32(0.5)).astype(int), 0, frame.shape[1] - 1)
        row = np.clip(np.floor(v + np.float32(0.5)).astype(int), 0, frame.shape[0] - 1)
        return frame[row, column]

    result = np.zeros((len(probes), 4), np.float32)
    offsets = np.arange(-1, 2, dtype=np.float32)
    for index, (cx, cy, radius) in enumerate(np.asarray(probes, np.float32)):
        ring = pixel(cx + radius * RING_COS, cy - radius * RING_SIN)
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
