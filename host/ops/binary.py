"""The binary fovea processor (paper section 5.4): bit-parallel morphology and logic.

A binary fovea is 128 rows of 128 bits; every PE computes all the pixels of a row at once, as the
FPGA's linear array of 128 one-bit processors does.  Every op takes bool (or 0/1 integer) numpy
arrays of shape (N, 128, 128) or (128, 128), or :class:`~foveacl.runtime.batch.BinaryBatch`
operands, and returns bool numpy with the leading shape of its first operand, or a batch when any
operand (or ``out=``) is one.

``flags=True`` also returns :class:`~foveacl.runtime.status.Flags`: the per-fovea global white,
black and change signals, computed on the device while the rows stream past.

The kernel files are under ``kernels/binary/``; see their headers for the border rules.
"""

from __future__ import annotations

import numpy as np
from foveacl.errors import InputTypeError
from foveacl.runtime.active import ActiveFoveas, fovea_list
from foveacl.runtime.batch import BinaryBatch
from foveacl.runtime.device import DeviceContext
from foveacl.runtime.launch import KernelName, launch
from foveacl.runtime.operands import resolve, target
from foveacl.runtime.status import Flags, StatusLines

NOT_KERNEL = ("binary/logic.cl", "binary_not")

BinaryOperand = np.ndarray | BinaryBatch
BinaryResult = np.ndarray | BinaryBatch | tuple[np.ndarray | BinaryBatch, Flags]


def _run(
    kernel: KernelName,
    operands: dict[str, BinaryOperand],
    flags: bool,
    device: DeviceContext | None,
    out: BinaryBatch | None,
    active: ActiveFoveas | None,
) -> BinaryResult:
    resolved = resolve(device, binary=operands)
    result = target(out, resolved, BinaryBatch)
    foveas = fovea_list(active, resolved.device, resolved.count, out is not None)
    status = StatusLines(resolved.device, resolved.count, flags, partial=foveas is not None)
    sources = [batch.buffer for batch in resolved.batches.values()]
    if kernel == NOT_KERNEL:  # logic kernels all take (a, b, ...); NOT reads a only
        sources *= 2
    launch(
        resolved.device,
        kernel,
        resolved.count,
        *sources,
        result.buffer,
        status.buffer,
        defines=status.defines,
        active=foveas,
    )
    binary = resolved.result(result)
    return (binary, resolved.per_fovea(status.read())) if flags else binary


def erode(
    x: BinaryOperand,
    *,
    cross: bool = False,
    flags: bool = False,
    device: DeviceContext | None = None,
    out: BinaryBatch | None = None,
    active: ActiveFoveas | None = None,
) -> BinaryResult:
    """Erosion by the 3x3 square (or, with ``cross``, the 4-connected cross).

    Equal to ``cv2.erode`` with the same structuring element and its default border: pixels outside
    the fovea do not take part.

    Parameters
    ----------
    x : numpy.ndarray or BinaryBatch
        bool, (N, 128, 128) or (128, 128).
    cross : bool
        Use the cross ``[[0,1,0],[1,1,1],[0,1,0]]`` instead of the full square.
    flags : bool
        Also return the status flags of every output fovea.
    device : DeviceContext, optional
        Where to run numpy operands; default: :func:`foveacl.default_device`.
    out : BinaryBatch, optional
        Target slot to write (and return); the change flag compares against its content.
    active : bool mask or indices, optional
        Work on these foveas only; needs ``out``, whose other foveas keep their content (and
        report all-false flags).

    Returns
    -------
    numpy.ndarray of bool or BinaryBatch, and Flags when ``flags`` is set
    """
    name = "binary_erode_cross" if cross else "binary_erode"
    return _run(("binary/erode.cl", name), {"x": x}, flags, device, out, active)


def dilate(
    x: BinaryOperand,
    *,
    cross: bool = False,
    flags: bool = False,
    device: DeviceContext | None = None,
    out: BinaryBatch | None = None,
    active: ActiveFoveas | None = None,
) -> BinaryResult:
    """Dilation by the 3x3 square (or the cross), as ``cv2.dilate``; arguments as ``erode``."""
    name = "binary_dilate_cross" if cross else "binary_dilate"
    return _run(("binary/dilate.cl", name), {"x": x}, flags, device, out, active)


def remove_single_pixels(
    x: BinaryOperand,
    *,
    flags: bool = False,
    device: DeviceContext | None = None,
    out: BinaryBatch | None = None,
    active: ActiveFoveas | None = None,
) -> BinaryResult:
    """Clear every white pixel that has no white 8-neighbour. Arguments as :func:`erode`."""
    kernel = ("binary/remove_single_pixels.cl", "binary_remove_single_pixels")
    return _run(kernel, {"x": x}, flags, device, out, active)


def reconstruct(
    marker: BinaryOperand,
    mask: BinaryOperand,
    *,
    flags: bool = False,
    device: DeviceContext | None = None,
    out: BinaryBatch | None = None,
    active: ActiveFoveas | None = None,
) -> BinaryResult:
    """Binary reconstruction by dilation, 8-connected: the parts of ``mask`` ``marker`` touches.

    Equal to ``skimage.morphology.reconstruction(marker & mask, mask)``.  Iterates on the device
    until its change flag stays clear; the iteration bound (``FOVEA_PIXELS + 1`` passes) can never
    be reached before the fixed point.

    Parameters
    ----------
    marker, mask : numpy.ndarray or BinaryBatch
        Equal fovea counts.
    flags, device, out
        As for :func:`erode`.
    """
    kernel = ("binary/reconstruct.cl", "binary_reconstruct")
    return _run(kernel, {"marker": marker, "mask": mask}, flags, device, out, active)


def logic_and(
    a: BinaryOperand,
    b: BinaryOperand,
    *,
    flags: bool = False,
    device: DeviceContext | None = None,
    out: BinaryBatch | None = None,
    active: ActiveFoveas | None = None,
) -> BinaryResult:
    """``a & b``. Arguments as :func:`erode`."""
    return _run(("binary/logic.cl", "binary_and"), {"a": a, "b": b}, flags, device, out, active)


def logic_or(
    a: BinaryOperand,
    b: BinaryOperand,
    *,
    flags: bool = False,
    device: DeviceContext | None = None,
    out: BinaryBatch | None = None,
    active: ActiveFoveas | None = None,
) -> BinaryResult:
    """``a | b``. Arguments as :func:`erode`."""
    return _run(("binary/logic.cl", "binary_or"), {"a": a, "b": b}, flags, device, out, active)


def logic_xor(
    a: BinaryOperand,
    b: BinaryOperand,
    *,
    flags: bool = False,
    device: DeviceContext | None = None,
    out: BinaryBatch | None = None,
    active: ActiveFoveas | None = None,
) -> BinaryResult:
    """``a ^ b``. Arguments as :func:`erode`."""
    return _run(("binary/logic.cl", "binary_xor"), {"a": a, "b": b}, flags, device, out, active)


def logic_not(
    x: BinaryOperand,
    *,
    flags: bool = False,
    device: DeviceContext | None = None,
    out: BinaryBatch | None = None,
    active: ActiveFoveas | None = None,
) -> BinaryResult:
    """``~x``. Arguments as :func:`erode`."""
    return _run(NOT_KERNEL, {"x": x}, flags, device, out, active)


def pack(x: np.ndarray, *, device: DeviceContext | None = None) -> BinaryBatch:
    """Pack a bool array into a device-resident batch (the ``binary_pack`` kernel)."""
    return BinaryBatch.from_numpy(x, device)


def unpack(batch: BinaryBatch) -> np.ndarray:
    """Unpack a batch into bool (N, 128, 128) (the ``binary_unpack`` kernel)."""
    if not isinstance(batch, BinaryBatch):
        raise InputTypeError(f"batch: expected a BinaryBatch, got {type(batch).__name__}")
    return batch.to_numpy()
