"""The op catalogue: every fovea processor op with its reference, its FPGA cost and a way to run it.

One :class:`OpSpec` per row of ``foveacl ops``; the benchmarks iterate over the same list, so a new
op added here is measured and checked everywhere.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import cv2
import numpy as np
from skimage.morphology import reconstruction

from foveacl.machine.cycle_model import FpgaModel
from foveacl.machine.dimensions import EDGE_MASKS, EDGE_ORIENTATIONS, LAPLACIAN
from foveacl.ops import binary, gray, reference
from foveacl.profiling.samples import SampleFoveas
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.device import DeviceContext


@dataclass
class DeviceSamples:
    """The sample operands resident on a device, and a target batch of each kind."""

    gray: GrayBatch
    gray_other: GrayBatch
    binary: BinaryBatch
    binary_other: BinaryBatch
    marker: BinaryBatch
    gray_out: GrayBatch
    binary_out: BinaryBatch

    @classmethod
    def upload(cls, samples: SampleFoveas, device: DeviceContext) -> DeviceSamples:
        count = len(samples.gray)
        return cls(
            gray=GrayBatch.from_numpy(samples.gray, device),
            gray_other=GrayBatch.from_numpy(samples.gray_other, device),
            binary=BinaryBatch.from_numpy(samples.binary, device),
            binary_other=BinaryBatch.from_numpy(samples.binary_other, device),
            marker=BinaryBatch.from_numpy(samples.marker, device),
            gray_out=GrayBatch.empty(count, device),
            binary_out=BinaryBatch.zeros(count, device),
        )


@dataclass(frozen=True)
class OpSpec:
    """One op of the suite.

    Attributes
    ----------
    name : str
        As called from Python, e.g. ``"gray.edge(45)"``.
    unit : str
        The FPGA unit that executes it: ``"gray"``, ``"binary"`` or ``"dma"``.
    run : callable
        Runs the op on :class:`DeviceSamples` into their target batch and returns that batch.
    reference : callable
        The OpenCV / scikit-image result for :class:`~foveacl.profiling.samples.SampleFoveas`
        (whole batch).
    reference_call : callable
        Given the samples, a no-argument function making one reference call on one fovea.
    exact : bool
        Results must be bit-identical; otherwise within :data:`FLOAT_TOLERANCE`.
    fpga_seconds : callable
        Modelled FPGA time of the op on one fovea of the samples.
    """

    name: str
    unit: str
    run: Callable[[DeviceSamples], GrayBatch | BinaryBatch]
    reference: Callable[[SampleFoveas], np.ndarray]
    reference_call: Callable[[SampleFoveas], Callable[[], object]]
    exact: bool
    fpga_seconds: Callable[[FpgaModel, SampleFoveas], float]


FLOAT_TOLERANCE = 1e-5
"""Float results agree with the reference to 1e-5 of the data's magnitude, max(1, max|ref|)."""


def matches(result: np.ndarray, expected: np.ndarray, exact: bool) -> tuple[bool, float]:
    """Whether ``result`` agrees with ``expected``, and the largest absolute difference."""
    if result.shape != expected.shape:
        return False, float("inf")
    if result.dtype == np.bool_:
        differ = int(np.count_nonzero(result != expected))
        return differ == 0, float(differ)
    error = float(np.max(np.abs(result.astype(np.float64) - expected)))
    if exact:
        return error == 0.0, error
    scale = max(1.0, float(np.max(np.abs(expected))))
    return error <= FLOAT_TOLERANCE * scale, error


def _gray_op(model: FpgaModel, _samples: SampleFoveas) -> float:
    return model.gray_op_seconds


def _binary_op(model: FpgaModel, _samples: SampleFoveas) -> float:
    return model.binary_op_seconds


def _reconstruct_fpga(model: FpgaModel, samples: SampleFoveas) -> float:
    steps = reference.reconstruction_iterations(samples.marker, samples.binary)
    return float(steps.mean()) * model.binary_op_seconds


def _one(function: Callable[..., object], *arrays: np.ndarray) -> Callable[[], object]:
    first = [a[0] if isinstance(a, np.ndarray) else a for a in arrays]
    return lambda: function(*first)


def _u8(x: np.ndarray) -> np.ndarray:
    return x.view(np.uint8)


def _edge_spec(orientation: int) -> OpSpec:
    mask = EDGE_MASKS[orientation]
    return OpSpec(
        f"gray.edge({orientation})",
        "gray",
        lambda d: gray.edge(d.gray, orientation, out=d.gray_out),
        lambda s: reference.edge(s.gray, orientation),
        lambda s: _one(
            lambda f: cv2.filter2D(f, -1, mask, borderType=cv2.BORDER_REPLICATE), s.gray
        ),
        False,
        _gray_op,
    )


def _binary_spec(
    name: str,
    run: Callable[[DeviceSamples], BinaryBatch],
    ref: Callable[[SampleFoveas], np.ndarray],
    call: Callable[[SampleFoveas], Callable[[], object]],
    fpga: Callable[[FpgaModel, SampleFoveas], float] = _binary_op,
) -> OpSpec:
    return OpSpec(name, "binary", run, ref, call, True, fpga)


OPS: list[OpSpec] = [
    OpSpec(
        "gray.local_average",
        "gray",
        lambda d: gray.local_average(d.gray, out=d.gray_out),
        lambda s: reference.local_average(s.gray),
        lambda s: _one(lambda f: cv2.blur(f, (3, 3), borderType=cv2.BORDER_REPLICATE), s.gray),
        False,
        _gray_op,
    ),
    OpSpec(
        "gray.diffusion",
        "gray",
        lambda d: gray.diffusion(d.gray, out=d.gray_out),
        lambda s: reference.diffusion(s.gray),
        lambda s: _one(
            lambda f: (
                f
                + np.float32(0.25) * cv2.filter2D(f, -1, LAPLACIAN, borderType=cv2.BORDER_REPLICATE)
            ),
            s.gray,
        ),
        False,
        _gray_op,
    ),
    *[_edge_spec(o) for o in EDGE_ORIENTATIONS],
    OpSpec(
        "gray.threshold",
        "gray",
        lambda d: gray.threshold(d.gray, 180.0, out=d.binary_out),
        lambda s: reference.threshold(s.gray, 180.0),
        lambda s: _one(lambda f: cv2.compare(f, 180.0, cv2.CMP_GT), s.gray),
        True,
        _gray_op,
    ),
    OpSpec(
        "gray.add",
        "gray",
        lambda d: gray.add(d.gray, d.gray_other, out=d.gray_out),
        lambda s: s.gray + s.gray_other,
        lambda s: _one(cv2.add, s.gray, s.gray_other),
        True,
        _gray_op,
    ),
    OpSpec(
        "gray.sub",
        "gray",
        lambda d: gray.sub(d.gray, d.gray_other, out=d.gray_out),
        lambda s: s.gray - s.gray_other,
        lambda s: _one(cv2.subtract, s.gray, s.gray_other),
        True,
        _gray_op,
    ),
    OpSpec(
        "gray.mul",
        "gray",
        lambda d: gray.mul(d.gray, d.gray_other, out=d.gray_out),
        lambda s: s.gray * s.gray_other,
        lambda s: _one(cv2.multiply, s.gray, s.gray_other),
        True,
        _gray_op,
    ),
    OpSpec(
        "gray.abs",
        "gray",
        lambda d: gray.abs(d.gray, out=d.gray_out),
        lambda s: np.abs(s.gray),
        lambda s: _one(lambda f: cv2.absdiff(f, 0.0), s.gray),
        True,
        _gray_op,
    ),
    _binary_spec(
        "binary.erode",
        lambda d: binary.erode(d.binary, out=d.binary_out),
        lambda s: reference.erode(s.binary),
        lambda s: _one(lambda f: cv2.erode(f, reference.SQUARE), _u8(s.binary)),
    ),
    _binary_spec(
        "binary.erode(cross)",
        lambda d: binary.erode(d.binary, cross=True, out=d.binary_out),
        lambda s: reference.erode(s.binary, cross=True),
        lambda s: _one(lambda f: cv2.erode(f, reference.CROSS), _u8(s.binary)),
    ),
    _binary_spec(
        "binary.dilate",
        lambda d: binary.dilate(d.binary, out=d.binary_out),
        lambda s: reference.dilate(s.binary),
        lambda s: _one(lambda f: cv2.dilate(f, reference.SQUARE), _u8(s.binary)),
    ),
    _binary_spec(
        "binary.dilate(cross)",
        lambda d: binary.dilate(d.binary, cross=True, out=d.binary_out),
        lambda s: reference.dilate(s.binary, cross=True),
        lambda s: _one(lambda f: cv2.dilate(f, reference.CROSS), _u8(s.binary)),
    ),
    _binary_spec(
        "binary.remove_single_pixels",
        lambda d: binary.remove_single_pixels(d.binary, out=d.binary_out),
        lambda s: reference.remove_single_pixels(s.binary),
        lambda s: _one(
            lambda f: f & (cv2.filter2D(f, -1, reference.RING, borderType=cv2.BORDER_CONSTANT) > 0),
            _u8(s.binary),
        ),
    ),
    _binary_spec(
        "binary.reconstruct",
        lambda d: binary.reconstruct(d.marker, d.binary, out=d.binary_out),
        lambda s: reference.reconstruct(s.marker, s.binary),
        lambda s: _one(
            lambda seed, limit: reconstruction(seed & limit, limit), _u8(s.marker), _u8(s.binary)
        ),
        _reconstruct_fpga,
    ),
    _binary_spec(
        "binary.logic_and",
        lambda d: binary.logic_and(d.binary, d.binary_other, out=d.binary_out),
        lambda s: s.binary & s.binary_other,
        lambda s: _one(cv2.bitwise_and, _u8(s.binary), _u8(s.binary_other)),
    ),
    _binary_spec(
        "binary.logic_or",
        lambda d: binary.logic_or(d.binary, d.binary_other, out=d.binary_out),
        lambda s: s.binary | s.binary_other,
        lambda s: _one(cv2.bitwise_or, _u8(s.binary), _u8(s.binary_other)),
    ),
    _binary_spec(
        "binary.logic_xor",
        lambda d: binary.logic_xor(d.binary, d.binary_other, out=d.binary_out),
        lambda s: s.binary ^ s.binary_other,
        lambda s: _one(cv2.bitwise_xor, _u8(s.binary), _u8(s.binary_other)),
    ),
    _binary_spec(
        "binary.logic_not",
        lambda d: binary.logic_not(d.binary, out=d.binary_out),
        lambda s: ~s.binary,
        lambda s: _one(cv2.bitwise_not, _u8(s.binary)),
    ),
]
"""Every op, in the order of the ops table."""
