"""One evaluation from start to end: sequences, jobs, outcomes, tables.

All input is read and checked before the first job starts, so bad input is one clear
``ValueError`` (naming the file and line); a job that fails later (the detector raising on one
sequence or parameter set) is recorded in the report and the other jobs finish.
"""

from __future__ import annotations

from pathlib import Path

from foveacl.errors import InputValueError
from foveacl.evaluation.groundtruth import discover
from foveacl.evaluation.jobs import Job, run_jobs
from foveacl.evaluation.metrics import Rule
from foveacl.evaluation.results import load_results, result_file
from foveacl.evaluation.sweep import ParameterSet, plan
from foveacl.evaluation.tables import Report, build_report

RESULTS_SET = "results"
"""The one parameter set's name when result files are evaluated."""


def evaluate(
    sequences: str | Path,
    *,
    results: str | Path | None = None,
    detector: str | None = None,
    params_file: str | Path | None = None,
    sweep_file: str | Path | None = None,
    device: str | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    rule: Rule | None = None,
    overlays: bool = True,
    baseline: str | None = None,
) -> Report:
    """Evaluate result files, or a detector over a sweep, on every sequence under ``sequences``.

    Parameters
    ----------
    sequences : path
        A sequence folder, a folder of them, or an AOT folder (see
        :func:`foveacl.evaluation.groundtruth.discover`).
    results : path, optional
        A folder with one MOTChallenge ``SEQUENCE.txt`` per sequence; without it the detector runs.
    detector, params_file, sweep_file :
        The detector and its parameter sets (see :mod:`foveacl.evaluation.sweep`).
    device : str, optional
        The OpenCL device spec every worker opens.
    workers, scheduler :
        Where the jobs run (see :mod:`foveacl.evaluation.jobs`).
    rule : Rule, optional
        How the metrics are taken (default :class:`~foveacl.evaluation.metrics.Rule`).
    overlays : bool
        Draw each sequence's contact sheet (for sequences with images).
    baseline : str, optional
        Another detector to run with its defaults beside the parameter sets.

    Raises
    ------
    ValueError
        Bad or missing input, or options that do not go together.
    """
    rule = rule or Rule()
    truth = discover(sequences)
    if results is not None:
        given = {"--detector": detector, "--params": params_file, "--sweep": sweep_file}
        given["--device"], given["--baseline"] = device, baseline
        clashing = [option for option, value in given.items() if value is not None]
        if clashing:
            raise InputValueError(f"--results evaluates result files: drop {', '.join(clashing)}")
        rows = {gt.name: load_results(result_file(results, gt), gt.frames) for gt in truth}
        sets = (ParameterSet(RESULTS_SET, {}, {}),)
        jobs = [Job(gt, RESULTS_SET, None, {}, rows[gt.name], None, rule, overlays) for gt in truth]
        detector = None
    else:
        chosen = plan(detector, params_file, sweep_file, baseline)
        for gt in truth:
            if gt.images is None:
                raise InputValueError(
                    f"{gt.source}: flight {gt.name} has no images to detect on (looked for "
                    f"Images/{gt.name}/ and {gt.name}/ beside the ground truth)"
                )
        sets, detector = chosen.sets, chosen.detector
        jobs = [
            Job(gt, s.name, s.detector or detector, s.params, None, device, rule, overlays)
            for s in sets
            for gt in truth
        ]
    outcomes = run_jobs(jobs, workers=workers, scheduler=scheduler)
    return build_report(detector, sets, outcomes, rule.range_bin)
