"""The built-in scenario suite: encounters across geometries and backgrounds.

``standard``: 3 geometries (head-on, crossing from the left, converging from above) x 4 skies
(clear, cumulus, broken cloud with many edges, overcast) = 12 encounters, each starting at
3200 m and ending inside 500 m at 100 m/s closing, with terrain below the horizon for the
converging ones.

``long``: where the detectors' first detections differ - 4 encounters (head-on against cumulus
and overcast, crossing from the left on clear sky, converging from above over broken cloud)
from 5000 m to 2500 m, where the intruder is 2 to 4 pixels wide and twinkles with its sub-pixel
position.

Sub-folder names are ``GEOMETRY-SKY``.

``dev``, ``test`` and ``empty``: the evaluation protocol's suites, rendered with physics
(:mod:`foveacl.sim.protocol`): tune on ``dev``, report on ``test`` and ``empty``.

A suite renders its sequences in ``workers`` processes at once, each sequence staged beside its
folder and moved in whole when done (:func:`foveacl.sim.sequence.render`).  A stop (SIGINT,
SIGTERM) or an error ends the renders under way at once: the sequences done stay, the staged ones
are removed, and the folders not reached stay as they were.
"""

from __future__ import annotations

import multiprocessing
import signal
from dataclasses import replace
from pathlib import Path
from types import FrameType

import cv2

from foveacl.errors import InputValueError
from foveacl.io.outputs import Outputs
from foveacl.sim.geometry import Encounter
from foveacl.sim.protocol import empty_suite, encounter_suite, folder_name
from foveacl.sim.sequence import META, Scenario, render

SUITES = {
    "standard": [
        Scenario(Encounter(geometry), sky=sky, seed=seed, terrain=geometry.startswith("conv"))
        for seed, (geometry, sky) in enumerate(
            (g, s)
            for g in ("headon", "crossing-left", "converging-above")
            for s in ("clear", "cumulus", "broken", "overcast")
        )
    ],
    "long": [
        Scenario(
            Encounter(geometry, 5000.0),
            sky=sky,
            seed=seed,
            end_range=2500.0,
            terrain=geometry.startswith("conv"),
        )
        for seed, (geometry, sky) in enumerate(
            [
                ("headon", "cumulus"),
                ("headon", "overcast"),
                ("crossing-left", "clear"),
                ("converging-above", "broken"),
            ],
            start=100,
        )
    ],
    "dev": encounter_suite("dev"),
    "test": encounter_suite("test"),
    "empty": empty_suite(),
}


def _folder(scenario: Scenario) -> str:
    if scenario.physics is None:
        return f"{scenario.encounter.geometry}-{scenario.sky}"
    return folder_name(scenario)


def _worker() -> None:
    """A worker process: OpenCV on one thread (the workers share the cores).  A terminal's Ctrl-C
    is the parent's to handle; SIGTERM, the parent ending the pool, leaves through the staged
    folder's clean-up."""
    cv2.setNumThreads(1)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _exit)


def _exit(signum: int, _frame: FrameType | None) -> None:
    raise SystemExit(128 + signum)


def _render(job: tuple[Scenario, Path]) -> Path:
    scenario, folder = job
    render(scenario, folder)
    return folder


def render_suite(name: str, out: str | Path, workers: int = 1, **overrides: object) -> list[Path]:
    """Render every scenario of suite ``name`` into ``out/NAME``; return the folders.

    ``overrides`` replace scenario fields (``fps``, ``camera``, ``frames``...) for all of them;
    ``workers`` processes render at once (1: in this process).
    """
    if name not in SUITES:
        raise InputValueError(f"suite: expected one of {', '.join(SUITES)}, got {name!r}")
    if workers < 1:
        raise InputValueError(f"suite: expected at least one worker, got {workers}")
    scenarios = [replace(scenario, **overrides) for scenario in SUITES[name]]
    jobs = [(scenario, Path(out) / _folder(scenario)) for scenario in scenarios]
    Path(out).mkdir(parents=True, exist_ok=True)
    checks = Outputs()
    for _scenario, folder in jobs:  # every folder before the first render
        checks.check_folder("out", folder, marker=META)
    if workers == 1:
        return [_render(job) for job in jobs]
    longest_first = sorted(jobs, key=lambda job: -job[0].frame_count)
    spawn = multiprocessing.get_context("spawn")  # a forked OpenCV can deadlock in its threads
    pool = spawn.Pool(workers, initializer=_worker)
    try:
        for _done in pool.imap_unordered(_render, longest_first):
            pass
    except BaseException:  # a stop or a failed render: end the others now, not when done
        pool.terminate()
        raise
    else:
        pool.close()
    finally:
        pool.join()
    return [folder for _scenario, folder in jobs]
