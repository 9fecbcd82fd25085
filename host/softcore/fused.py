"""The fused mode: the whole program in one launch of ``kernels/softcore/fused.cl``.

The kernel interprets the instruction words on the device, one work-group per fovea, its loops on
its own change flags.  It is built for the program (:mod:`foveacl.softcore.fused_plan`): the
slots the program names, in ``__local`` memory where the device has room and in global memory
where not, and one ``switch`` case per distinct instruction expanding the PE's body macro from the
op registry; so a PE added to the registry runs fused with no edit of the interpreter, and a
program runs fused on any device, down to OpenCL's minimum of 32 KiB of local memory.
"""

from __future__ import annotations

import time

import numpy as np
import pyopencl as cl

from foveacl.errors import DeviceError, NonTerminatingProgramError
from foveacl.isa import Instruction
from foveacl.machine.cycle_model import FpgaModel
from foveacl.machine.dimensions import BINARY_SLOTS
from foveacl.runtime.device import device_seconds
from foveacl.runtime.launch import launch
from foveacl.runtime.status import Flags
from foveacl.softcore.fused_plan import FusedPlan
from foveacl.softcore.memory import FoveaMemory
from foveacl.softcore.report import Executed, RunReport

FUSED_KERNEL = ("softcore/fused.cl", "softcore_fused")
MAX_LOOP_DEPTH = 8
"""Loops the interpreter's stack holds, nested."""

OUTCOME_FINISHED, OUTCOME_SKIPPED, OUTCOME_NOT_SETTLED, OUTCOME_UNKNOWN_OPCODE = 0, 1, 2, 3
"""Per fovea, how its program ended (``fused.cl``'s OUTCOME_* codes)."""


def run_fused(
    memory: FoveaMemory,
    program: list[Instruction],
    plan: FusedPlan,
    model: FpgaModel,
    max_loop_iterations: int,
) -> RunReport:
    """Run a checked program in one launch over every fovea of ``memory``, built as ``plan``.

    Raises
    ------
    NonTerminatingProgramError
        A loop did not settle within ``max_loop_iterations`` passes for some foveas.
    """
    device, count = memory.device, memory.count
    words = plan.words
    words_buffer = device.allocate(words.nbytes)
    cl.enqueue_copy(device.queue, words_buffer, words, is_blocking=False)
    device.hold(words)
    flags = device.allocate(4 * BINARY_SLOTS * count)
    runs = device.allocate(4 * len(program) * count)
    outcome = device.allocate(4 * count)
    slots = [memory.slot(name).buffer for name in plan.slots]
    start = time.perf_counter()
    with device.record_launches() as launches:
        launch(
            device, FUSED_KERNEL, count, words_buffer, len(program), max_loop_iterations, count,
            *slots, flags, runs, outcome, prelude=plan.prelude(),
        )  # fmt: skip
        words_out = np.empty((BINARY_SLOTS, count), np.uint32)
        runs_out = np.empty((count, len(program)), np.uint32)
        outcome_out = np.empty(count, np.uint32)
        for host_array, buffer in ((words_out, flags), (runs_out, runs), (outcome_out, outcome)):
            cl.enqueue_copy(device.queue, host_array, buffer, is_blocking=False)
        device.finish()  # one wait for the launch and the three read-backs
    report = RunReport("fused", wall_seconds=time.perf_counter() - start)
    report.kernel_seconds["fused"] = device_seconds(launches)
    report.fused_memory = plan.describe()
    _check_outcomes(outcome_out, max_loop_iterations)
    report.skipped = outcome_out == OUTCOME_SKIPPED
    _account(report, plan, words_out, runs_out, model)
    return report


def _check_outcomes(outcome: np.ndarray, max_loop_iterations: int) -> None:
    unknown = np.flatnonzero(outcome == OUTCOME_UNKNOWN_OPCODE)
    if len(unknown):
        raise DeviceError(
            f"foveas {unknown.tolist()}: the fused interpreter met an instruction its build does "
            "not dispatch; the program and the one it was built for disagree"
        )
    not_settled = np.flatnonzero(outcome == OUTCOME_NOT_SETTLED)
    if len(not_settled):
        raise NonTerminatingProgramError(
            f"foveas {not_settled.tolist()}: a loop still changes after "
            f"{max_loop_iterations} passes"
        )


def _account(
    report: RunReport,
    plan: FusedPlan,
    status_words: np.ndarray,
    runs: np.ndarray,
    model: FpgaModel,
) -> None:
    """The report's flags and executed steps from the interpreter's status words and run counts.

    A binary slot's flags are its final status words, so each written slot is decoded once; the
    steps and slots come from the plan, worked out once a program.
    """
    for slot in plan.binary_targets:
        report.flags[slot] = Flags.from_words(status_words[int(slot[1:])])
    fovea_runs, issue_counts = runs.sum(axis=0).tolist(), runs.max(axis=0).tolist()
    issue_seconds = model.issue_seconds
    op_seconds = {unit: model.op_seconds(unit) for unit in {unit for _, unit in plan.unit_steps}}
    for index, unit in plan.unit_steps:
        foveas, issues = fovea_runs[index], issue_counts[index]
        fpga_ns = (foveas * op_seconds[unit] + issues * issue_seconds) * 1e9
        report.steps.append(Executed(index, plan.instructions[index], foveas, fpga_ns))
