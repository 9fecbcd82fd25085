"""``foveacl ops``: every op checked against its reference and timed beside OpenCV and the FPGA."""

from __future__ import annotations

import argparse
import sys

from foveacl.cli.arguments import add_device_argument, positive_float, positive_int
from foveacl.runtime.device import open_device


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``ops`` to the sub-commands of ``foveacl``."""
    parser = commands.add_parser(
        "ops", help="check every op against OpenCV and time it beside OpenCV and the FPGA"
    )
    parser.add_argument("--batch", type=positive_int, default=256, help="foveas per launch")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sample foveas")
    parser.add_argument(
        "--min-time",
        type=positive_float,
        default=0.05,
        help="seconds of each timed run (default 0.05)",
    )
    parser.add_argument("--json", action="store_true", help="print JSON")
    add_device_argument(parser)
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Check and time every op; returns the exit status (1: an op does not match)."""
    from foveacl.profiling.optable import format_table, measure_ops, rows_as_json

    device = open_device(args.device)
    rows = measure_ops(device, count=args.batch, seed=args.seed, min_seconds=args.min_time)
    if args.json:
        print(rows_as_json(rows, device.name, args.batch))
    else:
        print(format_table(rows, device.name, args.batch))
    mismatched = [row.op for row in rows if not row.matches_reference]
    if mismatched:
        print(
            f"foveacl: these ops do not match their reference: {', '.join(mismatched)}",
            file=sys.stderr,
        )
        return 1
    return 0
