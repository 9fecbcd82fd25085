"""One sequence's evaluation: MOT metrics through motmetrics, encounters, range bins, false alarms.

Every frame's annotations and reports go into a ``motmetrics.MOTAccumulator`` with the distance
``1 - IoU`` of our grown boxes, pairs below :data:`~foveacl.evaluation.matching.MATCH_IOU` not
allowed (motmetrics' own ``iou_matrix`` is not used: it calls ``np.asfarray``, gone in NumPy 2).
motmetrics computes MOTA, MOTP, IDF1 and the rest from the accumulator's events, and those events'
pairs (``MATCH`` and ``SWITCH``) and unpaired reports (``FP``) are what everything else counts:

- **detection rate per range bin**: annotated boxes (frames where the object is visible) that a
  report is paired with, over all annotated boxes, in bins of :attr:`Rule.range_bin` metres;
- **first detection** of an encounter (an object with a known range): the first frame at which
  one track has been paired with the object for :attr:`Rule.confirm_frames` consecutive frames
  (1: the first paired frame), and the object's range and time to collision there;
- **false alarms**: reports paired with no object, per frame and per hour of the sequence;
- **false tracks**: track ids never paired with any object;
- **time to collision**: where a report paired with an object carries the track's estimate (see
  :data:`~foveacl.evaluation.results.TTC_COLUMN`) and the object is within
  :attr:`Rule.ttc_ranges`, the estimate's error relative to the true time to collision; paired
  reports there without an estimate are counted apart.

Objects not to be counted (ground truth's ``consider`` 0: distractors) take no part: a report on
one of them and on no counted object is left out before anything is counted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import motmetrics as mm
import numpy as np

from foveacl.evaluation.aot import AotCounts, AotRule, aot_counts
from foveacl.evaluation.groundtruth import GroundTruth
from foveacl.evaluation.matching import MATCH_IOU, grown_iou
from foveacl.evaluation.results import COLUMNS, TTC_COLUMN


@dataclass(frozen=True)
class Rule:
    """How our metrics are taken.

    Attributes
    ----------
    range_bin : float
        Width in metres of the detection-rate bins (bins start at multiples of it).
    confirm_frames : int
        Consecutive frames one track must be paired with an object for its first detection.
    aot : AotRule
        The constants of the AOT metrics.
    ttc_ranges : tuple of float
        The ranges (m, inclusive) within which time-to-collision estimates are scored: the
        issue's 500 to 1,000 m, where an avoidance manoeuvre is decided.
    """

    range_bin: float = 500.0
    confirm_frames: int = 1
    ttc_ranges: tuple[float, float] = (500.0, 1000.0)
    aot: AotRule = field(default_factory=AotRule)


@dataclass(frozen=True)
class Encounter:
    """The first detection of one object with a known range.

    ``first_frame`` is None, and the ranges and times NaN, when it was never detected.
    """

    sequence: str
    object: str
    visible_from: float
    closest: float
    first_frame: int | None
    first_range: float
    first_ttc: float

    @property
    def detected(self) -> bool:
        return self.first_frame is not None


@dataclass(frozen=True)
class SequenceEvaluation:
    """Everything one sequence contributes to the tables; counts add up over sequences.

    ``events`` is the motmetrics event table (a pandas DataFrame) for ``compute_many``;
    ``range_bins`` maps a bin's lower edge (m) to (paired boxes, annotated boxes);
    ``ttc_errors`` holds the relative errors of the time-to-collision estimates paired within
    :attr:`Rule.ttc_ranges`, ``ttc_missing`` the paired reports there without one;
    ``conditions`` the sequence's (:attr:`GroundTruth.conditions`).
    """

    name: str
    frames: int
    hours: float
    events: object
    objects: int
    reports: int
    false_alarms: int
    tracks: int
    false_tracks: int
    range_bins: dict[float, tuple[int, int]]
    encounters: tuple[Encounter, ...]
    aot: AotCounts
    ttc_errors: tuple[float, ...] = ()
    ttc_missing: int = 0
    conditions: dict[str, str] = field(default_factory=dict)


def _by_frame(rows: np.ndarray, frames: int) -> list[np.ndarray]:
    """Rows split by their frame number (column 0), frame 1 first."""
    rows = rows[np.argsort(rows[:, 0], kind="stable")]
    edges = np.searchsorted(rows[:, 0], np.arange(1, frames + 2))
    return [rows[edges[k] : edges[k + 1]] for k in range(frames)]


def evaluate_sequence(
    gt: GroundTruth, rows: np.ndarray, rule: Rule | None = None
) -> SequenceEvaluation:
    """Evaluate MOTChallenge result ``rows`` (``(N, 10)``) against one sequence's ground truth.

    Boxes of zero area are no labels here (the AOT metrics keep them, as objects no report
    matches).
    """
    rule = rule or Rule()
    rows = np.asarray(rows, dtype=np.float64).reshape(-1, COLUMNS)
    aot = aot_counts(gt, rows, rule.aot)
    gt = gt.labelled()
    rows = _without_ignored(gt, rows)
    accumulator = mm.MOTAccumulator(auto_id=False)
    for frame, (truth, reports) in enumerate(
        zip(_by_frame(gt.boxes, gt.frames), _by_frame(rows, gt.frames), strict=True), start=1
    ):
        overlap = grown_iou(truth[:, 2:6], reports[:, 2:6])
        distance = np.where(overlap >= MATCH_IOU, 1.0 - overlap, np.nan)
        accumulator.update(
            truth[:, 1].astype(int).tolist(), reports[:, 1].astype(int).tolist(), distance,
            frameid=frame,
        )  # fmt: skip
    events = accumulator.mot_events
    pairs = events[events["Type"].isin(["MATCH", "SWITCH"])]
    annotation = {(int(f), int(o)): i for i, (f, o) in enumerate(gt.boxes[:, :2])}
    paired = {  # annotation index -> the track paired with it
        annotation[int(frame), int(obj)]: int(track)
        for frame, obj, track in zip(
            pairs.index.get_level_values("FrameId"), pairs["OId"], pairs["HId"], strict=True
        )
    }
    tracks = {int(track) for track in rows[:, 1]}
    ttc_errors, ttc_missing = _ttc_errors(gt, rows, pairs, annotation, rule.ttc_ranges)
    bins: dict[float, list[int]] = {}
    for index in np.flatnonzero(np.isfinite(gt.range)):
        counts = bins.setdefault(math.floor(gt.range[index] / rule.range_bin) * rule.range_bin,
                                 [0, 0])  # fmt: skip
        counts[0] += index in paired
        counts[1] += 1
    return SequenceEvaluation(
        gt.name, gt.frames, gt.hours, accumulator.events, len(gt.boxes), len(rows),
        int((events["Type"] == "FP").sum()), len(tracks), len(tracks - set(paired.values())),
        {edge: (hits, total) for edge, (hits, total) in sorted(bins.items())},
        _encounters(gt, paired, rule.confirm_frames), aot, ttc_errors, ttc_missing,
        dict(gt.conditions),
    )  # fmt: skip


def _ttc_errors(
    gt: GroundTruth,
    rows: np.ndarray,
    pairs: object,
    annotation: dict[tuple[int, int], int],
    ranges: tuple[float, float],
) -> tuple[tuple[float, ...], int]:
    """Relative errors of the paired reports' time-to-collision estimates where the object's
    range is within ``ranges``, and the count of those paired reports without an estimate."""
    estimate = {(int(r[0]), int(r[1])): float(r[TTC_COLUMN]) for r in rows}
    errors, missing = [], 0
    for frame, obj, track in zip(
        pairs.index.get_level_values("FrameId"), pairs["OId"], pairs["HId"], strict=True
    ):
        index = annotation[int(frame), int(obj)]
        truth = float(gt.time_to_collision[index])
        if not (ranges[0] <= gt.range[index] <= ranges[1]) or not truth > 0:
            continue
        guess = estimate.get((int(frame), int(track)), -1.0)
        if guess > 0:
            errors.append((guess - truth) / truth)
        else:
            missing += 1
    return tuple(errors), missing


def _without_ignored(gt: GroundTruth, rows: np.ndarray) -> np.ndarray:
    """The result rows less those on an object not to be counted (a distractor) and on none that
    is: such a report is neither a detection nor a false alarm."""
    if not len(gt.ignored) or not len(rows):
        return rows
    keep = np.ones(len(rows), bool)
    for frame in np.unique(gt.ignored[:, 0]):
        mine = np.flatnonzero(rows[:, 0] == frame)
        if not len(mine):
            continue
        on_ignored = grown_iou(gt.ignored[gt.ignored[:, 0] == frame, 1:5], rows[mine, 2:6])
        on_counted = grown_iou(gt.boxes[gt.boxes[:, 0] == frame, 2:6], rows[mine, 2:6])
        keep[mine] = ~(
            (on_ignored >= MATCH_IOU).any(axis=0) & ~(on_counted >= MATCH_IOU).any(axis=0)
        )
    return rows[keep]


def _encounters(gt: GroundTruth, paired: dict[int, int], confirm: int) -> tuple[Encounter, ...]:
    """First detection of every object with a known range; ``paired``: annotation -> track."""
    encounters = []
    for obj, name in enumerate(gt.objects):
        mine = np.flatnonzero((gt.boxes[:, 1] == obj) & np.isfinite(gt.range))
        if not len(mine):
            continue
        mine = mine[np.argsort(gt.boxes[mine, 0])]
        first = _first_confirmed(gt, mine, paired, confirm)
        found = first is not None
        encounters.append(
            Encounter(
                sequence=gt.name,
                object=name,
                visible_from=float(gt.range[mine[0]]),
                closest=float(gt.range[mine].min()),
                first_frame=int(gt.boxes[first, 0]) if found else None,
                first_range=float(gt.range[first]) if found else math.nan,
                first_ttc=float(gt.time_to_collision[first]) if found else math.nan,
            )
        )
    return tuple(encounters)


def _first_confirmed(
    gt: GroundTruth, mine: np.ndarray, paired: dict[int, int], confirm: int
) -> int | None:
    """The annotation (of ``mine``, in frame order) at which one track has been paired with the
    object for ``confirm`` consecutive frames, or None."""
    run, previous = 0, None  # previous: (frame, track) of the last paired annotation
    for index in mine:
        frame, track = int(gt.boxes[index, 0]), paired.get(index)
        if track is None:
            run, previous = 0, None
            continue
        run = run + 1 if previous == (frame - 1, track) else 1
        previous = (frame, track)
        if run >= confirm:
            return int(index)
    return None
