"""The background of each detection: how it moved since an earlier frame, for either detector.

Per frame, :class:`BackgroundProbe` first measures the camera's own motion since the previous
frame (:class:`~foveacl.frontend.ego_motion.EgoMotion`, a grid of motion probes), then matches
the background of each detection against the frame ``frames_back`` earlier, searched about the
camera's displacement since then.  The foveacl detector probes on the device, from the frame
memory's earlier frames (:func:`foveacl.frontend.motion_probe.motion_probe`), the CMO baseline on
its host frames (:func:`foveacl.frontend.motion_rule.background_motion`); both by the same rule,
so the tracker's use of it (:mod:`foveacl.track.relative_motion`) is fair to both.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from foveacl.detect.detection import BackgroundMotion, Detection, exclusion_radius
from foveacl.frontend.ego_motion import EgoMotion, texture_of

Probe = Callable[[Any, Any, np.ndarray, tuple[int, int]], np.ndarray]
"""``probe(now, before, probes, prior)``: the motion probe on two frames of a detector's kind
(device frames or host arrays); rows (dx, dy, best, mean)."""

Earlier = Callable[[int], "tuple[int, Any] | None"]
"""``earlier(k)``: the kept frame closest to ``k`` frames back, with its number; or None."""


class BackgroundProbe:
    """The camera's motion, and the motion of each detection's background, frame after frame.

    Parameters
    ----------
    width, height : int
        Frame size.
    frames_back : int
        How many frames back each detection's background is matched.
    probe : callable
        The motion probe (:data:`Probe`).
    """

    def __init__(self, width: int, height: int, frames_back: int, probe: Probe) -> None:
        self.ego = EgoMotion(width, height)
        self.frames_back = frames_back
        self.probe = probe

    def measure(
        self, number: int, now: Any, earlier: Earlier, detections: list[Detection]
    ) -> list[Detection]:
        """The detections of frame ``number`` (``now``) with their backgrounds' motion."""
        previous = earlier(1)
        if previous is not None:
            then, frame = previous
            apart = number - then
            grid = self.probe(now, frame, self.ego.probes, self.ego.prior(apart))
            self.ego.update(number, grid, apart)
        back = earlier(self.frames_back)
        if back is None or not detections:
            return detections
        then, before = back
        motions = self.probe(now, before, probes_of(detections), self.ego.between(then, number))
        camera = np.array(self.ego.displacement(then, number)) / (number - then)
        surroundings = self.ego.surroundings([(d.x, d.y) for d in detections])
        return with_background(detections, motions, number - then, camera, surroundings)


def probes_of(detections: list[Detection]) -> np.ndarray:
    """The motion probes (x, y, exclusion radius) of detections, float32 (P, 3)."""
    return np.array([(d.x, d.y, exclusion_radius(d)) for d in detections], np.float32).reshape(
        -1, 3
    )


def with_background(
    detections: list[Detection],
    motions: np.ndarray,
    frames_apart: int,
    camera: np.ndarray,
    surroundings: np.ndarray,
) -> list[Detection]:
    """The detections with their background's motion per frame, from the probes' results, the
    camera's displacement per frame over the same frames and each one's surroundings."""
    textures = texture_of(motions)
    rates = motions[:, :2] / frames_apart
    motions_of = [
        BackgroundMotion(float(dx), float(dy), float(texture), *map(float, camera), float(around))
        for (dx, dy), texture, around in zip(rates, textures, surroundings, strict=True)
    ]
    return [
        dataclasses.replace(detection, background=motion)
        for detection, motion in zip(detections, motions_of, strict=True)
    ]
