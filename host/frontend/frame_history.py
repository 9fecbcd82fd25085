"""The frame memory's earlier frames: the last few camera frames kept on the device.

The paper's frame memory holds "several input frames ... for further analysis" (section 5.2).
:class:`FrameHistory` keeps copies of the preprocessor's frame (a device-to-device copy a frame,
no upload) with their frame numbers, so that a unit can compare this frame with one a few frames
earlier: the background-motion probe (``kernels/dma/motion_probe.cl``) does.
"""

from __future__ import annotations

from collections import deque

import pyopencl as cl

from foveacl.errors import InputValueError
from foveacl.frontend.frame_memory import DeviceFrame


class FrameHistory:
    """The last ``depth`` frames that went through a frame memory, newest last.

    Parameters
    ----------
    frame : DeviceFrame
        The frame memory whose frames are kept (the preprocessor's).
    depth : int
        Frames kept, at least 1.
    """

    def __init__(self, frame: DeviceFrame, depth: int) -> None:
        if depth < 1:
            raise InputValueError(f"depth: expected at least 1 frame, got {depth}")
        self.frame = frame
        self._free = [
            DeviceFrame.allocate(frame.width, frame.height, frame.device) for _ in range(depth)
        ]
        self._kept: deque[tuple[int, DeviceFrame]] = deque()

    def remember(self, number: int) -> None:
        """Keep a copy of the frame memory's present frame as frame ``number``."""
        if not self._free:  # full: the oldest frame's memory takes this one
            self._free.append(self._kept.popleft()[1])
        copy = self._free.pop()
        cl.enqueue_copy(self.frame.device.queue, copy.buffer, self.frame.buffer)
        self.frame.device.hold(self.frame.buffer, copy.buffer)
        self._kept.append((number, copy))

    def earlier(self, number: int, frames_back: int) -> tuple[int, DeviceFrame] | None:
        """The kept frame closest to ``frames_back`` frames before frame ``number`` (and not after
        ``number - 1``), with its number; None when nothing earlier is kept."""
        wanted = number - frames_back
        earlier = [(n, f) for n, f in self._kept if n < number]
        if not earlier:
            return None
        return min(earlier, key=lambda kept: (abs(kept[0] - wanted), -kept[0]))
