"""Thread stress: ops, soft cores and pipelines on one device from several threads at once.

Run as a script (``python -m validation.thread_stress``) by ``test_threads.py``, in a process of
its own, so that a crash is a failed test rather than a dead test run.  Python switches threads
every microsecond (``sys.setswitchinterval(1e-6)``), so any host-side step that another thread
can come between (setting a kernel's arguments and enqueueing it, say) is hit.  Every result of
every thread is compared with the same work done before on one thread; the script prints one
line per kind of work and exits 1 on any mismatch.
"""

from __future__ import annotations

import sys
import threading
from collections.abc import Callable

import numpy as np

from foveacl import binary, gray, open_device
from foveacl.isa import load_program
from foveacl.pipeline import Pipeline
from foveacl.profiling.samples import sample_foveas
from foveacl.runtime.batch import GrayBatch
from foveacl.scheduler import MODES, SoftCore

THREADS = 4
ROUNDS = 3
PAPER = load_program("paper")


def op_chain(seed: int) -> list[np.ndarray]:
    """A chain of gray and binary ops, numpy operands and device batches, on the default device."""
    foveas = sample_foveas(3, seed=seed).gray
    batch = GrayBatch.from_numpy(foveas, open_device())
    smooth = gray.local_average(batch)
    marks = gray.threshold(gray.abs(gray.sub(smooth, batch)), 6.0)
    kept = binary.reconstruct(binary.remove_single_pixels(marks), marks)
    edges = gray.edge(foveas, 45 * (seed % 4))
    mask, flags = binary.erode(gray.threshold(foveas, 100.0 + seed), flags=True)
    return [kept.to_numpy(), edges, mask, flags.change, gray.diffusion(foveas, 3, 0.2)]


def soft_core(seed: int) -> list[np.ndarray]:
    """The paper's program in every mode, each on a core of its own."""
    foveas = sample_foveas(4, seed=seed).gray
    results = []
    for mode in MODES:
        core = SoftCore(foveas, device=open_device())
        report = core.run(PAPER, mode)
        results += [core.slot("b1").to_numpy(), report.flags["b1"].change, report.skipped]
    return results


def sky_frames(seed: int, count: int = 6) -> list[np.ndarray]:
    """Frames of a textured sky with a dark dot moving across it."""
    rng = np.random.default_rng(seed)
    frames = []
    for index in range(count):
        frame = np.clip(rng.normal(200, 3, (160, 192)), 0, 255).astype(np.uint8)
        frame[70:73, 40 + 5 * index : 43 + 5 * index] = 150
        frames.append(frame)
    return frames


def pipeline(seed: int) -> list[np.ndarray]:
    """A pipeline of its own over a few frames: every detection and track, as numbers."""
    runner = Pipeline(192, 160, params={"confirm_hits": 2, "confirm_window": 3})
    results = []
    for number, frame in enumerate(sky_frames(seed), start=1):
        result = runner.process(number, frame)
        results.append(np.array([(d.x, d.y, d.width, d.height) for d in result.detections]))
        results.append(np.array([(t.track_id, t.x, t.y) for t in result.tracks]))
    return results


WORK: dict[str, Callable[[int], list[np.ndarray]]] = {
    "ops": op_chain,
    "soft core": soft_core,
    "pipeline": pipeline,
}


def same(first: list[np.ndarray], second: list[np.ndarray]) -> bool:
    if len(first) != len(second):
        return False
    pairs = zip(first, second, strict=True)
    return all(np.array_equal(a, b, equal_nan=a.dtype.kind == "f") for a, b in pairs)


def stress(name: str, work: Callable[[int], list[np.ndarray]]) -> int:
    """Run ``work`` on :data:`THREADS` threads, :data:`ROUNDS` times each; count mismatches."""
    expected = {seed: work(seed) for seed in range(THREADS)}  # one thread, first
    mismatches: list[str] = []
    errors: list[BaseException] = []

    def thread(seed: int) -> None:
        try:
            for round_number in range(ROUNDS):
                if not same(work(seed), expected[seed]):
                    mismatches.append(f"thread {seed}, round {round_number}")
        except BaseException as error:  # reported below, with the thread
            errors.append(error)

    threads = [threading.Thread(target=thread, args=(seed,)) for seed in range(THREADS)]
    for started in threads:
        started.start()
    for finished in threads:
        finished.join()
    print(f"{name}: {THREADS} threads x {ROUNDS} rounds, {len(mismatches)} mismatches, "
          f"{len(errors)} errors {[repr(e) for e in errors]}")  # fmt: skip
    return len(mismatches) + len(errors)


def main() -> int:
    sys.setswitchinterval(1e-6)
    failures = sum(stress(name, work) for name, work in WORK.items())
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
