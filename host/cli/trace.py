"""``foveacl trace``: a Chrome / Perfetto trace of a program over frames, model beside device."""

from __future__ import annotations

import argparse
import json

from foveacl.cli.arguments import add_device_argument, positive_int, program_inputs
from foveacl.io.outputs import Outputs
from foveacl.runtime.device import open_device


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``trace`` to the sub-commands of ``foveacl``."""
    parser = commands.add_parser("trace", help="Chrome/Perfetto trace of a program over frames")
    parser.add_argument("program", help="program file or built-in name")
    parser.add_argument("--frames", type=positive_int, default=3)
    parser.add_argument("--foveas", type=positive_int, default=16, help="foveas per frame")
    parser.add_argument("--stream", default="3x1920x1080@16.6")
    parser.add_argument("--out", required=True, help="trace JSON file")
    add_device_argument(parser)
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Trace the program; returns the exit status."""
    from foveacl.isa import load_program
    from foveacl.machine.cycle_model import Stream
    from foveacl.profiling.budget import FrameScheduler
    from foveacl.profiling.samples import sample_foveas
    from foveacl.profiling.trace import trace

    with Outputs(program_inputs(args.program)) as outputs:
        out = outputs.file("--out", args.out)
        scheduler = FrameScheduler(
            Stream.parse(args.stream), load_program(args.program), mode="step",
            device=open_device(args.device),
        )  # fmt: skip
        frames = [sample_foveas(args.foveas, seed=frame).gray for frame in range(args.frames)]
        document = trace(scheduler, frames)
        out.write(json.dumps(document).encode())
        outputs.commit()
    print(
        f"traced {args.frames} frames of {args.foveas} foveas ({len(document['traceEvents'])} "
        f"events, {scheduler.overruns} overruns); open {args.out} in ui.perfetto.dev"
    )
    return 0
