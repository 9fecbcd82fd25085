"""Enqueueing a fovea kernel: one work-group per fovea, of the work-items the kernel was built for
(one, or a PE kernel's NDRange lanes: ``-DFOVEACL_WORK_ITEMS``, see :func:`work_items_defines`)."""

from __future__ import annotations

import pyopencl as cl

from foveacl.runtime.active import FOVEA_LIST_DEFINE, FoveaList
from foveacl.runtime.device import DeviceContext
from foveacl.runtime.kernel_cache import scalar_arg, scalar_key

KernelName = tuple[str, str]
"""(kernel file relative to the kernel root, kernel function name)."""

FLAGS_DEFINE = ("-DFOVEACL_FLAGS=1",)
"""Build option that synthesises the status lines (white, black, change) into binary kernels."""


def work_items_defines(work_items: int) -> tuple[str, ...]:
    """Build options of a PE kernel with ``work_items`` work-items per fovea (none for one: the
    single work-item kernel)."""
    return (f"-DFOVEACL_WORK_ITEMS={work_items}",) if work_items > 1 else ()


def launch(
    device: DeviceContext,
    kernel: KernelName,
    count: int,
    *args: cl.MemoryObjectHolder | float | int,
    defines: tuple[str, ...] = (),
    active: FoveaList | None = None,
    prelude: str = "",
) -> cl.Event | None:
    """Enqueue ``kernel`` over ``count`` foveas: global size (count * W,), local size (W,), W
    the work-group size the kernel was built for (``reqd_work_group_size``).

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
    knl, width, scalars = device.kernels.launchable(kernel[0], kernel[1], defines, prelude)
    queue = device.queue
    held = []
    for index, value in enumerate(args):
        if type(value) in (float, int):
            # set only when changed: clSetKernelArg of a scalar costs about 10 us on PoCL,
            # forty times a buffer's
            key = scalar_key(value)
            if scalars.get(index) != key:
                knl.set_arg(index, scalar_arg(value))
                scalars[index] = key
            continue
        knl.set_arg(index, value)
        if getattr(value, "home_queue", None) is not queue:
            held.append(value)
    event = cl.enqueue_nd_range_kernel(queue, knl, (count * width,), (width,))
    if held:
        device.hold(*held)
    device.log_launch(kernel[1], event)
    return event
