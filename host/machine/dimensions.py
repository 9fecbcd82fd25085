"""The dimensions and fixed coefficients that the Python side and the kernels share: one source.

Every kernel is built with :func:`kernel_defines`, so no ``.cl`` or ``.h`` file writes one of these
numbers itself (``validation/test_kernel_sources.py`` checks that); a kernel built without them
stops at an ``#error`` that says so.

=====================  =====================================  ====================================
Python name            kernel macro                           what it is
=====================  =====================================  ====================================
``FOVEA``              ``FOVEA_SIZE``                         side of a fovea, the FPGA's 128 x 128
                                                              BRAM window
``TILE``               ``FCL_TILE``                           side of the preprocessor's counted
                                                              tiles; the DMA's 32-pixel alignment
``GRAY_SLOTS``         ``FCL_GRAY_SLOTS``                     gray fovea memories per fovea context
``BINARY_SLOTS``       ``FCL_BINARY_SLOTS``                   binary fovea memories per context
``RING_POINTS``        ``FCL_RING_POINTS``, ``FCL_RING_COS``  pixels on the cloud-edge circle, and
                                                              the cosines that place them
``MOTION_PATCH_RADIUS`` ``FCL_MOTION_PATCH_RADIUS``            the background square of the motion
``MOTION_SEARCH``      ``FCL_MOTION_SEARCH``                  probe, and its search range
``EDGE_MASKS``         ``FCL_EDGE_MASKS``                     the Sobel compass masks of gray.edge
``CENTRE_SURROUND``    ``FCL_CONTRAST_K`` (contrast.cl only)  the preprocessor's default 7 x 7
                                                              contrast mask
``POLARITIES``         ``FCL_BOTH_POLARITIES`` (contrast.cl)  what the preprocessor's threshold
                                                              finds: dark objects, or either sign
=====================  =====================================  ====================================
"""

from __future__ import annotations

import numpy as np

FOVEA = 128
"""Side of a fovea in pixels (the FPGA's 128 x 128 BRAM window)."""

TILE = 32
"""Side of the tiles whose candidate pixels the preprocessor counts, and the alignment of a fovea's
top-left corner (paper section 5.3: "must fall on a 32 pixel boundary")."""

FOVEA_TILES = FOVEA // TILE
"""A fovea spans this many tiles each way."""

GRAY_SLOTS = 4
"""Gray fovea memories of the paper's FPGA (section 6: "foveas can be stored in four on-chip
memories")."""

BINARY_SLOTS = 16
"""Binary fovea memories of the paper's FPGA (section 6: "four BRAM units ... 16 binary foveas")."""

RING_POINTS = 32
"""Pixels on the circle of the cloud-edge test (paper section 4.3)."""

RING_ANGLES = 2 * np.pi * np.arange(RING_POINTS) / RING_POINTS
RING_COS = np.cos(RING_ANGLES).astype(np.float32)
"""cos of circle point k; its sine is ``RING_COS[(k + 3 * RING_POINTS // 4) % RING_POINTS]``."""
RING_SIN = np.sin(RING_ANGLES).astype(np.float32)

MOTION_PATCH_RADIUS = 8
"""Half side of the square of background pixels the motion probe matches: 17 x 17 pixels."""

MOTION_SEARCH = 4
"""Largest background displacement per axis, pixels, that the motion probe searches for."""

EDGE_ORIENTATIONS = (0, 45, 90, 135)
"""Orientations of the edge PE, in degrees: the immediate of ``gray.edge`` everywhere."""

EDGE_MASKS = {
    0: np.array([[-1, 0, 1], [-2, 0, 2], [-1, 0, 1]], np.float32),
    45: np.array([[0, 1, 2], [-1, 0, 1], [-2, -1, 0]], np.float32),
    90: np.array([[1, 2, 1], [0, 0, 0], [-1, -2, -1]], np.float32),
    135: np.array([[2, 1, 0], [1, 0, -1], [0, -1, -2]], np.float32),
}
"""The Sobel compass masks of the edge PE, correlated with the image (as ``cv2.filter2D``).

Orientation theta is the direction of the intensity gradient that gives a positive response,
counter-clockwise from +x with y pointing up in the picture (row 0 is the top row)."""

LAPLACIAN = np.array([[0, 1, 0], [1, -4, 1], [0, 1, 0]], np.float32)
"""The 4-neighbour Laplacian of the diffusion PE (its taps are the kernel's own arithmetic)."""


def _centre_surround() -> np.ndarray:
    kernel = np.zeros((7, 7), np.int16)
    kernel[[0, -1], :] = 3
    kernel[:, [0, -1]] = 3
    kernel[2:5, 2:5] = -8
    return kernel


CENTRE_SURROUND = _centre_surround()
"""The default contrast mask of the preprocessor: +3 on the 24 pixels of the outer ring, -8 on the
central 3 x 3, 0 between.  Zero-sum, so flat sky or cloud gives 0; a small dark object on a
brighter surround gives a positive response (at most 72 x 255)."""

POLARITIES = ("dark", "both")
"""What the preprocessor's density threshold finds: dark objects (``C > T``, the paper's), or
objects of either polarity (``|C| > T``: sunlit aircraft too; ``FCL_BOTH_POLARITIES=1``)."""


def c_float(value: float) -> str:
    """``value`` as an OpenCL C float literal that parses back to the same float32 (the shortest
    decimal that does, no spaces)."""
    return np.format_float_positional(np.float32(value), unique=True, trim="0") + "f"


def c_list(values: np.ndarray, literal=str) -> str:
    """Comma-separated C literals, no spaces (a build option is one word)."""
    return ",".join(literal(v) for v in np.asarray(values).ravel().tolist())


def contrast_define(kernel: np.ndarray) -> str:
    """The build option that compiles a 7 x 7 contrast mask into ``preproc/contrast.cl``."""
    return f"-DFCL_CONTRAST_K={c_list(np.asarray(kernel, np.int16))}"


def kernel_defines() -> tuple[str, ...]:
    """The build options every kernel gets: each shared dimension and coefficient table.

    The contrast mask is not among them: the preprocessor compiles the mask it is given into its
    contrast kernel (:func:`contrast_define`; the default is :data:`CENTRE_SURROUND`)."""
    edge_masks = np.stack([EDGE_MASKS[o] for o in EDGE_ORIENTATIONS])
    return (
        f"-DFOVEA_SIZE={FOVEA}",
        f"-DFCL_TILE={TILE}",
        f"-DFCL_GRAY_SLOTS={GRAY_SLOTS}",
        f"-DFCL_BINARY_SLOTS={BINARY_SLOTS}",
        f"-DFCL_RING_POINTS={RING_POINTS}",
        f"-DFCL_RING_COS={c_list(RING_COS, c_float)}",
        f"-DFCL_MOTION_PATCH_RADIUS={MOTION_PATCH_RADIUS}",
        f"-DFCL_MOTION_SEARCH={MOTION_SEARCH}",
        f"-DFCL_EDGE_ORIENTATIONS={len(EDGE_ORIENTATIONS)}",
        f"-DFCL_EDGE_STEP_DEGREES={c_float(EDGE_ORIENTATIONS[1] - EDGE_ORIENTATIONS[0])}",
        f"-DFCL_EDGE_MASKS={c_list(edge_masks, c_float)}",
    )
