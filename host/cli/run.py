"""``foveacl run``: a fovea program on saved foveas, every slot and flag stored."""

from __future__ import annotations

import argparse
import io

from foveacl.cli.arguments import MODES, add_device_argument
from foveacl.errors import InputValueError
from foveacl.io.files import write_atomically
from foveacl.runtime.device import open_device


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``run`` to the sub-commands of ``foveacl``."""
    parser = commands.add_parser("run", help="run a program on saved foveas")
    parser.add_argument("program", help="program file or built-in name")
    parser.add_argument("--foveas", required=True, help=".npy file of (N, 128, 128) foveas")
    parser.add_argument("--out", required=True, help=".npz file for every slot and flag")
    parser.add_argument("--mode", choices=MODES, default="fused")
    add_device_argument(parser)
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Run the program; returns the exit status."""
    import numpy as np

    from foveacl.isa import load_program
    from foveacl.scheduler import SoftCore

    program = load_program(args.program)
    try:
        foveas = np.load(args.foveas, allow_pickle=False)
    except (OSError, ValueError) as error:
        raise InputValueError(
            f"--foveas: cannot read {args.foveas!r} as a .npy array: {error}"
        ) from None
    core = SoftCore(foveas, device=open_device(args.device))
    report = core.run(program, args.mode)
    arrays = {f"g{i}": slot.to_numpy() for i, slot in enumerate(core.gray_slots)}
    arrays |= {f"b{i}": slot.to_numpy() for i, slot in enumerate(core.binary_slots)}
    for slot, flags in report.flags.items():
        for name in ("white", "black", "change"):
            arrays[f"flags_{slot}_{name}"] = getattr(flags, name)
    arrays["skipped"] = report.skipped
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    write_atomically(args.out, buffer.getvalue())
    print(
        f"ran {len(program)} instructions on {core.count} foveas ({args.mode}): "
        f"{report.ops('gray')} gray and {report.ops('binary')} binary fovea-ops, "
        f"{int(report.skipped.sum())} foveas skipped; wrote {args.out}"
    )
    return 0
