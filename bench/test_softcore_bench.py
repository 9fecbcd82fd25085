"""Soft-core benchmarks: the paper program in each execution mode, and op costs inside fused runs.

``bench/report.py`` turns these into foveas per frame (three 16.6 Hz HD streams) beside the FPGA
model, the fused-over-step speed-up and the per-op cost inside a fused program.
"""

from __future__ import annotations

import pytest

from bench.conftest import samples
from foveacl import GrayBatch
from foveacl.isa import assemble, load_program
from foveacl.scheduler import MODES, SoftCore

ROUNDS = 5
PROGRAM_BATCHES = (45, 512)
OP_COST_BATCH = 256

# two programs that differ only in how many ops of one unit they run: the difference is the cost
# of those ops inside a fused program, with the slot loads and stores cancelled out
OP_COST_PROGRAMS = {
    "binary": (
        "binary.not b0 -> b1",
        "\n".join(["binary.erode b0 -> b1", "binary.dilate b1 -> b0"] * 25),
        49,
    ),
    "binary-pointwise": (  # the floor of a binary op: its loads, stores and flags, no window
        "binary.not b0 -> b1",
        "\n".join(["binary.not b0 -> b1", "binary.not b1 -> b0"] * 25),
        49,
    ),
    "gray": (
        "gray.abs g0 -> g1",
        "\n".join(["gray.local_average g0 -> g1", "gray.local_average g1 -> g2"] * 5),
        9,
    ),
}


@pytest.mark.parametrize("count", PROGRAM_BATCHES)
@pytest.mark.parametrize("mode", MODES)
def test_paper_program(benchmark, device, mode, count):
    program = load_program("paper")
    core = SoftCore(GrayBatch.from_numpy(samples(count).gray, device))
    core.run(program, mode)  # builds the kernels
    kernel_seconds = []

    def run_program():
        report = core.run(program, mode)
        kernel_seconds.append(sum(report.kernel_seconds.values()))

    benchmark.group = f"soft core, paper program, {count} foveas"
    benchmark.pedantic(run_program, rounds=ROUNDS, warmup_rounds=1)
    benchmark.extra_info.update(
        kind="softcore", mode=mode, batch=count, kernel_seconds_min=min(kernel_seconds[1:])
    )


@pytest.mark.parametrize("unit", OP_COST_PROGRAMS)
def test_op_cost_inside_fused_programs(benchmark, device, unit):
    short, long, extra_ops = OP_COST_PROGRAMS[unit]
    core = SoftCore(GrayBatch.from_numpy(samples(OP_COST_BATCH).gray, device))
    programs = assemble(short), assemble(long)
    for program in programs:
        core.run(program, "fused")

    def best(program) -> float:
        return min(sum(core.run(program, "fused").kernel_seconds.values()) for _ in range(ROUNDS))

    benchmark.group = "fused op cost"
    benchmark.pedantic(lambda: core.run(programs[1], "fused"), rounds=1, warmup_rounds=0)
    difference = best(programs[1]) - best(programs[0])
    benchmark.extra_info.update(
        kind="fused-op",
        unit=unit,
        batch=OP_COST_BATCH,
        seconds_per_fovea_op=difference / extra_ops / OP_COST_BATCH,
    )
