"""The cycle model reproduces the paper's section 6 from its clocks."""

from __future__ import annotations

import pytest

from foveacl.detect.params import FoveaParams
from foveacl.isa import load_program
from foveacl.machine.cycle_model import FpgaModel, Stream, frame_budget

PAPER = FpgaModel()
THREE_HD = Stream.parse("3x1920x1080@16.6")


def test_gray_op_is_16384_cycles_about_110_us_and_9100_per_second():
    assert PAPER.gray_op_cycles == 16_384
    assert PAPER.gray_op_seconds == pytest.approx(110e-6, rel=0.01)
    assert 9_000 < PAPER.gray_ops_per_second < 9_200


def test_binary_op_is_0_86_us_and_over_a_million_per_second():
    assert PAPER.binary_op_seconds == pytest.approx(0.86e-6, abs=0.005e-6)
    assert PAPER.binary_ops_per_second > 1e6


def test_three_hd_streams_at_16_6_hz():
    budget = frame_budget(PAPER, THREE_HD, gray_ops=4, binary_ops=50)
    assert budget.gray_ops_per_frame > 180
    assert budget.binary_ops_per_frame == pytest.approx(23_000, rel=0.02)
    assert budget.foveas_per_frame == pytest.approx(45, abs=1)


def test_the_detectors_foveas_fit_what_the_fpga_holds_of_its_program_at_20_frames_per_second():
    """The fovea units hold 57 foveas of the ``detect`` program in a 50 ms frame of the mosaic;
    the detector's default, ``FoveaParams.max_foveas``, places no more."""
    program = load_program("detect")
    gray = sum(instruction.op.unit == "gray" for instruction in program)
    binary = sum(instruction.op.unit == "binary" for instruction in program)
    budget = frame_budget(PAPER, Stream.parse("4650x1280@20"), gray, binary)
    assert budget.foveas_per_frame == 57
    assert FoveaParams().max_foveas <= budget.foveas_per_frame


def test_four_gray_units_quadruple_the_gray_rate():
    faster = FpgaModel(gray_arithmetic_units=4)
    assert faster.gray_ops_per_second == pytest.approx(4 * PAPER.gray_ops_per_second)
    budget = frame_budget(faster, THREE_HD, gray_ops=4, binary_ops=50)
    assert budget.foveas_per_frame > 4 * 45 - 4


@pytest.mark.parametrize(
    "text,expected",
    [
        ("3x1920x1080@16.6", Stream(3, 1920, 1080, 16.6)),
        ("5x1280x960@20", Stream(5, 1280, 960, 20.0)),
        ("4650x1280@20", Stream(1, 4650, 1280, 20.0)),
    ],
)
def test_stream_descriptions(text, expected):
    assert Stream.parse(text) == expected


@pytest.mark.parametrize("text", ["", "1920x1080", "3x1920x1080@", "0x1920x1080@20", "axb@c"])
def test_malformed_stream_descriptions(text):
    with pytest.raises(ValueError, match="stream:"):
        Stream.parse(text)


def test_dma_cost_is_bytes_over_bandwidth():
    assert PAPER.dma_seconds(1_600) == pytest.approx(1e-6)
