"""``foveacl funnel``: at which of the detector's stages the intruder is lost, by range."""

from __future__ import annotations

import argparse

from foveacl.cli.arguments import add_device_argument, positive_float

FUNNEL_MARKER = "funnel.md"
"""The file that makes a folder an earlier funnel report, which a new one may replace."""

DESCRIPTION = """\
Run foveacl's detector and tracker over sequences with ground truth (a sequence folder or a folder
of them, with img/) and report, per range bin, the share of frames in which the annotated
intruder reached each stage: a preprocessor candidate, inside a fovea, an object of the fovea
program, accepted by the cloud-edge and contrast tests, a detection, a confirmed track
(foveacl.evaluation.funnel), with the preprocessor's mean global constant.  Writes funnel.md and
funnel.csv into --out and prints the table.
"""


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``funnel`` to the sub-commands of ``foveacl``."""
    parser = commands.add_parser(
        "funnel", help="where the detector loses the intruder, stage by stage, by range",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter,
    )  # fmt: skip
    parser.add_argument("sequences", metavar="SEQUENCES",
                        help="a sequence folder or a folder of them")  # fmt: skip
    parser.add_argument("--out", required=True, help="report folder (funnel.md, funnel.csv)")
    parser.add_argument("--params", help="TOML parameter file (name = value lines)")
    parser.add_argument("--range-bin", type=positive_float, default=500.0, help="m")
    parser.add_argument(
        "--near", type=positive_float, default=6.0,
        help="how far from the intruder's box a stage's point may lie, px",
    )  # fmt: skip
    add_device_argument(parser)
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Run the sequences and write the funnel; returns the exit status."""
    from foveacl.errors import InputValueError
    from foveacl.evaluation.funnel import funnel, funnel_csv, funnel_table
    from foveacl.evaluation.groundtruth import discover
    from foveacl.io.outputs import Outputs
    from foveacl.parameters import load_params
    from foveacl.pipeline import check_detector, stage_records

    params = load_params(args.params) if args.params else {}
    with Outputs([args.sequences, args.params]) as outputs:
        folder = outputs.folder("--out", args.out, marker=FUNNEL_MARKER)
        truth = discover(args.sequences)
        for gt in truth:
            if gt.images is None:
                raise InputValueError(f"{gt.source}: the funnel needs the sequence's frames (img/)")
        check_detector("foveacl", params, args.device)  # before the first frame is read
        bins: dict = {}
        processed = [0]  # frames through the pipeline; skipped ones yield no record

        def counted(records):  # one frame's record at a time: memory stays flat
            for record in records:
                processed[0] += 1
                yield record

        for gt in truth:
            records = stage_records(gt.images, params=params, device=args.device, fps=gt.fps)
            funnel(gt, counted(records), range_bin=args.range_bin, near=args.near, bins=bins)
        annotated = sum(gt.frames for gt in truth)
        table = funnel_table(bins, args.range_bin)
        title = (
            f"# Where the intruder is lost: {len(truth)} sequences, {processed[0]:,} of "
            f"{annotated:,} frames processed\n\n"
        )
        (folder.temporary / FUNNEL_MARKER).write_text(title + table)
        (folder.temporary / "funnel.csv").write_text(funnel_csv(bins, args.range_bin))
        outputs.commit()
    print(title + table, end="")
    print(f"wrote {FUNNEL_MARKER} and funnel.csv into {args.out}")
    return 0
