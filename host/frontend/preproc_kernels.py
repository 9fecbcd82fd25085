"""Host side of the full-frame preprocessor kernels (paper sections 4.3, 5.2, ``kernels/preproc/``).

The 7 x 7 zero-sum contrast enhancement (``contrast.cl``), the edge-density space-variant
threshold with 32 x 32 tile counts (``candidates.cl``), and the FPGA preprocessor's own adaptive
threshold (``adaptive.cl``).  Each takes a camera frame (see :mod:`foveacl.frontend.frame_input`)
or, for the ``*_candidates`` functions, a frame already in the frame memory
(:class:`~foveacl.frontend.frame_memory.DeviceFrame`).  Frames of any size are accepted: every
kernel applies the replicate border of the real frame, and padding pixels are never candidates.
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from foveacl.errors import InputValueError
from foveacl.frontend.frame_memory import CandidateMask, DeviceFrame
from foveacl.machine.dimensions import CENTRE_SURROUND, TILE, contrast_define
from foveacl.runtime.device import DeviceContext
from foveacl.runtime.launch import KernelName, launch

ADAPTIVE_BLOCKS = (3, 5, 7)
"""Neighbourhoods the FPGA preprocessor's adaptive threshold offers."""


def check_contrast_kernel(kernel: np.ndarray) -> np.ndarray:
    """A 7 x 7 integer zero-sum kernel whose positive and negative parts each sum to <= 128.

    That bound keeps every partial sum of a uint8 frame inside int16.

    Returns
    -------
    numpy.ndarray of int16, (7, 7)

    Raises
    ------
    ValueError
        Another shape, a non-integer dtype, a non-zero sum or positive coefficients above 128.
    """
    kernel = np.asarray(kernel)
    if kernel.shape != (7, 7) or not np.issubdtype(kernel.dtype, np.integer):
        raise InputValueError(
            f"kernel: expected a 7 x 7 integer array, got {kernel.dtype} {kernel.shape}"
        )
    if kernel.sum() != 0:
        raise InputValueError(f"kernel: must sum to zero, sums to {kernel.sum()}")
    if kernel[kernel > 0].sum() > 128:
        raise InputValueError("kernel: its positive coefficients sum to more than 128")
    return kernel.astype(np.int16)


def check_adaptive(block: int, constant: float) -> None:
    """Reject an adaptive-threshold neighbourhood or constant the FPGA does not offer."""
    if block not in ADAPTIVE_BLOCKS:
        raise InputValueError(f"block: expected one of {ADAPTIVE_BLOCKS}, got {block!r}")
    if not np.isfinite(constant):
        raise InputValueError(f"constant: expected a finite number, got {constant}")


def contrast(
    frame: np.ndarray, kernel: np.ndarray = CENTRE_SURROUND, *, device: DeviceContext | None = None
) -> np.ndarray:
    """Contrast enhancement: the 7 x 7 zero-sum ``kernel`` over the frame, int16 (H, W).

    Equal to ``cv2.filter2D(frame, cv2.CV_16S, kernel, borderType=cv2.BORDER_REPLICATE)``.
    """
    target = DeviceFrame.of(frame, device)
    plane = _contrast_plane(target, check_contrast_kernel(kernel))
    out = np.empty((target.rows, target.pitch), np.int16)
    with target.device.blocking_transfer():
        cl.enqueue_copy(target.device.queue, out, plane)
    return out[: target.height, : target.width]


def candidates(
    frame: np.ndarray,
    a: float,
    g: float,
    kernel: np.ndarray = CENTRE_SURROUND,
    *,
    device: DeviceContext | None = None,
) -> CandidateMask:
    """Space-variant threshold of the contrast: ``C > a * mean7x7(|C|) + g``, with tile counts.

    Parameters
    ----------
    frame : numpy.ndarray
        A camera frame (see :func:`~foveacl.frontend.frame_input.check_frame`).
    a : float
        Weight of the edge density: higher raises the threshold at cloud edges.
    g : float
        The global constant, adapted frame by frame to keep the candidate count in a band.
    kernel : numpy.ndarray
        The contrast kernel.
    """
    return density_candidates(DeviceFrame.of(frame, device), check_contrast_kernel(kernel), a, g)


def density_candidates(frame: DeviceFrame, kernel: np.ndarray, a: float, g: float) -> CandidateMask:
    """:func:`candidates` of a frame already on the device, with a checked kernel."""
    plane = _contrast_plane(frame, kernel)
    return _candidate_mask(
        frame, ("preproc/candidates.cl", "preproc_candidates"), (), plane, float(a), float(g)
    )


def adaptive_threshold(
    frame: np.ndarray,
    block: int = 7,
    constant: float = 0.0,
    *,
    invert: bool = False,
    device: DeviceContext | None = None,
) -> CandidateMask:
    """The FPGA preprocessor's adaptive threshold, with tile counts.

    Equal to ``cv2.adaptiveThreshold(frame, 1, cv2.ADAPTIVE_THRESH_MEAN_C, THRESH_BINARY (or
    THRESH_BINARY_INV with invert), block, constant)``.

    Parameters
    ----------
    block : {3, 5, 7}
        Side of the local mean's neighbourhood.
    constant : float
        Subtracted from the mean (OpenCV's ``C``, rounded as OpenCV does: up for THRESH_BINARY,
        down for THRESH_BINARY_INV).
    invert : bool
        Candidates are the pixels at or below mean - constant (dark objects).
    """
    check_adaptive(block, constant)
    return adaptive_candidates(DeviceFrame.of(frame, device), block, constant, invert)


def adaptive_candidates(
    frame: DeviceFrame, block: int, constant: float, invert: bool
) -> CandidateMask:
    """:func:`adaptive_threshold` of a frame already on the device, with checked parameters."""
    delta = int(np.floor(constant) if invert else np.ceil(constant))  # as OpenCV rounds it
    return _candidate_mask(
        frame,
        ("preproc/adaptive.cl", "preproc_adaptive"),
        (f"-DADAPTIVE_BLOCK={block}",),
        frame.buffer,
        delta,
        int(invert),
    )


def _contrast_plane(frame: DeviceFrame, kernel: np.ndarray) -> cl.Buffer:
    """Run the contrast kernel, built for ``kernel``'s coefficients, into a new int16 plane."""
    device = frame.device
    plane = cl.Buffer(device.context, cl.mem_flags.READ_WRITE, 2 * frame.pitch * frame.rows)
    launch(
        device,
        ("preproc/contrast.cl", "preproc_contrast"),
        frame.bands,
        frame.buffer,
        plane,
        frame.width,
        frame.height,
        frame.pitch,
        defines=(contrast_define(kernel),),
    )
    return plane


def _candidate_mask(
    frame: DeviceFrame,
    kernel: KernelName,
    defines: tuple[str, ...],
    source: cl.Buffer,
    *parameters: float | int,
) -> CandidateMask:
    """Run a thresholding kernel over ``source`` (one band a work-group) and read back its mask.

    The kernel takes ``(source, mask, tile_counts, *parameters, width, height, pitch)`` and
    writes the packed candidate bits and the 32 x 32 tile counts of the padded frame; the counts
    come back cut to the real frame's tiles.
    """
    device = frame.device
    strips, tiles_x = frame.pitch // 16, frame.pitch // TILE
    mask = cl.Buffer(device.context, cl.mem_flags.READ_WRITE, 2 * strips * frame.rows)
    counts = cl.Buffer(device.context, cl.mem_flags.READ_WRITE, 4 * tiles_x * frame.bands)
    launch(
        device,
        kernel,
        frame.bands,
        source,
        mask,
        counts,
        *parameters,
        frame.width,
        frame.height,
        frame.pitch,
        defines=defines,
    )
    words = np.empty((frame.rows, strips), np.uint16)
    tile_counts = np.empty((frame.bands, tiles_x), np.uint32)
    with device.blocking_transfer():
        cl.enqueue_copy(device.queue, words, mask)
        cl.enqueue_copy(device.queue, tile_counts, counts)
    tiles = (-(-frame.height // TILE), -(-frame.width // TILE))
    return CandidateMask(words, frame.width, frame.height, tile_counts[: tiles[0], : tiles[1]])
