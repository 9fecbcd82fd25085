"""The binary fovea processor (paper section 5.4): bit-parallel morphology and logic.

A binary fovea is 128 rows of 128 bits; every PE computes all the pixels of a row at once, as the
FPGA's linear array of 128 one-bit processors does.  Every op takes bool (or 0/1 integer) numpy
arrays of shape (N, 128, 128) or (128, 128), or :class:`~foveacl.runtime.batch.BinaryBatch`
operands, and returns bool numpy with the leading shape of its first operand, or a batch when any
operand (or ``out=``) is one.

``flags=True`` also returns :class:`~foveacl.runtime.status.Flags`: the per-fovea global white,
black and change signals, computed on the device while the rows stream past.

Each op runs a row of the op registry (:mod:`foveacl.ops.registry`); the kernel files are under
``kernels/binary/``, and their headers give the border rules.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable

import numpy as np

from foveacl.errors import InputTypeError
from foveacl.ops.execute import apply
from foveacl.ops.registry import REGISTRY
from foveacl.runtime.active import ActiveFoveas
from foveacl.runtime.batch import BinaryBatch
from foveacl.runtime.device import DeviceContext
from foveacl.runtime.status import Flags

BinaryOperand = np.ndarray | BinaryBatch
BinaryResult = np.ndarray | BinaryBatch | tuple[np.ndarray | BinaryBatch, Flags]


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
        Use the cross ``[[0,1,0],[1,1,1],[0,1,0]]`` instead of the full square (PE
        ``binary.erode_cross``).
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
    element = REGISTRY["binary.erode_cross" if cross else "binary.erode"]
    return apply(element, {"x": x}, flags=flags, device=device, out=out, active=active)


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
    element = REGISTRY["binary.dilate_cross" if cross else "binary.dilate"]
    return apply(element, {"x": x}, flags=flags, device=device, out=out, active=active)


def _binary_op(mnemonic: str, arguments: tuple[str, ...], doc: str) -> Callable[..., BinaryResult]:
    """The op of the registry row ``mnemonic``, whose sources are named ``arguments`` (passed by
    position or by name)."""
    element = REGISTRY[mnemonic]
    name = mnemonic.split(".")[1]

    def op(
        *positional: BinaryOperand,
        flags: bool = False,
        device: DeviceContext | None = None,
        out: BinaryBatch | None = None,
        active: ActiveFoveas | None = None,
        **by_name: BinaryOperand,
    ) -> BinaryResult:
        operands = _operands(op.__name__, arguments, positional, by_name)
        return apply(element, operands, flags=flags, device=device, out=out, active=active)

    keyword = inspect.Parameter.KEYWORD_ONLY
    op.__signature__ = inspect.Signature(
        [inspect.Parameter(a, inspect.Parameter.POSITIONAL_OR_KEYWORD) for a in arguments]
        + [inspect.Parameter(o, keyword, default=d) for o, d in _OPTIONS.items()]
    )
    op.__name__ = op.__qualname__ = "logic_" + name if name in ("and", "or", "xor", "not") else name
    op.__doc__ = f"{doc} (PE ``{mnemonic}``).  Arguments as :func:`erode`."
    return op


_OPTIONS = {"flags": False, "device": None, "out": None, "active": None}


def _operands(
    function: str,
    arguments: tuple[str, ...],
    positional: tuple[BinaryOperand, ...],
    by_name: dict[str, BinaryOperand],
) -> dict[str, BinaryOperand]:
    """The operands of a call by argument name, as Python binds them."""
    unknown = sorted(set(by_name) - set(arguments))
    if unknown:
        raise InputTypeError(f"{function}() got an unexpected argument {unknown[0]!r}")
    if len(positional) > len(arguments):
        raise InputTypeError(
            f"{function}() takes {len(arguments)} operand(s), got {len(positional)}"
        )
    named = dict(zip(arguments, positional, strict=False))
    twice = sorted(set(named) & set(by_name))
    if twice:
        raise InputTypeError(f"{function}() got operand {twice[0]!r} twice")
    named.update(by_name)
    missing = [a for a in arguments if a not in named]
    if missing:
        raise InputTypeError(f"{function}() is missing operand {missing[0]!r}")
    return {a: named[a] for a in arguments}


remove_single_pixels = _binary_op(
    "binary.remove_single_pixels", ("x",), "Clear every white pixel that has no white 8-neighbour"
)
reconstruct = _binary_op(
    "binary.reconstruct",
    ("marker", "mask"),
    "Binary reconstruction by dilation, 8-connected: the parts of ``mask`` that ``marker`` "
    "touches.  Equal to ``skimage.morphology.reconstruction(marker & mask, mask)``; iterates on "
    "the device until its change flag stays clear (the bound, ``FOVEA_PIXELS + 1`` passes, is "
    "never reached before the fixed point)",
)
logic_and = _binary_op("binary.and", ("a", "b"), "``a & b``")
logic_or = _binary_op("binary.or", ("a", "b"), "``a | b``")
logic_xor = _binary_op("binary.xor", ("a", "b"), "``a ^ b``")
logic_not = _binary_op("binary.not", ("x",), "``~x``")


def pack(x: np.ndarray, *, device: DeviceContext | None = None) -> BinaryBatch:
    """Pack a bool array into a device-resident batch (the ``binary_pack`` kernel)."""
    return BinaryBatch.from_numpy(x, device)


def unpack(batch: BinaryBatch) -> np.ndarray:
    """Unpack a batch into bool (N, 128, 128) (the ``binary_unpack`` kernel)."""
    if not isinstance(batch, BinaryBatch):
        raise InputTypeError(f"batch: expected a BinaryBatch, got {type(batch).__name__}")
    return batch.to_numpy()
