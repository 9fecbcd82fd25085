"""The frame memory: a camera frame on the device, and the candidates read back from it.

A frame of any size is stored as uint8 with a row pitch and a row count rounded up to 32
(:data:`~foveacl.machine.dimensions.TILE`), so that 32 x 32 tiles cover it; the preprocessor
kernels (``kernels/preproc/``) sweep it band by band, and the fovea DMA (``kernels/dma/``) and the
cloud-edge probe read from it.  The kernels apply the replicate border of the real frame, so the
padding's contents never reach a result.

A thresholding kernel writes its candidates into one packed buffer (``kernels/preproc/frame.h``):
per tile its candidate count and the first moments of its candidates, then the bit mask.
:class:`FoundBuffer` holds that buffer for a frame size and reads it back in one transfer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyopencl as cl

from foveacl.errors import InputValueError
from foveacl.frontend.frame_input import check_frame
from foveacl.machine.dimensions import FOVEA_TILES, TILE
from foveacl.runtime.device import DeviceContext, default_device

TILE_WORDS = 4
"""uint32 words a tile's statistics take in the packed output: count, column sum, row sum, 0."""


@dataclass
class DeviceFrame:
    """A frame on the device: uint8, ``pitch`` bytes a row, ``rows`` rows (both multiples of 32).

    The buffer is zeroed when it is allocated, and a frame goes up in one copy straight from the
    caller's array, a rectangular write (clEnqueueWriteBufferRect) that the host need not wait
    for; the padding keeps its zeros, so no read of it is ever uninitialised.  Oclgrind, which
    checks that, does not follow a rectangular write: on it the frame's rows are mapped and
    written instead (with zeros in the padding columns), the same single copy, waited for.
    """

    device: DeviceContext
    buffer: cl.Buffer
    width: int
    height: int
    pitch: int
    rows: int

    @classmethod
    def allocate(cls, width: int, height: int, device: DeviceContext | None = None) -> DeviceFrame:
        """A zeroed frame buffer for ``width`` x ``height`` frames, reused frame after frame."""
        device = device or default_device()
        pitch, rows = -(-width // TILE) * TILE, -(-height // TILE) * TILE
        zeros = np.zeros((rows, pitch), np.uint8)
        buffer = cl.Buffer(
            device.context, cl.mem_flags.READ_WRITE | cl.mem_flags.COPY_HOST_PTR, hostbuf=zeros
        )
        return cls(device, buffer, width, height, pitch, rows)

    @classmethod
    def of(cls, frame: object, device: DeviceContext | None = None) -> DeviceFrame:
        """``frame``, checked by the input rule (:func:`check_frame`), put on the device."""
        pixels = check_frame(frame)
        target = cls.allocate(pixels.shape[1], pixels.shape[0], device)
        target.upload(pixels)
        return target

    def upload(
        self, frame: np.ndarray, wait_for: list[cl.Event] | None = None, wait: bool = True
    ) -> None:
        """Copy a checked (H, W) C-contiguous uint8 frame of this size into the buffer.

        Parameters
        ----------
        frame : numpy.ndarray
            The frame.
        wait_for : list of pyopencl.Event, optional
            Commands on other queues that must finish reading the previous frame first (the DMA).
        wait : bool
            Return once the copy is complete.  Without, the copy is complete once a later blocking
            command of this queue returns (a read-back), and ``frame`` must not change until then.
        """
        if frame.shape != (self.height, self.width):
            raise InputValueError(
                f"frame: expected {self.height} x {self.width} pixels, got {frame.shape}"
            )
        if _follows_rectangular_writes(self.device):
            cl.enqueue_copy(
                self.device.queue,
                self.buffer,
                frame,
                buffer_origin=(0, 0),
                host_origin=(0, 0),
                region=(self.width, self.height),
                buffer_pitches=(self.pitch,),
                host_pitches=(self.width,),
                wait_for=wait_for,
                is_blocking=wait,
            )
            self.device.hold(frame)
            return
        mapped, _event = cl.enqueue_map_buffer(
            self.device.queue,
            self.buffer,
            cl.map_flags.WRITE_INVALIDATE_REGION,
            0,
            (self.height, self.pitch),
            np.uint8,
            wait_for=wait_for,
        )
        mapped[:, : self.width] = frame
        mapped[:, self.width :] = 0
        mapped.base.release(self.device.queue)

    @property
    def bands(self) -> int:
        """Bands of 32 rows (rows of tiles): the work-groups of a preprocessor kernel."""
        return self.rows // TILE


def _follows_rectangular_writes(device: DeviceContext) -> bool:
    """Whether the device's memory checker sees what a rectangular write wrote (not Oclgrind's)."""
    return "oclgrind" not in device.device.platform.name.lower()


@dataclass
class CandidateMask:
    """Candidate pixels of a frame, packed as the kernels write them, and their tile statistics.

    Attributes
    ----------
    words : numpy.ndarray of uint16, (rows, pitch / 16)
        Bit i of word (y, j) is pixel (16 j + i, y); rows and pitch are the padded frame's.
    width, height : int
        The real frame size.
    tile_counts : numpy.ndarray of uint32, (ceil(H / 32), ceil(W / 32))
    tile_moments : numpy.ndarray of uint32, (ceil(H / 32), ceil(W / 32), 2)
        Per tile, the sums of its candidates' column and row inside the tile (0..31 each).
    """

    words: np.ndarray
    width: int
    height: int
    tile_counts: np.ndarray
    tile_moments: np.ndarray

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

    def centroids(self, foveas: np.ndarray) -> np.ndarray:
        """The centroid (x, y) of the candidate pixels inside each fovea, from the tile moments.

        Parameters
        ----------
        foveas : numpy.ndarray of int, (K, 4)
            x, y, width, height of 128 x 128 foveas on 32-pixel boundaries (a placement's).

        Returns
        -------
        numpy.ndarray of float, (K, 2)
            ``x + sum(column - x) / count`` and the same for y, the sums exact in integers; the
            fovea's centre where it holds no candidate.
        """
        origins = np.asarray(foveas, np.int64)[:, :2].reshape(-1, 2)
        tiles = self.tile_counts.shape
        stats = np.zeros((tiles[0] + FOVEA_TILES, tiles[1] + FOVEA_TILES, 3), np.int64)
        ty, tx = np.indices(tiles)
        stats[: tiles[0], : tiles[1], 0] = self.tile_counts
        # frame columns and rows of the candidates: the moments plus each tile's origin
        stats[: tiles[0], : tiles[1], 1] = self.tile_moments[..., 0] + tx * TILE * self.tile_counts
        stats[: tiles[0], : tiles[1], 2] = self.tile_moments[..., 1] + ty * TILE * self.tile_counts
        windows = np.lib.stride_tricks.sliding_window_view(
            stats, (FOVEA_TILES, FOVEA_TILES), (0, 1)
        )
        sums = windows[origins[:, 1] // TILE, origins[:, 0] // TILE].sum(axis=(-2, -1))
        count, offsets = sums[:, 0], sums[:, 1:] - origins * sums[:, :1]
        centres = origins + FOVEA_TILES * TILE / 2
        safe = np.maximum(count, 1)[:, None]
        return np.where(count[:, None] > 0, origins + offsets / safe, centres)


class FoundBuffer:
    """The packed output of a thresholding kernel for one frame memory, allocated once.

    Parameters
    ----------
    frame : DeviceFrame
        The frame memory the kernel sweeps: one band of tiles per work-group.
    """

    def __init__(self, frame: DeviceFrame) -> None:
        self.frame = frame
        self.tiles_x = frame.pitch // TILE
        self.tile_words = TILE_WORDS * self.tiles_x * frame.bands
        self.mask_words = frame.rows * frame.pitch // 16
        self.buffer = cl.Buffer(
            frame.device.context, cl.mem_flags.READ_WRITE, 4 * self.tile_words + 2 * self.mask_words
        )

    def read(self) -> CandidateMask:
        """Wait for the kernel and read its output back in one transfer, into new host arrays."""
        frame = self.frame
        found = np.empty(self.tile_words + self.mask_words // 2, np.uint32)
        with frame.device.blocking_transfer():
            cl.enqueue_copy(frame.device.queue, found, self.buffer)
        tiles = (-(-frame.height // TILE), -(-frame.width // TILE))
        stats = found[: self.tile_words].reshape(frame.bands, self.tiles_x, TILE_WORDS)
        stats = stats[: tiles[0], : tiles[1]]
        words = found[self.tile_words :].view(np.uint16).reshape(frame.rows, frame.pitch // 16)
        return CandidateMask(words, frame.width, frame.height, stats[..., 0], stats[..., 1:3])
