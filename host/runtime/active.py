"""Active fovea lists: which foveas of a batch an op works on.

The soft core stops issuing a fovea once it is done (its loop's change flag cleared, its candidate
mask is black).  An op given ``active=`` runs only on those foveas, through kernels built with
``-DFOVEACL_FOVEA_LIST=1``; every other fovea of the target slot keeps its content.
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from foveacl.errors import InputValueError
from foveacl.runtime.device import DeviceContext

FOVEA_LIST_DEFINE = "-DFOVEACL_FOVEA_LIST=1"

ActiveFoveas = np.ndarray | list[int]
"""A bool mask over the batch, or fovea indices."""


class FoveaList:
    """Sorted, distinct fovea indices, uploaded for one launch.

    Parameters
    ----------
    device : DeviceContext
    indices : numpy.ndarray
        uint32 indices into the batch.
    """

    def __init__(self, device: DeviceContext, indices: np.ndarray) -> None:
        self.indices = np.ascontiguousarray(indices, dtype=np.uint32)
        self.buffer = device.allocate(self.indices.nbytes) if len(self.indices) else None
        if self.buffer is not None:  # written before the launch that reads it, on its queue
            cl.enqueue_copy(device.queue, self.buffer, self.indices, is_blocking=False)
            device.hold(self.indices, self.buffer)

    def __len__(self) -> int:
        return len(self.indices)


def fovea_list(
    active: ActiveFoveas | None, device: DeviceContext, count: int, has_out: bool
) -> FoveaList | None:
    """Check ``active`` (a bool mask of ``count`` foveas, or indices) and upload it.

    Raises
    ------
    ValueError
        ``active`` without ``out=`` (the slot whose other foveas are kept), a mask of the wrong
        length, or indices out of range or repeated.
    """
    if active is None:
        return None
    if not has_out:
        raise InputValueError("active: needs out=, the target slot whose other foveas are kept")
    selection = np.asarray(active)
    if selection.dtype == np.bool_:
        if selection.shape != (count,):
            raise InputValueError(f"active: a mask of {count} foveas, got shape {selection.shape}")
        return FoveaList(device, np.flatnonzero(selection))
    if selection.ndim != 1 or not np.issubdtype(selection.dtype, np.integer):
        raise InputValueError("active: expected a bool mask or a 1-D array of fovea indices")
    if selection.size and (selection.min() < 0 or selection.max() >= count):
        raise InputValueError(f"active: indices must lie in 0..{count - 1}")
    if len(np.unique(selection)) != len(selection):
        raise InputValueError("active: an index is repeated")
    return FoveaList(device, np.sort(selection))
