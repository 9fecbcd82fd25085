"""Frame-budget accounting: what a stream's frame allows, on the FPGA model and on the device.

Two things live here:

- :func:`measure_budget` puts the paper's FPGA (the cycle model) beside the measured device for one
  program and stream: ops per second and per frame of each fovea unit, and foveas per frame.
- :class:`FrameScheduler` runs a program frame after frame on the foveas of each frame and accounts
  every frame: modelled FPGA time per unit, measured device time per unit, utilisation, how many
  foveas fit, and overruns.

Overrun policy.  The budget is the FPGA model's (foveacl emulates that machine): a frame whose
foveas need more modelled time than the frame lasts is an overrun, always counted and flagged.
``policy="drop"`` (the default, what a real-time system must do) processes only the foveas that
fit, in the given order (highest-ranked first), and reports how many were dropped;
``policy="late"`` processes them all and reports by how much the frame finished late.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from foveacl.errors import InputValueError
from foveacl.isa import Instruction
from foveacl.machine.cycle_model import FpgaModel, Stream, frame_budget
from foveacl.profiling.samples import sample_foveas
from foveacl.runtime.batch import GrayBatch
from foveacl.runtime.device import DeviceContext, default_device
from foveacl.scheduler import RunReport, SoftCore

POLICIES = ("drop", "late")


@dataclass(frozen=True)
class Rates:
    """The rows of the budget table, for one side (model or measured)."""

    gray_ops_per_s: float
    binary_ops_per_s: float
    gray_ops_per_frame: float
    binary_ops_per_frame: float
    foveas_per_frame: int


@dataclass(frozen=True)
class Budget:
    """The FPGA model beside the measured device for one program and stream."""

    stream: Stream
    gray_ops_per_fovea: float
    binary_ops_per_fovea: float
    fpga_model: Rates
    measured: Rates
    device: str
    mode: str

    def as_dict(self) -> dict:
        return {"fpga_model": asdict(self.fpga_model), "measured": asdict(self.measured)}


def measure_budget(
    stream: Stream,
    program: list[Instruction],
    *,
    device: DeviceContext | None = None,
    model: FpgaModel | None = None,
    foveas: int = 256,
    mode: str = "fused",
    repeats: int = 3,
) -> Budget:
    """Measure ``program`` on ``foveas`` sample foveas and set it beside the FPGA model.

    The measured ops per second of each unit come from a ``batched`` run (one launch per
    instruction, so each unit's kernel time is known); foveas per frame from a ``mode`` run, as
    the frame's time over the fovea units' kernel time per fovea.  Best of ``repeats`` runs.
    """
    device = device or default_device()
    model = model or FpgaModel()
    batch = GrayBatch.from_numpy(sample_foveas(foveas).gray, device)
    core = SoftCore(batch, model=model)

    def best(run_mode: str):
        core.run(program, run_mode)  # builds the kernels
        runs = [core.run(program, run_mode) for _ in range(repeats)]
        return min(runs, key=lambda r: sum(r.kernel_seconds.values()))

    batched = best("batched")
    per_mode = batched if mode == "batched" else best(mode)
    gray_ops, binary_ops = batched.ops("gray") / foveas, batched.ops("binary") / foveas
    frame = stream.frame_seconds
    fpga = frame_budget(model, stream, math.ceil(gray_ops), math.ceil(binary_ops))
    gray_rate = batched.ops("gray") / batched.kernel_seconds["gray"]
    binary_rate = batched.ops("binary") / batched.kernel_seconds["binary"]
    per_fovea = sum(per_mode.kernel_seconds.values()) / foveas
    return Budget(
        stream=stream,
        gray_ops_per_fovea=gray_ops,
        binary_ops_per_fovea=binary_ops,
        fpga_model=Rates(
            model.gray_ops_per_second,
            model.binary_ops_per_second,
            fpga.gray_ops_per_frame,
            fpga.binary_ops_per_frame,
            fpga.foveas_per_frame,
        ),
        measured=Rates(
            gray_rate,
            binary_rate,
            gray_rate * frame,
            binary_rate * frame,
            math.floor(frame / per_fovea),
        ),
        device=device.name,
        mode=mode,
    )


def format_budget(budget: Budget) -> str:
    """The budget as an aligned table."""
    s = budget.stream
    lines = [
        f"frame budget: {s.count} x {s.width}x{s.height} at {s.fps:g} Hz = "
        f"{s.frame_seconds * 1e3:.2f} ms a frame; program: {budget.gray_ops_per_fovea:g} gray + "
        f"{budget.binary_ops_per_fovea:g} binary ops per fovea",
        f"measured on {budget.device} ({budget.mode} mode for foveas per frame)",
        f"{'':<22}{'FPGA model':>14}{'measured':>14}{'ratio':>9}",
    ]
    for label, key in (
        ("gray ops/s", "gray_ops_per_s"),
        ("binary ops/s", "binary_ops_per_s"),
        ("gray ops/frame", "gray_ops_per_frame"),
        ("binary ops/frame", "binary_ops_per_frame"),
        ("foveas/frame", "foveas_per_frame"),
    ):
        model, measured = getattr(budget.fpga_model, key), getattr(budget.measured, key)
        ratio = measured / model if model else float("inf")
        lines.append(f"{label:<22}{model:>14,.0f}{measured:>14,.0f}{ratio:>8.1f}x")
    return "\n".join(lines)


@dataclass
class FrameReport:
    """The accounting of one frame."""

    frame: int
    foveas_given: int
    foveas_run: int
    foveas_fit: int
    fpga_seconds: dict[str, float]
    measured_seconds: dict[str, float]
    utilisation: dict[str, float]
    overrun: bool
    dropped: int
    late_seconds: float


@dataclass
class FrameScheduler:
    """Runs a program on each frame's foveas within the frame budget of a stream.

    Parameters
    ----------
    stream : Stream
    program : list of Instruction
    model : FpgaModel
    policy : {"drop", "late"}
        What an overrun does (see the module docstring).
    mode : str
        The soft core's execution mode.
    device : DeviceContext, optional
    """

    stream: Stream
    program: list[Instruction]
    model: FpgaModel = field(default_factory=FpgaModel)
    policy: str = "drop"
    mode: str = "fused"
    device: DeviceContext | None = None
    frames: list[FrameReport] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.policy not in POLICIES:
            raise InputValueError(
                f"policy: expected one of {', '.join(POLICIES)}, got {self.policy!r}"
            )

    @property
    def overruns(self) -> int:
        return sum(frame.overrun for frame in self.frames)

    def fovea_seconds(self) -> float:
        """Modelled FPGA time one fovea takes (the busier of the two overlapping units)."""
        units = [i.op.unit for i in self.program]
        return self.model.fovea_seconds(units.count("gray"), units.count("binary"))

    def process(self, foveas: np.ndarray) -> tuple[SoftCore | None, RunReport | None, FrameReport]:
        """Run the program on one frame's foveas, highest-ranked first.

        Returns
        -------
        SoftCore or None
            The core holding the results (None when no fovea ran).
        RunReport or None
            The program run.
        FrameReport
            The frame's accounting.
        """
        given = len(foveas)
        per_fovea = self.fovea_seconds()
        fit = math.floor(self.stream.frame_seconds / per_fovea) if per_fovea else given
        overrun = given > fit
        run = min(given, fit) if self.policy == "drop" else given
        core, report = None, None
        if run:
            core = SoftCore(foveas[:run], model=self.model, device=self.device)
            report = core.run(self.program, self.mode)
        fpga = {unit: report.fpga_seconds(unit) if report else 0.0 for unit in ("gray", "binary")}
        measured = dict(report.kernel_seconds) if report else {}
        frame_seconds = self.stream.frame_seconds
        modelled = max(fpga.values())
        frame = FrameReport(
            frame=len(self.frames) + 1,
            foveas_given=given,
            foveas_run=run,
            foveas_fit=fit,
            fpga_seconds=fpga,
            measured_seconds=measured,
            utilisation={unit: t / frame_seconds for unit, t in fpga.items()},
            overrun=overrun,
            dropped=given - run,
            late_seconds=max(0.0, modelled - frame_seconds),
        )
        self.frames.append(frame)
        return core, report, frame
