"""The background of each detection: how it moved since an earlier frame, for either detector.

The foveacl detector measures it on the device from the frame memory's earlier frames
(:func:`foveacl.detect.background_motion.motion_probe`), the CMO baseline on its host frames
(:func:`foveacl.detect.motion.background_motion`); both by the same rule, so the tracker's use of
it (:mod:`foveacl.track.tracker`) is fair to both.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from foveacl.detect.detection import BackgroundMotion, Detection, exclusion_radius


def probes_of(detections: list[Detection]) -> np.ndarray:
    """The motion probes (x, y, exclusion radius) of detections, float32 (P, 3)."""
    return np.array([(d.x, d.y, exclusion_radius(d)) for d in detections], np.float32).reshape(
        -1, 3
    )


NOISE_FLOOR = 1.0
"""Gray levels a pixel below which the best match's difference counts as this much (8-bit
quantisation): the texture of a perfect match stays finite."""


def texture(best: float, mean: float) -> float:
    """How much better the best shift matches the background than shifts do on average, in units
    of what is left at the best (noise, JPEG, the scene's change): about 0.5 on flat sky, 1 to
    5 on clouds and terrain."""
    return float(mean - best) / max(float(best), NOISE_FLOOR)


def with_background(
    detections: list[Detection], motions: np.ndarray, frames_apart: int
) -> list[Detection]:
    """The detections with their background's motion: per frame, from the probes' results."""
    return [
        dataclasses.replace(
            detection,
            background=BackgroundMotion(
                float(dx) / frames_apart, float(dy) / frames_apart, texture(best, mean)
            ),
        )
        for detection, (dx, dy, best, mean) in zip(detections, motions, strict=True)
    ]
