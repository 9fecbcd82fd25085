"""The op catalogue: every processing element with its reference, its FPGA cost and a way to run it.

One :class:`OpSpec` per row of ``foveacl ops``, derived from the op registry
(:mod:`foveacl.ops.registry`): a PE with an immediate gets one row per sample immediate (the four
edge orientations, say).  The benchmarks iterate over the same list, so a PE added to the registry
is checked and measured everywhere.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from foveacl.machine.cycle_model import FpgaModel
from foveacl.machine.dimensions import EDGE_ORIENTATIONS
from foveacl.ops import reference
from foveacl.ops.execute import apply
from foveacl.ops.registry import REGISTRY, ProcessingElement, Registry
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
        How the op API calls the PE (:attr:`~foveacl.ops.registry.ProcessingElement.api_name`),
        with the sample immediate when the PE has several, e.g. ``"gray.edge(45)"``.
    unit : str
        The FPGA unit that executes it: ``"gray"`` or ``"binary"``.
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


SAMPLE_IMMEDIATES: dict[str, tuple[float, ...]] = {
    "gray.diffusion": (0.25,),
    "gray.edge": tuple(float(o) for o in EDGE_ORIENTATIONS),
    "gray.threshold": (180.0,),
    "gray.add_imm": (3.5,),
    "gray.sub_imm": (3.5,),
    "gray.mul_imm": (0.5,),
}
"""The immediates each PE is checked and timed with (a PE missing here and taking one gets 1.0)."""

SAMPLE_OPERANDS: dict[str, tuple[str, ...]] = {"binary.reconstruct": ("marker", "binary")}
"""Which sample batches feed a PE's sources, where not the first and second of their kind."""

_OPERANDS_OF_KIND = {"g": ("gray", "gray_other"), "b": ("binary", "binary_other")}


def _operand_names(element: ProcessingElement) -> tuple[str, ...]:
    """The :class:`SampleFoveas` fields of the PE's sources."""
    if element.mnemonic in SAMPLE_OPERANDS:
        return SAMPLE_OPERANDS[element.mnemonic]
    used: dict[str, int] = {}
    names = []
    for kind in element.sources:
        names.append(_OPERANDS_OF_KIND[kind][used.get(kind, 0)])
        used[kind] = used.get(kind, 0) + 1
    return tuple(names)


def _with_immediate(
    function: Callable[..., np.ndarray], element: ProcessingElement, immediate: float
) -> Callable[..., np.ndarray]:
    """The reference of one fovea with the immediate bound, if the PE takes one."""
    if element.immediate is None:
        return function
    return lambda *foveas: function(*foveas, immediate)


def _fpga_seconds(element: ProcessingElement) -> Callable[[FpgaModel, SampleFoveas], float]:
    if not element.iterative:
        return lambda model, _samples: model.op_seconds(element.unit)

    def passes(model: FpgaModel, samples: SampleFoveas) -> float:
        steps = reference.reconstruction_iterations(samples.marker, samples.binary)
        return float(steps.mean()) * model.op_seconds(element.unit)

    return passes


def spec_of(element: ProcessingElement, immediate: float, name: str) -> OpSpec:
    """The catalogue row of one PE with one sample immediate."""
    names = _operand_names(element)
    target = "gray_out" if element.target == "g" else "binary_out"
    one = _with_immediate(element.reference, element, immediate)

    def run(d: DeviceSamples) -> GrayBatch | BinaryBatch:
        operands = {field: getattr(d, field) for field in names}
        return apply(element, operands, immediate, out=getattr(d, target))

    def whole(s: SampleFoveas) -> np.ndarray:
        return reference.per_fovea(one, *(getattr(s, field) for field in names))

    def one_call(s: SampleFoveas) -> Callable[[], object]:
        first = [getattr(s, field)[0] for field in names]
        return lambda: one(*first)

    return OpSpec(name, element.unit, run, whole, one_call, element.exact, _fpga_seconds(element))


def catalogue(registry: Registry = REGISTRY) -> list[OpSpec]:
    """One row per PE of ``registry`` and sample immediate, in registry order."""
    rows = []
    for element in registry.kernels():
        immediates = SAMPLE_IMMEDIATES.get(
            element.mnemonic, (1.0,) if element.immediate else (0.0,)
        )
        for immediate in immediates:
            several = len(immediates) > 1
            name = f"{element.api_name}({immediate:g})" if several else element.api_name
            rows.append(spec_of(element, immediate, name))
    return rows


OPS: list[OpSpec] = catalogue()
"""Every op, in the order of the ops table."""
