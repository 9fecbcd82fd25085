"""``foveacl simulate``: an encounter (or a suite of them) rendered with its ground truth."""

from __future__ import annotations

import argparse

from foveacl.cli.arguments import positive_int


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``simulate`` to the sub-commands of ``foveacl``."""
    from foveacl.sim.clouds import SKY_LAYERS
    from foveacl.sim.geometry import GEOMETRIES
    from foveacl.sim.physics import INTRUDERS
    from foveacl.sim.sky import SKIES
    from foveacl.sim.suite import SUITES

    parser = commands.add_parser("simulate", help="render an encounter with ground truth")
    parser.add_argument("--out", required=True, help="folder for img/, gt/gt.txt, meta.json")
    parser.add_argument("--suite", choices=sorted(SUITES), help="render a whole suite instead")
    parser.add_argument("--workers", type=positive_int, default=1,
                        help="processes rendering a suite's sequences at once")  # fmt: skip
    parser.add_argument("--geometry", choices=sorted(GEOMETRIES), default="headon")
    parser.add_argument("--sky", choices=sorted(set(SKIES) | set(SKY_LAYERS)), default="cumulus")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--range", type=float, default=3200.0, help="start range, m")
    parser.add_argument("--end-range", type=float, default=450.0, help="last range, m")
    parser.add_argument("--closing-speed", type=float, default=100.0, help="m/s")
    parser.add_argument("--own-speed", type=float, default=40.0, help="m/s")
    parser.add_argument("--width", type=positive_int, default=960)
    parser.add_argument("--height", type=positive_int, default=1280)
    parser.add_argument("--deg-per-px", type=float, default=0.05)
    parser.add_argument("--fps", type=float, default=20.0)
    parser.add_argument("--frames", type=positive_int, help="frame count (default: to end)")
    parser.add_argument("--terrain", action="store_true", help="ground below the horizon")
    parser.add_argument("--jpeg", type=int, metavar="QUALITY", help="lossy compression")
    physical = parser.add_argument_group(
        "physics (foveacl.sim.physics; defaults from the literature)"
    )
    physical.add_argument("--physics", action="store_true", help="render with physics")
    physical.add_argument("--visibility", type=float, default=20.0, help="km (5-50)")
    physical.add_argument("--intruder", choices=[*INTRUDERS, "none"], default="cessna")
    physical.add_argument("--lit", action="store_true", help="a sunlit intruder, else dark")
    physical.add_argument("--turn-rate", type=float, default=0.0, help="own-ship yaw, deg/s")
    physical.add_argument("--turn-period", type=float, help="s: a weave (default: constant)")
    physical.add_argument("--distant-aircraft", action="store_true", help="a crossing distractor")
    physical.add_argument("--birds", type=int, default=0, help="birds crossing nearby")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Render; returns the exit status."""
    from foveacl.sim.geometry import Encounter
    from foveacl.sim.ownship import Turn
    from foveacl.sim.physics import Physics
    from foveacl.sim.sensor import Sensor
    from foveacl.sim.sequence import Camera, Scenario, render
    from foveacl.sim.suite import render_suite

    camera = Camera(args.width, args.height, args.deg_per_px)
    if args.suite:
        overrides = {"camera": camera, "fps": args.fps}
        if args.frames:
            overrides["frames"] = args.frames
        folders = render_suite(args.suite, args.out, args.workers, **overrides)
        print(f"rendered {len(folders)} sequences of suite {args.suite!r} into {args.out}")
        return 0
    encounter = Encounter(args.geometry, args.range, args.closing_speed, args.own_speed)
    physics = None
    if args.physics:
        physics = Physics(
            visibility_m=1000.0 * args.visibility,
            intruder=None if args.intruder == "none" else args.intruder,
            lit=args.lit,
            sensor=Sensor(jpeg_quality=args.jpeg if args.jpeg is not None else 90),
            turn=Turn(args.turn_rate, args.turn_period),
            distant_aircraft=args.distant_aircraft,
            birds=args.birds,
        )
    scenario = Scenario(
        encounter, args.sky, args.seed, camera, args.fps, args.frames, args.end_range,
        args.terrain, args.jpeg, physics,
    )  # fmt: skip
    meta = render(scenario, args.out)
    shown = sum(frame["visible"] for frame in meta["frames"])
    first, last = meta["frames"][0]["range"], meta["frames"][-1]["range"]
    span = "" if first is None else f" from {first:.0f} m to {last:.0f} m"
    print(
        f"rendered {len(meta['frames'])} frames ({shown} with the intruder in view){span} "
        f"into {args.out}"
    )
    return 0
