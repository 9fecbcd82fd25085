"""Soak: memory stays flat over long runs (issue 13).

- 10,000 frames of one paper camera (960 x 1280) through one :class:`~foveacl.pipeline.Pipeline`:
  the resident set size after a warm-up of 1,000 frames (kernel builds, caches, the allocator's
  pools) may grow by less than 5% to the end;
- ``foveacl detect`` on a folder of 3,000 JPEG frames (640 x 480) in a process of its own: its
  resident set size, sampled every half second, may grow by less than 5% from the end of the
  first fifth of the run to its end.

The frames are synthetic and cheap to make: a sky gradient, drifting cloud edges, sensor noise
and a dark 4 x 3 intruder crossing, cycled so that tracks are confirmed, lost and made anew for
the whole run.  ``extra_info`` carries the frame rates and the resident set sizes for
``bench/RESULTS.md``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from foveacl.pipeline import Pipeline
from validation.quick_confirm import M_OF_N

PIPELINE_FRAMES = 10_000
WARM_UP_FRAMES = 1_000
CLI_FRAMES = 3_000
CYCLE = 200
"""Distinct synthetic frames, fed over and over."""
MAX_GROWTH = 0.05
FOVEACL = [sys.executable, "-c", "import sys; from foveacl.cli import main; sys.exit(main())"]
PAGE = os.sysconf("SC_PAGE_SIZE")


def sky_frames(width: int, height: int, count: int, seed: int = 0) -> list[np.ndarray]:
    """``count`` frames of a sky with drifting cloud edges and a dark intruder crossing."""
    rng = np.random.default_rng(seed)
    yy, xx = np.mgrid[:height, :width]
    sky = 170 + 40 * yy / height
    clouds = 45.0 * (np.sin(xx / 90.0) * np.cos(yy / 70.0) > 0.4)
    frames = []
    for index in range(count):
        frame = sky + np.roll(clouds, 3 * index, axis=1) + rng.normal(0, 2, (height, width))
        x, y = 100 + 4 * index % (width - 200), height // 3 + index % 50
        frame[y : y + 3, x : x + 4] -= 40
        frames.append(np.clip(frame, 0, 255).astype(np.uint8))
    return frames


def resident_bytes(pid: int | str = "self") -> int:
    """The resident set size of a process, from /proc (Linux)."""
    return int(Path(f"/proc/{pid}/statm").read_text().split()[1]) * PAGE


def mib(value: float) -> float:
    return round(value / 2**20, 1)


def test_pipeline_soak(benchmark):
    frames = sky_frames(960, 1280, CYCLE)
    pipeline = Pipeline(960, 1280, params=M_OF_N)
    samples: list[tuple[int, int]] = []

    def soak() -> int:
        tracks = 0
        for number in range(1, PIPELINE_FRAMES + 1):
            tracks += len(pipeline.process(number, frames[(number - 1) % CYCLE]).tracks)
            if number % 500 == 0:
                samples.append((number, resident_bytes()))
        return tracks

    started = time.perf_counter()
    tracks = benchmark.pedantic(soak, rounds=1, iterations=1)
    seconds = time.perf_counter() - started
    warm = dict(samples)[WARM_UP_FRAMES]
    after = [rss for number, rss in samples if number >= WARM_UP_FRAMES]
    growth = (after[-1] - warm) / warm
    benchmark.group = "soak"
    benchmark.extra_info.update(
        kind="soak", what="Pipeline, 960x1280", frames=PIPELINE_FRAMES,
        frames_per_second=PIPELINE_FRAMES / seconds, rss_warm_mib=mib(warm),
        rss_end_mib=mib(after[-1]), rss_max_mib=mib(max(after)), rss_growth=growth,
        rss_mib_every_1000_frames=[mib(rss) for number, rss in samples if number % 1000 == 0],
    )  # fmt: skip
    assert tracks > 0, "no track was ever confirmed: a soak of nothing"
    assert growth < MAX_GROWTH, benchmark.extra_info


def test_detect_command_soak(benchmark, tmp_path):
    folder = tmp_path / "img"
    folder.mkdir()
    for index, frame in enumerate(sky_frames(640, 480, CLI_FRAMES, seed=1), start=1):
        cv2.imwrite(str(folder / f"{index:06d}.jpg"), frame, [cv2.IMWRITE_JPEG_QUALITY, 95])
    report = tmp_path / "report.json"
    outputs = ["--out", str(tmp_path / "t.txt"), "--report", str(report)]
    command = [*FOVEACL, "detect", str(folder), *outputs]
    samples: list[tuple[float, int]] = []

    def soak() -> int:
        process = subprocess.Popen(command, stderr=subprocess.PIPE, text=True)
        started = time.perf_counter()
        while process.poll() is None:
            try:
                resident = resident_bytes(process.pid)
            except (OSError, IndexError):  # it ended between poll() and the read
                break
            if resident == 0:  # exiting (a zombie holds no pages): not a reading of the run
                break
            samples.append((time.perf_counter() - started, resident))
            time.sleep(0.5)
        assert process.wait() == 0, process.stderr.read()
        return int(time.perf_counter() - started)

    benchmark.pedantic(soak, rounds=1, iterations=1)
    total = samples[-1][0]
    after = [rss for when, rss in samples if when >= total / 5]
    growth = (after[-1] - after[0]) / after[0]
    written = json.loads(report.read_text())
    benchmark.group = "soak"
    benchmark.extra_info.update(
        kind="soak", what="foveacl detect, 640x480 JPEG folder", frames=written["frames"],
        frames_per_second=written["frames_per_second"], wall_seconds=total,
        rss_warm_mib=mib(after[0]), rss_end_mib=mib(after[-1]), rss_max_mib=mib(max(after)),
        rss_growth=growth,
    )  # fmt: skip
    assert written["frames"] == CLI_FRAMES and not written["skipped"]
    assert growth < MAX_GROWTH, benchmark.extra_info
