"""The instruction word's signature of every PE kernel (``kernels/common/foveacl.h``): sources ``a``
and ``b`` (a one-source PE gets ``a`` twice), target ``dst``, the status lines and the immediate;
and the build options of a PE kernel's variant.  The checked launch
(:func:`foveacl.ops.execute.execute`) and the bound kernel of a repeated call
(:mod:`foveacl.ops.repeated_call`) both set their arguments from here.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import pyopencl as cl

from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.launch import FLAGS_DEFINE, work_items_defines

Buffer = cl.MemoryObjectHolder


def pe_arguments(
    sources: Sequence[GrayBatch | BinaryBatch],
    destination: GrayBatch | BinaryBatch,
    status: Buffer,
    immediate: float,
) -> tuple[Buffer, Buffer, Buffer, Buffer, float]:
    """The kernel arguments of one PE launch: ``a``, ``b``, ``dst``, the status lines' buffer and
    the immediate (a Python float: float32 in the kernel)."""
    first = sources[0].buffer
    second = sources[1].buffer if len(sources) > 1 else first
    return first, second, destination.buffer, status, float(immediate)


@functools.cache
def pe_defines(flags: bool, work_items: int) -> tuple[str, ...]:
    """The build options of a PE kernel with or without status lines, of ``work_items``."""
    return (*(FLAGS_DEFINE if flags else ()), *work_items_defines(work_items))
