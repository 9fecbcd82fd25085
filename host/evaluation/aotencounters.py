"""The AOT metrics' encounters: which annotations make one, which are valid, which are detected.

Matched to the challenge's code (starter kit, ``core/metrics/airborne_metrics/``):
``calculate_encounters.py`` (``augment_with_encounters``, ``exclude_encounters_from_evaluation``)
for the encounters, and ``calculate_airborne_metrics.py``
(``compute_moving_frame_level_detection_rate_per_encounter`` with ``use_track_fl_dr``,
``augment_with_moving_most_common_track_id_count_per_encounter``,
``augment_with_detection_info``, ``_augment_with_is_encounter_detected_before_range``,
``get_encounter_frame_level_info``) for their detection and horizon class.  The rules are stated
in :mod:`foveacl.evaluation.aot`.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

import numpy as np

from foveacl.evaluation.aotrule import HORIZON_CLASSES, UNLABELLED, AotRule
from foveacl.evaluation.truth import GroundTruth


def frame_numbers(gt: GroundTruth, annotations: np.ndarray) -> np.ndarray:
    """The recording's frame number (``blob.frame``) of each annotation."""
    return gt.frame_numbers[gt.boxes[annotations, 0].astype(int) - 1]


def encounters(gt: GroundTruth, rule: AotRule) -> list[np.ndarray]:
    """The annotation indices of every encounter, each in its frame order.

    The planned annotations within ``max_range``, ordered by object name and then by image, run
    into one encounter until ``blob.frame`` goes back or jumps by more than ``max_gap``; under the
    published rules also until the object changes.
    """
    near = np.flatnonzero(gt.range <= rule.max_range)  # NaN (unplanned) compares False
    if not len(near):
        return []
    near = near[np.lexsort((gt.boxes[near, 0], gt.boxes[near, 1]))]
    step = np.diff(frame_numbers(gt, near))
    breaks = (step < 0) | (step > rule.frames(rule.max_gap, gt.fps))
    if not rule.official:
        breaks |= np.diff(gt.boxes[near, 1]) != 0
    return np.split(near, np.flatnonzero(breaks) + 1)


def is_valid(gt: GroundTruth, encounter: np.ndarray, rule: AotRule) -> bool:
    """Long enough (``min_length`` of annotations) and close enough (``min_range_upper_bound``)."""
    return bool(
        len(encounter) >= rule.frames(rule.min_length, gt.fps)
        and gt.range[encounter].min() <= rule.min_range_upper_bound
    )


def is_detected(
    gt: GroundTruth, encounter: np.ndarray, matched: Sequence[Sequence[int]], rule: AotRule
) -> bool:
    """Whether one track matches the object in ``window_rate`` of a window of the encounter's
    frames, first at ``detect_before`` or farther, or within ``fast`` of its first frame.

    ``matched[i]`` holds the track id of every report that matches annotation ``i`` (a track
    twice when two of its reports do).  The window slides over the encounter's distinct frame
    numbers; the frame where it first holds is the first one (by image) of those where it does.
    """
    numbers = frame_numbers(gt, encounter)
    starts = np.flatnonzero(np.r_[True, np.diff(numbers) != 0])  # one group per frame number
    groups = np.split(encounter, starts[1:])
    window = rule.frames(rule.window, gt.fps)
    reached = [
        g for g in range(window - 1, len(groups))
        if _best_share(groups[g - window + 1 : g + 1], matched, window, rule) >= rule.window_rate
    ]  # fmt: skip
    if not reached:
        return False
    candidates = np.concatenate([groups[g] for g in reached])
    first = candidates[np.argmin(gt.boxes[candidates, 0])]
    latency = frame_numbers(gt, np.array([first]))[0] - numbers.min()
    return bool(gt.range[first] >= rule.detect_before or latency < rule.frames(rule.fast, gt.fps))


def _best_share(
    groups: Sequence[np.ndarray], matched: Sequence[Sequence[int]], window: int, rule: AotRule
) -> float:
    """The most matches of one track over the window's frames, as a share of the window."""
    counts = Counter(track for group in groups for i in group for track in matched[i])
    if rule.official:
        counts.pop(-1, None)  # the code's mark for "no matching report"
    return max(counts.values(), default=0) / window


def horizon_class(gt: GroundTruth, encounter: np.ndarray) -> str:
    """``below``, ``mixed`` or ``above`` by the mean ``is_above_horizon`` of the encounter's
    boxes that have one; ``unlabelled`` when none has."""
    labels = gt.horizon[encounter]
    labels = labels[~np.isnan(labels)]
    if not len(labels):
        return UNLABELLED
    mean = float(labels.mean())
    below, mixed, above = HORIZON_CLASSES
    return below if mean == -1 else above if mean == 1 else mixed
