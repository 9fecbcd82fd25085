"""The ``foveacl`` command line.

Sub-commands:
  devices   list every OpenCL platform and device
  ops       check every op against OpenCV on sample foveas and time it beside OpenCV and the FPGA
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from dataclasses import asdict

from host.device import list_devices, open_device
from host.errors import FoveaclError


def _devices(args: argparse.Namespace) -> int:
    devices = list_devices()
    if args.json:
        print(json.dumps([asdict(d) for d in devices], indent=2))
        return 0
    header = f"{'spec':<6}{'type':<13}{'version':<12}{'CUs':>5}{'local mem':>11}  platform / device"
    print(header)
    print("-" * len(header))
    for d in devices:
        print(
            f"{d.spec:<6}{d.kind:<13}{d.opencl_version:<12}{d.compute_units:>5}"
            f"{d.local_memory_bytes // 1024:>8} KiB  {d.platform} / {d.name}"
        )
    print("open one with --device SPEC or PYOPENCL_CTX=SPEC (index or name substring)")
    return 0


def _ops(args: argparse.Namespace) -> int:
    from host.optable import format_table, measure_ops, rows_as_json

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


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="foveacl",
        description="OpenCL fovea processors of an on-board see-and-avoid system.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    devices = commands.add_parser("devices", help="list OpenCL platforms and devices")
    devices.add_argument("--json", action="store_true", help="print JSON")
    devices.set_defaults(handler=_devices)

    ops = commands.add_parser(
        "ops", help="check every op against OpenCV and time it beside OpenCV and the FPGA"
    )
    ops.add_argument("--device", metavar="SPEC", help="PYOPENCL_CTX-style device (default: PoCL)")
    ops.add_argument("--batch", type=_positive_int, default=256, help="foveas per launch")
    ops.add_argument("--seed", type=int, default=0, help="seed of the sample foveas")
    ops.add_argument(
        "--min-time", type=float, default=0.05, help="seconds of each timed run (default 0.05)"
    )
    ops.add_argument("--json", action="store_true", help="print JSON")
    ops.set_defaults(handler=_ops)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (2: bad usage or a foveacl error)."""
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except FoveaclError as error:
        print(f"foveacl: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
