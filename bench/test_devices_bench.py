"""Per device: every op at batch 256 and the detector on the mosaic, on each installed OpenCL
device, in the same run as OpenCV's numbers.

The devices are the named implementations that are installed (``pocl``; with ``foveacl[intel]``
also ``intel``, Intel's CPU runtime, and ``fpga``, its FPGA Emulation Platform), or those that
``FOVEACL_BENCH_DEVICES`` names (comma-separated specs).  ``bench/devices_report.py`` renders
them as a table of ns per fovea-op by device and the detector's frames per second by device,
beside the CMO baseline's (OpenCV) frame rate from ``test_pipeline_bench.py``.
"""

from __future__ import annotations

import functools
import os

import pytest

from bench.conftest import samples
from bench.test_ops_bench import launches_per_round
from bench.test_pipeline_bench import mosaic_sequence
from foveacl import list_devices, open_device
from foveacl.frontend.rig import PAPER_RIG
from foveacl.pipeline import Pipeline
from foveacl.profiling.catalogue import OPS, DeviceSamples
from foveacl.runtime.device import device_seconds
from validation.quick_confirm import M_OF_N

DEVICE_BATCH = 256
ROUNDS = 7
PIPELINE_ROUNDS = 2
NAMED = ("pocl", "intel", "fpga")
"""The implementations benchmarked when installed (Oclgrind is a checker, not a device to time)."""


def bench_devices() -> list[str]:
    """``FOVEACL_BENCH_DEVICES``, else every installed implementation of :data:`NAMED`."""
    named = os.environ.get("FOVEACL_BENCH_DEVICES")
    if named:
        return [spec.strip() for spec in named.split(",") if spec.strip()]
    installed = {info.alias for info in list_devices()}
    return [alias for alias in NAMED if alias in installed]


DEVICES = bench_devices()


@functools.cache
def device_samples(spec: str) -> DeviceSamples:
    return DeviceSamples.upload(samples(DEVICE_BATCH), open_device(spec))


@pytest.mark.parametrize("spec", DEVICES)
@pytest.mark.parametrize("op", OPS, ids=[op.name for op in OPS])
def test_op_on_device(benchmark, spec, op):
    device, on_device = open_device(spec), device_samples(spec)
    launches = launches_per_round(DEVICE_BATCH)
    kernel_seconds = []

    def round_of_launches():
        with device.record_launches() as log:
            for _ in range(launches):
                op.run(on_device)
        device.finish()
        kernel_seconds.append(device_seconds(log))

    benchmark.group = f"{op.name} by device"
    benchmark.pedantic(round_of_launches, rounds=ROUNDS, warmup_rounds=1)
    benchmark.extra_info.update(
        kind="device-op", device=spec, device_name=device.name, op=op.name, batch=DEVICE_BATCH,
        launches=launches, kernel_seconds_min=min(kernel_seconds[1:]),
    )  # fmt: skip


@pytest.mark.parametrize("spec", DEVICES)
def test_detector_on_device(benchmark, spec):
    frames = mosaic_sequence()
    height, width = frames[0].shape
    pipelines = []

    def fresh():
        pipelines.append(Pipeline(width, height, params=M_OF_N, device=spec, rig=PAPER_RIG))
        return (pipelines[-1],), {}

    def run(pipeline: Pipeline) -> int:
        return sum(len(pipeline.process(n, frame).tracks) for n, frame in enumerate(frames, 1))

    benchmark.group = "detector pipeline 4650x1280 by device"
    confirmed = benchmark.pedantic(run, setup=fresh, rounds=PIPELINE_ROUNDS, warmup_rounds=1)
    assert confirmed > 0, f"{spec}: the intruder was never confirmed"
    benchmark.extra_info.update(
        kind="device-pipeline", device=spec, device_name=open_device(spec).name,
        frames=len(frames), soft_core=pipelines[-1].soft_core,
    )  # fmt: skip
