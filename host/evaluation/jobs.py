"""Jobs, one per sequence x parameter set, run in local worker processes or on a Dask cluster.

A job runs the detector on one sequence with one parameter set (or takes a result file's rows),
evaluates the rows and draws the sequence's overlay; it returns plain picklable data (an
:class:`~foveacl.evaluation.outcome.Outcome`), and a job that raises returns its error message
instead, so the other jobs finish.  The detector comes in from outside, as a
:class:`DetectorRunner` the jobs carry: this package imports no detector and no OpenCL.

Where the jobs run:

- ``workers=1``: one after the other in this process;
- ``workers=N`` (default: the CPU count): N local worker processes, started with ``spawn`` (an
  OpenCL platform and ``fork`` do not mix);
- ``scheduler="tcp://HOST:PORT"``: the workers of that Dask distributed cluster; each opens its
  own OpenCL device, and reads the frames from the same paths as this machine (a shared file
  system); the ground truth and result rows travel with the jobs.

A progress bar (tqdm, on stderr when it is a terminal) counts finished jobs.

Interrupts: local workers ignore SIGINT (a Ctrl-C reaches the whole process group; the parent
decides), and when the parent is interrupted (``KeyboardInterrupt``, or
:class:`~foveacl.errors.Interrupted` for SIGINT and SIGTERM on the command line) it terminates
its workers (SIGTERM), waits for them and re-raises: no worker is left behind, and
multiprocessing's resource tracker ends with the last process that holds it.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np
from tqdm import tqdm

from foveacl.errors import InputValueError, error_kind
from foveacl.evaluation.groundtruth import GroundTruth
from foveacl.evaluation.metrics import Rule, SequenceEvaluation, evaluate_sequence
from foveacl.evaluation.outcome import Outcome
from foveacl.evaluation.plots import overlay_sheet


class DetectorRunner(Protocol):
    """What the jobs need of a detector: run it over one sequence's images.

    The evaluation imports no detector (and so no OpenCL); whoever calls
    :func:`~foveacl.evaluation.evaluation.evaluate` passes one, ``foveacl evaluate`` passes
    :func:`foveacl.pipeline.run_on_sequence`.  The jobs carry it to local worker processes and
    Dask workers, so it must pickle by reference: a module-level function.

    Parameters
    ----------
    images : Path
        The sequence's image folder, frames in name order.
    detector : str
        The detector's name.
    params : mapping
        Its parameters (the ones set by files; its defaults fill in the rest).
    device : str or None
        The OpenCL device spec to open (None: the default device).
    fps : float
        The sequence's frame rate.

    Returns
    -------
    rows : numpy.ndarray
        ``(N, 10)`` MOTChallenge result rows ``frame, id, x, y, w, h, conf, -1, -1, -1``.
    skipped : int
        Frames the detector could not use.
    seconds : float
        The detector's own wall seconds (decoding excluded).
    """

    def __call__(
        self,
        images: Path,
        *,
        detector: str,
        params: Mapping[str, object],
        device: str | None,
        fps: float,
    ) -> tuple[np.ndarray, int, float]: ...


@dataclass(frozen=True)
class Job:
    """One sequence x parameter set.

    ``detector`` None: evaluate the given ``rows`` (a result file's) instead of running one;
    otherwise ``runner`` runs it.
    """

    sequence: GroundTruth
    set_name: str
    detector: str | None
    params: dict[str, object]
    rows: np.ndarray | None
    device: str | None
    rule: Rule
    overlay: bool
    runner: DetectorRunner | None = None


def _detect(job: Job) -> tuple[np.ndarray, int, float]:
    """The job's rows, the frames its detector skipped and the detector's seconds."""
    if job.detector is None:
        return job.rows, 0, 0.0
    if job.runner is None:
        raise InputValueError(f"detector {job.detector!r}: the job has no runner to run it")
    return job.runner(
        job.sequence.images, detector=job.detector, params=job.params, device=job.device,
        fps=job.sequence.fps,
    )  # fmt: skip


def _overlay(job: Job, rows: np.ndarray, evaluation: SequenceEvaluation) -> bytes | None:
    """The sequence's contact sheet, when the job draws one and the sequence has images."""
    if job.overlay and job.sequence.image_files:
        return overlay_sheet(job.sequence, rows, evaluation)
    return None


def run_job(job: Job) -> Outcome:
    """Run one job; an exception becomes the outcome's ``error``."""
    started = time.perf_counter()
    try:
        rows, skipped, detector_seconds = _detect(job)
        evaluation = evaluate_sequence(job.sequence, rows, job.rule)
        overlay = _overlay(job, rows, evaluation)
        error = None
    except Exception as failure:
        evaluation, overlay, skipped, detector_seconds = None, None, 0, 0.0
        error = f"{error_kind(failure)}: {failure}"
    seconds = time.perf_counter() - started
    return Outcome(
        job.set_name, job.sequence.name, evaluation, error, seconds, detector_seconds, skipped,
        overlay,
    )  # fmt: skip


def _failed(job: Job, error: BaseException) -> Outcome:
    """The outcome of a job whose worker failed (it died, or the result did not come back)."""
    message = f"worker failed: {error_kind(error)}: {error}"
    return Outcome(job.set_name, job.sequence.name, None, message, 0.0, 0.0, 0, None)


def run_jobs(
    jobs: Sequence[Job], *, workers: int | None = None, scheduler: str | None = None
) -> list[Outcome]:
    """Run every job; the outcomes come back in the jobs' order.

    Raises
    ------
    ValueError
        ``workers`` below 1, or a scheduler that cannot be reached.
    """
    workers = (os.cpu_count() or 1) if workers is None else workers
    if workers < 1:
        raise InputValueError(f"workers: expected at least 1, got {workers}")
    if scheduler is not None:
        finished = _on_cluster(jobs, scheduler)
    elif workers == 1 or len(jobs) == 1:
        finished = ((i, run_job(job)) for i, job in enumerate(jobs))
    else:
        finished = _in_processes(jobs, min(workers, len(jobs)))
    outcomes: list[Outcome | None] = [None] * len(jobs)
    bar = tqdm(total=len(jobs), unit="job", file=sys.stderr, disable=not sys.stderr.isatty())
    try:
        with bar:
            for index, outcome in finished:
                outcomes[index] = outcome
                bar.update()
    finally:
        finished.close()  # an interrupt between two outcomes stops the workers too
    return outcomes


def _ignore_interrupts() -> None:
    """A local worker's start: SIGINT is the parent's to handle (it terminates the workers)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _in_processes(jobs: Sequence[Job], workers: int) -> Iterator[tuple[int, Outcome]]:
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(
        max_workers=workers, mp_context=context, initializer=_ignore_interrupts
    )
    try:
        futures = {pool.submit(run_job, job): i for i, job in enumerate(jobs)}
        yield from _collect(futures, jobs, as_completed)
    except BaseException:  # an interrupt, or the generator closed early: no worker stays
        _terminate_workers(pool)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _terminate_workers(pool: ProcessPoolExecutor) -> None:
    """SIGTERM to every worker process of ``pool``, then wait for each to end."""
    terminate = getattr(pool, "terminate_workers", None)  # Python 3.14
    if terminate is not None:
        terminate()
        return
    workers = list((getattr(pool, "_processes", None) or {}).values())
    for process in workers:
        process.terminate()
    for process in workers:
        process.join()


def _on_cluster(jobs: Sequence[Job], scheduler: str) -> Iterator[tuple[int, Outcome]]:
    from distributed import Client
    from distributed import as_completed as cluster_completed

    try:
        client = Client(scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as error:  # ValueError: a malformed address
        raise InputValueError(
            f"--scheduler {scheduler}: cannot reach the cluster: {error}"
        ) from None
    with client:
        futures = client.map(run_job, list(jobs), pure=False)
        yield from _collect(
            {future: i for i, future in enumerate(futures)}, jobs, cluster_completed
        )


def _collect(
    futures: dict, jobs: Sequence[Job], completed: Callable
) -> Iterator[tuple[int, Outcome]]:
    for future in completed(futures):
        index = futures[future]
        try:
            outcome = future.result()
        except Exception as error:
            outcome = _failed(jobs[index], error)
        yield index, outcome
