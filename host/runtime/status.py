"""The global status lines: per-fovea white, black and change flags computed on the device."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyopencl as cl

from foveacl.runtime.device import DeviceContext
from foveacl.runtime.launch import FLAGS_DEFINE

FLAG_WHITE = 1
FLAG_BLACK = 2
FLAG_CHANGE = 4


@dataclass(frozen=True)
class Flags:
    """Status of an op's output, one entry per fovea.

    Attributes
    ----------
    white : numpy.ndarray of bool
        Every output pixel is 1.
    black : numpy.ndarray of bool
        Every output pixel is 0.
    change : numpy.ndarray of bool
        The output differs from the target slot's previous content (a fresh target is all black).
    """

    white: np.ndarray
    black: np.ndarray
    change: np.ndarray

    @classmethod
    def from_words(cls, words: np.ndarray) -> Flags:
        """Decode the device's status words (bit 0 white, bit 1 black, bit 2 change)."""
        return cls(
            white=(words & FLAG_WHITE) != 0,
            black=(words & FLAG_BLACK) != 0,
            change=(words & FLAG_CHANGE) != 0,
        )

    def __getitem__(self, index) -> Flags:
        return Flags(self.white[index], self.black[index], self.change[index])


class StatusLines:
    """The flags buffer of one launch, and the kernel variant that fills it.

    Parameters
    ----------
    device : DeviceContext
    count : int
        Foveas in the launch.
    enabled : bool
        Build the kernel with the status lines; otherwise the kernel variant without them is used
        and gets the device's small placeholder buffer, which it never touches.
    partial : bool
        The launch covers only some foveas (``active=``); the others report all-false flags.
    """

    def __init__(
        self, device: DeviceContext, count: int, enabled: bool, partial: bool = False
    ) -> None:
        self.device = device
        self.enabled = enabled
        self.count = count
        if not enabled:
            self.buffer = device.unused_flags_buffer
        elif partial:  # foveas left out of the launch read as all-false
            self.buffer = device.allocate_cleared(4 * count)
        else:
            self.buffer = device.allocate(4 * count)

    @property
    def defines(self) -> tuple[str, ...]:
        """The build options of the kernel variant to launch."""
        return FLAGS_DEFINE if self.enabled else ()

    def read(self) -> Flags:
        """Wait for the device and decode the flags of every fovea."""
        words = np.empty(self.count, np.uint32)
        with self.device.blocking_transfer():
            cl.enqueue_copy(self.device.queue, words, self.buffer)
        return Flags.from_words(words)
