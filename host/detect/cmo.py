"""The baseline: the close-minus-open (CMO) morphological filter of Lai, Mejias and Ford.

J. Lai, L. Mejias, J. J. Ford, "Airborne vision-based collision-detection system", Journal of
Field Robotics 28(2), 2011: the frame is filtered by CMO(I) = close(I) - open(I) with 1-D line
structuring elements of ``length`` pixels, once horizontal and once vertical; the pixel-wise
minimum of the two responses keeps small objects (which respond in both directions) and drops
straight edges such as the horizon and cloud boundaries (which respond in one).  Pixels above
``threshold`` form objects (8-connected); each object of at most ``max_area`` pixels is a
detection, the ``max_detections`` strongest per frame.  The published system follows the filter
with hidden-Markov-model temporal filtering; here the baseline shares foveacl's tracker, so the
comparison isolates the detectors.  The whole filter runs in OpenCV on the host CPU.
"""

from __future__ import annotations

import time
from collections import deque

import cv2
import numpy as np

from foveacl.detect.background import BackgroundProbe
from foveacl.detect.detection import Detection
from foveacl.detect.params import CmoParams
from foveacl.errors import InputValueError
from foveacl.frontend.frame_input import check_frame
from foveacl.frontend.motion_rule import background_motion

STAGES = ("cmo", "background")


class CmoDetector:
    """CMO detections in frames of one size.

    Parameters
    ----------
    width, height : int
    params : CmoParams, optional
    """

    def __init__(self, width: int, height: int, params: CmoParams | None = None) -> None:
        self.params = params or CmoParams()
        self.check(self.params)
        self.shape = (height, width)
        self.lines = (
            cv2.getStructuringElement(cv2.MORPH_RECT, (self.params.length, 1)),
            cv2.getStructuringElement(cv2.MORPH_RECT, (1, self.params.length)),
        )
        self.history: deque[tuple[int, np.ndarray]] = deque(
            maxlen=max(self.params.motion_frames, 1)
        )
        self.background = BackgroundProbe(
            width, height, self.params.motion_frames, background_motion
        )
        self.frames_seen = 0
        self.stage_seconds = dict.fromkeys(STAGES, 0.0)

    @staticmethod
    def check(params: CmoParams) -> None:
        """Reject parameters the filter cannot use (InputValueError): an even or short length."""
        if params.length < 3 or params.length % 2 == 0:
            raise InputValueError(
                f"length: expected an odd length of 3 or more, got {params.length}"
            )

    def response(self, frame: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The CMO response (uint8) and, per pixel, whether the object is dark."""
        frame = check_frame(frame)
        if frame.shape != self.shape:
            raise InputValueError(
                f"frame: expected {self.shape[1]}x{self.shape[0]}, got "
                f"{frame.shape[1]}x{frame.shape[0]}"
            )
        darks, brights = [], []
        for line in self.lines:
            darks.append(cv2.morphologyEx(frame, cv2.MORPH_CLOSE, line) - frame)  # close >= I
            brights.append(frame - cv2.morphologyEx(frame, cv2.MORPH_OPEN, line))  # I >= open
        dark = np.minimum(*darks)
        bright = np.minimum(*brights)
        return np.maximum(dark, bright), dark >= bright

    def detect(self, frame: np.ndarray, number: int | None = None) -> list[Detection]:
        """The detections of one frame (``number``: its frame number, default one more than the
        last), with their background's motion since ``motion_frames`` frames back."""
        self.frames_seen = number = self.frames_seen + 1 if number is None else number
        found = self._detect(frame)
        start = time.perf_counter()
        gray = check_frame(frame)
        if self.params.motion_frames:
            found = self.background.measure(
                number, gray, lambda frames_back: self._earlier(number, frames_back), found
            )
            self.history.append((number, gray))
        self.stage_seconds["background"] += time.perf_counter() - start
        return found

    def _earlier(self, number: int, frames_back: int) -> tuple[int, np.ndarray] | None:
        """The kept frame closest to ``frames_back`` frames before ``number``, with its number."""
        earlier = [(n, f) for n, f in self.history if n < number]
        if not earlier:
            return None
        wanted = number - frames_back
        return min(earlier, key=lambda kept: (abs(kept[0] - wanted), -kept[0]))

    def _detect(self, frame: np.ndarray) -> list[Detection]:
        """The close-minus-open detections of one frame, strongest first."""
        start = time.perf_counter()
        response, dark = self.response(frame)
        mask = (response > self.params.threshold).view(np.uint8)
        count, labels, stats, _centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
        found = []
        for label in range(1, count):
            x, y, w, h, area = stats[label]
            if area > self.params.max_area:
                continue
            region = response[y : y + h, x : x + w] * (labels[y : y + h, x : x + w] == label)
            peak = np.unravel_index(np.argmax(region), region.shape)
            strength = float(region[peak])
            sign = -1.0 if dark[y + peak[0], x + peak[1]] else 1.0
            found.append(
                Detection(x + w / 2, y + h / 2, float(w), float(h), sign * strength, strength)
            )
        found.sort(key=lambda d: -d.score)
        self.stage_seconds["cmo"] += time.perf_counter() - start
        return found[: self.params.max_detections]
