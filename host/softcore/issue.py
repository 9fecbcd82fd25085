"""The step and batched modes: the soft core issues one launch per instruction on its unit's queue.

``step`` waits for each instruction's completion interrupt; ``batched`` queues the launches back
to back.  Both read a binary result's status lines as it ends, the way the soft core polls the
global white, black and change signals.  Units are separate in-order queues; where one unit uses a
slot another unit writes or reads, its queue waits for the other's event (an OpenCL barrier), and
each launch's completion raises an interrupt (an event callback).

Control flow is per fovea: a loop runs again only for the foveas whose closing instruction changed
its target, and ``control.skip_black`` drops the foveas whose slot is black; a launch covers only
the foveas still running (kernels built with an active fovea list), so every mode gives the same
bits.
"""

from __future__ import annotations

import queue
import time

import numpy as np
import pyopencl as cl

from foveacl.errors import InterruptTimeoutError, NonTerminatingProgramError
from foveacl.isa import Instruction
from foveacl.machine.cycle_model import FpgaModel
from foveacl.ops.execute import execute
from foveacl.runtime.active import fovea_list
from foveacl.runtime.device import DeviceContext, device_seconds
from foveacl.runtime.status import Flags
from foveacl.softcore.memory import FoveaMemory
from foveacl.softcore.report import Executed, RunReport

INTERRUPT_TIMEOUT = 600.0
"""Seconds the step mode waits for an instruction's completion interrupt before giving up."""


class IssueLoop:
    """One step or batched run of a checked program over the foveas of a fovea memory.

    Parameters
    ----------
    memory : FoveaMemory
    units : dict of str to DeviceContext
        The unit queues (``gray``, ``binary``, ...).
    model : FpgaModel
        Op and issue costs.
    max_loop_iterations : int
        Passes a loop may make for a fovea.
    """

    def __init__(
        self,
        memory: FoveaMemory,
        units: dict[str, DeviceContext],
        model: FpgaModel,
        max_loop_iterations: int,
    ) -> None:
        self.memory = memory
        self.units = units
        self.model = model
        self.max_loop_iterations = max_loop_iterations
        self.count = memory.count
        self._launches: list[tuple[str, cl.Event]] = []
        self._writers: dict[str, tuple[str, cl.Event]] = {}
        self._readers: dict[str, list[tuple[str, cl.Event]]] = {}
        self._arrived: list[tuple[int, float]] = []
        self._interrupts: queue.SimpleQueue = queue.SimpleQueue()
        self._started = 0.0

    def run(self, program: list[Instruction], loop_starts: dict[int, int], mode: str) -> RunReport:
        """Issue ``program`` (loops as :func:`foveacl.isa.loops` finds them) in ``mode``.

        Raises
        ------
        NonTerminatingProgramError
            A loop did not settle within ``max_loop_iterations`` passes.
        """
        report = RunReport(mode)
        self._started = time.perf_counter()
        try:
            skipped = self._execute(program, loop_starts, mode, report)
        finally:
            for unit in self.units.values():
                unit.finish()
        report.wall_seconds = time.perf_counter() - self._started
        report.skipped = skipped
        report.interrupts = self._collect_interrupts(report)
        for unit in ("gray", "binary"):
            report.kernel_seconds[unit] = device_seconds(
                [(name, event) for name, event in self._launches if name.startswith(unit)]
            )
        return report

    def _execute(
        self, program: list[Instruction], loop_starts: dict[int, int], mode: str, report: RunReport
    ) -> np.ndarray:
        """The issue loop; returns the foveas ``skip_black`` dropped."""
        running = np.ones(self.count, bool)
        skipped = np.zeros(self.count, bool)
        entered: dict[int, np.ndarray] = {}  # the running foveas when each open loop was entered
        passes: dict[int, int] = {}
        index = 0
        while index < len(program):
            instruction = program[index]
            if instruction.repeat and index not in entered:
                entered[index], passes[index] = running.copy(), 0
            if instruction.op.unit == "control":
                black = self._flags(report, instruction.source_slots()[0]).black
                skipped |= running & black
                running &= ~black
                index += 1
                continue
            self._issue(index, instruction, running, mode, report)
            if instruction.until_no_change:
                start = loop_starts[index]
                changed = running & report.flags[instruction.target_slot()].change
                passes[start] += 1
                if changed.any():
                    self._check_settles(instruction, changed, passes[start])
                    running, index = changed, start
                    continue
                running = entered.pop(start) & ~skipped
            index += 1
        return skipped

    def _check_settles(self, instruction: Instruction, changed: np.ndarray, passes: int) -> None:
        if passes >= self.max_loop_iterations:
            raise NonTerminatingProgramError(
                f"{instruction.where()}: foveas {np.flatnonzero(changed).tolist()} "
                f"still change after {self.max_loop_iterations} passes"
            )

    def _issue(
        self,
        index: int,
        instruction: Instruction,
        running: np.ndarray,
        mode: str,
        report: RunReport,
    ) -> None:
        """Launch one instruction on its unit's queue over the running foveas.

        The unit's queue first waits (an OpenCL barrier) for the commands of other units that
        wrote its sources or use its target; the launch's completion event raises the interrupt
        (an event callback) that the step mode waits for.
        """
        element = instruction.op
        unit = self.units[element.unit]
        foveas = int(running.sum())
        fpga_ns = (foveas * self.model.op_seconds(element.unit) + self.model.issue_seconds) * 1e9
        executed = Executed(index, instruction, foveas, fpga_ns)
        report.steps.append(executed)
        sources = [self.memory.slot(name) for name in instruction.source_slots()]
        target = self.memory.slot(instruction.target_slot())
        hazards = self._hazards(instruction, element.unit)
        began = time.perf_counter()
        if hazards:
            cl.enqueue_barrier(unit.queue, wait_for=hazards)
        with unit.record_launches() as launches:
            active = fovea_list(running, unit, self.count, True)
            status = execute(
                element, sources, target, instruction.immediate, unit=unit, active=active,
                flags=True,
            )  # fmt: skip
        if element.drives_status:  # the soft core reads the status lines as each op ends
            self._merge_flags(report, executed, status.read(), running)
        self._launches += launches
        if launches:
            self._record(instruction, element.unit, launches[-1][1], len(report.steps) - 1)
            if mode == "step":
                self._wait_for_interrupt(len(report.steps) - 1, instruction)
                executed.measured_ns = (time.perf_counter() - began) * 1e9
                executed.started_ns = (began - self._started) * 1e9

    def _record(self, instruction: Instruction, unit: str, event: cl.Event, issue: int) -> None:
        """Note the launch as its slots' writer and reader, and ask for its interrupt."""
        for name in instruction.source_slots():
            self._readers.setdefault(name, []).append((unit, event))
        self._writers[instruction.target_slot()] = (unit, event)
        self._readers[instruction.target_slot()] = []
        event.set_callback(
            cl.command_execution_status.COMPLETE,
            lambda _status, i=issue: self._interrupts.put((i, time.perf_counter())),
        )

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
                raise InterruptTimeoutError(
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
        return sorted((issue, when - self._started) for issue, when in arrived)

    def _merge_flags(
        self, report: RunReport, executed: Executed, new: Flags, active: np.ndarray
    ) -> None:
        """Merge the flags of an issued binary result into its slot's flags: the foveas it ran
        on take the new flags, the others keep theirs."""
        executed.flags = new
        slot = executed.instruction.target_slot()
        old = self._flags(report, slot)
        report.flags[slot] = Flags(
            white=np.where(active, new.white, old.white),
            black=np.where(active, new.black, old.black),
            change=np.where(active, new.change, old.change),
        )

    def _flags(self, report: RunReport, slot: str) -> Flags:
        """The flags of ``slot`` so far; a slot not yet written is black."""
        flags = report.flags.get(slot)
        if flags is None:
            none = np.zeros(self.count, bool)
            flags = Flags(white=none, black=np.ones(self.count, bool), change=none)
        return flags
