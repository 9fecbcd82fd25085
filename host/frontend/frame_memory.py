"""The frame memory: a camera frame on the device, and the candidate mask read back from it.

A frame of any size is stored as uint8 with a row pitch and a row count rounded up to 32
(:data:`~foveacl.machine.dimensions.TILE`), so that 32 x 32 tiles cover it; the preprocessor
kernels (``kernels/preproc/``) sweep it band by band, and the fovea DMA (``kernels/dma/``) and the
cloud-edge probe read from it.  The kernels apply the replicate border of the real frame, so the
padding's contents never reach a result.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyopencl as cl

from foveacl.errors import InputValueError
from foveacl.frontend.frame_input import check_frame
from foveacl.machine.dimensions import TILE
from foveacl.runtime.device import DeviceContext, default_device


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
        """``frame``, checked by the input rule (:func:`check_frame`), put on the device."""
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
        """Bands of 32 rows (rows of tiles): the work-groups of a preprocessor kernel."""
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
