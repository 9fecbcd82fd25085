"""Launching a processing element: the one path of the op API and of the soft core's step and
batched modes.

Every PE kernel has the instruction word's signature (:mod:`foveacl.ops.pe_signature`), so one
launch serves every row of the registry.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from foveacl.ops.chained_call import chained_call
from foveacl.ops.pe_signature import pe_arguments, pe_defines
from foveacl.ops.registry import ProcessingElement
from foveacl.ops.repeated_call import remember, remembered
from foveacl.runtime.active import ActiveFoveas, FoveaList, fovea_list
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.device import DeviceContext
from foveacl.runtime.launch import launch
from foveacl.runtime.operands import resolve, target
from foveacl.runtime.status import StatusLines

Batch = GrayBatch | BinaryBatch
BATCH_KINDS = {"g": GrayBatch, "b": BinaryBatch}
"""The batch type of each slot kind."""


def execute(
    element: ProcessingElement,
    sources: Sequence[Batch],
    destination: Batch,
    immediate: float,
    *,
    unit: DeviceContext,
    active: FoveaList | None = None,
    flags: bool = False,
) -> StatusLines:
    """Enqueue one PE over device-resident operands on ``unit``'s queue.

    Parameters
    ----------
    element : ProcessingElement
        The registry row.
    sources : sequence of GrayBatch or BinaryBatch
        One batch per source of the row, of its slot kinds.
    destination : GrayBatch or BinaryBatch
        The target slot.
    immediate : float
        Already checked (:meth:`ProcessingElement.check_immediate`).
    unit : DeviceContext
        The queue to launch on.
    active : FoveaList, optional
        Only these foveas.
    flags : bool
        Compute the status lines (binary targets only).

    Returns
    -------
    StatusLines
        Read them (``.read()``) when the flags are wanted; the launch is not waited for.
    """
    status = StatusLines(
        unit, destination.count, flags and element.drives_status, partial=active is not None
    )
    launch(
        unit,
        (element.kernel_file, element.kernel),
        destination.count,
        *pe_arguments(sources, destination, status.buffer, immediate),
        defines=pe_defines(status.enabled, unit.work_items),
        active=active,
    )
    return status


def apply(
    element: ProcessingElement,
    operands: Mapping[str, object],
    immediate: float = 0.0,
    *,
    flags: bool = False,
    device: DeviceContext | None = None,
    out: Batch | None = None,
    active: ActiveFoveas | None = None,
) -> object:
    """The op API's call of one PE: operands checked and placed, the target made, the PE run.

    Two plain calls on batches skip most of it: ``x = op(x)`` makes its target from the pool and
    enqueues (:mod:`foveacl.ops.chained_call`), and a call into ``out`` that repeats the last call
    into ``out`` enqueues the kernel bound to that call (:mod:`foveacl.ops.repeated_call`).

    Parameters
    ----------
    element : ProcessingElement
    operands : mapping of str to numpy.ndarray or batch
        The sources by argument name, in the row's order (their names appear in messages).
    immediate : float
        Already checked.
    flags, device, out, active
        As every op of :mod:`foveacl.ops.gray` and :mod:`foveacl.ops.binary` takes them.

    Returns
    -------
    numpy.ndarray or batch, and Flags when ``flags`` is set
    """
    sources = tuple(operands.values())
    bare = not flags and active is None and device is None
    if bare and out is None:
        fresh = chained_call(element, sources, immediate)
        if fresh is not None:
            return fresh
    plain = bare and out is not None  # a call into ``out`` that a bound call can repeat
    if plain:
        call = remembered(element, sources, out, immediate)
        if call is not None:
            return call.run(out)
    resolved = resolve(device, operands, element.sources)
    result = target(out, resolved, BATCH_KINDS[element.target], flags)
    foveas = fovea_list(active, resolved.device, resolved.count, out is not None)
    status = execute(
        element,
        list(resolved.batches.values()),
        result,
        immediate,
        unit=resolved.device,
        active=foveas,
        flags=flags,
    )
    if plain and all(
        given is batch for given, batch in zip(sources, resolved.batches.values(), strict=True)
    ):
        remember(element, sources, out, immediate, resolved.device)  # every operand a batch
    value = resolved.result(result)
    return (value, resolved.per_fovea(status.read())) if flags else value
