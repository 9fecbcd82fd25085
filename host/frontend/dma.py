"""The fovea DMA (paper section 5.3, ``kernels/dma/cutout.cl``): foveas from the frame memory.

One launch copies every placed fovea of a frame out of the frame memory into a gray fovea batch,
without a round trip through the host; pixels a fovea reaches past the frame's right or bottom
edge replicate its last column and row.
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from foveacl.frontend.frame_memory import DeviceFrame
from foveacl.frontend.placement import Placement
from foveacl.runtime.batch import GrayBatch
from foveacl.runtime.device import DeviceContext
from foveacl.runtime.launch import launch


def cut_out(
    frame: DeviceFrame, placement: Placement, device: DeviceContext, capacity: int = 0
) -> GrayBatch | None:
    """Cut the foveas of ``placement`` out of ``frame`` in one launch on ``device``'s queue.

    Parameters
    ----------
    frame : DeviceFrame
        The complete frame (its tile counts have been read, so no kernel is still writing it).
    placement : Placement
        The foveas, their top-left corners on 32-pixel boundaries.
    device : DeviceContext
        The DMA's queue: the frame's device or another queue of its context.
    capacity : int
        Foveas the batch's memory is allocated for, at least the placement's: a frame budget
        gives every frame's batch one block of the memory pool, whatever its fovea count.

    Returns
    -------
    GrayBatch or None
        The foveas in placement order, float32; None when the placement is empty.
    """
    if not len(placement):
        return None
    origins = np.ascontiguousarray(placement.foveas[:, :2], np.int32)
    mf = cl.mem_flags
    origin_buffer = cl.Buffer(device.context, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=origins)
    room = max(capacity, len(placement)) * GrayBatch.fovea_bytes
    batch = GrayBatch(device, device.allocate(room), len(placement))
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
