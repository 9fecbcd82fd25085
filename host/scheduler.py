"""The soft core: the paper's MicroBlaze issuing instruction words to the fovea processors.

Fovea memory is a fixed set of slots per fovea context, like BRAM: ``g0``..``g3`` gray and
``b0``..``b15`` binary by default (the paper's configuration, from
:class:`~foveacl.machine.cycle_model.FpgaModel`).  ``g0`` holds the foveas; every other slot starts
zero.
:meth:`SoftCore.run` checks a whole program (see :mod:`foveacl.isa`) before it starts, then issues
it over every fovea of the batch.

Control flow is per fovea, as on the FPGA where the soft core decides for each fovea: a loop
(``repeat`` ... ``until !change``) runs again only for the foveas whose closing instruction changed
its target, and ``control.skip_black bN`` drops the foveas whose slot bN is black.  A launch only
covers the foveas still running (kernels built with an active fovea list), so the other foveas'
slots are never touched and every mode gives the same bits.

Modes:

``step``
    one launch per instruction, then wait for it (the completion interrupt) and read its global
    flags: the faithful, traceable mimic, with a measured time per instruction;
``batched``
    the same launches queued back to back; the host waits only where control flow needs a flag
    (a loop's ``until``, a ``skip_black``) and at the end;
``fused``
    the whole program in one launch: ``kernels/softcore/fused.cl`` interprets the instruction
    words on the device, one work-group per fovea, and runs its loops on its own change flags
    (:mod:`foveacl.softcore.fused`).  It is built for the program: the slots it names, in
    ``__local`` memory where the device has room and in global memory where not, and a dispatch
    generated from the op registry (:mod:`foveacl.softcore.fused_plan`); so it runs within any
    device's local memory, down to OpenCL's minimum of 32 KiB.

Every binary result's white / black / change flags are computed on the device; the report holds,
per binary slot and fovea, the flags of the last instruction that wrote it.  The modelled FPGA
time of each executed instruction is its unit's op time times the foveas it ran on, plus the
soft core's issue time.

The parts live in :mod:`foveacl.softcore`: the fovea memory (:mod:`~foveacl.softcore.memory`), the
step and batched issue loop (:mod:`~foveacl.softcore.issue`), the fused interpreter
(:mod:`~foveacl.softcore.fused`) and the run report (:mod:`~foveacl.softcore.report`).  Programs
are checked once, here, against the op registry the core was made with: every mode accepts and
rejects the same programs.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from foveacl.errors import InputValueError, NonTerminatingProgramError
from foveacl.isa import MAX_LOOP_ITERATIONS, Instruction, loops
from foveacl.machine.cycle_model import FpgaModel
from foveacl.machine.dimensions import BINARY_SLOTS, GRAY_SLOTS
from foveacl.ops.registry import REGISTRY, Registry
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.checks import whole_number
from foveacl.runtime.device import DeviceContext, default_device
from foveacl.softcore.fused import MAX_LOOP_DEPTH, run_fused
from foveacl.softcore.fused_plan import FusedPlan, plan_fused
from foveacl.softcore.issue import IssueLoop
from foveacl.softcore.memory import FoveaMemory, Slot
from foveacl.softcore.report import Executed, RunReport

__all__ = [
    "MODES",
    "UNITS",
    "Executed",
    "NonTerminatingProgramError",
    "RunReport",
    "SoftCore",
]

MODES = ("step", "batched", "fused")
"""Execution modes, all bit-identical in every slot and flag."""

MAX_LOOP_BOUND = 2**31 - 1
"""The largest ``max_loop_iterations``: the fused interpreter counts passes in a 32-bit int."""

UNITS = ("preprocessor", "dma", "gray", "binary")
"""The units of the paper's FPGA, each with an in-order command queue of its own (their clock
domains).  The DMA unit loads the foveas into slot g0; the full-frame preprocessor runs its
kernels on its own queue."""


class SoftCore:
    """Fovea slots and the issue loop of the soft core.

    Parameters
    ----------
    foveas : numpy.ndarray or GrayBatch
        The foveas cut out by the DMA; they are loaded into slot ``g0``.
    model : FpgaModel, optional
        Slot counts and costs; default: the paper's FPGA.
    device : DeviceContext, optional
        Where numpy foveas are uploaded; default: :func:`foveacl.default_device`.
    max_foveas : int, optional
        Fovea contexts the memory holds at once; default: as many as fit in a quarter of the
        device's global memory.
    max_loop_iterations : int
        Passes a loop may make for a fovea before the program is reported as not terminating,
        1 to :data:`MAX_LOOP_BOUND`.
    registry : Registry
        The processing elements the programs may use (default: the paper's).
    local_memory : int, optional
        Bytes of local memory per work-group the fused mode may use (default: the device's); less
        keeps more slots in global memory, never changes a bit.
    capacity : int, optional
        Fovea contexts to allocate the slots for (default: the batch's): :meth:`load` reuses
        them for any batch of up to as many foveas.

    Raises
    ------
    InputValueError
        An empty batch, more foveas than ``max_foveas``, or a loop bound out of its range.
    InputTypeError
        A loop bound that is not an integer.

    Notes
    -----
    A core is one fovea memory: run it from one thread at a time.  Cores of different threads
    may share a device.  A core is made to be kept: :meth:`load` gives it the next frame's
    foveas, and its queues, slots and built programs serve every frame.
    """

    def __init__(
        self,
        foveas: np.ndarray | GrayBatch,
        *,
        model: FpgaModel | None = None,
        device: DeviceContext | None = None,
        max_foveas: int | None = None,
        max_loop_iterations: int = MAX_LOOP_ITERATIONS,
        registry: Registry = REGISTRY,
        local_memory: int | None = None,
        capacity: int | None = None,
    ) -> None:
        self.model = model or FpgaModel()
        self.max_loop_iterations = whole_number(
            "max_loop_iterations", max_loop_iterations, 1, MAX_LOOP_BOUND
        )
        self.registry = registry
        if isinstance(foveas, GrayBatch):
            foveas.check_usable()
        home = foveas.device if isinstance(foveas, GrayBatch) else device or default_device()
        self.units = {name: home.with_queue() for name in UNITS}
        first = (
            foveas
            if isinstance(foveas, GrayBatch)
            else GrayBatch.from_numpy(foveas, self.units["dma"])  # the fovea DMA
        )
        self.device = home
        self.local_memory = local_memory or home.device.local_mem_size
        self.count = first.count
        self.memory = FoveaMemory(first, home, self.model, max_foveas, capacity)
        self._checked: dict[tuple[Instruction, ...], tuple] = {}
        """Per program run: the program bound to the registry, its loops, its fused plan."""
        for queue in (self.device, self.units["dma"]):
            queue.finish()  # the foveas are loaded and the slots cleared before any unit runs

    def load(self, foveas: GrayBatch) -> None:
        """Put the next foveas into slot ``g0``, keeping the core's queues, slots and programs.

        The next :meth:`run` sees the slots of a fresh core (zero, but for ``g0``): what it could
        read of the runs before is cleared first (:meth:`FoveaMemory.prepare`).

        Raises
        ------
        InputValueError
            A released batch, one of another context, or more foveas than ``max_foveas``.
        """
        if not isinstance(foveas, GrayBatch):
            raise InputValueError(f"foveas: expected a GrayBatch, got {type(foveas).__name__}")
        foveas.check_usable()
        if foveas.device.context != self.device.context:
            raise InputValueError(
                f"foveas: live on {foveas.device.label}, the core on {self.device.label}"
            )
        if foveas.device.queue is not self.device.queue:
            foveas.device.finish()  # loaded before any unit reads them
        self.memory.load(foveas)
        self.count = foveas.count

    @property
    def gray_slots(self) -> list[GrayBatch]:
        """The gray slots ``g0``.."""
        return self.memory.gray

    @property
    def binary_slots(self) -> list[BinaryBatch]:
        """The binary slots ``b0``.."""
        return self.memory.binary

    def slot(self, name: str) -> Slot:
        """The batch behind a slot name such as ``"g0"`` or ``"b15"``."""
        return self.memory.slot(name)

    def check(self, program: Sequence[Instruction]) -> dict[int, int]:
        """Reject a program that cannot run, naming the instruction; return its loops.

        Raises
        ------
        InputValueError
            Unknown opcode, wrong number or kind of slots, a slot that does not exist, a target
            that is also a source, an immediate its PE does not accept, a loop closed on an
            instruction without a change flag, or unbalanced loops.
        """
        if not program:
            raise InputValueError("program: no instructions")
        for instruction in program:
            self._check_instruction(instruction)
        return loops(list(program))

    def _check_instruction(self, instruction: Instruction) -> None:
        where = instruction.where()
        element = self.registry.get(instruction.opcode)
        if element is None:
            raise InputValueError(f"{where}: unknown opcode; known: {', '.join(self.registry)}")
        if len(instruction.sources) != len(element.sources):
            raise InputValueError(
                f"{where}: takes {len(element.sources)} source slot(s), "
                f"got {len(instruction.sources)}"
            )
        names = instruction.source_slots() + [n for n in [instruction.target_slot()] if n]
        for name in names:
            try:
                self.slot(name)
            except InputValueError as error:
                raise InputValueError(f"{where}: {error}") from None
        if instruction.target_slot() in instruction.source_slots():
            raise InputValueError(f"{where}: the target slot must differ from the sources")
        if instruction.until_no_change and not element.drives_status:
            raise InputValueError(
                f"{where}: 'until !change' reads the change flag of a binary result; "
                f"{element.mnemonic} has none"
            )
        try:
            element.check_immediate(instruction.immediate)
        except InputValueError as error:
            raise InputValueError(f"{where}: {error}") from None

    def run(self, program: Sequence[Instruction], mode: str = "step") -> RunReport:
        """Check ``program``, then execute it over every fovea.

        Raises
        ------
        InputValueError
            The program is malformed (see :meth:`check`) or ``mode`` is unknown.
        NonTerminatingProgramError
            A loop did not settle within ``max_loop_iterations`` passes.
        """
        if mode not in MODES:
            raise InputValueError(f"mode: expected one of {', '.join(MODES)}, got {mode!r}")
        key = tuple(program)
        checked = self._checked.get(key)
        if checked is None:  # checked once a program: the slots and the registry do not change
            bound = [self._bound(instruction) for instruction in program]
            checked = self._checked[key] = (bound, self.check(bound), {})
        program, loop_starts, plans = checked
        self.memory.prepare(key, program)
        if mode == "fused":
            if "fused" not in plans:
                plans["fused"] = self.fused_plan(program)
            return run_fused(
                self.memory, program, plans["fused"], self.model, self.max_loop_iterations
            )
        self.device.finish()  # the slots cleared before the units use them
        loop = IssueLoop(self.memory, self.units, self.model, self.max_loop_iterations)
        return loop.run(program, loop_starts, mode)

    def _bound(self, instruction: Instruction) -> Instruction:
        """The instruction, looked up in this core's registry."""
        if instruction.registry is self.registry:
            return instruction
        return Instruction(
            instruction.opcode, instruction.sources, instruction.target, instruction.immediate,
            instruction.repeat, instruction.until_no_change, instruction.line,
            registry=self.registry,
        )  # fmt: skip

    def fused_plan(self, program: Sequence[Instruction]) -> FusedPlan:
        """The fused build of a checked ``program`` on this core's device: its slots and which of
        them it keeps in local memory.

        Raises
        ------
        InputValueError
            The program cannot run fused: more slots than the interpreter's status words, loops
            nested too deep, more words than constant memory holds, or PEs whose scratch memories
            exceed the device's local memory.
        """
        program = list(program)
        if self.model.gray_slots > GRAY_SLOTS or self.model.binary_slots > BINARY_SLOTS:
            raise InputValueError(
                f"mode fused: built for at most {GRAY_SLOTS} gray and {BINARY_SLOTS} "
                "binary slots; use batched for larger fovea contexts"
            )
        depth = deepest = 0
        for instruction in program:
            depth += instruction.repeat
            deepest = max(deepest, depth)
            depth -= instruction.until_no_change
        if deepest > MAX_LOOP_DEPTH:
            raise InputValueError(
                f"mode fused: loops nest {deepest} deep, the interpreter holds {MAX_LOOP_DEPTH}"
            )
        limit = self.device.device.max_constant_buffer_size // 8
        if len(program) > limit:
            raise InputValueError(f"mode fused: {len(program)} instructions exceed {limit} words")
        return plan_fused(program, self.local_memory)
