"""Timing helpers: throughput of device ops and per-call time of reference calls."""

from __future__ import annotations

import time
from collections.abc import Callable

from foveacl.runtime.device import DeviceContext


def _calibrated(run_batch: Callable[[int], float], min_seconds: float, repeats: int) -> float:
    """Best seconds per iteration over ``repeats`` runs, each grown until it lasts long enough.

    The minimum, not the median: on a shared machine interference only ever adds time.
    """
    iterations = 1
    while True:
        elapsed = run_batch(iterations)
        if elapsed >= min_seconds or iterations >= 1 << 20:
            break
        iterations *= 2 if elapsed <= 0 else max(2, min(10, int(min_seconds / elapsed) + 1))
    return min(run_batch(iterations) / iterations for _ in range(repeats))


def queued_seconds(
    operation: Callable[[], object],
    device: DeviceContext,
    min_seconds: float = 0.05,
    repeats: int = 5,
) -> float:
    """Seconds per call of ``operation`` when calls are queued back to back and waited for once.

    This is the throughput the fovea units would see from a full instruction queue; it includes
    the host's enqueue cost.  One warm-up call (which builds the kernel) is not counted.
    """
    operation()
    device.finish()

    def run_batch(iterations: int) -> float:
        start = time.perf_counter()
        for _ in range(iterations):
            operation()
        device.finish()
        return time.perf_counter() - start

    return _calibrated(run_batch, min_seconds, repeats)


def call_seconds(call: Callable[[], object], min_seconds: float = 0.05, repeats: int = 5) -> float:
    """Seconds per call of a synchronous function (a reference OpenCV call), best of the runs."""
    call()

    def run_batch(iterations: int) -> float:
        start = time.perf_counter()
        for _ in range(iterations):
            call()
        return time.perf_counter() - start

    return _calibrated(run_batch, min_seconds, repeats)
