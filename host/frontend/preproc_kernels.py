"""Host side of the full-frame preprocessor kernels (paper sections 4.3, 5.2, ``kernels/preproc/``).

The 7 x 7 zero-sum contrast enhancement alone (``contrast.cl``: ``preproc_contrast``), the
contrast fused with the edge-density space-variant threshold and the 32 x 32 tile statistics
(``contrast.cl``: ``preproc_candidates``), and the FPGA preprocessor's own adaptive threshold
(``adaptive.cl``).  Each takes a camera frame (see :mod:`foveacl.frontend.frame_input`); a
:class:`ThresholdSweep` binds a thresholding kernel to a frame memory
(:class:`~foveacl.frontend.frame_memory.DeviceFrame`) and its output buffer once, for frame after
frame.  Frames of any size are accepted: every kernel applies the replicate border of the real
frame, and padding pixels are never candidates.

A contrast mask that is constant on each square ring around its centre (the default
centre-surround mask is) is computed as a combination of box sums (``FCL_CONTRAST_RINGS``, see
``kernels/preproc/contrast.h``); any other mask takes the general path of 49 taps.  Both give the
same int16 contrast, bit for bit.
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from foveacl.errors import InputValueError
from foveacl.frontend.frame_memory import CandidateMask, DeviceFrame, FoundBuffer
from foveacl.machine.dimensions import CENTRE_SURROUND, POLARITIES, contrast_define
from foveacl.runtime.device import DeviceContext
from foveacl.runtime.launch import KernelName, launch

ADAPTIVE_BLOCKS = (3, 5, 7)
"""Neighbourhoods the FPGA preprocessor's adaptive threshold offers."""

CONTRAST_FILE = "preproc/contrast.cl"
RING_DISTANCE = np.maximum.outer(np.abs(np.arange(7) - 3), np.abs(np.arange(7) - 3))
"""The Chebyshev distance of each tap of a 7 x 7 mask from its centre: its square ring."""


def check_contrast_kernel(kernel: np.ndarray) -> np.ndarray:
    """A 7 x 7 integer zero-sum kernel whose positive and negative parts each sum to <= 128.

    That bound keeps every contrast value of a uint8 frame inside int16.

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


def has_rings(kernel: np.ndarray) -> bool:
    """Whether a 7 x 7 mask is constant on each square ring around its centre (box sums apply)."""
    return all(np.ptp(kernel[ring == RING_DISTANCE]) == 0 for ring in range(4))


def contrast_defines(kernel: np.ndarray, general: bool = False) -> tuple[str, ...]:
    """The build options of ``contrast.cl`` for a checked mask: the mask, and the box-sum path
    when the mask has rings and ``general`` does not ask for the 49-tap path."""
    rings = ("-DFCL_CONTRAST_RINGS=1",) if has_rings(kernel) and not general else ()
    return (contrast_define(kernel), *rings)


def polarity_defines(polarity: str) -> tuple[str, ...]:
    """The build option of ``contrast.cl`` for a candidate ``polarity`` of :data:`POLARITIES`.

    Raises
    ------
    ValueError
        Another polarity.
    """
    if polarity not in POLARITIES:
        raise InputValueError(
            f"polarity: expected one of {', '.join(POLARITIES)}, got {polarity!r}"
        )
    return ("-DFCL_BOTH_POLARITIES=1",) if polarity == "both" else ()


def check_adaptive(block: int, constant: float) -> None:
    """Reject an adaptive-threshold neighbourhood or constant the FPGA does not offer."""
    if block not in ADAPTIVE_BLOCKS:
        raise InputValueError(f"block: expected one of {ADAPTIVE_BLOCKS}, got {block!r}")
    if not np.isfinite(constant):
        raise InputValueError(f"constant: expected a finite number, got {constant}")


def contrast(
    frame: np.ndarray,
    kernel: np.ndarray = CENTRE_SURROUND,
    *,
    general: bool = False,
    device: DeviceContext | None = None,
) -> np.ndarray:
    """Contrast enhancement: the 7 x 7 zero-sum ``kernel`` over the frame, int16 (H, W).

    Equal to ``cv2.filter2D(frame, cv2.CV_16S, kernel, borderType=cv2.BORDER_REPLICATE)``.
    ``general`` takes the 49-tap path even for a mask with rings (the box path's reference).
    """
    target = DeviceFrame.of(frame, device)
    checked = check_contrast_kernel(kernel)
    plane = cl.Buffer(
        target.device.context, cl.mem_flags.READ_WRITE, 2 * target.pitch * target.rows
    )
    launch(
        target.device,
        (CONTRAST_FILE, "preproc_contrast"),
        target.bands,
        target.buffer,
        plane,
        target.width,
        target.height,
        target.pitch,
        defines=contrast_defines(checked, general),
    )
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
    general: bool = False,
    polarity: str = "dark",
    device: DeviceContext | None = None,
) -> CandidateMask:
    """Space-variant threshold of the contrast: ``C > a * mean7x7(|C|) + g``, with tile counts
    (``|C| > ...`` for ``polarity`` ``both``).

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
    general : bool
        Take the contrast's 49-tap path even for a mask with rings.
    polarity : str
        ``dark`` (the paper's: positive contrast) or ``both`` (either sign).
    """
    sweep = ThresholdSweep.density(
        DeviceFrame.of(frame, device), check_contrast_kernel(kernel), a, general, polarity
    )
    return sweep.run(g)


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
    return ThresholdSweep.adaptive(DeviceFrame.of(frame, device), block, constant, invert).run()


class ThresholdSweep:
    """A thresholding kernel bound to a frame memory and its packed output buffer, set up once.

    The kernel object is this sweep's own, its arguments set when it is made; a frame costs one
    launch and one read-back (:meth:`run`).  Made by :meth:`density` or :meth:`adaptive`.

    Parameters
    ----------
    frame : DeviceFrame
        The frame memory the kernel sweeps.
    kernel : (str, str)
        Kernel file and function name; it takes ``(frame, found, *parameters, width, height,
        pitch)``.
    defines : tuple of str
        Its build options.
    parameters : tuple of float or int
        Its parameters (Python floats are passed as float32, ints as int32).
    """

    def __init__(
        self,
        frame: DeviceFrame,
        kernel: KernelName,
        defines: tuple[str, ...],
        parameters: tuple[float | int, ...],
    ) -> None:
        self.frame, self.name = frame, kernel[1]
        self.found = FoundBuffer(frame)
        program = frame.device.kernels.program(kernel[0], defines)
        self.kernel = cl.Kernel(program, kernel[1])
        arguments = (*parameters, frame.width, frame.height, frame.pitch)
        self.kernel.set_args(frame.buffer, self.found.buffer, *map(_scalar, arguments))

    @classmethod
    def density(
        cls,
        frame: DeviceFrame,
        kernel: np.ndarray,
        a: float,
        general: bool = False,
        polarity: str = "dark",
    ) -> ThresholdSweep:
        """Contrast with a checked ``kernel``, then ``C > a * mean|C| + g`` (g per :meth:`run`;
        ``|C|`` for ``polarity`` ``both``)."""
        defines = contrast_defines(kernel, general) + polarity_defines(polarity)
        return cls(frame, (CONTRAST_FILE, "preproc_candidates"), defines, (float(a), 0.0))

    @classmethod
    def adaptive(
        cls, frame: DeviceFrame, block: int, constant: float, invert: bool
    ) -> ThresholdSweep:
        """The adaptive threshold with checked parameters."""
        delta = int(np.floor(constant) if invert else np.ceil(constant))  # as OpenCV rounds it
        defines = (f"-DADAPTIVE_BLOCK={block}",)
        return cls(
            frame, ("preproc/adaptive.cl", "preproc_adaptive"), defines, (delta, int(invert))
        )

    def run(self, g: float | None = None) -> CandidateMask:
        """Threshold the frame now in the frame memory and read the candidates back.

        Parameters
        ----------
        g : float, optional
            The density threshold's global constant for this frame (density sweeps only).
        """
        device = self.frame.device
        if g is not None:
            self.kernel.set_arg(3, np.float32(g))
        event = cl.enqueue_nd_range_kernel(device.queue, self.kernel, (self.frame.bands,), (1,))
        device.log_launch(self.name, event)
        device.hold(self.frame.buffer, self.found.buffer)
        return self.found.read()


def _scalar(value: float | int) -> np.generic:
    """A kernel's scalar argument: float32 for a Python float, int32 for an int."""
    return np.float32(value) if isinstance(value, float) else np.int32(value)
