"""Per-op benchmarks: each op at batch sizes 1, 16, 256 and 1024 beside OpenCV in the same run.

A round queues LAUNCHES_PER_ROUND(N) launches of the op on a device-resident batch of N foveas and
waits once, the way the soft core keeps a unit's instruction queue full; ``bench/report.py`` divides
by launches x N to get nanoseconds per fovea-op, both wall time (what a Python caller sees, host
overhead included) and kernel time (OpenCL profiling events of the same launches).  The OpenCV
anchor is one call on one fovea.  The memory floor is a NumPy copy of what a standalone binary op
moves (2 KiB in, 2 KiB out per fovea).
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from bench.conftest import BATCH_SIZES, device_samples, samples
from foveacl import binary
from foveacl.profiling.catalogue import OPS
from foveacl.runtime.device import device_seconds

ROUNDS = 15


def launches_per_round(count: int) -> int:
    """Enough launches that a round of the cheapest op lasts a few milliseconds."""
    return max(2, 4096 // count)


# OpenCV and the memory floor run first, before the OpenCL runtime starts its worker threads.


@pytest.mark.parametrize("spec", OPS, ids=[spec.name for spec in OPS])
def test_opencv(benchmark, spec):
    """Back-to-back reference calls on one fovea, like the device's back-to-back launches."""
    call = spec.reference_call(samples(1))
    calls = max(1, round(0.002 / _seconds_per_call(call)))

    def round_of_calls():
        for _ in range(calls):
            call()

    benchmark.group = spec.name
    benchmark.extra_info.update(kind="opencv", op=spec.name, batch=1, launches=calls)
    benchmark.pedantic(round_of_calls, rounds=ROUNDS, warmup_rounds=1)


def _seconds_per_call(call) -> float:
    start = time.perf_counter()
    call()
    return max(time.perf_counter() - start, 1e-7)


@pytest.mark.parametrize("count", BATCH_SIZES)
def test_memory_floor(benchmark, count):
    """Copy 2 KiB per fovea into another 2 KiB: the traffic of one standalone binary op."""
    source = np.ones(count * 512, np.uint32)
    target = np.empty_like(source)
    copies = launches_per_round(count)

    def round_of_copies():
        for _ in range(copies):
            np.copyto(target, source)

    benchmark.group = "memory floor"
    benchmark.extra_info.update(
        kind="floor", op="copy 4 KiB per fovea", batch=count, launches=copies
    )
    benchmark.pedantic(round_of_copies, rounds=ROUNDS, warmup_rounds=1)


@pytest.mark.parametrize("count", BATCH_SIZES)
@pytest.mark.parametrize("spec", OPS, ids=[spec.name for spec in OPS])
def test_op(benchmark, device, spec, count):
    on_device = device_samples(count)
    launches = launches_per_round(count)
    kernel_seconds = []

    def round_of_launches():
        with device.record_launches() as log:
            for _ in range(launches):
                spec.run(on_device)
        device.finish()
        kernel_seconds.append(device_seconds(log))

    benchmark.group = spec.name
    benchmark.pedantic(round_of_launches, rounds=ROUNDS, warmup_rounds=1)
    benchmark.extra_info.update(
        kind="foveacl",
        op=spec.name,
        unit=spec.unit,
        batch=count,
        launches=launches,
        kernel_seconds_min=min(kernel_seconds[1:]),
    )


@pytest.mark.parametrize("count", BATCH_SIZES)
def test_pack_unpack(benchmark, device, count):
    bits = samples(count).binary
    benchmark.group = "binary.pack+unpack"
    benchmark.extra_info.update(
        kind="foveacl", op="binary.pack+unpack", unit="dma", batch=count, launches=1
    )
    benchmark(lambda: binary.unpack(binary.pack(bits)))
