"""The grayscale fovea processor (paper section 5.3): 3x3 neighbourhood PEs on float32 foveas.

Every op takes numpy arrays of shape (N, 128, 128) or (128, 128) (uint8 or float32) or
:class:`~foveacl.runtime.batch.GrayBatch` operands, runs one work-group per fovea on the device,
and returns numpy with the leading shape of its first operand, or a batch when any operand (or
``out=``) is one.  Border rule of every neighbourhood op: replicate.

Each op runs a row of the op registry (:mod:`foveacl.ops.registry`); the kernel files, one per PE,
are under ``kernels/gray/``, and their headers give the arithmetic.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from foveacl.machine.dimensions import EDGE_MASKS, EDGE_ORIENTATIONS, LAPLACIAN
from foveacl.ops.execute import apply, execute
from foveacl.ops.registry import REGISTRY, float32_value
from foveacl.runtime.active import ActiveFoveas, fovea_list
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.checks import whole_number
from foveacl.runtime.device import DeviceContext
from foveacl.runtime.operands import resolve, target
from foveacl.runtime.status import Flags

__all__ = [
    "EDGE_MASKS",
    "EDGE_ORIENTATIONS",
    "LAPLACIAN",
    "abs",
    "add",
    "diffusion",
    "edge",
    "local_average",
    "mul",
    "sub",
    "threshold",
]
"""The ops, and the masks their kernels are built with (from :mod:`foveacl.machine.dimensions`)."""

GrayOperand = np.ndarray | GrayBatch
GrayResult = np.ndarray | GrayBatch

MAX_DIFFUSION_STEPS = 128 * 128
"""Steps one :func:`diffusion` call takes at most: a fovea's pixel count, more than it takes to
flatten any fovea (heat spreads about sqrt(steps) pixels)."""


def local_average(
    x: GrayOperand,
    *,
    device: DeviceContext | None = None,
    out: GrayBatch | None = None,
    active: ActiveFoveas | None = None,
) -> GrayResult:
    """3x3 mean, ``cv2.blur(x, (3, 3), borderType=cv2.BORDER_REPLICATE)``.

    Parameters
    ----------
    x : numpy.ndarray or GrayBatch
        (N, 128, 128) or (128, 128), uint8 or float32.
    device : DeviceContext, optional
        Where to run numpy operands; default: :func:`foveacl.default_device`.
    out : GrayBatch, optional
        Target batch to write (and return).
    active : bool mask or indices, optional
        Work on these foveas only; needs ``out``, whose other foveas keep their content.

    Returns
    -------
    numpy.ndarray or GrayBatch
        float32, shaped like ``x``.
    """
    return apply(REGISTRY["gray.local_average"], {"x": x}, device=device, out=out, active=active)


def diffusion(
    x: GrayOperand,
    steps: int = 1,
    rate: float = 0.25,
    *,
    unstable: bool = False,
    device: DeviceContext | None = None,
    out: GrayBatch | None = None,
    active: ActiveFoveas | None = None,
) -> GrayResult:
    """``steps`` explicit diffusion steps, each ``x + rate * L(x)``, L the 4-neighbour Laplacian.

    Parameters
    ----------
    x : numpy.ndarray or GrayBatch
    steps : int
        Number of steps, 1 to :data:`MAX_DIFFUSION_STEPS` (one FPGA instruction each).
    rate : float
        Step size; the scheme is stable for ``0 <= rate <= 0.25``
        (:data:`~foveacl.ops.registry.STABLE_DIFFUSION_RATE`), and other rates are refused.
    unstable : bool
        Run any finite float32 rate, unstable or not.
    device, out, active
        As for :func:`local_average`.

    Returns
    -------
    numpy.ndarray or GrayBatch

    Raises
    ------
    InputValueError
        A step count out of range, a rate that is not finite or (without ``unstable``) outside
        the stable range.
    InputTypeError
        A step count that is not an integer, a rate that is not a number.
    """
    steps = whole_number("steps", steps, 1, MAX_DIFFUSION_STEPS)
    element = REGISTRY["gray.diffusion"]
    rate = float32_value("rate", rate) if unstable else element.check_immediate(rate, "rate")
    operands = resolve(device, {"x": x}, element.sources)
    result = target(out, operands, GrayBatch)
    foveas = fovea_list(active, operands.device, operands.count, out is not None)
    scratch = GrayBatch.empty(operands.count, operands.device) if steps > 1 else None
    source = operands["x"]
    for step in range(int(steps)):  # ping-pong so that the last step lands in result
        step_target = result if (steps - 1 - step) % 2 == 0 else scratch
        execute(element, [source], step_target, rate, unit=operands.device, active=foveas)
        source = step_target
    return operands.result(result)


def edge(
    x: GrayOperand,
    orientation: int,
    *,
    device: DeviceContext | None = None,
    out: GrayBatch | None = None,
    active: ActiveFoveas | None = None,
) -> GrayResult:
    """Orientation-selective edge response: ``cv2.filter2D(x, -1, EDGE_MASKS[orientation])``.

    Border: replicate (``borderType=cv2.BORDER_REPLICATE``), as every gray neighbourhood PE.

    Parameters
    ----------
    x : numpy.ndarray or GrayBatch
    orientation : {0, 45, 90, 135}
        Gradient direction in degrees; see :data:`foveacl.machine.dimensions.EDGE_MASKS`.
    device, out, active
        As for :func:`local_average`.
    """
    element = REGISTRY["gray.edge"]
    degrees = element.check_immediate(orientation, "orientation")
    return apply(element, {"x": x}, degrees, device=device, out=out, active=active)


def threshold(
    x: GrayOperand,
    level: float | GrayOperand,
    *,
    flags: bool = False,
    device: DeviceContext | None = None,
    out: BinaryBatch | None = None,
    active: ActiveFoveas | None = None,
) -> np.ndarray | BinaryBatch | tuple[np.ndarray | BinaryBatch, Flags]:
    """Binarise: ``x > level``, into a packed binary fovea.

    Parameters
    ----------
    x : numpy.ndarray or GrayBatch
    level : float, numpy.ndarray or GrayBatch
        One threshold for every pixel (compared in float32), or a per-pixel threshold batch shaped
        like ``x``.
    flags : bool
        Also return the white / black / change status of each output fovea.
    device : DeviceContext, optional
    out : BinaryBatch, optional
        Target slot; the change flag compares against its previous content.
    active : bool mask or indices, optional
        Work on these foveas only; needs ``out``.

    Returns
    -------
    numpy.ndarray of bool or BinaryBatch, and Flags when ``flags`` is set
    """
    options = {"flags": flags, "device": device, "out": out, "active": active}
    if isinstance(level, (np.ndarray, GrayBatch)):
        return apply(REGISTRY["gray.threshold_map"], {"x": x, "level": level}, **options)
    element = REGISTRY["gray.threshold"]
    return apply(element, {"x": x}, element.check_immediate(level, "level"), **options)


def _arithmetic(name: str, symbol: str) -> Callable[..., GrayResult]:
    """The op of the two-operand PE ``gray.NAME`` and its immediate form ``gray.NAME_imm``."""
    with_batch, with_scalar = REGISTRY[f"gray.{name}"], REGISTRY[f"gray.{name}_imm"]

    def op(
        a: GrayOperand,
        b: float | GrayOperand,
        *,
        device: DeviceContext | None = None,
        out: GrayBatch | None = None,
        active: ActiveFoveas | None = None,
    ) -> GrayResult:
        options = {"device": device, "out": out, "active": active}
        if isinstance(b, (np.ndarray, GrayBatch)):
            return apply(with_batch, {"a": a, "b": b}, **options)
        return apply(with_scalar, {"a": a}, with_scalar.check_immediate(b, "b"), **options)

    op.__name__ = op.__qualname__ = name
    op.__doc__ = (
        f"``a {symbol} b`` in float32; ``b`` a gray batch shaped like ``a`` (PE ``gray.{name}``) "
        f"or a scalar (PE ``gray.{name}_imm``).  Arguments as :func:`local_average`."
    )
    return op


add = _arithmetic("add", "+")
sub = _arithmetic("sub", "-")
mul = _arithmetic("mul", "*")


def abs(  # noqa: A001 - the PE is called abs
    x: GrayOperand,
    *,
    device: DeviceContext | None = None,
    out: GrayBatch | None = None,
    active: ActiveFoveas | None = None,
) -> GrayResult:
    """``|x|``. Arguments as :func:`local_average`."""
    return apply(REGISTRY["gray.abs"], {"x": x}, device=device, out=out, active=active)
