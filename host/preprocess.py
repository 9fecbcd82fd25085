"""The full-frame preprocessor (paper sections 4.3, 5.2): frames to candidate pixels and tiles.

Kernels in ``kernels/preproc/``: the 7 x 7 zero-sum contrast enhancement, the edge-density
space-variant threshold with 32 x 32 tile counts, and the FPGA preprocessor's own adaptive
threshold.  Frames of any size are accepted: the device copy has a row pitch and a row count
rounded up to 32 (so 32 x 32 tiles cover it), every kernel applies the replicate border of the
real frame, and padding pixels are never candidates.

Input rule: 2-D uint8 frames are used as they are; 3-channel uint8 frames (BGR, as OpenCV reads
them) are converted with ``cv2.cvtColor(..., COLOR_BGR2GRAY)``; uint16 frames are scaled to 8 bits
by ``(x + 128) // 257`` (round to nearest of x * 255 / 65535).  Anything else is a ``ValueError``.

Still to come (issue 4): fovea placement from the tile counts, the DMA cut-out kernel, the global
adaptation of ``g``, the camera rig, and the ``Preprocessor`` class that joins them.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import pyopencl as cl

from host.device import DeviceContext, default_device
from host.launch import launch

TILE = 32
"""Side of the tiles whose candidates are counted, in pixels."""

ADAPTIVE_BLOCKS = (3, 5, 7)
"""Neighbourhoods the FPGA preprocessor's adaptive threshold offers."""


def _centre_surround() -> np.ndarray:
    kernel = np.zeros((7, 7), np.int16)
    kernel[[0, -1], :] = 3
    kernel[:, [0, -1]] = 3
    kernel[2:5, 2:5] = -8
    return kernel


CENTRE_SURROUND = _centre_surround()
"""The default contrast kernel: +3 on the 24 pixels of the outer ring, -8 on the central 3 x 3,
0 between.  Zero-sum, so flat sky or cloud gives 0; a small dark object on a brighter surround gives
a positive response (at most 72 x 255)."""


def check_frame(frame: object) -> np.ndarray:
    """A camera frame as C-contiguous uint8 (H, W), by the module's input rule.

    Raises
    ------
    ValueError
        Not a numpy array, an empty frame, or a shape or dtype the rule does not cover.
    """
    if not isinstance(frame, np.ndarray):
        raise ValueError(f"frame: expected a numpy array, got {type(frame).__name__}")
    if frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8:
        frame = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
    if frame.ndim != 2:
        raise ValueError(
            f"frame: expected a gray (H, W) or BGR (H, W, 3) frame, got shape {frame.shape}"
        )
    if frame.size == 0:
        raise ValueError(f"frame: empty frame of shape {frame.shape}")
    if frame.dtype == np.uint16:
        frame = ((frame.astype(np.uint32) + 128) // 257).astype(np.uint8)
    if frame.dtype != np.uint8:
        raise ValueError(
            f"frame: expected uint8 (or uint16, or BGR uint8) pixels, got {frame.dtype}"
        )
    return np.ascontiguousarray(frame)


def check_contrast_kernel(kernel: np.ndarray) -> np.ndarray:
    """A 7 x 7 integer zero-sum kernel whose positive and negative parts each sum to <= 128.

    That bound keeps every partial sum of a uint8 frame inside int16.
    """
    kernel = np.asarray(kernel)
    if kernel.shape != (7, 7) or not np.issubdtype(kernel.dtype, np.integer):
        raise ValueError(
            f"kernel: expected a 7 x 7 integer array, got {kernel.dtype} {kernel.shape}"
        )
    if kernel.sum() != 0:
        raise ValueError(f"kernel: must sum to zero, sums to {kernel.sum()}")
    if kernel[kernel > 0].sum() > 128:
        raise ValueError("kernel: its positive coefficients sum to more than 128")
    return kernel.astype(np.int16)


@dataclass
class DeviceFrame:
    """A frame on the device: uint8, ``pitch`` bytes a row, ``rows`` rows (both multiples of 32).

    Frames go up through a padded host copy in one transfer: a rectangular write
    (clEnqueueWriteBufferRect) would leave the padding as it was, which Oclgrind then reports as
    uninitialised wherever a strip of 16 pixels reaches past the frame's last column.
    """

    device: DeviceContext
    buffer: cl.Buffer
    width: int
    height: int
    pitch: int
    rows: int
    staging: np.ndarray

    @classmethod
    def allocate(cls, width: int, height: int, device: DeviceContext | None = None) -> DeviceFrame:
        """A zeroed frame buffer for ``width`` x ``height`` frames, reused frame after frame."""
        device = device or default_device()
        pitch, rows = -(-width // TILE) * TILE, -(-height // TILE) * TILE
        staging = np.zeros((rows, pitch), np.uint8)
        buffer = cl.Buffer(
            device.context, cl.mem_flags.READ_WRITE | cl.mem_flags.COPY_HOST_PTR, hostbuf=staging
        )
        return cls(device, buffer, width, height, pitch, rows, staging)

    def upload(self, frame: np.ndarray) -> None:
        """Copy a checked (H, W) uint8 frame of this size into the buffer."""
        if frame.shape != (self.height, self.width):
            raise ValueError(
                f"frame: expected {self.height} x {self.width} pixels, got {frame.shape}"
            )
        self.staging[: self.height, : self.width] = frame
        cl.enqueue_copy(self.device.queue, self.buffer, self.staging)

    @property
    def bands(self) -> int:
        return self.rows // TILE


@dataclass
class CandidateMask:
    """Candidate pixels of a frame and their count in every 32 x 32 tile.

    Attributes
    ----------
    mask : numpy.ndarray of bool, (H, W)
    tile_counts : numpy.ndarray of uint32, (ceil(H / 32), ceil(W / 32))
    """

    mask: np.ndarray
    tile_counts: np.ndarray


def contrast(
    frame: np.ndarray, kernel: np.ndarray = CENTRE_SURROUND, *, device: DeviceContext | None = None
) -> np.ndarray:
    """Contrast enhancement: the 7 x 7 zero-sum ``kernel`` over the frame, int16 (H, W).

    Equal to ``cv2.filter2D(frame, cv2.CV_16S, kernel, borderType=cv2.BORDER_REPLICATE)``.
    """
    pixels = check_frame(frame)
    target = DeviceFrame.allocate(pixels.shape[1], pixels.shape[0], device)
    target.upload(pixels)
    plane = _contrast_plane(target, check_contrast_kernel(kernel))
    out = np.empty((target.rows, target.pitch), np.int16)
    cl.enqueue_copy(target.device.queue, out, plane)
    target.device.commands_completed()
    return out[: target.height, : target.width]


def _contrast_plane(frame: DeviceFrame, kernel: np.ndarray) -> cl.Buffer:
    device = frame.device
    coefficients = cl.Buffer(
        device.context,
        cl.mem_flags.READ_ONLY | cl.mem_flags.COPY_HOST_PTR,
        hostbuf=np.ascontiguousarray(kernel, np.int16),
    )
    plane = cl.Buffer(device.context, cl.mem_flags.READ_WRITE, 2 * frame.pitch * frame.rows)
    launch(
        device,
        ("preproc/contrast.cl", "preproc_contrast"),
        frame.bands,
        frame.buffer,
        plane,
        coefficients,
        frame.width,
        frame.height,
        frame.pitch,
    )
    return plane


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
        A camera frame (see the module's input rule).
    a : float
        Weight of the edge density: higher raises the threshold at cloud edges.
    g : float
        The global constant, adapted frame by frame to keep the candidate count in a band.
    kernel : numpy.ndarray
        The contrast kernel.
    """
    pixels = check_frame(frame)
    target = DeviceFrame.allocate(pixels.shape[1], pixels.shape[0], device)
    target.upload(pixels)
    plane = _contrast_plane(target, check_contrast_kernel(kernel))
    return _binarised(
        target, ("preproc/candidates.cl", "preproc_candidates"), (), plane, float(a), float(g)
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
    if block not in ADAPTIVE_BLOCKS:
        raise ValueError(f"block: expected one of {ADAPTIVE_BLOCKS}, got {block!r}")
    if not np.isfinite(constant):
        raise ValueError(f"constant: expected a finite number, got {constant}")
    pixels = check_frame(frame)
    target = DeviceFrame.allocate(pixels.shape[1], pixels.shape[0], device)
    target.upload(pixels)
    delta = int(np.floor(constant) if invert else np.ceil(constant))  # as OpenCV rounds it
    return _binarised(
        target,
        ("preproc/adaptive.cl", "preproc_adaptive"),
        (f"-DADAPTIVE_BLOCK={block}",),
        target.buffer,
        delta,
        int(invert),
    )


def _binarised(
    frame: DeviceFrame,
    kernel: tuple[str, str],
    defines: tuple[str, ...],
    source: cl.Buffer,
    *parameters: float | int,
) -> CandidateMask:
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
    cl.enqueue_copy(device.queue, words, mask)
    cl.enqueue_copy(device.queue, tile_counts, counts)
    device.commands_completed()
    bits = np.unpackbits(words.view(np.uint8), axis=1, bitorder="little").astype(bool)
    tiles = (-(-frame.height // TILE), -(-frame.width // TILE))
    return CandidateMask(bits[: frame.height, : frame.width], tile_counts[: tiles[0], : tiles[1]])
