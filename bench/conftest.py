"""Fixtures of the benchmark suite: sample foveas resident on the device, per batch size."""

from __future__ import annotations

import functools
import os

import pytest

from foveacl import default_device
from foveacl.profiling.catalogue import DeviceSamples
from foveacl.profiling.samples import sample_foveas

BATCH_SIZES = (1, 16, 256, 1024)


@functools.cache
def samples(count: int):
    return sample_foveas(count, seed=0)


@functools.cache
def device_samples(count: int) -> DeviceSamples:
    return DeviceSamples.upload(samples(count), default_device())


@pytest.fixture(scope="session")
def device():
    return default_device()


LAST = ("test_api_bench", "test_devices_bench")
"""The modules that open other runtimes than the default device (and pyclesperanto), in order."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The benchmarks of several runtimes last: OpenCV's and the default device's numbers are
    taken before the other OpenCL runtimes start their worker threads."""
    items.sort(key=_run_order)


def _run_order(item: pytest.Item) -> int:
    """0 for a module of the default device alone, else 1 + its place in :data:`LAST`."""
    name = item.module.__name__.rsplit(".", 1)[-1]
    return 1 + LAST.index(name) if name in LAST else 0


def pytest_benchmark_update_machine_info(config: pytest.Config, machine_info: dict) -> None:
    """The load averages as the run ends (1, 5, 15 minutes): on a shared machine, how much other
    work the benchmarks ran beside."""
    machine_info["load_average"] = list(os.getloadavg())
