"""``foveacl evaluate``: the command line of the evaluation framework."""

from __future__ import annotations

import argparse
import sys

from foveacl.cli.arguments import positive_float, positive_int

DESCRIPTION = """\
Evaluate a detector (over a parameter sweep) or a folder of MOTChallenge result files against
ground truth: our sequence folders (gt/gt.txt, meta.json, img/) or an Airborne Object Tracking
groundtruth.json.  Writes per parameter set a Markdown and CSV table (one row per sequence and a
total) and overlays, a summary across the sets and PNG plots into --out, and prints the summary.
Exit status: 0, 1 when a job failed (the report lists it), 2 for bad input.
"""


def run(args: argparse.Namespace) -> int:
    """Evaluate and write the report folder; returns the exit status (1: a job failed).

    The composition root of the evaluation: it hands the pipeline's runner
    (:func:`foveacl.pipeline.run_on_sequence`) to :func:`~foveacl.evaluation.evaluation.evaluate`,
    which imports no detector itself.  ``--out`` and ``--device`` are checked before the first
    job; the report folder is built beside ``--out`` and replaces it only when it is whole, so an
    evaluation that fails or is interrupted leaves the earlier report as it was.
    """
    from foveacl.evaluation.evaluation import evaluate
    from foveacl.evaluation.metrics import Rule
    from foveacl.evaluation.report import REPORT_MARKER, markdown_table, write_report_files
    from foveacl.io.outputs import Outputs
    from foveacl.pipeline import run_on_sequence
    from foveacl.runtime.device import select_device

    rule = Rule(range_bin=args.range_bin, confirm_frames=args.confirm)
    inputs = [args.sequences, args.results, args.params, args.sweep]
    with Outputs(inputs) as outputs:
        folder = outputs.folder("--out", args.out, marker=REPORT_MARKER)
        if args.device is not None and args.results is None:
            select_device(args.device)  # every worker opens it: a missing one fails here, once
        report = evaluate(
            args.sequences, results=args.results, detector=args.detector,
            params_file=args.params, sweep_file=args.sweep, device=args.device,
            workers=args.workers, scheduler=args.scheduler, rule=rule,
            overlays=not args.no_overlays, baseline=args.baseline, runner=run_on_sequence,
        )  # fmt: skip
        written = write_report_files(report, folder.temporary, rule.range_bin)
        outputs.commit()
    print(markdown_table(report.summary), end="")
    print(f"wrote {len(written)} files into {args.out}")
    for set_name, sequence, error in report.failures:
        print(f"foveacl: job {set_name} / {sequence} failed: {error}", file=sys.stderr)
    return 1 if report.failures else 0


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add the ``evaluate`` sub-command to ``foveacl``'s sub-parsers."""
    parser = commands.add_parser(
        "evaluate", help="evaluate a detector or result files against ground truth",
        description=DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter,
    )  # fmt: skip
    parser.add_argument(
        "sequences", metavar="SEQUENCES",
        help="a sequence folder, a folder of them, or an AOT folder with groundtruth.json",
    )  # fmt: skip
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--results", metavar="DIR", help="MOTChallenge SEQUENCE.txt files")
    source.add_argument("--detector", metavar="NAME", help="the detector (default: foveacl)")
    parser.add_argument("--params", metavar="P.toml", help="detector parameters: name = value")
    parser.add_argument("--sweep", metavar="S.toml", help="detector, [params] and [grid]")
    parser.add_argument(
        "--baseline", metavar="NAME", help="also run this detector with its defaults, e.g. cmo"
    )
    parser.add_argument(
        "--out", metavar="DIR", default="evaluation", help="report folder (default: evaluation)"
    )
    parser.add_argument(
        "--workers", metavar="N", type=positive_int, help="local worker processes (default: CPUs)"
    )
    parser.add_argument(
        "--scheduler", metavar="tcp://HOST:PORT", help="run the jobs on this Dask cluster"
    )
    parser.add_argument("--device", metavar="SPEC", help="OpenCL device of every worker")
    parser.add_argument(
        "--range-bin",
        metavar="M",
        type=positive_float,
        default=500.0,
        help="width of the detection-rate bins, m (default 500)",
    )
    parser.add_argument(
        "--confirm", metavar="N", type=positive_int, default=1,
        help="consecutive paired frames that make a first detection (default 1)",
    )  # fmt: skip
    parser.add_argument("--no-overlays", action="store_true", help="skip the contact sheets")
    parser.set_defaults(handler=run)
