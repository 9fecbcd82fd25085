"""The op API's fast path for the chained form ``x = op(x)`` on batches.

A loop of ``x = op(x)`` on device-resident batches makes a fresh target from the device's memory
pool on every call.  The checked path (:func:`foveacl.ops.execute.apply`) resolves the operands,
builds a status record and a fovea list that such a call does not use, and checks the fovea count
of the new batch twice.  :func:`chained_call` does only what the call needs: it checks that every
operand is a held batch of its slot kind, of one fovea count, on one queue; takes the target from
that queue's pool (uninitialised: an op without ``flags`` never reads its target, see
:func:`foveacl.runtime.operands.target`); and enqueues the PE.

Only the plain chained form takes it: every operand a batch, no ``out=``, ``flags``, ``active``
or ``device``.  Any call it does not serve (numpy operands, a released batch, counts that differ,
batches of several queues) returns None, and the checked path then runs and raises where the call
is wrong, with its messages.
"""

from __future__ import annotations

from collections.abc import Sequence

from foveacl.ops.pe_signature import pe_arguments, pe_defines
from foveacl.ops.registry import ProcessingElement
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.launch import launch

Batch = GrayBatch | BinaryBatch
_KINDS = {"g": GrayBatch, "b": BinaryBatch}


def chained_call(
    element: ProcessingElement, sources: Sequence[object], immediate: float
) -> Batch | None:
    """Run ``element(*sources)`` into a fresh pooled batch, or None when the call is not the plain
    chained form on batches of one queue.

    Parameters
    ----------
    element : ProcessingElement
        The registry row.
    sources : sequence of object
        The operands in the row's order.
    immediate : float
        Already checked (:meth:`ProcessingElement.check_immediate`).

    Returns
    -------
    GrayBatch or BinaryBatch or None
        The new batch (the launch is not waited for), or None: take the checked path.
    """
    first = sources[0]
    unit = getattr(first, "device", None)
    count = getattr(first, "count", None)
    for source, kind in zip(sources, element.sources, strict=True):
        if type(source) is not _KINDS[kind] or source.released:
            return None
        if source.count != count or source.device is not unit:
            return None
    kind = _KINDS[element.target]
    result = kind(unit, unit.allocate(count * kind.fovea_bytes), count)
    launch(
        unit,
        (element.kernel_file, element.kernel),
        count,
        *pe_arguments(sources, result, unit.unused_flags_buffer, immediate),
        defines=pe_defines(False, unit.work_items),
    )
    return result
