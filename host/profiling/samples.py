"""Built-in sample foveas: deterministic sky scenes with small dark targets, for demos and tests.

Each gray fovea is a sky gradient with soft, drifting cumulus blobs (some with hard edges), sensor
noise and a few small dark "aircraft" of 2 to 6 pixels; the binary foveas are the candidate masks a
detector would make of them (dark residue over the local mean), plus a sparse marker.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from foveacl.errors import InputValueError
from foveacl.runtime.checks import FOVEA


@dataclass(frozen=True)
class SampleFoveas:
    """A batch of sample foveas, all of shape (N, 128, 128).

    Attributes
    ----------
    gray : numpy.ndarray, float32
        Integer-valued sky pixels (0..255), as uint8 camera data converted to float.
    gray_other : numpy.ndarray, float32
        A second gray operand (the batch rotated by one fovea and mirrored).
    binary : numpy.ndarray, bool
        Candidate masks: pixels darker than their 9x9 local mean by more than 6 grey levels.
    binary_other : numpy.ndarray, bool
        A second binary operand (random blobs).
    marker : numpy.ndarray, bool
        Sparse seeds for reconstruction.
    """

    gray: np.ndarray
    gray_other: np.ndarray
    binary: np.ndarray
    binary_other: np.ndarray
    marker: np.ndarray


def sky_fovea(rng: np.random.Generator) -> np.ndarray:
    """One 128x128 uint8 sky fovea with clouds and one to three small dark targets."""
    rows = np.linspace(0.0, 1.0, FOVEA, dtype=np.float32)[:, None]
    sky = 150.0 + 60.0 * rows + rng.uniform(-15, 15) * np.linspace(-1, 1, FOVEA)[None, :]
    clouds = cv2.GaussianBlur(rng.random((FOVEA, FOVEA)).astype(np.float32), (0, 0), 9.0)
    clouds = (clouds - clouds.mean()) / (clouds.std() + 1e-6)
    cover = np.clip(clouds - rng.uniform(-0.5, 1.0), 0.0, None)
    if rng.random() < 0.5:  # a hard cumulus edge
        cover = np.where(cover > 0.3, 1.0, cover)
    image = sky + 50.0 * cover
    for _ in range(rng.integers(1, 4)):
        size = int(rng.integers(2, 7))
        y, x = rng.integers(4, FOVEA - 4 - size, size=2)
        image[y : y + size, x : x + size // 2 + 1] -= rng.uniform(25, 60)
    image += rng.normal(0.0, 2.0, image.shape)
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def sample_foveas(count: int = 256, seed: int = 0) -> SampleFoveas:
    """Make ``count`` sample foveas, the same for the same ``seed``.

    Parameters
    ----------
    count : int
        Foveas in the batch, at least 1.
    seed : int
        Seed of the random scene generator.
    """
    if count < 1:
        raise InputValueError(f"count: expected at least one fovea, got {count}")
    rng = np.random.default_rng(seed)
    gray_u8 = np.stack([sky_fovea(rng) for _ in range(count)])
    gray = gray_u8.astype(np.float32)
    local_mean = np.stack([cv2.blur(g, (9, 9)) for g in gray])
    binary = gray < local_mean - 6.0
    blobs = np.stack(
        [cv2.GaussianBlur(rng.random((FOVEA, FOVEA)), (0, 0), 3.0) for _ in range(count)]
    )
    binary_other = blobs > np.median(blobs)
    marker = rng.random(gray.shape) > 0.999
    return SampleFoveas(
        gray=gray,
        gray_other=np.ascontiguousarray(np.roll(gray, 1, axis=0)[:, :, ::-1]),
        binary=binary,
        binary_other=binary_other,
        marker=marker,
    )


def drifting_cumulus_frames(
    frames: int, width: int = 640, height: int = 480, seed: int = 0
) -> tuple[list[np.ndarray], list[tuple[int, int]]]:
    """Frames of a drifting, hard-edged cumulus sky with one small dark target crossing it.

    Cheap, deterministic input for the preprocessor's tests and benchmarks (the global adaptation
    over a few frames, the chain's speed); not a model of a real sky or an aircraft: that is the
    encounter simulator's job (:mod:`foveacl.sim`).  Returns the uint8 frames and the target's
    centre (x, y) in each.
    """
    rng = np.random.default_rng(seed)
    field_w = width + 4 * frames
    rows = np.linspace(0.0, 1.0, height, dtype=np.float32)[:, None]
    clouds = cv2.GaussianBlur(rng.random((height, field_w)).astype(np.float32), (0, 0), 14.0)
    clouds = (clouds - clouds.mean()) / clouds.std()
    cover = np.where(clouds > 0.4, 1.0, np.clip(clouds, 0.0, None))
    sequence, centres = [], []
    for k in range(frames):
        sky = 150.0 + 60.0 * rows + 50.0 * cover[:, 4 * k : 4 * k + width]
        x, y = int(width * 0.2 + 6 * k), int(height * 0.4 + 2 * k)
        sky[y - 2 : y + 2, x - 3 : x + 3] -= 45.0
        sky = sky + rng.normal(0.0, 2.0, sky.shape)
        sequence.append(np.clip(np.rint(sky), 0, 255).astype(np.uint8))
        centres.append((x, y))
    return sequence, centres
