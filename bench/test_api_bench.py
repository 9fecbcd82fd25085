"""The op API as users call it, beside its anchors on the same pixels, in one run (issue 14).

Two ops, binary erode 3x3 and gray 3x3 mean, on the 256 sample foveas (128x128):

- the two forms at batch 256: ``op(x, out=y)`` and the chained ``x = op(x)`` (a fresh result a
  call, from the device's memory pool), rounds of launches waited once, both forms in every round,
  on each CPU runtime installed (PoCL; with ``foveacl[intel]`` Intel's CPU runtime too);
- the host overhead of a call: one op on one fovea through the op API (device-resident batches,
  ``out=``) against a bare pyopencl enqueue of the same kernel, a cached ``cl.Kernel`` whose
  arguments were set once, both in rounds of back-to-back calls waited once (the op API's calls
  after the first take its fast path for a repeated call, ``foveacl.ops.repeated_call``);
- anchors: OpenCV per fovea, OpenCV on one 2048x2048 mosaic of the same foveas, pyclesperanto's
  ``minimum_box`` / ``mean_box`` on that mosaic on the same PoCL (the ``bench`` extra's optional
  package; skipped when it is not installed), and the memory floor (a NumPy copy of the op's
  traffic: 2 KiB in and out a binary fovea, 64 KiB a gray one).

``bench/report.py`` divides every figure by the foveas it covers and sets each beside its anchor.
"""

from __future__ import annotations

import functools
import os
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np
import pyopencl as cl
import pytest

from bench.conftest import samples
from bench.test_devices_bench import DEVICES
from foveacl import binary, gray, open_device
from foveacl.ops.registry import REGISTRY
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.device import DeviceContext

BATCH = 256
GRID = 16
"""The mosaic: GRID x GRID foveas, 2048 x 2048 pixels."""
ROUNDS = 15
LAUNCHES = 16
"""Launches a round at batch 256."""
CALLS = 512
"""Calls a round of one fovea."""
OPS = ("binary.erode", "gray.local_average")
FORM_DEVICES = [spec for spec in DEVICES if spec != "fpga"]
"""The CPU runtimes (the FPGA emulator's kernels are not what a user times)."""

_API = {"binary.erode": binary.erode, "gray.local_average": gray.local_average}


def _fovea_pixels(op: str, count: int) -> np.ndarray:
    """The sample foveas of the op's kind: bool for binary, float32 for gray."""
    return samples(count).binary if op.startswith("binary") else samples(count).gray


def _batch(op: str, count: int, device: DeviceContext) -> BinaryBatch | GrayBatch:
    kind = BinaryBatch if op.startswith("binary") else GrayBatch
    return kind.from_numpy(_fovea_pixels(op, count), device)


def _mosaic(op: str) -> np.ndarray:
    """The 256 foveas as one 2048 x 2048 image (uint8 0/1 for binary, float32 for gray)."""
    pixels = _fovea_pixels(op, BATCH)
    pixels = pixels.view(np.uint8) if pixels.dtype == np.bool_ else pixels
    return np.ascontiguousarray(
        pixels.reshape(GRID, GRID, 128, 128).transpose(0, 2, 1, 3).reshape(GRID * 128, -1)
    )


def _opencv(op: str):
    """The OpenCV call of the op on one image."""
    if op.startswith("binary"):
        element = np.ones((3, 3), np.uint8)
        return lambda image: cv2.erode(image, element)
    return lambda image: cv2.blur(image, (3, 3), borderType=cv2.BORDER_REPLICATE)


# OpenCV and the memory floor first, before an OpenCL runtime starts its worker threads


@pytest.mark.parametrize("op", OPS)
def test_opencv_per_fovea(benchmark, op):
    call, foveas = _opencv(op), _fovea_pixels(op, BATCH)
    foveas = foveas.view(np.uint8) if foveas.dtype == np.bool_ else foveas

    def every_fovea():
        for fovea in foveas:
            call(fovea)

    benchmark.group = f"api anchors {op}"
    benchmark.extra_info.update(kind="api-anchor", op=op, anchor="opencv-fovea", foveas=BATCH)
    benchmark.pedantic(every_fovea, rounds=ROUNDS, warmup_rounds=1)


@pytest.mark.parametrize("op", OPS)
def test_opencv_on_the_mosaic(benchmark, op):
    call, mosaic = _opencv(op), _mosaic(op)
    benchmark.group = f"api anchors {op}"
    benchmark.extra_info.update(kind="api-anchor", op=op, anchor="opencv-mosaic", foveas=BATCH)
    benchmark.pedantic(lambda: call(mosaic), rounds=ROUNDS, warmup_rounds=1)


@pytest.mark.parametrize("op", OPS)
def test_memory_floor(benchmark, op):
    """A NumPy copy of what the op moves: its source fovea read, its target written."""
    words = BATCH * (512 if op.startswith("binary") else 128 * 128)
    source, target = np.ones(words, np.uint32), np.empty(words, np.uint32)
    benchmark.group = f"api anchors {op}"
    benchmark.extra_info.update(kind="api-anchor", op=op, anchor="floor", foveas=BATCH)
    benchmark.pedantic(lambda: np.copyto(target, source), rounds=ROUNDS, warmup_rounds=1)


@pytest.mark.parametrize("op", OPS)
def test_pyclesperanto_on_the_mosaic(benchmark, op):
    cle = _pyclesperanto()
    mosaic = _mosaic(op)
    source, target = cle.push(mosaic), cle.create(mosaic.shape, dtype=mosaic.dtype)
    box = cle.minimum_box if op.startswith("binary") else cle.mean_box

    def round_of_calls():
        for _ in range(LAUNCHES):
            box(source, target, radius_x=1, radius_y=1)
        cle.wait_for_kernel_to_finish()

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # *_box: "use mean() instead"
        benchmark.group = f"api anchors {op}"
        benchmark.extra_info.update(
            kind="api-anchor", op=op, anchor="pyclesperanto-mosaic", foveas=BATCH * LAUNCHES,
            device=cle.get_device().name,
        )  # fmt: skip
        benchmark.pedantic(round_of_calls, rounds=ROUNDS, warmup_rounds=1)


@functools.cache
def _pyclesperanto():
    """pyclesperanto on PoCL, or a skip naming why not.

    Its wheel brings an ICD loader of its own, which does not look in pyopencl's folder for the
    PoCL that pyopencl embeds: for its import (its first platform query) the loader is given a
    vendors folder naming that library beside the ICDs of the folder in use.
    """
    try:
        from importlib.util import find_spec

        found = find_spec("pyclesperanto")
    except ImportError:
        found = None
    if found is None:
        pytest.skip("pyclesperanto is not installed (pip install pyclesperanto): no anchor")
    pocl = sorted((Path(cl.__file__).parent / ".libs").glob("libpocl*.so*"))
    if not pocl:
        pytest.skip("no PoCL library beside pyopencl to give pyclesperanto")
    vendors = Path(tempfile.mkdtemp(prefix="foveacl-cle-icd-"))
    (vendors / "pocl.icd").write_text(f"{pocl[0]}\n")
    earlier = os.environ.get("OCL_ICD_VENDORS")
    if earlier and Path(earlier).is_dir():
        for icd in Path(earlier).glob("*.icd"):
            (vendors / icd.name).write_text(icd.read_text())
    os.environ["OCL_ICD_VENDORS"] = str(vendors)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            import pyclesperanto as cle

            if not cle._backend_available:
                pytest.skip("pyclesperanto found no OpenCL platform")
            names = cle.list_available_devices()
            pthread = [name for name in names if "pthread" in name]
            if not pthread:
                pytest.skip(f"pyclesperanto sees no PoCL CPU device, only {names}")
            cle.select_device(pthread[0])
    finally:
        if earlier is None:
            del os.environ["OCL_ICD_VENDORS"]
        else:
            os.environ["OCL_ICD_VENDORS"] = earlier
    return cle


@functools.cache
def _operands(op: str, count: int, spec: str) -> tuple[BinaryBatch | GrayBatch, ...]:
    device = open_device(spec)
    return _batch(op, count, device), _batch(op, count, device)


def _interleaved(benchmark, runs: dict[str, Callable[[], None]]) -> dict[str, float]:
    """Best seconds of each of ``runs``, all of them in every round, their order alternating: the
    ratios of these are taken under the same load (separate tests, minutes apart on a shared
    machine, gave 0.7x to 1.4x for the same code).  The warm-up round is left out."""
    seconds: dict[str, list[float]] = {name: [] for name in runs}
    order = list(runs.items())

    def every_run():
        for name, run in order:
            start = time.perf_counter()
            run()
            seconds[name].append(time.perf_counter() - start)
        order.reverse()

    benchmark.pedantic(every_run, rounds=ROUNDS, warmup_rounds=1)
    return {f"{name}_seconds": min(times[1:]) for name, times in seconds.items()}


@pytest.mark.parametrize("op", OPS)
def test_one_fovea_call_against_a_bare_enqueue(benchmark, op):
    """The op API's call on device-resident batches with ``out=``, and its anchor: the op's
    kernel, cached, its arguments set once, enqueued bare."""
    device = open_device(FORM_DEVICES[0])
    source, target = _operands(op, 1, FORM_DEVICES[0])
    element = REGISTRY[op]
    kernel = cl.Kernel(device.kernels.program(element.kernel_file), element.kernel)
    kernel.set_args(
        source.buffer, source.buffer, target.buffer, device.unused_flags_buffer, np.float32(0)
    )
    width = device.kernels.work_group_width(kernel)
    queue = device.queue
    call = _API[op]

    def bare():
        for _ in range(CALLS):
            cl.enqueue_nd_range_kernel(queue, kernel, (width,), (width,))
        queue.finish()

    def op_call():
        for _ in range(CALLS):
            call(source, out=target)
        device.finish()

    benchmark.group = f"api call {op}"
    best = _interleaved(benchmark, {"bare": bare, "op": op_call})
    benchmark.extra_info.update(kind="api-calls", op=op, calls=CALLS, **best)


@pytest.mark.parametrize("spec", FORM_DEVICES)
@pytest.mark.parametrize("op", OPS)
def test_forms_at_batch_256(benchmark, op, spec):
    device = open_device(spec)
    source, target = _operands(op, BATCH, spec)
    call = _API[op]

    def out_form():
        for _ in range(LAUNCHES):
            call(source, out=target)
        device.finish()

    def chained():
        x = source
        for _ in range(LAUNCHES):
            x = call(x)
        device.finish()

    benchmark.group = f"api forms {op} {spec}"
    best = _interleaved(benchmark, {"out": out_form, "chained": chained})
    benchmark.extra_info.update(
        kind="api-forms", op=op, device=spec, device_name=device.name, foveas=BATCH * LAUNCHES,
        **best,
    )  # fmt: skip
