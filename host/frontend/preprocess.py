"""The full-frame preprocessor (paper sections 4.3, 5.2): frames to candidate pixels and tiles.

Kernels in ``kernels/preproc/``: the 7 x 7 zero-sum contrast enhancement, the edge-density
space-variant threshold with 32 x 32 tile counts, and the FPGA preprocessor's own adaptive
threshold.  Frames of any size are accepted: the device copy has a row pitch and a row count
rounded up to 32 (so 32 x 32 tiles cover it), every kernel applies the replicate border of the
real frame, and padding pixels are never candidates.

Input rule (:func:`foveacl.frontend.frame.check_frame`): 2-D uint8 frames are used as they are;
3-channel uint8 frames (BGR, as OpenCV reads them) are converted with ``cv2.cvtColor(...,
COLOR_BGR2GRAY)``; uint16 frames are scaled to 8 bits by ``(x + 128) // 257`` (round to nearest of
x * 255 / 65535).  Anything else is a ``ValueError``.

Frame after frame, :class:`Preprocessor` joins them: contrast, density threshold (or the
adaptive threshold), tile counts, fovea placement (:mod:`foveacl.frontend.placement`), the fovea DMA
(``kernels/dma/cutout.cl``) and the global adaptation of ``g`` (:mod:`foveacl.frontend.adaptation`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyopencl as cl
from foveacl.errors import InputValueError
from foveacl.frontend.adaptation import GlobalAdaptation
from foveacl.frontend.frame import check_frame
from foveacl.frontend.placement import Placement, place_foveas
from foveacl.machine.dimensions import CENTRE_SURROUND, TILE, contrast_define
from foveacl.runtime.batch import GrayBatch
from foveacl.runtime.device import DeviceContext, default_device
from foveacl.runtime.launch import launch

ADAPTIVE_BLOCKS = (3, 5, 7)
"""Neighbourhoods the FPGA preprocessor's adaptive threshold offers."""


def check_contrast_kernel(kernel: np.ndarray) -> np.ndarray:
    """A 7 x 7 integer zero-sum kernel whose positive and negative parts each sum to <= 128.

    That bound keeps every partial sum of a uint8 frame inside int16.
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

    @classmethod
    def of(cls, frame: object, device: DeviceContext | None = None) -> DeviceFrame:
        """Check ``frame`` (the module's input rule) and put it on the device."""
        pixels = check_frame(frame)
        target = cls.allocate(pixels.shape[1], pixels.shape[0], device)
        target.upload(pixels)
        return target

    def upload(self, frame: np.ndarray) -> None:
        """Copy a checked (H, W) uint8 frame of this size into the buffer."""
        if frame.shape != (self.height, self.width):
            raise InputValueError(
                f"frame: expected {self.height} x {self.width} pixels, got {frame.shape}"
            )
        self.staging[: self.height, : self.width] = frame
        cl.enqueue_copy(self.device.queue, self.buffer, self.staging)

    @property
    def bands(self) -> int:
        return self.rows // TILE


@dataclass
class CandidateMask:
    """Candidate pixels of a frame, packed as the kernels write them, and their tile counts.

    Attributes
    ----------
    words : numpy.ndarray of uint16, (rows, pitch / 16)
        Bit i of word (y, j) is pixel (16 j + i, y); rows and pitch are the padded frame's.
    width, height : int
        The real frame size.
    tile_counts : numpy.ndarray of uint32, (ceil(H / 32), ceil(W / 32))
    """

    words: np.ndarray
    width: int
    height: int
    tile_counts: np.ndarray

    @property
    def mask(self) -> np.ndarray:
        """The candidate pixels as bool (H, W), unpacked on request."""
        return self.region(0, 0, self.width, self.height)

    def region(self, x: int, y: int, width: int, height: int) -> np.ndarray:
        """The candidate pixels of a rectangle (x a multiple of 16), clipped to the frame."""
        x1, y1 = min(x + width, self.width), min(y + height, self.height)
        words = self.words[y:y1, x // 16 : -(-x1 // 16)]
        bits = np.unpackbits(words.view(np.uint8), axis=1, bitorder="little")
        return bits[:, : x1 - x].astype(bool)


def contrast(
    frame: np.ndarray, kernel: np.ndarray = CENTRE_SURROUND, *, device: DeviceContext | None = None
) -> np.ndarray:
    """Contrast enhancement: the 7 x 7 zero-sum ``kernel`` over the frame, int16 (H, W).

    Equal to ``cv2.filter2D(frame, cv2.CV_16S, kernel, borderType=cv2.BORDER_REPLICATE)``.
    """
    target = DeviceFrame.of(frame, device)
    plane = _contrast_plane(target, check_contrast_kernel(kernel))
    out = np.empty((target.rows, target.pitch), np.int16)
    cl.enqueue_copy(target.device.queue, out, plane)
    target.device.commands_completed()
    return out[: target.height, : target.width]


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
    return density_candidates(DeviceFrame.of(frame, device), check_contrast_kernel(kernel), a, g)


def density_candidates(frame: DeviceFrame, kernel: np.ndarray, a: float, g: float) -> CandidateMask:
    """:func:`candidates` of a frame already on the device, with a checked kernel."""
    plane = _contrast_plane(frame, kernel)
    return _binarised(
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


def check_adaptive(block: int, constant: float) -> None:
    """Reject an adaptive-threshold neighbourhood or constant the FPGA does not offer."""
    if block not in ADAPTIVE_BLOCKS:
        raise InputValueError(f"block: expected one of {ADAPTIVE_BLOCKS}, got {block!r}")
    if not np.isfinite(constant):
        raise InputValueError(f"constant: expected a finite number, got {constant}")


def adaptive_candidates(
    frame: DeviceFrame, block: int, constant: float, invert: bool
) -> CandidateMask:
    """:func:`adaptive_threshold` of a frame already on the device, with checked parameters."""
    delta = int(np.floor(constant) if invert else np.ceil(constant))  # as OpenCV rounds it
    return _binarised(
        frame,
        ("preproc/adaptive.cl", "preproc_adaptive"),
        (f"-DADAPTIVE_BLOCK={block}",),
        frame.buffer,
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
    tiles = (-(-frame.height // TILE), -(-frame.width // TILE))
    return CandidateMask(words, frame.width, frame.height, tile_counts[: tiles[0], : tiles[1]])


METHODS = ("density", "adaptive")


@dataclass
class Candidates:
    """What the preprocessor found in one frame.

    Attributes
    ----------
    tile_counts : numpy.ndarray of uint32, (ceil(H / 32), ceil(W / 32))
        Candidate pixels per 32 x 32 tile.
    positions : numpy.ndarray of float, (K, 2)
        x and y of each fovea's candidate: the centroid of its candidate pixels.
    foveas : numpy.ndarray of int, (K, 4)
        x, y, width, height of each fovea, ranked (highest score first).
    scores : numpy.ndarray of int, (K,)
        Candidate pixels inside each fovea.
    batch : GrayBatch or None
        The K foveas cut out on the device (None when K is 0).
    found : CandidateMask
        The candidate pixels (``found.mask``, bool (H, W)) and tile counts.
    locations : int
        Foveas needed to cover every candidate, counted up to max(max_foveas, band's high + 1):
        the count the global adaptation holds in its band.
    g : float
        The global constant this frame was thresholded with.
    """

    tile_counts: np.ndarray
    positions: np.ndarray
    foveas: np.ndarray
    scores: np.ndarray
    batch: GrayBatch | None
    found: CandidateMask
    locations: int
    g: float

    @property
    def mask(self) -> np.ndarray:
        """The candidate pixels, bool (H, W)."""
        return self.found.mask


class Preprocessor:
    """The full-frame preprocessor and fovea DMA for frames of one size.

    Parameters
    ----------
    width, height : int
        Frame size in pixels (a single camera or a mosaic).
    method : {"density", "adaptive"}
        ``density``: contrast, then ``C > a * mean|C| + g`` (the paper's algorithm);
        ``adaptive``: the FPGA preprocessor's adaptive threshold on the raw frame.
    a : float
        Edge-density weight (density method).
    g : float
        Initial global constant (density method); adapted after every frame when ``adapt``.
    kernel : numpy.ndarray
        7 x 7 contrast kernel (density method).
    block, constant, invert
        The adaptive threshold's neighbourhood, constant and polarity (adaptive method).
    min_count : int
        Candidate pixels that make a tile a candidate.
    max_foveas : int
        Foveas per frame (the frame budget): the highest-ranked are cut out.
    band : (int, int)
        Target band of candidate locations for the global adaptation.
    adapt : bool
        Adapt g frame by frame.
    device : DeviceContext, optional
        Where the preprocessor kernels run (the soft core's "preprocessor" unit, say).
    dma_device : DeviceContext, optional
        Another queue of the same context for the fovea DMA (the "dma" unit); default: device.
    """

    def __init__(
        self,
        width: int,
        height: int,
        *,
        method: str = "density",
        a: float = 1.0,
        g: float = 400.0,
        kernel: np.ndarray = CENTRE_SURROUND,
        block: int = 7,
        constant: float = 8.0,
        invert: bool = True,
        min_count: int = 1,
        max_foveas: int = 45,
        band: tuple[int, int] = (1, 10),
        adapt: bool = True,
        device: DeviceContext | None = None,
        dma_device: DeviceContext | None = None,
    ) -> None:
        if method not in METHODS:
            raise InputValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
        if min(width, height) < 1:
            raise InputValueError(
                f"frame size: expected a positive width and height, got {width}x{height}"
            )
        check_adaptive(block, constant)
        if max_foveas < 0:
            raise InputValueError(f"max_foveas: expected 0 or more, got {max_foveas}")
        self.method = method
        self.a = float(a)
        self.kernel = check_contrast_kernel(kernel)
        self.block, self.constant, self.invert = block, float(constant), bool(invert)
        self.min_count, self.max_foveas = min_count, max_foveas
        self.adaptation = GlobalAdaptation(float(g), *band) if adapt else None
        # the adaptation only needs to know that a count is above the band
        self.placement_limit = max(max_foveas, band[1] + 1)
        self.g = float(g)
        self.frame = DeviceFrame.allocate(width, height, device)
        self.device = self.frame.device
        self.dma = dma_device or self.device

    def run(self, frame: np.ndarray) -> Candidates:
        """Find the candidates of one frame and cut their foveas out on the device.

        Raises
        ------
        ValueError
            A frame of the wrong size, or one the input rule does not accept.
        """
        pixels = check_frame(frame)
        self.frame.upload(pixels)
        g = self.g
        if self.method == "density":
            found = density_candidates(self.frame, self.kernel, self.a, g)
        else:
            found = adaptive_candidates(self.frame, self.block, self.constant, self.invert)
        placement = place_foveas(found.tile_counts, self.min_count, self.placement_limit)
        chosen = placement.first(self.max_foveas)
        if self.adaptation is not None and self.method == "density":
            self.g = self.adaptation.update(len(placement))
        return Candidates(
            tile_counts=found.tile_counts,
            positions=_centroids(found, chosen),
            foveas=chosen.foveas,
            scores=chosen.scores,
            batch=self._cut_out(chosen),
            found=found,
            locations=len(placement),
            g=g,
        )

    def _cut_out(self, placement: Placement) -> GrayBatch | None:
        """The fovea DMA: one launch copies every fovea of the frame into a gray batch."""
        if not len(placement):
            return None
        device, frame = self.dma, self.frame  # the frame is complete: its tile counts are read
        origins = np.ascontiguousarray(placement.foveas[:, :2], np.int32)
        mf = cl.mem_flags
        origin_buffer = cl.Buffer(device.context, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=origins)
        batch = GrayBatch.empty(len(placement), device)
        launch(
            device,
            ("dma/cutout.cl", "dma_cutout"),
            len(placement),
            frame.buffer,
            origin_buffer,
            batch.buffer,
            frame.width,
            frame.height,
            frame.pitch,
        )
        return batch


def _centroids(found: CandidateMask, placement: Placement) -> np.ndarray:
    """The centroid (x, y) of the candidate pixels inside each fovea."""
    positions = np.zeros((len(placement), 2))
    for index, (x, y, w, h) in enumerate(placement.foveas):
        region = found.region(x, y, w, h)
        columns, rows = region.sum(axis=0), region.sum(axis=1)
        total = columns.sum()
        positions[index] = (
            (x + columns @ np.arange(len(columns)) / total, y + rows @ np.arange(len(rows)) / total)
            if total
            else (x + w / 2, y + h / 2)
        )
    return positions
