"""The op API's fast path: a call repeated on the same device-resident operands.

A loop of ``op(x, out=y)`` on batches checks and places the same operands on every call, and sets
the same kernel arguments.  The target batch remembers its last call (:class:`RepeatedCall`); the
second identical call in a row builds a ``cl.Kernel`` of its own for it, its arguments set once,
and every later identical call only checks that the operands are the same batch objects, still
held, and enqueues that kernel: the host cost of a bare pyopencl enqueue plus a few identity tests
(issue 14's "host overhead per call").

Only the plain form takes the fast path: every operand a batch, ``out=`` given, no ``flags``, no
``active``, no ``device``.  Any other call, and any call that differs from the remembered one,
takes the checked path of :func:`foveacl.ops.execute.apply`, which raises on bad operands.

The record holds its operand batches (not their memory once they are released), so a source batch
lives on, at most, until the next different call into the same target or the target's release.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import pyopencl as cl

from foveacl.ops.pe_signature import pe_arguments, pe_defines
from foveacl.ops.registry import ProcessingElement
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.device import DeviceContext
from foveacl.runtime.kernel_cache import scalar_arg, scalar_key

Batch = GrayBatch | BinaryBatch


@dataclass(eq=False)
class RepeatedCall:
    """The last op written into one target batch, and, once repeated, its own bound kernel.

    Attributes
    ----------
    element : ProcessingElement
        The PE of the call.
    sources : tuple of GrayBatch or BinaryBatch
        Its operands, compared by identity (a batch's memory never changes while it is held).
    immediate : object
        The immediate's bits (:func:`~foveacl.runtime.kernel_cache.scalar_key`).
    unit : DeviceContext
        The queue the call ran on (the operands' device).
    kernel : pyopencl.Kernel or None
        Built on the first repeat, its arguments set once; None before.
    sizes : tuple of tuple of int
        The global and local sizes of ``kernel``'s launch: one work-group of its width a fovea of
        the target (whose count never changes).
    foreign : bool
        Some operand's memory is not from ``unit``'s own pool, so each launch must
        :meth:`~foveacl.runtime.device.DeviceContext.hold` it.
    """

    element: ProcessingElement
    sources: tuple[Batch, ...]
    immediate: object
    unit: DeviceContext
    kernel: cl.Kernel | None = None
    sizes: tuple[tuple[int], tuple[int]] = ((1,), (1,))
    foreign: bool = False

    def matches(
        self, element: ProcessingElement, sources: Sequence[object], immediate: float
    ) -> bool:
        """The call ``element(*sources)`` with ``immediate`` is this one again, every operand
        still held."""
        if element is not self.element or len(sources) != len(self.sources):
            return False
        for given, remembered in zip(sources, self.sources, strict=True):
            if given is not remembered or remembered.released:
                return False
        return scalar_key(float(immediate)) == self.immediate

    def run(self, target: Batch) -> Batch:
        """Enqueue the bound kernel into ``target`` (not released: checked by the caller)."""
        unit = self.unit
        event = cl.enqueue_nd_range_kernel(unit.queue, self.kernel, *self.sizes)
        if self.foreign:
            unit.hold(*(source.buffer for source in self.sources), target.buffer)
        unit.log_launch(self.element.kernel, event)
        return target


def remembered(
    element: ProcessingElement, sources: Sequence[object], target: Batch, immediate: float
) -> RepeatedCall | None:
    """The target's bound call when ``element(*sources)`` repeats it, else None."""
    call = target.last_call
    if call is None or call.kernel is None or target.released:
        return None
    return call if call.matches(element, sources, immediate) else None


def remember(
    element: ProcessingElement,
    sources: Sequence[Batch],
    target: Batch,
    immediate: float,
    unit: DeviceContext,
) -> None:
    """After a checked call of ``element(*sources)`` into ``target`` on ``unit``: note it on the
    target, binding a kernel of its own when it repeats the call noted before."""
    previous = target.last_call
    if (
        previous is None
        or previous.unit is not unit
        or not previous.matches(element, sources, immediate)
    ):
        target.last_call = RepeatedCall(element, tuple(sources), scalar_key(float(immediate)), unit)
        return
    kernel = cl.Kernel(
        unit.kernels.program(element.kernel_file, pe_defines(False, unit.work_items)),
        element.kernel,
    )
    *buffers, value = pe_arguments(sources, target, unit.unused_flags_buffer, immediate)
    kernel.set_args(*buffers, scalar_arg(value))
    width = unit.kernels.work_group_width(kernel)
    previous.sizes = ((target.count * width,), (width,))
    previous.foreign = any(getattr(b, "home_queue", None) is not unit.queue for b in buffers)
    previous.kernel = kernel  # last: a record with a kernel is complete
