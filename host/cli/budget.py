"""``foveacl budget``: a stream's frame budget for a fovea program, FPGA model beside device."""

from __future__ import annotations

import argparse
import json

from foveacl.cli.arguments import MODES, add_device_argument, positive_int
from foveacl.runtime.device import open_device


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``budget`` to the sub-commands of ``foveacl``."""
    parser = commands.add_parser(
        "budget", help="frame budget of a program on a stream: FPGA model beside the device"
    )
    parser.add_argument("--stream", required=True, help="e.g. 3x1920x1080@16.6 or 4650x1280@20")
    parser.add_argument("--program", required=True, help="program file or built-in name (paper)")
    parser.add_argument("--foveas", type=positive_int, default=256, help="sample foveas to run")
    parser.add_argument("--mode", choices=MODES, default="fused", help="mode for foveas/frame")
    parser.add_argument("--json", action="store_true", help="print JSON")
    add_device_argument(parser)
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Measure and print the budget; returns the exit status."""
    from foveacl.isa import load_program
    from foveacl.machine.cycle_model import Stream
    from foveacl.profiling.budget import format_budget, measure_budget

    budget = measure_budget(
        Stream.parse(args.stream),
        load_program(args.program),
        device=open_device(args.device),
        foveas=args.foveas,
        mode=args.mode,
    )
    print(json.dumps(budget.as_dict(), indent=2) if args.json else format_budget(budget))
    return 0
