"""The whole preprocessing chain per frame, beside the same chain in OpenCV and the memory floor,
in one run.

Chain: frame upload, contrast, edge density, space-variant threshold, tile counts, fovea
placement, fovea DMA.  ``bench/report.py`` turns the times into megapixels per second beside the
FPGA preprocessor's 165 Mpx/s pixel clock.

The memory floor: the chain cannot move fewer bytes than it must, a frame's
:func:`chain_bytes` (the upload's read and write, one read of the frame memory by the fused sweep,
the packed candidates written and read back, the foveas read and written by the DMA), at the
copy bandwidth measured here in the same run (a NumPy copy of the frame's bytes, and a
clEnqueueCopyBuffer of the frame memory: each moves twice the bytes it copies).  Its
``extra_info`` carries the bandwidth and the floor in Mpx/s.
"""

from __future__ import annotations

import cv2
import numpy as np
import pyopencl as cl
import pytest

from foveacl.frontend.frame_memory import DeviceFrame
from foveacl.frontend.placement import place_foveas
from foveacl.frontend.preprocessor import Preprocessor
from foveacl.machine.dimensions import CENTRE_SURROUND, FOVEA
from foveacl.profiling.samples import drifting_cumulus_frames

FRAMES = {"1920x1080": (1920, 1080), "4650x1280": (4650, 1280)}
ROUNDS = 7
COPIES = ("numpy", "opencl")


def frame_of(width: int, height: int) -> np.ndarray:
    frames, _ = drifting_cumulus_frames(1, width, height, seed=1)
    return frames[0]


def opencv_chain(frame: np.ndarray, a: float, g: float) -> list[np.ndarray]:
    """The same arithmetic written with OpenCV and NumPy: what foveacl is measured against."""
    contrast = cv2.filter2D(
        frame, cv2.CV_16S, CENTRE_SURROUND.astype(np.float32), borderType=cv2.BORDER_REPLICATE
    )
    density = cv2.boxFilter(
        cv2.absdiff(contrast, 0), cv2.CV_32F, (7, 7), normalize=False,
        borderType=cv2.BORDER_REPLICATE,
    )  # fmt: skip
    mask = contrast.astype(np.float32) > np.float32(a) * (density / np.float32(49)) + np.float32(g)
    rows, cols = -(-frame.shape[0] // 32), -(-frame.shape[1] // 32)
    padded = np.zeros((rows * 32, cols * 32), np.uint8)
    padded[: frame.shape[0], : frame.shape[1]] = mask
    counts = padded.reshape(rows, 32, cols, 32).sum(axis=(1, 3))
    placement = place_foveas(counts).first(45)
    wide = cv2.copyMakeBorder(frame, 0, 128, 0, 128, cv2.BORDER_REPLICATE)
    return [wide[y : y + 128, x : x + 128].astype(np.float32) for x, y, _, _ in placement.foveas]


def chain_bytes(width: int, height: int, foveas: int) -> int:
    """The bytes a frame's chain must move at least: the upload reads and writes the frame, the
    sweep reads it once, its bit mask is written and copied back, and the DMA reads each fovea's
    pixels and writes them as float32."""
    pixels = width * height
    return 2 * pixels + pixels + 3 * pixels // 8 + foveas * FOVEA * FOVEA * (1 + 4)


@pytest.mark.parametrize("name", FRAMES)
def test_opencv_preprocessing_chain(benchmark, name):
    width, height = FRAMES[name]
    frame = frame_of(width, height)
    benchmark.group = f"preprocessor {name}"
    benchmark.extra_info.update(kind="preproc", chain="opencv", frame=name, pixels=width * height)
    benchmark.pedantic(lambda: opencv_chain(frame, 1.0, 600.0), rounds=ROUNDS, warmup_rounds=1)


@pytest.mark.parametrize("name", FRAMES)
def test_foveacl_preprocessing_chain(benchmark, device, name):
    width, height = FRAMES[name]
    frame = frame_of(width, height)
    preprocessor = Preprocessor(width, height, g=600.0, adapt=False, device=device)

    def chain():
        candidates = preprocessor.run(frame)
        device.finish()  # the foveas are in device memory
        return candidates

    foveas = len(chain().foveas)
    benchmark.group = f"preprocessor {name}"
    benchmark.extra_info.update(
        kind="preproc",
        chain="foveacl",
        frame=name,
        pixels=width * height,
        foveas=foveas,
        bytes_per_pixel=chain_bytes(width, height, foveas) / (width * height),
    )
    benchmark.pedantic(chain, rounds=ROUNDS, warmup_rounds=1)


@pytest.mark.parametrize("copy", COPIES)
@pytest.mark.parametrize("name", FRAMES)
def test_preprocessor_memory_floor(benchmark, device, name, copy):
    """A copy of the frame's bytes (NumPy) or of its frame memory (clEnqueueCopyBuffer)."""
    width, height = FRAMES[name]
    frame = frame_of(width, height)
    if copy == "numpy":
        target = np.empty_like(frame)
        copied = frame.nbytes

        def one_copy():
            np.copyto(target, frame)

    else:
        memory = DeviceFrame.allocate(width, height, device)
        target = cl.Buffer(device.context, cl.mem_flags.READ_WRITE, memory.pitch * memory.rows)
        copied = memory.pitch * memory.rows

        def one_copy():
            cl.enqueue_copy(device.queue, target, memory.buffer)
            device.queue.finish()

    foveas = len(Preprocessor(width, height, g=600.0, adapt=False, device=device).run(frame).foveas)
    benchmark.group = f"preprocessor {name}"
    benchmark.pedantic(one_copy, rounds=ROUNDS * 3, warmup_rounds=1)
    bandwidth = 2 * copied / benchmark.stats.stats.min  # a copy reads and writes its bytes
    per_pixel = chain_bytes(width, height, foveas) / (width * height)
    benchmark.extra_info.update(
        kind="preproc-floor",
        copy=copy,
        frame=name,
        pixels=width * height,
        bytes_per_pixel=per_pixel,
        bytes_per_second=bandwidth,
        floor_mpx_per_second=bandwidth / per_pixel / 1e6,
    )
