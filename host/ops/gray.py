"""The grayscale fovea processor (paper section 5.3): 3x3 neighbourhood PEs on float32 foveas.

Every op takes numpy arrays of shape (N, 128, 128) or (128, 128) (uint8 or float32) or
:class:`~foveacl.runtime.batch.GrayBatch` operands, runs one work-group per fovea on the device,
and returns numpy with the leading shape of its first operand, or a batch when any operand (or
``out=``) is one. Border rule of every neighbourhood op: replicate.

The kernel files, one per PE, are under ``kernels/gray/``; see their headers for the arithmetic.
"""

from __future__ import annotations

import numpy as np
from foveacl.errors import InputValueError
from foveacl.machine.dimensions import EDGE_ORIENTATIONS
from foveacl.runtime.active import ActiveFoveas, fovea_list
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.checks import finite_scalar
from foveacl.runtime.device import DeviceContext
from foveacl.runtime.launch import KernelName, launch
from foveacl.runtime.operands import resolve, target
from foveacl.runtime.status import Flags, StatusLines

GrayOperand = np.ndarray | GrayBatch
GrayResult = np.ndarray | GrayBatch


def _window(
    kernel: KernelName,
    x: GrayOperand,
    imm: float,
    device: DeviceContext | None,
    out: GrayBatch | None,
    active: ActiveFoveas | None,
) -> GrayResult:
    operands = resolve(device, gray={"x": x})
    result = target(out, operands, GrayBatch)
    foveas = fovea_list(active, operands.device, operands.count, out is not None)
    launch(
        operands.device,
        kernel,
        operands.count,
        operands["x"].buffer,
        result.buffer,
        imm,
        active=foveas,
    )
    return operands.result(result)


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
    return _window(("gray/local_average.cl", "gray_local_average"), x, 0.0, device, out, active)


def diffusion(
    x: GrayOperand,
    steps: int = 1,
    rate: float = 0.25,
    *,
    device: DeviceContext | None = None,
    out: GrayBatch | None = None,
    active: ActiveFoveas | None = None,
) -> GrayResult:
    """``steps`` explicit diffusion steps, each ``x + rate * L(x)``, L the 4-neighbour Laplacian.

    Parameters
    ----------
    x : numpy.ndarray or GrayBatch
    steps : int
        Number of steps, at least 1 (one FPGA instruction each).
    rate : float
        Step size; the scheme is stable for ``0 <= rate <= 0.25``.
    device, out, active
        As for :func:`local_average`.

    Returns
    -------
    numpy.ndarray or GrayBatch
    """
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise InputValueError(f"steps: expected an integer >= 1, got {steps!r}")
    rate = finite_scalar("rate", rate)
    operands = resolve(device, gray={"x": x})
    result = target(out, operands, GrayBatch)
    foveas = fovea_list(active, operands.device, operands.count, out is not None)
    scratch = GrayBatch.empty(operands.count, operands.device) if steps > 1 else None
    kernel = ("gray/diffusion.cl", "gray_diffusion")
    source = operands["x"]
    for step in range(int(steps)):  # ping-pong so that the last step lands in result
        step_target = result if (steps - 1 - step) % 2 == 0 else scratch
        launch(
            operands.device,
            kernel,
            operands.count,
            source.buffer,
            step_target.buffer,
            rate,
            active=foveas,
        )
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

    Parameters
    ----------
    x : numpy.ndarray or GrayBatch
    orientation : {0, 45, 90, 135}
        Gradient direction in degrees; see :data:`foveacl.machine.dimensions.EDGE_MASKS`.
    device, out, active
        As for :func:`local_average`.
    """
    if orientation not in EDGE_ORIENTATIONS:
        raise InputValueError(
            f"orientation: expected one of {EDGE_ORIENTATIONS}, got {orientation!r}"
        )
    return _window(("gray/edge.cl", "gray_edge"), x, float(orientation), device, out, active)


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
        One threshold for every pixel, or a per-pixel threshold batch shaped like ``x``.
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
    if isinstance(level, (np.ndarray, GrayBatch)):
        operands = resolve(device, gray={"x": x, "level": level})
    else:
        level = finite_scalar("level", level)
        operands = resolve(device, gray={"x": x})
    result = target(out, operands, BinaryBatch)
    foveas = fovea_list(active, operands.device, operands.count, out is not None)
    status = StatusLines(operands.device, operands.count, flags, partial=foveas is not None)
    if isinstance(level, float):
        kernel, args = "gray_threshold", (result.buffer, status.buffer, level)
    else:
        kernel, args = (
            "gray_threshold_map",
            (operands["level"].buffer, result.buffer, status.buffer),
        )
    launch(
        operands.device,
        ("gray/threshold.cl", kernel),
        operands.count,
        operands["x"].buffer,
        *args,
        defines=status.defines,
        active=foveas,
    )
    binary = operands.result(result)
    return (binary, operands.per_fovea(status.read())) if flags else binary


def _pointwise(
    name: str,
    operands: dict[str, GrayOperand],
    scalar: float | None,
    device: DeviceContext | None,
    out: GrayBatch | None,
    active: ActiveFoveas | None,
) -> GrayResult:
    """Run a pointwise PE over gray operands, with the scalar variant when ``scalar`` is given."""
    resolved = resolve(device, gray=operands)
    result = target(out, resolved, GrayBatch)
    foveas = fovea_list(active, resolved.device, resolved.count, out is not None)
    first, *second = [batch.buffer for batch in resolved.batches.values()]
    kernel = name if scalar is None else f"{name}_scalar"
    launch(  # every arithmetic kernel takes (a, b, scalar, dst); unused operands repeat a
        resolved.device,
        ("gray/arithmetic.cl", kernel),
        resolved.count,
        first,
        second[0] if second else first,
        0.0 if scalar is None else scalar,
        result.buffer,
        active=foveas,
    )
    return resolved.result(result)


def _two_operands(
    name: str,
    a: GrayOperand,
    b: float | GrayOperand,
    device: DeviceContext | None,
    out: GrayBatch | None,
    active: ActiveFoveas | None,
) -> GrayResult:
    if isinstance(b, (np.ndarray, GrayBatch)):
        return _pointwise(name, {"a": a, "b": b}, None, device, out, active)
    return _pointwise(name, {"a": a}, finite_scalar("b", b), device, out, active)


def add(
    a: GrayOperand,
    b: float | GrayOperand,
    *,
    device: DeviceContext | None = None,
    out: GrayBatch | None = None,
    active: ActiveFoveas | None = None,
) -> GrayResult:
    """``a + b``; ``b`` a gray batch shaped like ``a``, or a scalar."""
    return _two_operands("gray_add", a, b, device, out, active)


def sub(
    a: GrayOperand,
    b: float | GrayOperand,
    *,
    device: DeviceContext | None = None,
    out: GrayBatch | None = None,
    active: ActiveFoveas | None = None,
) -> GrayResult:
    """``a - b``; ``b`` a gray batch shaped like ``a``, or a scalar."""
    return _two_operands("gray_sub", a, b, device, out, active)


def mul(
    a: GrayOperand,
    b: float | GrayOperand,
    *,
    device: DeviceContext | None = None,
    out: GrayBatch | None = None,
    active: ActiveFoveas | None = None,
) -> GrayResult:
    """``a * b``; ``b`` a gray batch shaped like ``a``, or a scalar."""
    return _two_operands("gray_mul", a, b, device, out, active)


def abs(  # noqa: A001 - the PE is called abs
    x: GrayOperand,
    *,
    device: DeviceContext | None = None,
    out: GrayBatch | None = None,
    active: ActiveFoveas | None = None,
) -> GrayResult:
    """``|x|``."""
    return _pointwise("gray_abs", {"x": x}, None, device, out, active)
