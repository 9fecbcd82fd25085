"""The cycle model of the paper's FPGA (section 6), from first principles.

Every figure the paper quotes follows from its clocks and from how the units stream a fovea:

- the grayscale processor produces one pixel per clock per arithmetic unit, so one op on a 128x128
  fovea takes 128 * 128 = 16,384 cycles, 109 us at 150 MHz ("110 us", "about 9,100 ops/s");
- the binary processor produces one 128-pixel row per clock, plus one cycle to fill its three-line
  buffer: 129 cycles, 0.86 us at 150 MHz ("0.86 us", "more than a million ops/s");
- the gray and the binary processor work concurrently on different foveas, so a program's rate is
  set by the busier unit: 4 gray ops take 437 us a fovea, 50 binary ops 43 us, and a frame of three
  16.6 Hz HD streams (20.1 ms) holds 45 foveas ("approximately 45").

Change a field to model another FPGA, e.g. ``FpgaModel(gray_arithmetic_units=4)``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from foveacl.errors import InputValueError
from foveacl.machine.dimensions import BINARY_SLOTS, FOVEA, GRAY_SLOTS


@dataclass(frozen=True)
class FpgaModel:
    """Clocks, widths and costs of the fovea processor FPGA.

    Attributes
    ----------
    microblaze_hz : float
        Soft-core clock (paper: 66 MHz).
    pixel_clock_hz : float
        Full-frame preprocessor clock (paper: 165 MHz).
    gray_unit_hz, binary_unit_hz : float
        Fovea processor clocks (paper: 150 MHz, limited by BRAM and multipliers).
    ddr_bytes_per_s : float
        Peak DDR3 bandwidth seen by the fovea DMA (paper: 1.6 GB/s).
    fovea_size : int
        Fovea side in pixels (128).
    gray_arithmetic_units : int
        Gray PEs working in parallel, one pixel per clock each (paper: 1; "four if required").
    binary_fill_cycles : int
        Cycles to fill the binary three-line buffer before the first row comes out (1, which gives
        the paper's 0.86 us).
    issue_cycles : int
        Soft-core cycles to write one instruction word and take its interrupt.  Not given by the
        paper; 32 cycles (0.48 us) is an estimate for a MicroBlaze bus write plus interrupt entry.
    gray_slots, binary_slots : int
        Fovea memories (paper: 4 gray, 16 binary).
    """

    microblaze_hz: float = 66e6
    pixel_clock_hz: float = 165e6
    gray_unit_hz: float = 150e6
    binary_unit_hz: float = 150e6
    ddr_bytes_per_s: float = 1.6e9
    fovea_size: int = FOVEA
    gray_arithmetic_units: int = 1
    binary_fill_cycles: int = 1
    issue_cycles: int = 32
    gray_slots: int = GRAY_SLOTS
    binary_slots: int = BINARY_SLOTS

    @property
    def gray_op_cycles(self) -> int:
        """Cycles of one gray op on one fovea: one pixel per clock per arithmetic unit."""
        return math.ceil(self.fovea_size**2 / self.gray_arithmetic_units)

    @property
    def binary_op_cycles(self) -> int:
        """Cycles of one binary op on one fovea: one row per clock, plus the buffer fill."""
        return self.fovea_size + self.binary_fill_cycles

    @property
    def gray_op_seconds(self) -> float:
        return self.gray_op_cycles / self.gray_unit_hz

    @property
    def binary_op_seconds(self) -> float:
        return self.binary_op_cycles / self.binary_unit_hz

    def op_seconds(self, unit: str) -> float:
        """Time of one op of ``unit`` ("gray" or "binary") on one fovea."""
        return {"gray": self.gray_op_seconds, "binary": self.binary_op_seconds}[unit]

    @property
    def issue_seconds(self) -> float:
        """Soft-core time to issue one instruction."""
        return self.issue_cycles / self.microblaze_hz

    @property
    def gray_ops_per_second(self) -> float:
        return 1.0 / self.gray_op_seconds

    @property
    def binary_ops_per_second(self) -> float:
        return 1.0 / self.binary_op_seconds

    def dma_seconds(self, nbytes: int) -> float:
        """Time to move ``nbytes`` between DDR and a fovea memory."""
        return nbytes / self.ddr_bytes_per_s

    def fovea_seconds(self, gray_ops: int, binary_ops: int) -> float:
        """Time a fovea occupies the busier unit; the two units overlap on successive foveas."""
        return max(gray_ops * self.gray_op_seconds, binary_ops * self.binary_op_seconds)


@dataclass(frozen=True)
class Stream:
    """Camera streams sharing one FPGA: ``count`` streams of ``width`` x ``height`` at ``fps``."""

    count: int
    width: int
    height: int
    fps: float

    @classmethod
    def parse(cls, text: str) -> Stream:
        """Parse ``"3x1920x1080@16.6"`` or ``"4650x1280@20"`` (one stream).

        Raises
        ------
        ValueError
            The text is not ``[COUNTx]WIDTHxHEIGHT@FPS`` with positive numbers.
        """
        match = re.fullmatch(r"\s*(?:(\d+)x)?(\d+)x(\d+)@(\d+(?:\.\d*)?|\.\d+)\s*", text)
        if not match:
            raise InputValueError(
                f"stream: expected [COUNTx]WIDTHxHEIGHT@FPS such as 3x1920x1080@16.6, got {text!r}"
            )
        count, width, height, fps = match.groups()
        stream = cls(int(count or 1), int(width), int(height), float(fps))
        if min(stream.count, stream.width, stream.height) < 1 or stream.fps <= 0:
            raise InputValueError(f"stream: every number must be positive, got {text!r}")
        return stream

    @property
    def frames_per_second(self) -> float:
        """Frames the FPGA must process per second, over all streams."""
        return self.count * self.fps

    @property
    def frame_seconds(self) -> float:
        """The time budget of one frame."""
        return 1.0 / self.frames_per_second


@dataclass(frozen=True)
class FrameBudget:
    """What one frame of a stream allows on a model."""

    gray_ops_per_frame: float
    binary_ops_per_frame: float
    foveas_per_frame: int


def frame_budget(model: FpgaModel, stream: Stream, gray_ops: int, binary_ops: int) -> FrameBudget:
    """Ops per frame of each unit, and foveas per frame for a program of the given op counts."""
    per_fovea = model.fovea_seconds(gray_ops, binary_ops)
    foveas = math.floor(stream.frame_seconds / per_fovea) if per_fovea > 0 else 0
    return FrameBudget(
        gray_ops_per_frame=model.gray_ops_per_second * stream.frame_seconds,
        binary_ops_per_frame=model.binary_ops_per_second * stream.frame_seconds,
        foveas_per_frame=foveas,
    )
