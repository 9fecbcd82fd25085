"""Enqueueing a fovea kernel: one work-group of one work-item per fovea."""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from foveacl.runtime.active import FOVEA_LIST_DEFINE, FoveaList
from foveacl.runtime.device import DeviceContext

KernelName = tuple[str, str]
"""(kernel file relative to the kernel root, kernel function name)."""

FLAGS_DEFINE = ("-DFOVEACL_FLAGS=1",)
"""Build option that synthesises the status lines (white, black, change) into binary kernels."""


def launch(
    device: DeviceContext,
    kernel: KernelName,
    count: int,
    *args: cl.Buffer | float | int,
    defines: tuple[str, ...] = (),
    active: FoveaList | None = None,
    prelude: str = "",
) -> cl.Event | None:
    """Enqueue ``kernel`` over ``count`` foveas: global size (count,), local size (1,).

    Parameters
    ----------
    device : DeviceContext
    kernel : (str, str)
        Kernel file and function name.
    count : int
        Number of foveas, one work-group each.
    *args
        Buffers, and Python floats (passed as float32) or ints (as int32).
    defines : tuple of str
        Build options selecting a variant, e.g. :data:`FLAGS_DEFINE`.
    active : FoveaList, optional
        Run only these foveas (one work-group each); the kernel variant built with the fovea list
        is used.
    prelude : str
        Generated source put before the kernel file's text (the fused interpreter's dispatch).

    Returns
    -------
    pyopencl.Event or None
        Completion of the launch: the "operation done" interrupt of the hardware; None when
        ``active`` is empty and nothing was launched.
    """
    if active is not None:
        if not len(active):
            return None
        defines, args, count = (*defines, FOVEA_LIST_DEFINE), (*args, active.buffer), len(active)
    knl = device.kernels.kernel(kernel[0], kernel[1], defines, prelude)
    knl.set_args(*[_kernel_arg(a) for a in args])
    event = cl.enqueue_nd_range_kernel(device.queue, knl, (count,), (1,))
    device.hold(*args)
    device.log_launch(kernel[1], event)
    return event


def _kernel_arg(value: cl.Buffer | float | int) -> cl.Buffer | np.generic:
    if type(value) is float:
        return np.float32(value)
    if type(value) is int:
        return np.int32(value)
    return value
