"""The full-frame preprocessor (paper sections 4.3, 5.2): frames to candidates and their foveas.

Frame after frame, :class:`Preprocessor` joins the front end: the frame into the frame memory
(:mod:`foveacl.frontend.frame_memory`), contrast and density threshold or the adaptive threshold
with their tile counts (:mod:`foveacl.frontend.preproc_kernels`), fovea placement
(:mod:`foveacl.frontend.placement`), the fovea DMA (:mod:`foveacl.frontend.dma`) and the global
adaptation of ``g`` (:mod:`foveacl.frontend.adaptation`).
"""

from __future__ import annotations

from dataclasses import dataclass
from numbers import Integral

import numpy as np
import pyopencl as cl

from foveacl.errors import InputTypeError, InputValueError
from foveacl.frontend.adaptation import GlobalAdaptation
from foveacl.frontend.dma import cut_out
from foveacl.frontend.frame_input import check_frame
from foveacl.frontend.frame_memory import CandidateMask, DeviceFrame
from foveacl.frontend.placement import place_foveas
from foveacl.frontend.preproc_kernels import (
    ThresholdSweep,
    check_adaptive,
    check_contrast_kernel,
    polarity_defines,
)
from foveacl.machine.dimensions import CENTRE_SURROUND
from foveacl.runtime.batch import GrayBatch
from foveacl.runtime.checks import finite_scalar, whole_number
from foveacl.runtime.device import DeviceContext

METHODS = ("density", "adaptive")
"""The preprocessor's thresholds: the paper's edge-density threshold, the FPGA's adaptive one."""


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

    What a frame needs on the device is set up once: the frame memory, the thresholding kernel
    with its arguments, and its packed output buffer.  A frame then costs one upload, one launch
    of the fused sweep, one read-back of its candidates (into new host arrays, so earlier results
    stay as they were), the placement on the host and one DMA launch into a new fovea batch.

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
    polarity : str
        Density method: ``dark`` finds objects darker than their surround (the paper's), ``both``
        brighter ones too (``|C| > T``: a sunlit aircraft).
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
        polarity: str = "dark",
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
        width, height, max_foveas, min_count = _check_settings(
            method, (width, height), block, constant, (max_foveas, min_count)
        )
        band = _check_band(band)
        polarity_defines(polarity)  # rejects an unknown polarity for either method
        self.method = method
        self.a = finite_scalar("a", a)
        g = finite_scalar("g", g)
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
        self.sweep = (
            ThresholdSweep.density(self.frame, self.kernel, self.a, polarity=polarity)
            if method == "density"
            else ThresholdSweep.adaptive(self.frame, block, self.constant, self.invert)
        )

    def run(self, frame: np.ndarray) -> Candidates:
        """Find the candidates of one frame and cut their foveas out on the device.

        Raises
        ------
        ValueError
            A frame of the wrong size, or one the input rule does not accept.
        """
        pixels = check_frame(frame)
        # a DMA on its own queue may still be reading the previous frame from the frame memory
        previous = (
            None if self.dma.queue is self.device.queue else [cl.enqueue_marker(self.dma.queue)]
        )
        self.frame.upload(pixels, wait_for=previous, wait=False)  # the sweep's read-back waits
        g = self.g
        found = self.sweep.run(g if self.method == "density" else None)
        placement = place_foveas(found.tile_counts, self.min_count, self.placement_limit)
        chosen = placement.first(self.max_foveas)
        # the device cuts while the host goes on
        batch = cut_out(self.frame, chosen, self.dma, self.max_foveas)
        if self.adaptation is not None and self.method == "density":
            self.g = self.adaptation.update(len(placement))
        return Candidates(
            tile_counts=found.tile_counts,
            positions=found.centroids(chosen.foveas),
            foveas=chosen.foveas,
            scores=chosen.scores,
            batch=batch,
            found=found,
            locations=len(placement),
            g=g,
        )


def _check_settings(
    method: str,
    size: tuple[int, int],
    block: int,
    constant: float,
    budget: tuple[int, int],
) -> tuple[int, int, int, int]:
    """Reject a method, frame size, adaptive threshold or frame budget the preprocessor lacks;
    return the width, height, max_foveas and min_count as ints.

    Raises
    ------
    InputTypeError
        A size or count that is not an integer, a constant that is not a number.
    InputValueError
        Anything out of its range, or not finite.
    """
    if method not in METHODS:
        raise InputValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    width, height = size
    if not all(isinstance(n, (Integral, np.integer)) and not isinstance(n, bool) for n in size):
        raise InputTypeError(f"frame size: expected integers, got {width!r} x {height!r}")
    if min(width, height) < 1:
        raise InputValueError(
            f"frame size: expected a positive width and height, got {width}x{height}"
        )
    check_adaptive(block, finite_scalar("constant", constant))
    max_foveas = whole_number("max_foveas", budget[0], 0)
    return int(width), int(height), max_foveas, whole_number("min_count", budget[1], 1)


def _check_band(band: object) -> tuple[int, int]:
    """The adaptation's target band: two integers 0 <= low <= high."""
    if not isinstance(band, (tuple, list)) or len(band) != 2:
        raise InputTypeError(f"band: expected (low, high), got {band!r}")
    low, high = (
        whole_number(f"band {end}", value, 0)
        for end, value in zip(("low", "high"), band, strict=True)
    )
    if low > high:
        raise InputValueError(f"band: expected low <= high, got ({low}, {high})")
    return low, high
