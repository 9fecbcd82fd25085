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
    words on the device, one work-group per fovea, its slots in ``__local`` memory and its
    loops on its own change flags.  Needs 292 KiB of local memory per work-group (CPU devices).

Every binary result's white / black / change flags are computed on the device; the report holds,
per binary slot and fovea, the flags of the last instruction that wrote it.  The modelled FPGA
time of each executed instruction is its unit's op time times the foveas it ran on, plus the
soft core's issue time.
"""

from __future__ import annotations

import queue
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pyopencl as cl
from foveacl.errors import InputValueError
from foveacl.isa import MAX_LOOP_ITERATIONS, OPCODES, Instruction, encode, loops
from foveacl.machine.cycle_model import FpgaModel
from foveacl.machine.dimensions import BINARY_SLOTS, GRAY_SLOTS
from foveacl.ops import binary, gray
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.device import DeviceContext, default_device, device_seconds
from foveacl.runtime.launch import launch
from foveacl.runtime.status import Flags

MODES = ("step", "batched", "fused")
"""Execution modes, all bit-identical in every slot and flag."""

FUSED_KERNEL = ("softcore/fused.cl", "softcore_fused")
FUSED_GRAY_SLOTS, FUSED_BINARY_SLOTS, FUSED_MAX_LOOP_DEPTH = GRAY_SLOTS, BINARY_SLOTS, 8
FUSED_LOCAL_BYTES = (
    FUSED_GRAY_SLOTS * GrayBatch.fovea_bytes + FUSED_BINARY_SLOTS * BinaryBatch.fovea_bytes + 4096
)
"""Local memory the fused interpreter holds per fovea: its slots and two reconstruction rows."""


def _slot_masks(program: list[Instruction]) -> tuple[int, int]:
    """Bit masks (gray slots bits 0..3, binary slots 4..19) of the slots the fused interpreter
    must load (read before written; and every binary target, whose change flag compares with its
    previous content) and of the slots it writes."""
    live_in = written = 0
    for instruction in program:
        for name in instruction.source_slots():
            bit = _slot_bit(name)
            if not written & bit:
                live_in |= bit
        target = instruction.target_slot()
        if target:
            written |= _slot_bit(target)
            if target.startswith("b"):
                live_in |= _slot_bit(target)
    return live_in, written


def _slot_bit(name: str) -> int:
    index = int(name[1:])
    return 1 << (index if name[0] == "g" else FUSED_GRAY_SLOTS + index)


Launcher = Callable[[list, object, float, np.ndarray, DeviceContext], object]
"""(sources, target, immediate, active foveas, unit) -> the op's result."""


def _gray(op: Callable[..., object]) -> Launcher:
    return lambda s, t, imm, active, unit: op(*s, out=t, active=active, device=unit)


def _gray_imm(op: Callable[..., object]) -> Launcher:
    return lambda s, t, imm, active, unit: op(s[0], imm, out=t, active=active, device=unit)


def _binary(op: Callable[..., object], **options: object) -> Launcher:
    return lambda s, t, imm, active, unit: op(
        *s, out=t, active=active, flags=True, device=unit, **options
    )


LAUNCHERS: dict[str, Launcher] = {
    "gray.local_average": _gray(gray.local_average),
    "gray.diffusion": lambda s, t, imm, a, unit: gray.diffusion(
        s[0], rate=imm, out=t, active=a, device=unit
    ),
    "gray.edge": lambda s, t, imm, a, unit: gray.edge(s[0], int(imm), out=t, active=a, device=unit),
    "gray.threshold": lambda s, t, imm, a, unit: gray.threshold(
        s[0], imm, out=t, active=a, flags=True, device=unit
    ),
    "gray.threshold_map": lambda s, t, imm, a, unit: gray.threshold(
        s[0], s[1], out=t, active=a, flags=True, device=unit
    ),
    "gray.add": _gray(gray.add),
    "gray.sub": _gray(gray.sub),
    "gray.mul": _gray(gray.mul),
    "gray.abs": _gray(gray.abs),
    "gray.add_imm": _gray_imm(gray.add),
    "gray.mul_imm": _gray_imm(gray.mul),
    "binary.erode": _binary(binary.erode),
    "binary.erode_cross": _binary(binary.erode, cross=True),
    "binary.dilate": _binary(binary.dilate),
    "binary.dilate_cross": _binary(binary.dilate, cross=True),
    "binary.remove_single_pixels": _binary(binary.remove_single_pixels),
    "binary.reconstruct": _binary(binary.reconstruct),
    "binary.and": _binary(binary.logic_and),
    "binary.or": _binary(binary.logic_or),
    "binary.xor": _binary(binary.logic_xor),
    "binary.not": _binary(binary.logic_not),
}
"""How each processing-element opcode is launched over the active foveas, on its unit's queue."""

UNITS = ("preprocessor", "dma", "gray", "binary")
"""The units of the paper's FPGA, each with an in-order command queue of its own (their clock
domains).  The DMA unit loads the foveas into slot g0; the full-frame preprocessor's queue waits
for its kernels (issue 4)."""

INTERRUPT_TIMEOUT = 600.0
"""Seconds the step mode waits for an instruction's completion interrupt before giving up."""


class NonTerminatingProgramError(RuntimeError):
    """A loop still changed its target after MAX_LOOP_ITERATIONS passes for some foveas."""


@dataclass
class Executed:
    """One issued instruction: on how many foveas, its modelled time and, in step mode, when it
    started (from the start of the run) and how long it took until its interrupt, in ns."""

    index: int
    instruction: Instruction
    foveas: int
    fpga_ns: float
    measured_ns: float | None = None
    started_ns: float | None = None
    flags: Flags | None = None


@dataclass
class RunReport:
    """What a program run did.

    Attributes
    ----------
    mode : str
    steps : list of Executed
        Every issued instruction, loops unrolled, in issue order.
    flags : dict of str to Flags
        Per binary slot that the program wrote, the flags of the last write, per fovea.
    skipped : numpy.ndarray of bool
        Foveas dropped by ``control.skip_black``.
    wall_seconds : float
        Host time of the whole run.
    kernel_seconds : dict of str to float
        Device (kernel) time per unit, from profiling events.
    interrupts : list of (int, float)
        The completion interrupts the units raised: (index into ``steps``, seconds from the start
        of the run).
    """

    mode: str
    steps: list[Executed] = field(default_factory=list)
    flags: dict[str, Flags] = field(default_factory=dict)
    skipped: np.ndarray | None = None
    wall_seconds: float = 0.0
    kernel_seconds: dict[str, float] = field(default_factory=dict)
    interrupts: list[tuple[int, float]] = field(default_factory=list)

    def fpga_seconds(self, unit: str | None = None) -> float:
        """Modelled FPGA time of the run, of one unit or of all."""
        return (
            sum(s.fpga_ns for s in self.steps if unit is None or s.instruction.op.unit == unit)
            * 1e-9
        )

    def ops(self, unit: str) -> int:
        """Fovea-ops the run issued on ``unit``."""
        return sum(s.foveas for s in self.steps if s.instruction.op.unit == unit)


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
        Passes a loop may make for a fovea before the program is reported as not terminating.

    Raises
    ------
    ValueError
        An empty batch, or more foveas than ``max_foveas``.
    """

    def __init__(
        self,
        foveas: np.ndarray | GrayBatch,
        *,
        model: FpgaModel | None = None,
        device: DeviceContext | None = None,
        max_foveas: int | None = None,
        max_loop_iterations: int = MAX_LOOP_ITERATIONS,
    ) -> None:
        self.model = model or FpgaModel()
        self.max_loop_iterations = max_loop_iterations
        home = foveas.device if isinstance(foveas, GrayBatch) else device or default_device()
        self.units = {name: home.with_queue() for name in UNITS}
        first = (
            foveas
            if isinstance(foveas, GrayBatch)
            else GrayBatch.from_numpy(foveas, self.units["dma"])  # the fovea DMA
        )
        self.device = home
        self.count = first.count
        context_bytes = (
            self.model.gray_slots * GrayBatch.fovea_bytes
            + self.model.binary_slots * BinaryBatch.fovea_bytes
        )
        limit = max_foveas or self.device.device.global_mem_size // 4 // context_bytes
        if self.count > limit:
            raise InputValueError(
                f"foveas: {self.count} fovea contexts of {context_bytes // 1024} KiB do not fit "
                f"the fovea memory, which holds {limit}; run the batch in parts"
            )
        self.gray_slots = [first] + [
            GrayBatch.zeros(self.count, self.device) for _ in range(self.model.gray_slots - 1)
        ]
        self.binary_slots = [
            BinaryBatch.zeros(self.count, self.device) for _ in range(self.model.binary_slots)
        ]
        self.device.finish()  # the slots are cleared before any unit's queue touches them

    def slot(self, name: str) -> GrayBatch | BinaryBatch:
        """The batch behind a slot name such as ``"g0"`` or ``"b15"``."""
        slots = {"g": self.gray_slots, "b": self.binary_slots}.get(name[:1])
        index = name[1:]
        if slots is None or not index.isdigit() or int(index) >= len(slots):
            raise InputValueError(
                f"slot {name!r} does not exist: gray slots are g0..g{len(self.gray_slots) - 1}, "
                f"binary slots b0..b{len(self.binary_slots) - 1}"
            )
        return slots[int(index)]

    def check(self, program: Sequence[Instruction]) -> dict[int, int]:
        """Reject a program that cannot run, naming the instruction; return its loops.

        Raises
        ------
        ValueError
            Unknown opcode, wrong number or kind of slots, a slot that does not exist, a target
            that is also a source, a loop closed on an instruction without a change flag, or
            unbalanced loops.
        """
        if not program:
            raise InputValueError("program: no instructions")
        for instruction in program:
            where = instruction.where()
            opcode = OPCODES.get(instruction.opcode)
            if opcode is None:
                raise InputValueError(f"{where}: unknown opcode; known: {', '.join(OPCODES)}")
            if len(instruction.sources) != len(opcode.sources):
                raise InputValueError(
                    f"{where}: takes {len(opcode.sources)} source slot(s), "
                    f"got {len(instruction.sources)}"
                )
            names = instruction.source_slots() + [n for n in [instruction.target_slot()] if n]
            for name in names:
                try:
                    self.slot(name)
                except ValueError as error:
                    raise InputValueError(f"{where}: {error}") from None
            if instruction.target_slot() in instruction.source_slots():
                raise InputValueError(f"{where}: the target slot must differ from the sources")
            if instruction.until_no_change and opcode.target != "b":
                raise InputValueError(
                    f"{where}: 'until !change' reads the change flag of a binary result; "
                    f"{opcode.mnemonic} has none"
                )
        return loops(list(program))

    def run(self, program: Sequence[Instruction], mode: str = "step") -> RunReport:
        """Check ``program``, then execute it over every fovea.

        Raises
        ------
        ValueError
            The program is malformed (see :meth:`check`) or ``mode`` is unknown.
        NonTerminatingProgramError
            A loop did not settle within ``max_loop_iterations`` passes.
        """
        if mode not in MODES:
            raise InputValueError(f"mode: expected one of {', '.join(MODES)}, got {mode!r}")
        program = list(program)
        loop_starts = self.check(program)
        if mode == "fused":
            return self._run_fused(program)
        report = RunReport(mode)
        running = np.ones(self.count, bool)
        skipped = np.zeros(self.count, bool)
        loop_stack: list[tuple[int, np.ndarray]] = []
        iterations: dict[int, int] = {}
        pending: list[tuple[Executed, object, np.ndarray]] = []  # flags not read yet
        self._launches, self._writers, self._readers, self._arrived = [], {}, {}, []
        self._interrupts: queue.SimpleQueue = queue.SimpleQueue()
        start = self._run_started = time.perf_counter()
        try:
            index = 0
            while index < len(program):
                instruction = program[index]
                if instruction.repeat and (not loop_stack or loop_stack[-1][0] != index):
                    loop_stack.append((index, running.copy()))
                    iterations[index] = 0
                if instruction.opcode == "control.skip_black":
                    self._read_pending(pending, report)
                    (slot,) = instruction.source_slots()
                    black = self._black(report, slot)
                    skipped |= running & black
                    running &= ~black
                    index += 1
                    continue
                executed, result = self._issue(index, instruction, running, mode, report)
                if instruction.target_slot().startswith("b"):
                    pending.append((executed, result, running.copy()))
                if instruction.until_no_change:
                    self._read_pending(pending, report)
                    loop_start = loop_starts[index]
                    changed = running & report.flags[instruction.target_slot()].change
                    iterations[loop_start] += 1
                    if changed.any() and iterations[loop_start] < self.max_loop_iterations:
                        running = changed
                        index = loop_start
                        continue
                    if changed.any():
                        raise NonTerminatingProgramError(
                            f"{instruction.where()}: foveas {np.flatnonzero(changed).tolist()} "
                            f"still change after {self.max_loop_iterations} passes"
                        )
                    _start, entered = loop_stack.pop()
                    running = entered & ~skipped
                if mode == "step":
                    self._read_pending(pending, report)
                index += 1
            self._read_pending(pending, report)
        finally:
            for unit in self.units.values():
                unit.finish()
        report.wall_seconds = time.perf_counter() - start
        report.skipped = skipped
        report.interrupts = self._collect_interrupts(report)
        for unit in ("gray", "binary"):
            report.kernel_seconds[unit] = device_seconds(
                [(name, event) for name, event in self._launches if name.startswith(unit)]
            )
        return report

    def _run_fused(self, program: list[Instruction]) -> RunReport:
        """Run the whole program in one launch of the device-side interpreter."""
        self._check_fused(program)
        device, count = self.device, self.count
        words = np.array(encode(program), np.uint64)
        live_in, written = _slot_masks(program)
        mf = cl.mem_flags
        words_buffer = cl.Buffer(device.context, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=words)
        flags = cl.Buffer(device.context, mf.READ_WRITE, 4 * FUSED_BINARY_SLOTS * count)
        runs = cl.Buffer(device.context, mf.READ_WRITE, 4 * len(program) * count)
        outcome = cl.Buffer(device.context, mf.READ_WRITE, 4 * count)
        gray_slots = [s.buffer for s in self.gray_slots]
        binary_slots = [s.buffer for s in self.binary_slots]
        gray_slots += gray_slots[:1] * (FUSED_GRAY_SLOTS - len(gray_slots))  # never touched
        binary_slots += binary_slots[:1] * (FUSED_BINARY_SLOTS - len(binary_slots))
        start = time.perf_counter()
        with device.record_launches() as launches:
            launch(
                device,
                FUSED_KERNEL,
                count,
                words_buffer,
                len(program),
                self.max_loop_iterations,
                live_in,
                written,
                count,
                *gray_slots,
                *binary_slots,
                flags,
                runs,
                outcome,
            )
            words_out = np.empty((FUSED_BINARY_SLOTS, count), np.uint32)
            runs_out = np.empty((count, len(program)), np.uint32)
            outcome_out = np.empty(count, np.uint32)
            for host, buffer in ((words_out, flags), (runs_out, runs), (outcome_out, outcome)):
                cl.enqueue_copy(device.queue, host, buffer)
            device.finish()
        report = RunReport("fused", wall_seconds=time.perf_counter() - start)
        report.kernel_seconds["fused"] = device_seconds(launches)
        not_settled = np.flatnonzero(outcome_out == 2)
        if len(not_settled):
            raise NonTerminatingProgramError(
                f"foveas {not_settled.tolist()}: a loop still changes after "
                f"{self.max_loop_iterations} passes"
            )
        report.skipped = outcome_out == 1
        for index, instruction in enumerate(program):
            if instruction.op.unit == "control":  # decided by the soft core, not a unit's op
                continue
            slot = instruction.target_slot()
            if slot.startswith("b"):
                report.flags[slot] = Flags.from_words(words_out[int(slot[1:])])
            foveas = int(runs_out[:, index].sum())
            issues = int(runs_out[:, index].max())
            unit = instruction.op.unit
            fpga_ns = (
                foveas * self.model.op_seconds(unit) + issues * self.model.issue_seconds
            ) * 1e9
            report.steps.append(Executed(index, instruction, foveas, fpga_ns))
        return report

    def _check_fused(self, program: list[Instruction]) -> None:
        if self.model.gray_slots > FUSED_GRAY_SLOTS or self.model.binary_slots > FUSED_BINARY_SLOTS:
            raise InputValueError(
                f"mode fused: built for at most {FUSED_GRAY_SLOTS} gray and {FUSED_BINARY_SLOTS} "
                "binary slots; use batched for larger fovea contexts"
            )
        local = self.device.device.local_mem_size
        if local < FUSED_LOCAL_BYTES:
            raise InputValueError(
                f"mode fused: needs {FUSED_LOCAL_BYTES // 1024} KiB of local memory per fovea, "
                f"{self.device.name} has {local // 1024} KiB; use batched"
            )
        depth = deepest = 0
        for instruction in program:
            depth += instruction.repeat
            deepest = max(deepest, depth)
            depth -= instruction.until_no_change
        if deepest > FUSED_MAX_LOOP_DEPTH:
            raise InputValueError(
                f"mode fused: loops nest {deepest} deep, the interpreter holds "
                f"{FUSED_MAX_LOOP_DEPTH}"
            )
        limit = self.device.device.max_constant_buffer_size // 8
        if len(program) > limit:
            raise InputValueError(f"mode fused: {len(program)} instructions exceed {limit} words")

    def _issue(
        self,
        index: int,
        instruction: Instruction,
        running: np.ndarray,
        mode: str,
        report: RunReport,
    ) -> tuple[Executed, object]:
        """Launch one instruction on its unit's queue over the running foveas.

        The unit's queue first waits (an OpenCL barrier) for the commands of other units that
        wrote its sources or use its target; the launch's completion event raises the interrupt
        (an event callback) that the step mode waits for.
        """
        model = self.model
        unit_name = instruction.op.unit
        unit = self.units[unit_name]
        foveas = int(running.sum())
        fpga_ns = (foveas * model.op_seconds(unit_name) + model.issue_seconds) * 1e9
        executed = Executed(index, instruction, foveas, fpga_ns)
        report.steps.append(executed)
        sources = [self.slot(name) for name in instruction.source_slots()]
        target = self.slot(instruction.target_slot())
        hazards = self._hazards(instruction, unit_name)
        began = time.perf_counter()
        if hazards:
            cl.enqueue_barrier(unit.queue, wait_for=hazards)
        with unit.record_launches() as launches:
            result = LAUNCHERS[instruction.opcode](
                sources, target, instruction.immediate, running, unit
            )
        self._launches += launches
        if launches:
            event = launches[-1][1]
            for name in instruction.source_slots():
                self._readers.setdefault(name, []).append((unit_name, event))
            self._writers[instruction.target_slot()] = (unit_name, event)
            self._readers[instruction.target_slot()] = []
            issue = len(report.steps) - 1
            event.set_callback(
                cl.command_execution_status.COMPLETE,
                lambda _status, i=issue: self._interrupts.put((i, time.perf_counter())),
            )
            if mode == "step":
                self._wait_for_interrupt(issue, instruction)
                executed.measured_ns = (time.perf_counter() - began) * 1e9
                executed.started_ns = (began - self._run_started) * 1e9
        return executed, result

    def _hazards(self, instruction: Instruction, unit_name: str) -> list[cl.Event]:
        """Events of other units' commands this instruction must wait for: the writers of its
        sources (read after write) and the writer and readers of its target."""
        target = instruction.target_slot()
        others = [self._writers.get(name) for name in (*instruction.source_slots(), target)]
        others += self._readers.get(target, [])
        return [
            event for entry in others if entry for owner, event in [entry] if owner != unit_name
        ]

    def _wait_for_interrupt(self, issue: int, instruction: Instruction) -> None:
        """Block until the completion interrupt of issue number ``issue`` arrives."""
        while True:
            try:
                done, when = self._interrupts.get(timeout=INTERRUPT_TIMEOUT)
            except queue.Empty:
                raise RuntimeError(
                    f"{instruction.where()}: no completion interrupt after "
                    f"{INTERRUPT_TIMEOUT:.0f} s; the device stopped responding"
                ) from None
            self._arrived.append((done, when))
            if done == issue:
                return

    def _collect_interrupts(self, report: RunReport) -> list[tuple[int, float]]:
        """Every completion interrupt of the run, (issue number, seconds from the run's start)."""
        expected = sum(1 for step in report.steps if step.foveas)
        arrived = self._arrived
        deadline = time.perf_counter() + 5.0
        while len(arrived) < expected and time.perf_counter() < deadline:
            try:
                arrived.append(self._interrupts.get(timeout=0.05))
            except queue.Empty:
                continue
        self._arrived = []
        return sorted((issue, when - self._run_started) for issue, when in arrived)

    def _read_pending(self, pending: list, report: RunReport) -> None:
        """Read the flags of issued binary results and merge them, in issue order, into the
        per-slot flags (only the foveas each instruction ran on)."""
        for executed, result, active in pending:
            new = executed.flags = result[1]
            slot = executed.instruction.target_slot()
            old = report.flags.get(slot) or self._initial_flags()
            report.flags[slot] = Flags(
                white=np.where(active, new.white, old.white),
                black=np.where(active, new.black, old.black),
                change=np.where(active, new.change, old.change),
            )
        pending.clear()

    def _initial_flags(self) -> Flags:
        none = np.zeros(self.count, bool)
        return Flags(white=none, black=np.ones(self.count, bool), change=none)

    def _black(self, report: RunReport, slot: str) -> np.ndarray:
        flags = report.flags.get(slot) or self._initial_flags()
        return flags.black
