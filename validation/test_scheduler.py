"""The soft core: programs over fovea slots, per-fovea control flow, identical modes."""

from __future__ import annotations

import numpy as np
import pytest

from foveacl.isa import Instruction, assemble, load_program
from foveacl.machine.cycle_model import FpgaModel, Stream, frame_budget
from foveacl.ops import reference
from foveacl.profiling.samples import sample_foveas
from foveacl.scheduler import MODES, NonTerminatingProgramError, SoftCore

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

DETECT = assemble("""
gray.local_average g0 -> g1
gray.sub g1, g0 -> g2
gray.threshold g2 -> b0 = 6
binary.remove_single_pixels b0 -> b1
binary.dilate b1 -> b2
binary.reconstruct b1, b2 -> b3
binary.and b3, b0 -> b4
""")

GEODESIC = assemble("""
gray.threshold g0 -> b0 = 100       # mask
gray.threshold g0 -> b1 = 250       # seeds
control.skip_black b1               # no seed: nothing to grow
repeat
binary.dilate b1 -> b2
binary.and b2, b0 -> b1 until !change
""")


def runs_per_instruction(report) -> dict[int, int]:
    """Fovea-runs of each instruction (step and batched list every pass, fused sums them)."""
    runs: dict[int, int] = {}
    for step in report.steps:
        runs[step.index] = runs.get(step.index, 0) + step.foveas
    return runs


def state(core: SoftCore) -> dict[str, np.ndarray]:
    return {
        **{f"g{i}": s.to_numpy() for i, s in enumerate(core.gray_slots)},
        **{f"b{i}": s.to_numpy() for i, s in enumerate(core.binary_slots)},
    }


def test_program_matches_direct_calls():
    samples = sample_foveas(6, seed=3)
    core = SoftCore(samples.gray)
    report = core.run(DETECT)
    candidates = (reference.local_average(samples.gray) - samples.gray) > 6.0
    kept = reference.remove_single_pixels(candidates)
    grown = reference.reconstruct(kept, reference.dilate(kept))
    np.testing.assert_array_equal(core.slot("b4").to_numpy(), grown & candidates)
    np.testing.assert_array_equal(report.flags["b4"].black, ~(grown & candidates).any(axis=(1, 2)))
    assert len(report.steps) == len(DETECT) and report.fpga_seconds() > 0
    assert all(step.measured_ns > 0 for step in report.steps)  # step mode times each one


@pytest.mark.parametrize("program", [DETECT, GEODESIC, load_program("paper")],
                         ids=["detect", "geodesic", "paper"])  # fmt: skip
def test_every_mode_gives_the_same_bits_and_flags(program):
    samples = sample_foveas(5, seed=11)
    results = {}
    for mode in MODES:
        core = SoftCore(samples.gray)
        report = core.run(program, mode)
        results[mode] = (state(core), report)
    (first_state, first_report), *others = results.values()
    for other_state, other_report in others:
        for slot in first_state:
            np.testing.assert_array_equal(other_state[slot], first_state[slot], err_msg=slot)
        assert other_report.flags.keys() == first_report.flags.keys()
        for slot, flags in first_report.flags.items():
            for name in ("white", "black", "change"):
                np.testing.assert_array_equal(
                    getattr(other_report.flags[slot], name), getattr(flags, name)
                )
        np.testing.assert_array_equal(other_report.skipped, first_report.skipped)
        assert runs_per_instruction(other_report) == runs_per_instruction(first_report)
        assert other_report.fpga_seconds() == pytest.approx(first_report.fpga_seconds())


@pytest.mark.parametrize("mode", MODES)
def test_loops_run_per_fovea_until_their_change_flag_clears(mode):
    x = np.zeros((3, 128, 128), np.float32)
    x[0, 10:20, 10:100] = 200  # a long bar: many passes
    x[0, 15, 11] = 255
    x[1, 50:53, 50:53] = 200  # a small blob: few passes
    x[1, 51, 51] = 255
    x[2] = 200  # no seed: skipped before the loop
    core = SoftCore(x)
    report = core.run(GEODESIC, mode)
    mask, seeds = x > 100, x > 250
    np.testing.assert_array_equal(core.slot("b1").to_numpy()[:2],
                                  reference.reconstruct(seeds, mask)[:2])  # fmt: skip
    np.testing.assert_array_equal(report.skipped, [False, False, True])
    assert not core.slot("b1").to_numpy()[2].any()  # the skipped fovea's slot was never written
    dilate_runs = runs_per_instruction(report)[3]
    assert dilate_runs > 80 + 2  # the bar needs many more passes than the blob


@pytest.mark.parametrize("mode", MODES)
def test_a_loop_that_never_settles_is_reported(mode):
    never = assemble("""
    repeat
    binary.not b1 -> b2
    binary.not b2 -> b3
    binary.not b3 -> b1 until !change
    """)
    core = SoftCore(np.zeros((2, 128, 128), np.float32), max_loop_iterations=20)
    with pytest.raises(NonTerminatingProgramError, match=r"foveas \[0, 1\].* after 20"):
        core.run(never, mode)


@pytest.mark.parametrize(
    "instruction,match",
    [
        (Instruction("binary.erode", (0,), 16), r"slot 'b16' does not exist"),
        (Instruction("gray.abs", (4,), 1), r"slot 'g4' does not exist"),
        (Instruction("gray.blur", (0,), 1), r"unknown opcode"),
        (Instruction("gray.add", (0,), 1), r"takes 2 source slot\(s\), got 1"),
        (Instruction("binary.erode", (1,), 1), r"target slot must differ"),
        (
            Instruction("gray.abs", (0,), 1, repeat=True, until_no_change=True),
            r"'until !change' reads the change flag of a binary result; gray.abs has none",
        ),
    ],
)
def test_bad_programs_are_rejected_before_they_run(instruction, match):
    core = SoftCore(np.ones((1, 128, 128), np.float32))
    first = Instruction("gray.threshold", (0,), 5, 0.5)  # would make b5 all white
    with pytest.raises(ValueError, match=match):
        core.run([first, instruction])
    assert not core.slot("b5").to_numpy().any()  # nothing ran: the program is checked first


def test_unknown_mode_and_empty_program():
    core = SoftCore(np.zeros((1, 128, 128), np.float32))
    with pytest.raises(ValueError, match=r"mode: expected one of step, batched, fused"):
        core.run(DETECT, "turbo")
    with pytest.raises(ValueError, match=r"program: no instructions"):
        core.run([])


def test_more_foveas_than_the_memory_holds_are_rejected():
    with pytest.raises(ValueError, match=r"3 fovea contexts of 288 KiB do not fit.*holds 2"):
        SoftCore(np.zeros((3, 128, 128), np.float32), max_foveas=2)


def test_slot_counts_come_from_the_model():
    core = SoftCore(np.zeros((1, 128, 128), np.float32), model=FpgaModel(binary_slots=4))
    core.slot("b3")
    with pytest.raises(ValueError, match=r"binary slots b0..b3"):
        core.slot("b4")


def test_modelled_time_counts_foveas_and_units():
    core = SoftCore(np.zeros((4, 128, 128), np.float32))
    report = core.run(load_program("paper"), "batched")
    model = core.model
    assert report.ops("gray") == 4 * 4 and report.ops("binary") == 50 * 4
    assert report.fpga_seconds("gray") == pytest.approx(
        16 * model.gray_op_seconds + 4 * model.issue_seconds
    )
    assert report.kernel_seconds["gray"] > 0 and report.kernel_seconds["binary"] > 0
    budget = frame_budget(model, Stream.parse("3x1920x1080@16.6"), 4, 50)
    assert budget.foveas_per_frame == pytest.approx(45, abs=1)


def test_fused_mode_fits_a_fovea_context_in_any_local_memory():
    """Down to OpenCL's minimum of 32 KiB: the gray slots stay in global memory, same bits."""
    x = sample_foveas(3, seed=2).gray
    wide = SoftCore(x, local_memory=1 << 40)
    assert wide.fused_plan(DETECT).local == {"g0", "g1", "g2", *(f"b{k}" for k in range(5))}
    small = SoftCore(x, local_memory=32 * 1024)
    plan = small.fused_plan(DETECT)
    assert plan.local == {f"b{k}" for k in range(5)} and plan.local_bytes <= 31 * 1024
    report = small.run(DETECT, "fused")
    assert report.fused_memory.endswith("global: g0 g1 g2")
    wide.run(DETECT, "fused")
    np.testing.assert_array_equal(small.slot("b4").to_numpy(), wide.slot("b4").to_numpy())
    with pytest.raises(ValueError, match=r"mode fused: the program's PEs need 4224 bytes.*batched"):
        SoftCore(x, local_memory=4096).run(DETECT, "fused")


def test_fused_mode_limits():
    wide = SoftCore(np.zeros((1, 128, 128), np.float32), model=FpgaModel(binary_slots=20))
    with pytest.raises(ValueError, match=r"mode fused: built for at most 4 gray and 16 binary"):
        wide.run(DETECT, "fused")
    nested = "repeat\nbinary.not b0 -> b1\n" * 9 + "binary.not b1 -> b2 until !change\n" * 9
    with pytest.raises(ValueError, match=r"loops nest 9 deep"):
        SoftCore(np.zeros((1, 128, 128), np.float32)).run(assemble(nested), "fused")


def test_units_have_their_own_queues_and_raise_interrupts():
    core = SoftCore(sample_foveas(4).gray)
    queues = {id(unit.queue) for unit in core.units.values()}
    assert len(queues) == len(core.units) == 4 and id(core.device.queue) not in queues
    assert set(core.units) == {"preprocessor", "dma", "gray", "binary"}
    report = core.run(DETECT, "step")
    issued = [i for i, step in enumerate(report.steps) if step.foveas]
    assert [issue for issue, _when in report.interrupts] == issued
    times = [when for _issue, when in report.interrupts]
    assert times == sorted(times) and all(t > 0 for t in times)
    batched = core.run(DETECT, "batched")
    assert len(batched.interrupts) == len(issued)


def test_units_wait_for_each_other_on_shared_slots():
    """Write-after-read across queues: the gray unit rewrites b0 while the binary unit reads it."""
    program = assemble("""
    gray.threshold g0 -> b0 = 100
    binary.reconstruct b0, b0 -> b1
    gray.threshold g0 -> b0 = 200
    binary.and b1, b0 -> b2
    """)
    x = sample_foveas(64, seed=5).gray
    core = SoftCore(x)
    core.run(program, "batched")
    np.testing.assert_array_equal(core.slot("b1").to_numpy(), x > 100)
    np.testing.assert_array_equal(core.slot("b2").to_numpy(), (x > 100) & (x > 200))


def test_an_empty_fovea_batch_is_rejected():
    with pytest.raises(ValueError, match=r"x: empty batch"):
        SoftCore(np.zeros((0, 128, 128), np.float32))
