"""``foveacl devices``: every OpenCL platform and device, with what the suite needs of it."""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict

from foveacl.runtime.device import list_devices


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``devices`` to the sub-commands of ``foveacl``."""
    parser = commands.add_parser("devices", help="list OpenCL platforms and devices")
    parser.add_argument("--json", action="store_true", help="print JSON")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """List the devices; returns the exit status."""
    devices = list_devices()
    if args.json:
        print(json.dumps([asdict(d) for d in devices], indent=2))
        return 0
    header = (
        f"{'spec':<6}{'name':<10}{'type':<13}{'version':<12}{'CUs':>5}{'local mem':>11}"
        "  platform / device"
    )
    print(header)
    print("-" * len(header))
    for d in devices:
        print(
            f"{d.spec:<6}{d.alias or '-':<10}{d.kind:<13}{d.opencl_version:<12}{d.compute_units:>5}"
            f"{d.local_memory_bytes // 1024:>8} KiB  {d.platform} / {d.name}"
        )
    print(
        "open one with --device SPEC or PYOPENCL_CTX=SPEC (its name, P:D, or a name substring); "
        "pip install 'foveacl[intel]' adds Intel's CPU runtime and FPGA emulator"
    )
    return 0
