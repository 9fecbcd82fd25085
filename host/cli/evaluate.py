"""``foveacl evaluate``: the command line of the evaluation framework."""

from __future__ import annotations

import argparse
import sys

from foveacl.cli.arguments import positive_float, positive_int

AOT_RULES = ("published", "official")
"""``--aot-rules``: :data:`foveacl.evaluation.aotrule.RULES` (not imported: the CLI loads fast)."""

DESCRIPTION = """\
Evaluate a detector (over a parameter sweep), a folder of MOTChallenge result files or an Airborne
Object Tracking results file against ground truth: our sequence folders (gt/gt.txt, meta.json,
img/) or the AOT dataset's groundtruth.json (in GT_FOLDER, its ImageSets/, or part folders below
it; images are optional for result files).  Writes per parameter set a Markdown and CSV table (one
row per sequence and a total) and overlays, a summary across the sets, the AOT metrics (aot.json:
EDR, HFAR, AFDR, FPPI, their counts, EDR per horizon class, the ranking budget) and PNG plots into
--out, and prints the summary.  Exit status: 0, 1 when a job failed (the report lists it), 2 for
bad input.
"""


def _score(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a score, got {text!r}") from None
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"expected a score of at least 0, got {text}")
    return value


def _frames(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a track length of at least 0, got {text}")
    return value


def _print_aot(document: dict) -> None:
    """One line of the AOT metrics and whether they are within the ranking budget."""

    def number(value: float | None) -> str:
        return "n/a" if value is None else f"{value:.4g}"

    ranking = document["ranking"]
    within = [f"{b['metric']} ({b['budget']}): {'yes' if b['within_budget'] else 'no'}"
              for b in ranking.values()]  # fmt: skip
    print(
        f"AOT ({document['rules']} rules): EDR {number(document['EDR'])} "
        f"({document['encounters_detected']}/{document['encounters']}), HFAR "
        f"{number(document['HFAR'])}, AFDR {number(document['AFDR'])}, FPPI "
        f"{number(document['FPPI'])}; within the ranking budget: {', '.join(within)}"
    )


def run(args: argparse.Namespace) -> int:
    """Evaluate and write the report folder; returns the exit status (1: a job failed).

    The composition root of the evaluation: it hands the pipeline's runner
    (:func:`foveacl.pipeline.run_on_sequence`) to :func:`~foveacl.evaluation.evaluation.evaluate`,
    which imports no detector itself.  ``--out`` and ``--device`` are checked before the first
    job; the report folder is built beside ``--out`` and replaces it only when it is whole, so an
    evaluation that fails or is interrupted leaves the earlier report as it was.
    """
    from foveacl.evaluation.aot import AotRule
    from foveacl.evaluation.evaluation import evaluate
    from foveacl.evaluation.metrics import Rule
    from foveacl.evaluation.report import (
        REPORT_MARKER,
        aot_document,
        markdown_table,
        write_report_files,
    )
    from foveacl.io.outputs import Outputs
    from foveacl.pipeline import run_on_sequence
    from foveacl.runtime.device import select_device

    aot = AotRule(
        rules=args.aot_rules, min_score=args.aot_min_score, min_track_length=args.aot_min_track_len
    )
    rule = Rule(range_bin=args.range_bin, confirm_frames=args.confirm, aot=aot)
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
        written = write_report_files(report, folder.temporary, rule.range_bin, aot)
        outputs.commit()
    print(markdown_table(report.summary), end="")
    if report.sets:
        _print_aot(aot_document(report, aot))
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
    source.add_argument(
        "--results", metavar="DIR|result.json",
        help="a folder of MOTChallenge SEQUENCE.txt files, or an AOT results file (.json[.gz])",
    )  # fmt: skip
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
    parser.add_argument(
        "--aot-rules", choices=AOT_RULES, default=AOT_RULES[0],
        help="AOT metrics by the benchmark's text (published, the default) or by the "
        "challenge's metric code (official: 2 minutes a flight, AFDR out to the largest "
        "encounter range, encounters across a change of object, frames as at 10 Hz)",
    )  # fmt: skip
    parser.add_argument(
        "--aot-min-score", metavar="S", type=_score, default=0.0,
        help="AOT metrics: leave out reports of a lower score (default 0)",
    )  # fmt: skip
    parser.add_argument(
        "--aot-min-track-len", metavar="N", type=_frames, default=0,
        help="AOT metrics: leave out reports fewer than N frames into their track (default 0)",
    )  # fmt: skip
    parser.set_defaults(handler=run)
