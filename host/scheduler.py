"""The soft core: the paper's MicroBlaze issuing instruction words to the fovea processors.

First version (step mode).  Fovea memory is a fixed set of slots per fovea context, like BRAM:
``g0``..``g3`` gray and ``b0``..``b15`` binary by default (the paper's configuration, taken from
:class:`~host.fpga_model.FpgaModel`).  An :class:`Instruction` names a unit, an opcode (one
processing element), up to two source slots, one target slot and an immediate.
:meth:`SoftCore.run` checks a whole program before it starts, then issues one launch per
instruction and waits for it (the completion interrupt), reads the global white / black / change
flags of every binary result, and accounts each instruction's modelled FPGA time beside its
measured time.

The next step (issue 3) adds the binary instruction encoding, the text assembler, per-unit queues
with event callbacks, the batched and fused execution modes and the frame-budget report.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from host import binary, gray
from host.batch import BinaryBatch, GrayBatch
from host.device import DeviceContext
from host.fpga_model import FpgaModel, FrameBudget, Stream, frame_budget
from host.status import Flags


@dataclass(frozen=True)
class Opcode:
    """One processing element: which unit runs it, what it reads and writes, how to launch it."""

    unit: str
    sources: str  # the kinds of the source slots, "g" or "b" each, e.g. "gg"
    target: str  # "g" or "b"
    launch: Callable[..., object]


def _gray1(op: Callable[..., object]) -> Callable[..., object]:
    return lambda sources, target, imm: op(sources[0], out=target)


OPCODES: dict[str, Opcode] = {
    "gray.local_average": Opcode("gray", "g", "g", _gray1(gray.local_average)),
    "gray.diffusion": Opcode(
        "gray", "g", "g", lambda s, t, imm: gray.diffusion(s[0], rate=imm, out=t)
    ),
    "gray.edge": Opcode("gray", "g", "g", lambda s, t, imm: gray.edge(s[0], int(imm), out=t)),
    "gray.threshold": Opcode(
        "gray", "g", "b", lambda s, t, imm: gray.threshold(s[0], imm, out=t, flags=True)
    ),
    "gray.threshold_map": Opcode(
        "gray", "gg", "b", lambda s, t, imm: gray.threshold(s[0], s[1], out=t, flags=True)
    ),
    "gray.add": Opcode("gray", "gg", "g", lambda s, t, imm: gray.add(s[0], s[1], out=t)),
    "gray.sub": Opcode("gray", "gg", "g", lambda s, t, imm: gray.sub(s[0], s[1], out=t)),
    "gray.mul": Opcode("gray", "gg", "g", lambda s, t, imm: gray.mul(s[0], s[1], out=t)),
    "gray.abs": Opcode("gray", "g", "g", _gray1(gray.abs)),
    "binary.erode": Opcode(
        "binary", "b", "b", lambda s, t, imm: binary.erode(s[0], out=t, flags=True)
    ),
    "binary.erode_cross": Opcode(
        "binary", "b", "b", lambda s, t, imm: binary.erode(s[0], cross=True, out=t, flags=True)
    ),
    "binary.dilate": Opcode(
        "binary", "b", "b", lambda s, t, imm: binary.dilate(s[0], out=t, flags=True)
    ),
    "binary.dilate_cross": Opcode(
        "binary", "b", "b", lambda s, t, imm: binary.dilate(s[0], cross=True, out=t, flags=True)
    ),
    "binary.remove_single_pixels": Opcode(
        "binary", "b", "b", lambda s, t, imm: binary.remove_single_pixels(s[0], out=t, flags=True)
    ),
    "binary.reconstruct": Opcode(
        "binary", "bb", "b", lambda s, t, imm: binary.reconstruct(s[0], s[1], out=t, flags=True)
    ),
    "binary.and": Opcode(
        "binary", "bb", "b", lambda s, t, imm: binary.logic_and(s[0], s[1], out=t, flags=True)
    ),
    "binary.or": Opcode(
        "binary", "bb", "b", lambda s, t, imm: binary.logic_or(s[0], s[1], out=t, flags=True)
    ),
    "binary.xor": Opcode(
        "binary", "bb", "b", lambda s, t, imm: binary.logic_xor(s[0], s[1], out=t, flags=True)
    ),
    "binary.not": Opcode(
        "binary", "b", "b", lambda s, t, imm: binary.logic_not(s[0], out=t, flags=True)
    ),
}
"""Every opcode the soft core can issue, by ``unit.name``."""


@dataclass(frozen=True)
class Instruction:
    """One instruction word: ``opcode sources -> target`` with an immediate.

    Attributes
    ----------
    opcode : str
        A key of :data:`OPCODES`, e.g. ``"binary.erode"``.
    sources : tuple of str
        Source slot names, e.g. ``("b2", "b3")``.
    target : str
        Target slot name; never one of the sources (the FPGA reads and writes distinct memories).
    immediate : float
        Threshold level, diffusion rate or edge orientation in degrees; 0 when unused.
    """

    opcode: str
    sources: tuple[str, ...]
    target: str
    immediate: float = 0.0

    def __str__(self) -> str:
        text = f"{self.opcode} {', '.join(self.sources)} -> {self.target}"
        return f"{text} #{self.immediate:g}" if self.immediate else text


@dataclass
class Executed:
    """What one instruction did: its flags (binary targets) and its times in nanoseconds."""

    instruction: Instruction
    flags: Flags | None
    measured_ns: float
    fpga_ns: float


@dataclass
class RunReport:
    """The trace of one program run over a batch of foveas."""

    steps: list[Executed] = field(default_factory=list)

    @property
    def measured_ns(self) -> float:
        return sum(step.measured_ns for step in self.steps)

    @property
    def fpga_ns(self) -> float:
        return sum(step.fpga_ns for step in self.steps)


class SoftCore:
    """Fovea slots and an in-order, one-instruction-at-a-time issue loop.

    Parameters
    ----------
    foveas : numpy.ndarray or GrayBatch
        The foveas cut out by the DMA; they are loaded into slot ``g0``.
    model : FpgaModel, optional
        Slot counts and costs; default: the paper's FPGA.
    device : DeviceContext, optional
        Where numpy foveas are uploaded; default: :func:`host.default_device`.
    """

    def __init__(
        self,
        foveas: np.ndarray | GrayBatch,
        *,
        model: FpgaModel | None = None,
        device: DeviceContext | None = None,
    ) -> None:
        self.model = model or FpgaModel()
        first = foveas if isinstance(foveas, GrayBatch) else GrayBatch.from_numpy(foveas, device)
        self.device = first.device
        self.count = first.count
        self.gray_slots = [first] + [
            GrayBatch.empty(self.count, self.device) for _ in range(self.model.gray_slots - 1)
        ]
        self.binary_slots = [
            BinaryBatch.zeros(self.count, self.device) for _ in range(self.model.binary_slots)
        ]

    def slot(self, name: str) -> GrayBatch | BinaryBatch:
        """The batch behind a slot name such as ``"g0"`` or ``"b15"``."""
        slots = {"g": self.gray_slots, "b": self.binary_slots}.get(name[:1])
        index = name[1:]
        if slots is None or not index.isdigit() or int(index) >= len(slots):
            raise ValueError(
                f"slot {name!r} does not exist: gray slots are g0..g{len(self.gray_slots) - 1}, "
                f"binary slots b0..b{len(self.binary_slots) - 1}"
            )
        return slots[int(index)]

    def check(self, program: Sequence[Instruction]) -> None:
        """Reject a program that cannot run, naming the instruction and what is wrong.

        Raises
        ------
        ValueError
            Unknown opcode, wrong number or kind of slots, a slot that does not exist, or a target
            that is also a source.
        """
        for line, instruction in enumerate(program, start=1):
            where = f"instruction {line} ({instruction})"
            opcode = OPCODES.get(instruction.opcode)
            if opcode is None:
                raise ValueError(f"{where}: unknown opcode; known: {', '.join(OPCODES)}")
            if len(instruction.sources) != len(opcode.sources):
                raise ValueError(
                    f"{where}: takes {len(opcode.sources)} source slot(s), "
                    f"got {len(instruction.sources)}"
                )
            for name, kind in zip(
                (*instruction.sources, instruction.target),
                (*opcode.sources, opcode.target),
                strict=True,
            ):
                if name[:1] != kind:
                    raise ValueError(f"{where}: slot {name!r} must be a {kind}-slot")
                try:
                    self.slot(name)
                except ValueError as error:
                    raise ValueError(f"{where}: {error}") from None
            if instruction.target in instruction.sources:
                raise ValueError(f"{where}: the target slot must differ from the sources")

    def run(self, program: Sequence[Instruction]) -> RunReport:
        """Check ``program``, then execute it instruction by instruction over every fovea."""
        self.check(program)
        report = RunReport()
        for instruction in program:
            opcode = OPCODES[instruction.opcode]
            sources = [self.slot(name) for name in instruction.sources]
            target = self.slot(instruction.target)
            start = time.perf_counter()
            result = opcode.launch(sources, target, instruction.immediate)
            self.device.finish()  # the completion interrupt
            measured = (time.perf_counter() - start) * 1e9
            flags = result[1] if isinstance(result, tuple) else None
            unit_ns = (
                self.model.gray_op_seconds
                if opcode.unit == "gray"
                else self.model.binary_op_seconds
            ) * 1e9
            fpga = self.count * (unit_ns + self.model.issue_seconds * 1e9)
            report.steps.append(Executed(instruction, flags, measured, fpga))
        return report

    def budget(self, stream: Stream, program: Sequence[Instruction]) -> FrameBudget:
        """The model's frame budget for ``program`` on ``stream`` (see :func:`frame_budget`)."""
        units = [OPCODES[i.opcode].unit for i in program]
        return frame_budget(self.model, stream, units.count("gray"), units.count("binary"))
