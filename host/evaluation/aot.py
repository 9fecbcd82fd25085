"""The Airborne Object Tracking challenge's metrics: EDR, HFAR, AFDR and FPPI, by its own rule.

Source: the benchmark definition of Amazon Prime Air's Airborne Object Tracking challenge
(aicrowd.com/challenges/airborne-object-tracking-challenge, "Benchmarks"; copied in the
airborne-detection starter kit's ``Overview.md``) and its reference code,
``core/metrics/airborne_metrics/{calculate_encounters, match_groundtruth_results,
calculate_airborne_metrics}.py`` (Amazon, 2020), which fixes what the text leaves open.

Matching (see :mod:`foveacl.evaluation.matching`): extended IoU; a report *matches* an object at
eIoU >= 0.2, is *no match* for it below 0.02, "don't care" between.  Every labelled object counts
here, planned aircraft, unplanned aircraft and birds alike.

- **FPPI**, false positives per image: reports that are no match for every object of their frame
  (any class; a frame without objects makes all its reports false), over all frames.
- **HFAR**, false alarms per flight hour: distinct track ids with at least one such false report,
  over the hours flown.  The code takes 2 minutes per flight (its flights are 1200 frames at
  10 Hz); here the hours are each sequence's ``frames / fps``, the same for those flights.
- **AFDR**, average frame-level detection rate: the share of *planned* objects (those with a
  range) within 700 m (``UPPER_BOUND_MAX_DIST``) that some report matches, frame by frame.
  Unplanned objects and planned ones farther away are "don't care".  (The code takes the largest
  range of the valid encounters as the limit; the published definition, kept here, says 700 m.)
- **EDR**, encounter-level detection rate: detected valid encounters over valid encounters.  An
  *encounter* is the run of frames in which one planned object is annotated within 700 m, split
  where more than 3 frames (0.3 s) pass between annotations (``maxGap3``); it is *valid* when it
  has at least 30 annotated frames (3 s, ``minEncLen30``) and comes within 330 m (1.1 x 300 m,
  ``UPPER_BOUND_MIN_DIST``).  It is *detected* when, over a window of the last 30 annotated
  frames (3 s), one track id matches the object in at least half of them (the code's
  ``--use-track-fl-dr``, as its benchmark runs it), and that first happens while the object is
  at 300 m or farther, or less than 30 frames (3 s) after the encounter's first frame.

The challenge's data are 10 Hz, and its code counts frames; here every duration is in seconds and
turned into frames with the sequence's own frame rate (so 3 s is 60 frames at 20 Hz).  No score
threshold and no minimum track length are applied (both 0 in the code's defaults): every result
row is an airborne report.  Reports come as MOTChallenge rows (``x, y`` the top-left corner); the
challenge's own result JSON is not read (its text puts ``x, y`` at the top-left corner, its code
at the centre).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from foveacl.evaluation.groundtruth import GroundTruth
from foveacl.evaluation.matching import AOT_MATCH_IOU, AOT_NO_MATCH_IOU, extended_iou
from foveacl.evaluation.results import COLUMNS


@dataclass(frozen=True)
class AotRule:
    """The challenge's constants (distances in metres, durations in seconds)."""

    max_range: float = 700.0
    """Encounters and AFDR take planned objects up to this range (``UPPER_BOUND_MAX_DIST``)."""
    min_range_upper_bound: float = 330.0
    """A valid encounter comes at least this close (``UPPER_BOUND_MIN_DIST``, 1.1 x 300 m)."""
    detect_before: float = 300.0
    """An encounter counts as detected when its detection happens at this range or farther."""
    window: float = 3.0
    """The sliding window of annotated frames for the track's detection rate (30 frames)."""
    window_rate: float = 0.5
    """The share of the window's frames in which one track must match (``DEFAULT_MIN_FL_DR_``)."""
    fast: float = 3.0
    """...or the detection happens this soon after the encounter starts (30 frames)."""
    max_gap: float = 0.3
    """Annotations further apart than this split an encounter (3 frames)."""
    min_length: float = 3.0
    """A valid encounter has at least this much annotated time (30 frames)."""

    @staticmethod
    def frames(seconds: float, fps: float) -> int:
        """A duration in frames at ``fps`` (at least 1)."""
        return max(1, round(seconds * fps))


@dataclass(frozen=True)
class AotCounts:
    """One sequence's counts behind the AOT metrics; they add up over sequences."""

    frames: int
    hours: float
    false_positives: int
    false_tracks: int
    planned: int
    planned_detected: int
    encounters: int
    encounters_detected: int


def aot_counts(gt: GroundTruth, rows: np.ndarray, rule: AotRule | None = None) -> AotCounts:
    """Count one sequence's AOT outcomes; ``rows`` are MOTChallenge result rows."""
    rule = rule or AotRule()
    rows = np.asarray(rows, dtype=np.float64).reshape(-1, COLUMNS)
    matched = [frozenset()] * len(gt.boxes)  # the track ids matching each annotation
    false_positives, false_tracks = 0, set()
    for frame in range(1, gt.frames + 1):
        boxes = np.flatnonzero(gt.boxes[:, 0] == frame)
        reports = rows[rows[:, 0] == frame]
        if not len(reports):
            continue
        eiou = extended_iou(gt.boxes[boxes, 2:6], reports[:, 2:6])
        false = np.all(eiou < AOT_NO_MATCH_IOU, axis=0)
        false_positives += int(false.sum())
        false_tracks.update(int(track) for track in reports[false, 1])
        for i, box in enumerate(boxes):
            matched[box] = frozenset(int(t) for t in reports[eiou[i] >= AOT_MATCH_IOU, 1])
    planned = np.flatnonzero(gt.range <= rule.max_range)  # NaN (unplanned) compares False
    encounters = [
        _is_detected(gt, segment, matched, rule)
        for segment in _encounters(gt, planned, rule)
        if len(segment) >= rule.frames(rule.min_length, gt.fps)
        and gt.range[segment].min() <= rule.min_range_upper_bound
    ]
    return AotCounts(
        gt.frames, gt.hours, false_positives, len(false_tracks), len(planned),
        sum(bool(matched[i]) for i in planned), len(encounters), sum(encounters),
    )  # fmt: skip


def _encounters(gt: GroundTruth, planned: np.ndarray, rule: AotRule) -> list[np.ndarray]:
    """The annotation indices of every encounter: per object, split at gaps over max_gap."""
    gap = rule.frames(rule.max_gap, gt.fps)
    segments = []
    for obj in np.unique(gt.boxes[planned, 1]):
        mine = planned[gt.boxes[planned, 1] == obj]
        mine = mine[np.argsort(gt.boxes[mine, 0])]
        breaks = np.flatnonzero(np.diff(gt.boxes[mine, 0]) > gap) + 1
        segments.extend(np.split(mine, breaks))
    return segments


def _is_detected(gt: GroundTruth, segment: np.ndarray, matched: list, rule: AotRule) -> bool:
    window = rule.frames(rule.window, gt.fps)
    for last in range(window - 1, len(segment)):
        counts = Counter(t for i in segment[last - window + 1 : last + 1] for t in matched[i])
        if counts and max(counts.values()) / window >= rule.window_rate:
            latency = gt.boxes[segment[last], 0] - gt.boxes[segment[0], 0]
            return bool(
                gt.range[segment[last]] >= rule.detect_before
                or latency < rule.frames(rule.fast, gt.fps)
            )
    return False


def aot_metrics(counts: Iterable[AotCounts]) -> dict[str, float]:
    """EDR, HFAR, AFDR and FPPI over sequences (NaN where there is nothing to divide by)."""
    counts = list(counts)

    def ratio(numerator: str, denominator: str) -> float:
        below = sum(getattr(c, denominator) for c in counts)
        return sum(getattr(c, numerator) for c in counts) / below if below else math.nan

    return {
        "EDR": ratio("encounters_detected", "encounters"),
        "HFAR": ratio("false_tracks", "hours"),
        "AFDR": ratio("planned_detected", "planned"),
        "FPPI": ratio("false_positives", "frames"),
    }
