"""The whole preprocessing chain per frame, beside the same chain in OpenCV, in one run.

Chain: contrast, edge density, space-variant threshold, tile counts, fovea placement, fovea DMA.
``bench/report.py`` turns the times into megapixels per second beside the FPGA preprocessor's
165 Mpx/s pixel clock.
"""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from foveacl.frontend.placement import place_foveas
from foveacl.frontend.preprocessor import Preprocessor
from foveacl.machine.dimensions import CENTRE_SURROUND
from foveacl.profiling.samples import drifting_cumulus_frames

FRAMES = {"1920x1080": (1920, 1080), "4650x1280": (4650, 1280)}
ROUNDS = 7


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

    benchmark.group = f"preprocessor {name}"
    benchmark.extra_info.update(kind="preproc", chain="foveacl", frame=name, pixels=width * height)
    benchmark.pedantic(chain, rounds=ROUNDS, warmup_rounds=1)
