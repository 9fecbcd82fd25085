"""The whole detector per 4650 x 1280 mosaic frame, and per camera frame among cloud edges,
beside the CMO baseline in OpenCV, in one run.

The mosaic frames: the paper's 5-camera rig, a head-on intruder at 2500 m in the centre camera
against cumulus, the other cameras broken cloud, clear sky, overcast and cumulus (different seeds),
each simulated and stitched with :meth:`foveacl.frontend.rig.CameraRig.build_mosaic`.  The clutter
frames: the first frames of a dev encounter rendered with the physics (fractal cumulus, terrain,
sensor noise), whose cloud edges leave tens of objects a frame.  Each round runs a fresh pipeline
over the sequence (decoding excluded: the frames are in memory), so the global
adaptation starts from its default as it would in flight.  ``bench/report.py`` turns the times into
frames per second beside the paper's 20 frames per second (120 MB/s of mosaic) and the FPGA budget
model.
"""

from __future__ import annotations

import functools
import tempfile
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest

from foveacl.frontend.rig import PAPER_RIG
from foveacl.pipeline import Pipeline
from foveacl.sim.geometry import Encounter
from foveacl.sim.protocol import encounter_suite
from foveacl.sim.sequence import Scenario, render
from validation.quick_confirm import M_OF_N

FRAMES = 12
ROUNDS = 5
"""Rounds a pipeline benchmark takes the best of: on a shared 2-core VM a whole stretch of a run
may be 1.5x slower (every stage alike), and 3 rounds of 12 frames can all fall in it."""
SKIES = ("broken", "clear", "cumulus", "overcast", "cumulus")


@functools.cache
def mosaic_sequence() -> tuple[np.ndarray, ...]:
    """FRAMES mosaics of the paper's rig, the intruder in camera 2."""
    cameras = []
    with tempfile.TemporaryDirectory() as folder:
        for index, sky in enumerate(SKIES):
            out = Path(folder) / str(index)
            render(Scenario(Encounter("headon", 2500), sky, seed=20 + index, frames=FRAMES), out)
            cameras.append(
                [cv2.imread(str(p), cv2.IMREAD_GRAYSCALE) for p in sorted(out.glob("img/*"))]
            )
    return tuple(PAPER_RIG.build_mosaic(list(frames)) for frames in zip(*cameras, strict=True))


def bench_pipeline(
    benchmark, frames: tuple[np.ndarray, ...], make: Callable[[], Pipeline], count: str
) -> int:
    """Time ``make()``'s pipeline over ``frames``, a fresh one a round; return the sum over the
    frames of ``count`` (``tracks`` or ``detections``) in the last round, whose seconds per stage
    go into the benchmark's ``stage_seconds_per_frame``."""
    pipelines = []

    def fresh():
        pipelines.append(make())
        return (pipelines[-1],), {}

    def run(pipeline: Pipeline) -> int:
        return sum(
            len(getattr(pipeline.process(number, frame), count))
            for number, frame in enumerate(frames, start=1)
        )

    total = benchmark.pedantic(run, setup=fresh, rounds=ROUNDS, warmup_rounds=1)
    benchmark.extra_info["stage_seconds_per_frame"] = {
        stage: seconds / len(frames) for stage, seconds in pipelines[-1].stage_seconds.items()
    }
    return total


@pytest.mark.parametrize("detector", ["foveacl", "cmo"])
def test_detector_pipeline_on_the_mosaic(benchmark, device, detector):
    frames = mosaic_sequence()
    height, width = frames[0].shape
    benchmark.group = "detector pipeline 4650x1280"
    benchmark.extra_info.update(kind="pipeline", detector=detector, frames=len(frames))
    confirmed = bench_pipeline(
        benchmark,
        frames,
        lambda: Pipeline(width, height, detector=detector, params=M_OF_N, rig=PAPER_RIG),
        "tracks",
    )
    assert confirmed > 0, "the intruder was never confirmed: a benchmark of nothing"


CLUTTER_FRAMES = 40
CLUTTER_SCENARIO = 1
"""The dev suite's encounter 1 (a glider crossing in front of cumulus at 20 km visibility, the
physics on): its first frames, the intruder still kilometres away, the clutter of the cloud edges
in every frame."""


@functools.cache
def clutter_sequence() -> tuple[np.ndarray, ...]:
    """CLUTTER_FRAMES frames of one camera (960 x 1280) among cloud edges."""
    scenario = replace(encounter_suite("dev")[CLUTTER_SCENARIO], frames=CLUTTER_FRAMES)
    with tempfile.TemporaryDirectory() as folder:
        render(scenario, Path(folder))
        return tuple(
            cv2.imread(str(p), cv2.IMREAD_GRAYSCALE) for p in sorted(Path(folder).glob("img/*"))
        )


@pytest.mark.parametrize("detector", ["foveacl", "cmo"])
def test_detector_pipeline_among_cloud_edges(benchmark, device, detector):
    """The shipped detector and tracker (default parameters) on frames whose cloud edges give
    tens of objects a frame to probe, merge and track: where the host's share of the work is."""
    frames = clutter_sequence()
    height, width = frames[0].shape
    benchmark.group = "detector pipeline among cloud edges"
    benchmark.extra_info.update(kind="pipeline-clutter", detector=detector, frames=len(frames))
    detections = bench_pipeline(
        benchmark, frames, lambda: Pipeline(width, height, detector=detector), "detections"
    )
    assert detections >= 10 * len(frames), "too few objects: a benchmark of an empty sky"
    benchmark.extra_info["detections_per_frame"] = detections / len(frames)
