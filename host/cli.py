"""The ``foveacl`` command line.

Sub-commands:
  devices   list every OpenCL platform and device
  ops       check every op against OpenCV on sample foveas and time it beside OpenCV and the FPGA
  budget    a stream's frame budget for a fovea program: the FPGA model beside this device
  run       run a fovea program on saved foveas and store every slot and flag
  trace     a Chrome / Perfetto trace of a program over several frames, model beside device
  simulate  render an encounter (or a suite of them) with ground truth
  detect    detect and track intruders in a video or an image folder
  evaluate  score a detector's parameter sweep, or result files, against ground truth
"""

from __future__ import annotations

import argparse
import io
import json
import sys
from collections.abc import Sequence
from dataclasses import asdict

from host.device import list_devices, open_device
from host.errors import FoveaclError
from host.files import write_atomically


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


def _budget(args: argparse.Namespace) -> int:
    from host.budget import format_budget, measure_budget
    from host.fpga_model import Stream
    from host.isa import load_program

    budget = measure_budget(
        Stream.parse(args.stream),
        load_program(args.program),
        device=open_device(args.device),
        foveas=args.foveas,
        mode=args.mode,
    )
    print(json.dumps(budget.as_dict(), indent=2) if args.json else format_budget(budget))
    return 0


def _run(args: argparse.Namespace) -> int:
    import numpy as np

    from host.isa import load_program
    from host.scheduler import SoftCore

    program = load_program(args.program)
    try:
        foveas = np.load(args.foveas, allow_pickle=False)
    except (OSError, ValueError) as error:
        raise ValueError(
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


def _trace(args: argparse.Namespace) -> int:
    from host.budget import FrameScheduler
    from host.fpga_model import Stream
    from host.isa import load_program
    from host.samples import sample_foveas
    from host.trace import trace

    scheduler = FrameScheduler(
        Stream.parse(args.stream), load_program(args.program), mode="step",
        device=open_device(args.device),
    )  # fmt: skip
    frames = [sample_foveas(args.foveas, seed=frame).gray for frame in range(args.frames)]
    document = trace(scheduler, frames)
    write_atomically(args.out, json.dumps(document).encode())
    print(
        f"traced {args.frames} frames of {args.foveas} foveas ({len(document['traceEvents'])} "
        f"events, {scheduler.overruns} overruns); open {args.out} in ui.perfetto.dev"
    )
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from host.sim.geometry import Encounter
    from host.sim.sequence import Camera, Scenario, render
    from host.sim.suite import render_suite

    camera = Camera(args.width, args.height, args.deg_per_px)
    if args.suite:
        overrides = {"camera": camera, "fps": args.fps}
        if args.frames:
            overrides["frames"] = args.frames
        folders = render_suite(args.suite, args.out, **overrides)
        print(f"rendered {len(folders)} encounters of suite {args.suite!r} into {args.out}")
        return 0
    encounter = Encounter(args.geometry, args.range, args.closing_speed, args.own_speed)
    scenario = Scenario(
        encounter, args.sky, args.seed, camera, args.fps, args.frames, args.end_range,
        args.terrain, args.jpeg,
    )  # fmt: skip
    meta = render(scenario, args.out)
    shown = sum(frame["visible"] for frame in meta["frames"])
    print(
        f"rendered {len(meta['frames'])} frames ({shown} with the intruder in view) from "
        f"{meta['frames'][0]['range']:.0f} m to {meta['frames'][-1]['range']:.0f} m into {args.out}"
    )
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

    modes = ("step", "batched", "fused")
    budget = commands.add_parser(
        "budget", help="frame budget of a program on a stream: FPGA model beside the device"
    )
    budget.add_argument("--stream", required=True, help="e.g. 3x1920x1080@16.6 or 4650x1280@20")
    budget.add_argument("--program", required=True, help="program file or built-in name (paper)")
    budget.add_argument("--device", metavar="SPEC")
    budget.add_argument("--foveas", type=_positive_int, default=256, help="sample foveas to run")
    budget.add_argument("--mode", choices=modes, default="fused", help="mode for foveas/frame")
    budget.add_argument("--json", action="store_true", help="print JSON")
    budget.set_defaults(handler=_budget)

    run = commands.add_parser("run", help="run a program on saved foveas")
    run.add_argument("program", help="program file or built-in name")
    run.add_argument("--foveas", required=True, help=".npy file of (N, 128, 128) foveas")
    run.add_argument("--out", required=True, help=".npz file for every slot and flag")
    run.add_argument("--mode", choices=modes, default="fused")
    run.add_argument("--device", metavar="SPEC")
    run.set_defaults(handler=_run)

    trace = commands.add_parser("trace", help="Chrome/Perfetto trace of a program over frames")
    trace.add_argument("program", help="program file or built-in name")
    trace.add_argument("--frames", type=_positive_int, default=3)
    trace.add_argument("--foveas", type=_positive_int, default=16, help="foveas per frame")
    trace.add_argument("--stream", default="3x1920x1080@16.6")
    trace.add_argument("--out", required=True, help="trace JSON file")
    trace.add_argument("--device", metavar="SPEC")
    trace.set_defaults(handler=_trace)

    from host.sim.geometry import GEOMETRIES
    from host.sim.sky import SKIES
    from host.sim.suite import SUITES

    simulate = commands.add_parser("simulate", help="render an encounter with ground truth")
    simulate.add_argument("--out", required=True, help="folder for img/, gt/gt.txt, meta.json")
    simulate.add_argument("--suite", choices=sorted(SUITES), help="render a whole suite instead")
    simulate.add_argument("--geometry", choices=sorted(GEOMETRIES), default="headon")
    simulate.add_argument("--sky", choices=SKIES, default="cumulus")
    simulate.add_argument("--seed", type=int, default=0)
    simulate.add_argument("--range", type=float, default=3200.0, help="start range, m")
    simulate.add_argument("--end-range", type=float, default=450.0, help="last range, m")
    simulate.add_argument("--closing-speed", type=float, default=100.0, help="m/s")
    simulate.add_argument("--own-speed", type=float, default=40.0, help="m/s")
    simulate.add_argument("--width", type=_positive_int, default=960)
    simulate.add_argument("--height", type=_positive_int, default=1280)
    simulate.add_argument("--deg-per-px", type=float, default=0.05)
    simulate.add_argument("--fps", type=float, default=20.0)
    simulate.add_argument("--frames", type=_positive_int, help="frame count (default: to end)")
    simulate.add_argument("--terrain", action="store_true", help="ground below the horizon")
    simulate.add_argument("--jpeg", type=int, metavar="QUALITY", help="lossy compression")
    simulate.set_defaults(handler=_simulate)

    from host.detect_command import add_parser as add_detect
    from host.evaluation.cli import add_parser as add_evaluate

    add_detect(commands)
    add_evaluate(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (2: bad usage or a foveacl error)."""
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except (FoveaclError, ValueError) as error:
        print(f"foveacl: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
