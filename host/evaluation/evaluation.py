"""One evaluation from start to end: sequences, jobs, outcomes, tables.

All input is read and checked before the first job starts, so bad input is one clear
``ValueError`` (naming the file and line); a job that fails later (the detector raising on one
sequence or parameter set) is recorded in the report and the other jobs finish.

The detector is not imported here: the caller passes what runs it, a
:class:`~foveacl.evaluation.jobs.DetectorRunner` (``foveacl evaluate`` passes
:func:`foveacl.pipeline.run_on_sequence`); evaluating result files needs none.
"""

from __future__ import annotations

from pathlib import Path

from foveacl.errors import InputValueError
from foveacl.evaluation.groundtruth import GroundTruth, discover
from foveacl.evaluation.jobs import DetectorRunner, Job, run_jobs
from foveacl.evaluation.metrics import Rule
from foveacl.evaluation.results import load_aot_results, load_results, result_file
from foveacl.evaluation.sweep import ParameterSet, Plan, plan
from foveacl.evaluation.tables import Report, build_report

RESULTS_SET = "results"
"""The one parameter set's name when result files are evaluated."""
RUNNER_HINT = (
    "evaluate() runs a detector here and needs a runner: pass "
    "runner=foveacl.pipeline.run_on_sequence (or another foveacl.evaluation.jobs.DetectorRunner)"
)
"""The message when a detector is to run and no runner was given."""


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
    runner: DetectorRunner | None = None,
) -> Report:
    """Evaluate result files, or a detector over a sweep, on every sequence under ``sequences``.

    Parameters
    ----------
    sequences : path
        A sequence folder, a folder of them, or an AOT folder (see
        :func:`foveacl.evaluation.groundtruth.discover`).
    results : path, optional
        A folder with one MOTChallenge ``SEQUENCE.txt`` per sequence, or an AOT results file
        (``.json`` or ``.json.gz``, every flight in one); without it the detector runs, on the
        frames that have images (a partial AOT download: only those frames are evaluated).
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
    runner : DetectorRunner, optional
        What runs the detector (:func:`foveacl.pipeline.run_on_sequence`, say); needed unless
        ``results`` is given.

    Raises
    ------
    ValueError
        Bad or missing input, options that do not go together, or a detector to run without a
        ``runner``.
    """
    rule = rule or Rule()
    truth = discover(sequences)
    if results is not None:
        given = {"--detector": detector, "--params": params_file, "--sweep": sweep_file}
        given["--device"], given["--baseline"] = device, baseline
        _refuse_with_results(given)
        sets = (ParameterSet(RESULTS_SET, {}, {}),)
        jobs = _result_jobs(truth, results, rule, overlays)
        detector = None
    else:
        chosen = plan(detector, params_file, sweep_file, baseline)
        _check_images(truth)
        truth = [gt.with_images_only() for gt in truth]
        if runner is None:
            raise InputValueError(RUNNER_HINT)
        sets, detector = chosen.sets, chosen.detector
        jobs = _detector_jobs(truth, chosen, device, rule, overlays, runner)
    outcomes = run_jobs(jobs, workers=workers, scheduler=scheduler)
    return build_report(detector, sets, outcomes, rule.range_bin)


def _refuse_with_results(given: dict[str, object]) -> None:
    """Result files are evaluated as they are: no option of a detector run goes with them."""
    clashing = [option for option, value in given.items() if value is not None]
    if clashing:
        raise InputValueError(f"--results evaluates result files: drop {', '.join(clashing)}")


def _result_jobs(
    truth: list[GroundTruth], results: str | Path, rule: Rule, overlays: bool
) -> list[Job]:
    """One job per sequence, its result file's rows read (and checked) now."""
    if Path(results).is_file():
        rows = load_aot_results(results, truth)
    else:
        rows = {gt.name: load_results(result_file(results, gt), gt.frames) for gt in truth}
    return [Job(gt, RESULTS_SET, None, {}, rows[gt.name], None, rule, overlays) for gt in truth]


def _check_images(truth: list[GroundTruth]) -> None:
    """Every sequence has images for the detector."""
    for gt in truth:
        if gt.images is None:
            raise InputValueError(
                f"{gt.source}: flight {gt.name} has no images to detect on (looked for "
                f"Images/{gt.name}/ and {gt.name}/ beside the ground truth)"
            )


def _detector_jobs(
    truth: list[GroundTruth],
    chosen: Plan,
    device: str | None,
    rule: Rule,
    overlays: bool,
    runner: DetectorRunner,
) -> list[Job]:
    """One job per parameter set x sequence, the sets' order outermost."""
    return [
        Job(gt, s.name, s.detector or chosen.detector, s.params, None, device, rule, overlays,
            runner=runner)
        for s in chosen.sets
        for gt in truth
    ]  # fmt: skip
