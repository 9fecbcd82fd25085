"""Resolving an op's operands: checked, on one device, equal in fovea count.

Numpy operands are checked and uploaded; batch operands are used where they are.  The result comes
back as numpy when every operand was numpy (with the leading shape of the first operand), and as a
device-resident batch otherwise.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from foveacl.errors import InputTypeError, InputValueError
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.checks import binary_array, gray_array
from foveacl.runtime.device import DeviceContext, default_device


@dataclass
class Operands:
    """The resolved operands of one op call.

    Attributes
    ----------
    device : DeviceContext
        Where the op runs (its queue): ``device=``, else the batches' device, else the default
        device.  A ``device=`` that is another queue of the batches' context is allowed.
    count : int
        Foveas per operand.
    batches : dict of str to GrayBatch or BinaryBatch
        Each operand, on the device.
    as_numpy : bool
        Every operand was a numpy array: results go back to numpy.
    squeeze : bool
        The first operand was a single (128, 128) fovea: numpy results drop the batch axis.
    """

    device: DeviceContext
    count: int
    batches: dict[str, GrayBatch | BinaryBatch]
    as_numpy: bool
    squeeze: bool

    def __getitem__(self, name: str) -> GrayBatch | BinaryBatch:
        return self.batches[name]

    def result(self, batch: GrayBatch | BinaryBatch) -> GrayBatch | BinaryBatch | np.ndarray:
        """``batch`` itself, or its numpy copy when the call was made with numpy operands."""
        if not self.as_numpy:
            return batch
        array = batch.to_numpy()
        return array[0] if self.squeeze else array

    def per_fovea(self, values: np.ndarray) -> np.ndarray:
        """Shape a per-fovea array like the result's leading shape."""
        return values[0] if self.as_numpy and self.squeeze else values


def resolve(
    device: DeviceContext | None, operands: Mapping[str, object], kinds: Sequence[str]
) -> Operands:
    """Check, place and count the operands of one op.

    Parameters
    ----------
    device : DeviceContext, optional
        The caller's ``device=``; must agree with the device of any batch operand.
    operands : mapping of str to array or batch
        The operands by argument name, in argument order.
    kinds : sequence of str
        Each operand's kind, ``"g"`` (gray) or ``"b"`` (binary), as a PE's ``sources``.

    Raises
    ------
    ValueError
        An operand of the wrong kind, shape, dtype or value; batches on different devices; fovea
        counts that differ.
    """
    batches: dict[str, GrayBatch | BinaryBatch] = {}
    arrays: dict[str, np.ndarray] = {}
    count = first = None
    for (name, value), kind in zip(operands.items(), kinds, strict=True):
        batch_type = BATCH_TYPES[kind]
        if isinstance(value, batch_type):  # device-resident: checked where it was made
            value.check_usable()
            batches[name] = value
            size = value.count
        else:
            arrays[name] = _checked_array(name, value, batch_type, CHECKS[kind])
            size = len(arrays[name])
        if first is None:
            first, count = name, size
            squeeze = isinstance(value, np.ndarray) and value.ndim == 2
        elif size != count:
            raise InputValueError(
                f"{name}: a batch of {size} foveas, expected {count} to match {first}"
            )
    device = _operand_device(device, batches)
    if not arrays:
        return Operands(device, count, batches, False, False)
    for name, array in arrays.items():
        batches[name] = _on_device(array, device)
    in_argument_order = {name: batches[name] for name in operands}
    as_numpy = len(arrays) == len(operands)
    return Operands(device, count, in_argument_order, as_numpy, squeeze)


BATCH_TYPES = {"g": GrayBatch, "b": BinaryBatch}
"""The batch type of each operand kind."""
CHECKS = {"g": gray_array, "b": binary_array}
"""The check of a numpy operand of each kind."""


def _checked_array(
    name: str, value: object, batch_type: type, check: Callable[[str, object], np.ndarray]
) -> np.ndarray:
    """A numpy operand, checked; a batch of the other kind is a type error."""
    if isinstance(value, (GrayBatch, BinaryBatch)):
        kind = "gray" if batch_type is GrayBatch else "binary"
        raise InputTypeError(f"{name}: expected a {kind} operand, got a {type(value).__name__}")
    return check(name, value)


def _operand_device(
    device: DeviceContext | None, batches: dict[str, GrayBatch | BinaryBatch]
) -> DeviceContext:
    """Where the op runs: ``device``, else the batches' device, else the default device."""
    if not batches:
        return device or default_device()
    batch_device = None
    for name, batch in batches.items():
        if batch_device is None:
            batch_device, first = batch.device, name
        elif batch.device.context != batch_device.context:
            raise InputValueError(
                f"operands: the batches live on different devices: {name} on "
                f"{batch.device.label}, {first} on {batch_device.label}"
            )
    if device is not None and device.context != batch_device.context:
        raise InputValueError(
            f"device: the batches live on {batch_device.label}, not on {device.label}"
        )
    return device or batch_device


def _on_device(value: object, device: DeviceContext) -> GrayBatch | BinaryBatch:
    if isinstance(value, (GrayBatch, BinaryBatch)):
        return value
    if value.dtype == np.float32:
        return GrayBatch.upload_checked(value, device)
    return BinaryBatch.upload_checked(value, device)


def target(
    out: GrayBatch | BinaryBatch | None,
    operands: Operands,
    kind: type[GrayBatch] | type[BinaryBatch],
    flags: bool = False,
) -> GrayBatch | BinaryBatch:
    """The batch an op writes: ``out`` (checked), or a fresh one from the device's memory pool.

    A fresh target is left uninitialised, except where ``flags`` asks for the status lines of a
    binary result: then it is cleared (all black), as a BRAM slot before its first write, so the
    change flag of an op into a fresh target says whether the result has any white pixel (an op
    without flags never reads its target).  Passing ``out`` makes the op return ``out`` itself
    rather than a numpy copy.
    """
    if out is None:
        if kind is BinaryBatch and flags:
            return BinaryBatch.zeros(operands.count, operands.device)
        return kind.empty(operands.count, operands.device)
    if not isinstance(out, kind):
        raise InputTypeError(f"out: expected a {kind.__name__}, got {type(out).__name__}")
    out.check_usable()
    if out.device.context != operands.device.context:
        raise InputValueError(
            f"out: lives on {out.device.label}, the operands on {operands.device.label}"
        )
    if out.count != operands.count:
        raise InputValueError(f"out: holds {out.count} foveas, the operands {operands.count}")
    if any(out is batch for batch in operands.batches.values()):
        raise InputValueError(
            "out: must not be one of the operands; the target memory is distinct from the sources, "
            "as on the FPGA"
        )
    operands.as_numpy = False
    return out
