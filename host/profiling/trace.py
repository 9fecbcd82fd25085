"""Chrome / Perfetto traces of fovea programs: the FPGA model and the device side by side.

The trace is JSON in the trace-event format (``ui.perfetto.dev`` and ``chrome://tracing`` open
it).  Process "FPGA model" has one track per unit (soft core, gray, binary): each instruction
starts when its unit is free and its source slots are written, and lasts its modelled time, so
the gray and binary units overlap where the program lets them.  Process "measured" has the same
tracks with the step-mode times of this device (issue to completion interrupt).  Frame k starts
at k frame periods on both.
"""

from __future__ import annotations

from foveacl.errors import InputValueError
from foveacl.profiling.budget import FrameScheduler
from foveacl.scheduler import RunReport

TRACKS = {"soft core": 1, "gray": 2, "binary": 3}
PROCESSES = {"FPGA model": 1, "measured": 2}


def _metadata() -> list[dict]:
    events = []
    for process, pid in PROCESSES.items():
        events.append({"ph": "M", "name": "process_name", "pid": pid, "args": {"name": process}})
        for track, tid in TRACKS.items():
            events.append(
                {"ph": "M", "name": "thread_name", "pid": pid, "tid": tid, "args": {"name": track}}
            )
    return events


def frame_events(report: RunReport, frame: int, frame_start_us: float, issue_us: float) -> list:
    """The trace events of one frame's run (step mode, so measured times exist)."""
    events = []
    unit_free = {"soft core": frame_start_us, "gray": frame_start_us, "binary": frame_start_us}
    slot_ready: dict[str, float] = {}
    for step in report.steps:
        instruction, unit = step.instruction, step.instruction.op.unit
        issue_start = unit_free["soft core"]
        unit_free["soft core"] = issue_start + issue_us
        events.append(
            {"ph": "X", "name": "issue", "cat": "soft core", "pid": 1, "tid": 1,
             "ts": issue_start, "dur": issue_us, "args": {"instruction": str(instruction)}}
        )  # fmt: skip
        start = max(
            [unit_free["soft core"], unit_free[unit]]
            + [slot_ready.get(s, frame_start_us) for s in instruction.source_slots()]
        )
        duration = step.fpga_ns / 1e3 - issue_us
        unit_free[unit] = start + duration
        slot_ready[instruction.target_slot()] = start + duration
        args = {"foveas": step.foveas, "frame": frame}
        events.append(
            {"ph": "X", "name": str(instruction), "cat": unit, "pid": 1, "tid": TRACKS[unit],
             "ts": start, "dur": duration, "args": args}
        )  # fmt: skip
        if step.measured_ns is not None:
            events.append(
                {"ph": "X", "name": str(instruction), "cat": unit, "pid": 2,
                 "tid": TRACKS[unit], "ts": frame_start_us + step.started_ns / 1e3,
                 "dur": step.measured_ns / 1e3, "args": args}
            )  # fmt: skip
    return events


def trace(scheduler: FrameScheduler, frames: list) -> dict:
    """Run ``scheduler`` on each frame's foveas in step mode and return the trace document."""
    if scheduler.mode != "step":
        raise InputValueError("trace: needs the step mode, which times every instruction")
    events = _metadata()
    frame_us = scheduler.stream.frame_seconds * 1e6
    issue_us = scheduler.model.issue_seconds * 1e6
    for index, foveas in enumerate(frames):
        _core, report, frame = scheduler.process(foveas)
        start = index * frame_us
        for pid in PROCESSES.values():
            events.append(
                {"ph": "i", "name": f"frame {frame.frame}", "s": "p", "pid": pid, "tid": 1,
                 "ts": start, "args": {"overrun": frame.overrun, "dropped": frame.dropped}}
            )  # fmt: skip
        if report is not None:
            events += frame_events(report, frame.frame, start, issue_us)
    return {"traceEvents": events, "displayTimeUnit": "ms"}
