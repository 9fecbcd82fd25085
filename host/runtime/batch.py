"""Device-resident fovea batches: the fovea memories of the two processors.

A :class:`GrayBatch` is N gray foveas (float32, 64 KiB each); a :class:`BinaryBatch` is N binary
foveas packed 128 bits a row (2 KiB each: row = 4 little-endian uint32 words, word k bit b is
column 32k + b).  Ops accept and return batches, so chains of ops never leave the device;
``to_numpy()`` waits for the device and copies back.

A batch holds its device memory, a block of the device's memory pool
(:meth:`~foveacl.runtime.device.DeviceContext.allocate`), until :meth:`~_Batch.release` (or the
end of a ``with`` block, or garbage collection); any use after ``release()`` raises
:class:`~foveacl.errors.InputValueError`.  Release through the batch, never through
``batch.buffer.release()``: pyopencl cannot tell a released buffer from a live one.

Threads may read one batch at once (as an operand); two threads writing one batch (``out=``)
race, as two writers of one memory do.
"""

from __future__ import annotations

from types import TracebackType

import numpy as np
import pyopencl as cl

from foveacl.errors import InputValueError
from foveacl.runtime.checks import FOVEA, binary_array, gray_array, whole_number
from foveacl.runtime.device import DeviceContext, default_device
from foveacl.runtime.launch import launch

GRAY_FOVEA_BYTES = FOVEA * FOVEA * 4
BINARY_WORDS_PER_ROW = FOVEA // 32
BINARY_FOVEA_BYTES = FOVEA * FOVEA // 8


class _Batch:
    """What both batch kinds share: a device, a buffer and a fovea count."""

    fovea_bytes: int

    def __init__(self, device: DeviceContext, buffer: cl.MemoryObjectHolder, count: int) -> None:
        count = _fovea_count(count)
        if buffer.size < count * self.fovea_bytes:
            raise InputValueError(
                f"buffer: {buffer.size} bytes cannot hold {count} foveas of "
                f"{self.fovea_bytes} bytes"
            )
        self.device = device
        self._buffer: cl.MemoryObjectHolder | None = buffer
        self.count = count
        self.last_call: object | None = None
        """The op API's record of the last op written into this batch
        (:class:`foveacl.ops.repeated_call.RepeatedCall`): its fast path for a repeated call."""

    def __len__(self) -> int:
        return self.count

    def __repr__(self) -> str:
        released = ", released" if self.released else ""
        return f"{type(self).__name__}(count={self.count}, device={self.device.label}{released})"

    @property
    def buffer(self) -> cl.MemoryObjectHolder:
        """The device memory of the foveas.

        Raises
        ------
        InputValueError
            The batch was released.
        """
        self.check_usable()
        return self._buffer

    def check_usable(self) -> None:
        """Raise InputValueError, naming the batch, when it was released."""
        if self._buffer is None:
            raise InputValueError(
                f"{type(self).__name__} of {self.count} foveas: used after release()"
            )

    @property
    def released(self) -> bool:
        """:meth:`release` was called."""
        return self._buffer is None

    def release(self) -> None:
        """Give the device memory back to its pool; any later use of the batch raises
        InputValueError.

        Commands already enqueued that use the batch still complete: the pool gets the memory
        back once they are done.  Releasing twice is allowed.
        """
        self._buffer = None
        self.last_call = None

    def __enter__(self) -> _Batch:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.release()

    @classmethod
    def zeros(cls, count: int, device: DeviceContext | None = None) -> _Batch:
        """A cleared batch (all zero: black binary foveas, zero gray pixels), as a fresh slot."""
        count = _fovea_count(count)
        device = device or default_device()
        return cls(device, device.allocate_cleared(count * cls.fovea_bytes), count)

    @classmethod
    def empty(cls, count: int, device: DeviceContext | None = None) -> _Batch:
        """An uninitialised batch of ``count`` foveas from the device's memory pool, to be
        written by an op."""
        count = _fovea_count(count)
        device = device or default_device()
        return cls(device, device.allocate(count * cls.fovea_bytes), count)


def _fovea_count(count: object) -> int:
    """A batch's fovea count: an integer of at least 1 (InputTypeError, InputValueError)."""
    return whole_number("count", count, 1)


class GrayBatch(_Batch):
    """N gray foveas of 128x128 float32 pixels on one device."""

    fovea_bytes = GRAY_FOVEA_BYTES

    @classmethod
    def from_numpy(cls, x: np.ndarray, device: DeviceContext | None = None) -> GrayBatch:
        """Upload a (N, 128, 128) or (128, 128) uint8 / float32 array.

        Raises
        ------
        ValueError
            Wrong shape or dtype, an empty batch, or a non-finite pixel.
        """
        return cls.upload_checked(gray_array("x", x), device)

    @classmethod
    def upload_checked(cls, pixels: np.ndarray, device: DeviceContext | None) -> GrayBatch:
        """Upload pixels that :func:`foveacl.runtime.checks.gray_array` has already checked."""
        batch = cls.empty(len(pixels), device)
        cl.enqueue_copy(batch.device.queue, batch.buffer, pixels)
        return batch

    def to_numpy(self) -> np.ndarray:
        """Wait for the device and return the pixels, float32 (N, 128, 128)."""
        out = np.empty((self.count, FOVEA, FOVEA), np.float32)
        with self.device.blocking_transfer():
            cl.enqueue_copy(self.device.queue, out, self.buffer)
        return out


class BinaryBatch(_Batch):
    """N packed binary foveas of 128x128 bits on one device."""

    fovea_bytes = BINARY_FOVEA_BYTES

    @classmethod
    def from_numpy(cls, x: np.ndarray, device: DeviceContext | None = None) -> BinaryBatch:
        """Pack a bool (or 0/1 integer) array of shape (N, 128, 128) or (128, 128) on the device.

        Raises
        ------
        ValueError
            Wrong shape or dtype, values other than 0 and 1, or an empty batch.
        """
        return cls.upload_checked(binary_array("x", x), device)

    @classmethod
    def upload_checked(cls, pixels: np.ndarray, device: DeviceContext | None) -> BinaryBatch:
        """Pack pixels that :func:`foveacl.runtime.checks.binary_array` has already checked."""
        device = device or default_device()
        staging = device.allocate(pixels.nbytes)
        cl.enqueue_copy(device.queue, staging, pixels)
        batch = cls.empty(len(pixels), device)
        launch(device, ("binary/pack.cl", "binary_pack"), batch.count, staging, batch.buffer)
        return batch

    @classmethod
    def from_words(cls, words: np.ndarray, device: DeviceContext | None = None) -> BinaryBatch:
        """Upload already packed rows, uint32 of shape (N, 128, 4)."""
        if words.dtype != np.uint32 or words.ndim != 3 or words.shape[1:] != (FOVEA, 4):
            raise InputValueError(
                f"words: expected uint32 of shape (N, {FOVEA}, {BINARY_WORDS_PER_ROW}), got "
                f"{words.dtype} {words.shape}"
            )
        batch = cls.empty(len(words), device)
        cl.enqueue_copy(batch.device.queue, batch.buffer, np.ascontiguousarray(words))
        return batch

    def to_words(self) -> np.ndarray:
        """Wait for the device and return the packed rows, uint32 (N, 128, 4)."""
        out = np.empty((self.count, FOVEA, BINARY_WORDS_PER_ROW), np.uint32)
        with self.device.blocking_transfer():
            cl.enqueue_copy(self.device.queue, out, self.buffer)
        return out

    def to_numpy(self) -> np.ndarray:
        """Unpack on the device, wait, and return bool (N, 128, 128)."""
        device = self.device
        staging = device.allocate(self.count * FOVEA * FOVEA)
        launch(device, ("binary/unpack.cl", "binary_unpack"), self.count, self.buffer, staging)
        out = np.empty((self.count, FOVEA, FOVEA), np.uint8)
        with device.blocking_transfer():
            cl.enqueue_copy(device.queue, out, staging)
        return out.view(np.bool_)
