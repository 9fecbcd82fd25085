"""Several threads on one device: ops, soft cores and pipelines never crash and never mix
arguments (``validation/thread_stress.py``, in a process of its own)."""

from __future__ import annotations

import subprocess
import sys
import threading
from pathlib import Path

import numpy as np

from foveacl import gray, open_device

ROOT = Path(__file__).resolve().parent.parent


def test_the_thread_stress_run_matches_one_thread():
    done = subprocess.run(
        [sys.executable, "-m", "validation.thread_stress"], cwd=ROOT, capture_output=True,
        text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.count(" 0 mismatches, 0 errors") == 3, done.stdout


def test_each_thread_launches_kernel_objects_of_its_own(device):
    kernels = []

    def fetch():
        kernels.append(device.kernels.kernel("binary/erode.cl", "binary_erode"))

    threads = [threading.Thread(target=fetch) for _ in range(2)]
    for thread in threads:
        thread.start()
        thread.join()
    assert kernels[0] is not kernels[1]
    assert device.kernels.program("binary/erode.cl") is device.kernels.program("binary/erode.cl")


def test_opening_a_device_from_many_threads_gives_one_context():
    opened = []
    threads = [threading.Thread(target=lambda: opened.append(open_device())) for _ in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert all(device is opened[0] for device in opened)


def test_launch_records_are_per_thread(device):
    x = np.zeros((1, 128, 128), np.float32)
    seen = {}

    def other_thread():
        gray.abs(x, device=device)

    with device.record_launches() as launches:
        worker = threading.Thread(target=other_thread)
        worker.start()
        worker.join()
        seen["during"] = list(launches)
        gray.local_average(x, device=device)
    assert seen["during"] == [] and [name for name, _ in launches] == ["gray_local_average"]
