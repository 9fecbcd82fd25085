"""What each stage of foveacl's detector kept of one frame: :class:`StageRecord`.

:class:`~foveacl.detect.fovea.FoveaDetector` fills one per frame when asked to
(``record_stages``), for :mod:`foveacl.evaluation.funnel`, which tells at which stage an intruder
is lost: never a preprocessor candidate, outside every fovea, not an object of the fovea program,
rejected by the cloud-edge and contrast tests, or merged away.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from foveacl.detect.detection import Detection


@dataclass(frozen=True)
class StageRecord:
    """One frame through the detector's steps (numbered as in :mod:`foveacl.detect.fovea`).

    Attributes
    ----------
    g : float
        Step 1: the global constant the frame was thresholded with.
    candidates : numpy.ndarray of bool, (H, W)
        Step 1: the preprocessor's candidate pixels.
    foveas : numpy.ndarray of int, (K, 4)
        Step 1: x, y, width, height of the foveas cut out, frame pixels.
    probes : numpy.ndarray of float32, (P, 3)
        Step 3: x, y of every object of the fovea program that fits ``max_area`` and
        ``max_length`` (its centroid, frame pixels), and its ring's radius.
    ring_deviation, contrast : numpy.ndarray of float32, (P,)
        Step 4: each object's ring standard deviation and its contrast, gray levels.
    accepted : numpy.ndarray of bool, (P,)
        Step 4: the objects that passed the cloud-edge and contrast tests.
    detections : list of Detection
        Step 5: the frame's detections, merged (before the background's motion, step 6).
    """

    g: float
    candidates: np.ndarray
    foveas: np.ndarray
    probes: np.ndarray
    ring_deviation: np.ndarray
    contrast: np.ndarray
    accepted: np.ndarray
    detections: list[Detection]
