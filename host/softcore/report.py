"""What a fovea program run did: every issued instruction, the flags, the time on each unit."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from foveacl.isa import Instruction
from foveacl.runtime.status import Flags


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
    fused_memory : str
        Fused mode: the local memory of its build and which slots it keeps local and global
        (:meth:`foveacl.softcore.fused_plan.FusedPlan.describe`); ``""`` in the other modes.
    """

    mode: str
    steps: list[Executed] = field(default_factory=list)
    flags: dict[str, Flags] = field(default_factory=dict)
    skipped: np.ndarray | None = None
    wall_seconds: float = 0.0
    kernel_seconds: dict[str, float] = field(default_factory=dict)
    interrupts: list[tuple[int, float]] = field(default_factory=list)
    fused_memory: str = ""

    def fpga_seconds(self, unit: str | None = None) -> float:
        """Modelled FPGA time of the run, of one unit or of all."""
        return (
            sum(s.fpga_ns for s in self.steps if unit is None or s.instruction.op.unit == unit)
            * 1e-9
        )

    def ops(self, unit: str) -> int:
        """Fovea-ops the run issued on ``unit``."""
        return sum(s.foveas for s in self.steps if s.instruction.op.unit == unit)
