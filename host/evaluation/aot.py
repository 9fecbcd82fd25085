"""The Airborne Object Tracking challenge's metrics: EDR, HFAR, AFDR and FPPI, by its own rules.

Sources.  The benchmark's definition is the text of the challenge's page (aicrowd.com,
*Airborne Object Tracking Challenge*, "Benchmarks"); the starter kit (Amazon Prime Air and
AIcrowd, 2021) holds the dataset's description (``docs/DATASET.md``), the results format
(``core/metrics/README.md``) and the metric code that scores submissions,
``core/metrics/airborne_metrics/`` (Amazon, 2020): ``match_groundtruth_results.py`` (reports
against annotations), ``calculate_encounters.py`` (encounters) and
``calculate_airborne_metrics.py`` (the metrics), driven by ``core/metrics/run_airborne_metrics.py``
(which runs the last with ``--use-track-fl-dr`` and holds the ranking budget).  This module is
written from them, not copied; each step names the function it matches.

Matching (:func:`~foveacl.evaluation.matching.extended_iou`): a report *matches* an object at
eIoU >= 0.2, is *no match* for it below 0.02, "don't care" between; every labelled object counts,
planned aircraft, unplanned aircraft and birds alike (``compute_groundtruth_detections_matches``).
Reports are first thinned, as the code does: a score below ``min_score`` out
(``threshold_results_based_on_score``), then those fewer than ``min_track_length`` frames into
their track (``augment_with_track_len``, ``threshold_results_based_on_track_id_len``); both are 0,
nothing left out, by default.

- **FPPI**, false positives per image: reports that are no match for every object of their image
  (an image without objects makes all its reports false), over all images of the ground truth
  (``compute_false_positives_per_image``).
- **HFAR**, false alarms per flight hour: distinct track ids of a flight with at least one such
  false report, over the hours flown (``compute_false_alarms_per_hour``).
- **AFDR**, average frame-level detection rate: the share of annotations of *planned* objects
  (those with a range) within a range limit that some report matches
  (``compute_probability_of_detection_of_planned_intruders``).
- **EDR**, encounter-level detection rate: detected valid encounters over valid encounters.  An
  *encounter* is a run of annotations of planned objects within 700 m (``DEFAULT_MAX_RANGE_M``),
  ordered by object name and image, that ends where ``blob.frame`` goes back or jumps by more than
  3 frames (``augment_with_encounters``); it is *valid* with at least 30 annotations
  (``DEFAULT_MIN_LENGTH_``) and when it comes within 330 m (1.1 x 300 m,
  ``exclude_encounters_from_evaluation``).  It is *detected* when, over a window of its last 30
  annotated frames, one track id matches the object in at least half of them, and that first
  happens while the object is at 300 m or farther, or less than 30 frames after the encounter's
  first frame (see :mod:`~foveacl.evaluation.aotencounters`).  Its horizon class (below, mixed,
  above) is the mean ``is_above_horizon`` of its annotations: -1, between, 1.

The two rule sets (:class:`~foveacl.evaluation.aotrule.AotRule`, ``rules=``) differ where the
text and the code do:

======================  ==========================================  ============================
                        ``published`` (the text; the default)       ``official`` (the code)
======================  ==========================================  ============================
durations               seconds, at the sequence's frame rate       frames (30, 3), as at 10 Hz
HFAR's hours            the sequence's frames / fps                 2 minutes per flight
AFDR's range limit      700 m                                       the largest range of any
                                                                    valid encounter's annotation
a change of object      ends an encounter                           does not (back-to-back
                                                                    objects make one encounter)
EDR's encounters        all valid ones                              those with a horizon label
                                                                    (its ``All`` class); 0, not
                                                                    NaN, without any
======================  ==========================================  ============================

Both take gaps and latencies from ``blob.frame``.  The challenge ranks the detection-tracking
benchmark by EDR among submissions with HFAR <= 0.5 and the detection-only benchmark by AFDR among
those with FPPI <= 0.0005 (``MAX_FAR_TO_BE_RANKED``, ``MAX_FPPI_TO_BE_RANKED``):
:func:`aot_summary` says whether a result is within them.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from foveacl.evaluation.aotencounters import (
    encounters,
    horizon_class,
    is_detected,
    is_valid,
)
from foveacl.evaluation.aotrule import HORIZON_CLASSES, UNLABELLED, AotCounts, AotRule
from foveacl.evaluation.matching import AOT_MATCH_IOU, AOT_NO_MATCH_IOU, extended_iou
from foveacl.evaluation.results import COLUMNS
from foveacl.evaluation.truth import GroundTruth

__all__ = ["AotCounts", "AotRule", "aot_counts", "aot_metrics", "aot_summary"]

MAX_HFAR_TO_BE_RANKED = 0.5
"""The detection-tracking benchmark ranks EDR among results with HFAR up to this."""
MAX_FPPI_TO_BE_RANKED = 0.0005
"""The detection-only benchmark ranks AFDR among results with FPPI up to this."""


def aot_counts(gt: GroundTruth, rows: np.ndarray, rule: AotRule | None = None) -> AotCounts:
    """Count one sequence's AOT outcomes; ``rows`` are MOTChallenge result rows."""
    rule = rule or AotRule()
    rows = _thinned(gt, np.asarray(rows, dtype=np.float64).reshape(-1, COLUMNS), rule)
    matched, false_positives, false_tracks = _match(gt, rows)
    valid = [e for e in encounters(gt, rule) if is_valid(gt, e, rule)]
    planned = np.flatnonzero(np.isfinite(gt.range))
    limit = rule.max_range
    if rule.official:
        limit = max((gt.range[e].max() for e in valid), default=math.nan)
    return AotCounts(
        rule.official, gt.frames, rule.hours(gt), false_positives, false_tracks,
        gt.range[planned], np.array([bool(matched[i]) for i in planned], dtype=bool),
        float(limit), tuple(horizon_class(gt, e) for e in valid),
        tuple(is_detected(gt, e, matched, rule) for e in valid),
    )  # fmt: skip


def _thinned(gt: GroundTruth, rows: np.ndarray, rule: AotRule) -> np.ndarray:
    """The rows the metrics take: by score, then by how far into its track each is."""
    if rule.min_score > 0:
        rows = rows[rows[:, 6] >= rule.min_score]
    if rule.min_track_length > 0 and len(rows):
        numbers = gt.frame_numbers[rows[:, 0].astype(int) - 1]
        tracks, first = np.unique(rows[:, 1], return_inverse=True)
        start = np.full(len(tracks), np.iinfo(np.int64).max)
        np.minimum.at(start, first, numbers)
        rows = rows[1 + numbers - start[first] >= rule.min_track_length]
    return rows


def _match(gt: GroundTruth, rows: np.ndarray) -> tuple[list[tuple[int, ...]], int, int]:
    """Per annotation the track ids of the reports matching it; false reports; false tracks."""
    matched: list[tuple[int, ...]] = [()] * len(gt.boxes)
    false_positives, false_tracks = 0, set()
    for frame in np.unique(rows[:, 0]):
        boxes = np.flatnonzero(gt.boxes[:, 0] == frame)
        reports = rows[rows[:, 0] == frame]
        eiou = extended_iou(gt.boxes[boxes, 2:6], reports[:, 2:6])
        false = np.all(eiou < AOT_NO_MATCH_IOU, axis=0)
        false_positives += int(false.sum())
        false_tracks.update(int(track) for track in reports[false, 1])
        for i, box in enumerate(boxes):
            matched[box] = tuple(int(t) for t in reports[eiou[i] >= AOT_MATCH_IOU, 1])
    return matched, false_positives, len(false_tracks)


def _ratio(numerator: float, denominator: float, empty: float = math.nan) -> float:
    return numerator / denominator if denominator else empty


def _encounter_rates(counts: Sequence[AotCounts]) -> dict[str, dict[str, float]]:
    """Per horizon class and for all (``all``): encounters, detected, EDR."""
    official = any(c.official for c in counts)
    pairs = [(h, hit) for c in counts for h, hit in zip(c.horizons, c.hits, strict=True)]
    rates = {}
    for name in (*HORIZON_CLASSES, "all"):
        chosen = [hit for h, hit in pairs if h == name or (name == "all" and h != UNLABELLED)]
        if name == "all" and not official:
            chosen = [hit for _h, hit in pairs]
        rates[name] = {
            "encounters": len(chosen),
            "detected": sum(chosen),
            "EDR": _ratio(sum(chosen), len(chosen), 0.0 if official else math.nan),
        }
    return rates


def _planned(counts: Sequence[AotCounts]) -> tuple[float, int, int]:
    """AFDR's range limit, and the planned annotations within it and those matched."""
    limits = [c.range_limit for c in counts if not math.isnan(c.range_limit)]
    limit = max(limits, default=math.nan)
    within = [c.within(limit) for c in counts]
    total = sum(int(w.sum()) for w in within)
    return (
        limit,
        total,
        sum(int(c.planned_hits[w].sum()) for c, w in zip(counts, within, strict=True)),
    )


def aot_metrics(counts: Iterable[AotCounts]) -> dict[str, float]:
    """EDR, HFAR, AFDR and FPPI over sequences (NaN where there is nothing to divide by)."""
    summary = aot_summary(counts)
    return {name: summary[name] for name in ("EDR", "HFAR", "AFDR", "FPPI")}


def aot_summary(counts: Iterable[AotCounts]) -> dict[str, object]:
    """The AOT metrics over sequences with their counts, EDR per horizon class and the budget.

    The keys: ``EDR``, ``HFAR``, ``AFDR``, ``FPPI``; ``encounters``, ``encounters_detected``,
    ``EDR_by_horizon`` (``below``, ``mixed``, ``above``: ``encounters``, ``detected``, ``EDR``);
    ``flights``, ``images``, ``hours``, ``false_positives``, ``false_tracks``; ``planned``,
    ``planned_detected``, ``AFDR_range_limit_m``; ``ranking`` (per benchmark its metric, its
    budget and whether the result is within it).
    """
    counts = list(counts)
    rates = _encounter_rates(counts)
    limit, planned, planned_detected = _planned(counts)
    images = sum(c.frames for c in counts)
    hours = sum(c.hours for c in counts)
    false_positives = sum(c.false_positives for c in counts)
    false_tracks = sum(c.false_tracks for c in counts)
    hfar, fppi = _ratio(false_tracks, hours), _ratio(false_positives, images)
    return {
        "EDR": rates["all"]["EDR"], "HFAR": hfar, "AFDR": _ratio(planned_detected, planned),
        "FPPI": fppi, "encounters": rates["all"]["encounters"],
        "encounters_detected": rates["all"]["detected"],
        "EDR_by_horizon": {name: rates[name] for name in HORIZON_CLASSES},
        "flights": len(counts), "images": images, "hours": hours,
        "false_positives": false_positives, "false_tracks": false_tracks, "planned": planned,
        "planned_detected": planned_detected, "AFDR_range_limit_m": limit,
        "ranking": {
            "detection_tracking": {"metric": "EDR", "budget": f"HFAR <= {MAX_HFAR_TO_BE_RANKED}",
                                   "within_budget": hfar <= MAX_HFAR_TO_BE_RANKED},
            "detection_only": {"metric": "AFDR", "budget": f"FPPI <= {MAX_FPPI_TO_BE_RANKED}",
                               "within_budget": fppi <= MAX_FPPI_TO_BE_RANKED},
        },
    }  # fmt: skip
