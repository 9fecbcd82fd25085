"""The first soft core: programs over fovea slots give the same results as direct op calls."""

from __future__ import annotations

import numpy as np
import pytest

from host import gray, reference
from host.fpga_model import FpgaModel, Stream
from host.samples import sample_foveas
from host.scheduler import Instruction, SoftCore

PROGRAM = [
    Instruction("gray.local_average", ("g0",), "g1"),
    Instruction("gray.sub", ("g1", "g0"), "g2"),
    Instruction("gray.threshold", ("g2",), "b0", 6.0),
    Instruction("binary.remove_single_pixels", ("b0",), "b1"),
    Instruction("binary.dilate", ("b1",), "b2"),
    Instruction("binary.reconstruct", ("b1", "b2"), "b3"),
    Instruction("binary.and", ("b3", "b0"), "b4"),
]


def test_program_matches_direct_calls():
    samples = sample_foveas(6, seed=3)
    core = SoftCore(samples.gray)
    report = core.run(PROGRAM)
    smooth = reference.local_average(samples.gray)
    candidates = (smooth - samples.gray) > 6.0
    kept = reference.remove_single_pixels(candidates)
    grown = reference.reconstruct(kept, reference.dilate(kept))
    np.testing.assert_array_equal(core.slot("b4").to_numpy(), grown & candidates)
    assert len(report.steps) == len(PROGRAM)
    flags = report.steps[-1].flags
    np.testing.assert_array_equal(flags.black, ~(grown & candidates).any(axis=(1, 2)))
    assert report.fpga_ns > 0 and report.measured_ns > 0


def test_flags_are_read_after_every_binary_instruction():
    core = SoftCore(np.zeros((2, 128, 128), np.float32))
    report = core.run([Instruction("gray.threshold", ("g0",), "b0", 1.0)])
    assert report.steps[0].flags.black.all() and not report.steps[0].flags.change.any()


@pytest.mark.parametrize(
    "instruction,match",
    [
        (Instruction("binary.erode", ("b0",), "b16"), r"slot 'b16' does not exist"),
        (Instruction("gray.abs", ("g4",), "g1"), r"slot 'g4' does not exist"),
        (Instruction("gray.blur", ("g0",), "g1"), r"unknown opcode"),
        (Instruction("gray.add", ("g0",), "g1"), r"takes 2 source slot\(s\), got 1"),
        (Instruction("binary.erode", ("g0",), "b1"), r"slot 'g0' must be a b-slot"),
        (Instruction("binary.erode", ("b1",), "b1"), r"target slot must differ"),
    ],
)
def test_bad_programs_are_rejected_before_they_run(instruction, match):
    core = SoftCore(np.ones((1, 128, 128), np.float32))
    first = Instruction("gray.threshold", ("g0",), "b5", 0.5)  # would make b5 all white
    with pytest.raises(ValueError, match=r"instruction 2 .*" + match):
        core.run([first, instruction])
    assert not core.slot("b5").to_numpy().any()  # nothing ran: the program is checked first


def test_slot_counts_come_from_the_model():
    core = SoftCore(np.zeros((1, 128, 128), np.float32), model=FpgaModel(binary_slots=4))
    core.slot("b3")
    with pytest.raises(ValueError, match=r"binary slots b0..b3"):
        core.slot("b4")


def test_budget_of_the_paper_program():
    core = SoftCore(np.zeros((1, 128, 128), np.float32))
    program = [Instruction("gray.abs", ("g0",), "g1")] * 4 + [
        Instruction("binary.not", ("b0",), "b1")
    ] * 50
    budget = core.budget(Stream.parse("3x1920x1080@16.6"), program)
    assert budget.foveas_per_frame == pytest.approx(45, abs=1)


def test_gray_results_land_in_gray_slots(rng):
    x = rng.uniform(0, 255, (3, 128, 128)).astype(np.float32)
    core = SoftCore(x)
    core.run([Instruction("gray.edge", ("g0",), "g1", 45.0)])
    np.testing.assert_array_equal(core.slot("g1").to_numpy(), gray.edge(x, 45))
