"""``foveacl run``: a fovea program on saved foveas, every slot and flag stored."""

from __future__ import annotations

import argparse
import io
from typing import TYPE_CHECKING

from foveacl.cli.arguments import MODES, add_device_argument, program_inputs
from foveacl.errors import InputValueError
from foveacl.io.outputs import Outputs
from foveacl.runtime.device import open_device

if TYPE_CHECKING:
    from foveacl.isa import Instruction
    from foveacl.scheduler import RunReport, SoftCore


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
    """Run the program; returns the exit status (``--out`` is checked before it runs, and
    written whole or not at all)."""
    with Outputs([args.foveas, *program_inputs(args.program)]) as outputs:
        out = outputs.file("--out", args.out)
        program, core, report = _run_program(args)
        out.write(_archive(core, report))
        outputs.commit()
    print(
        f"ran {len(program)} instructions on {core.count} foveas ({args.mode}): "
        f"{report.ops('gray')} gray and {report.ops('binary')} binary fovea-ops, "
        f"{int(report.skipped.sum())} foveas skipped; wrote {args.out}"
    )
    return 0


def _run_program(args: argparse.Namespace) -> tuple[list[Instruction], SoftCore, RunReport]:
    """The program, the soft core it ran on and its report."""
    import numpy as np

    from foveacl.isa import load_program
    from foveacl.scheduler import SoftCore

    program = load_program(args.program)
    try:
        foveas = np.load(args.foveas, allow_pickle=False)
    except (OSError, ValueError, EOFError) as error:
        raise InputValueError(
            f"--foveas: cannot read {args.foveas!r} as a .npy array: {error}"
        ) from None
    core = SoftCore(foveas, device=open_device(args.device))
    return program, core, core.run(program, args.mode)


def _archive(core: SoftCore, report: RunReport) -> bytes:
    """Every slot and flag of a run as a compressed .npz archive."""
    import numpy as np

    arrays = {f"g{i}": slot.to_numpy() for i, slot in enumerate(core.gray_slots)}
    arrays |= {f"b{i}": slot.to_numpy() for i, slot in enumerate(core.binary_slots)}
    for slot, flags in report.flags.items():
        for name in ("white", "black", "change"):
            arrays[f"flags_{slot}_{name}"] = getattr(flags, name)
    arrays["skipped"] = report.skipped
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    return buffer.getvalue()
