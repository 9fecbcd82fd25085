"""Which reported box is which annotated object: the two matching rules, for few-pixel targets.

Plain intersection over union (IoU) fails on objects a few pixels across: a one-pixel offset of a
3 x 3 box halves it.  Both rules here therefore grow small boxes before taking the IoU.

**Ours** (:func:`grown_iou`, used by the MOT metrics, the detection rates, the first-detection
ranges and the false alarms): every box, annotation and report alike, is grown about its centre
to at least :data:`MIN_SIDE` pixels in width and in height, and a pair matches when the IoU of the
grown boxes is at least :data:`MATCH_IOU`.  Growing each side on its own, unlike the AOT rule,
keeps a thin box (a head-on wing, 11 x 1 pixels) matchable by a square report on its centre; two
minimum-size boxes match up to about 6 pixels apart.  The assignment of reports to objects within
a frame is motmetrics' (Hungarian, keeping last frame's pairs where it can), on the distance
``1 - IoU``.

**The Airborne Object Tracking challenge's** (:func:`extended_iou`): the *extended IoU* of the
challenge's benchmark definition (the challenge's page on aicrowd.com, "Benchmarks"; see
:mod:`foveacl.evaluation.aot`) and of its metric code (the starter kit's
``core/metrics/airborne_metrics/match_groundtruth_results.py``, Amazon, 2020,
``extend_bounding_boxes_based_on_gt_area`` and ``augment_with_iou``): when the annotation's area
is below :data:`AOT_MIN_OBJECT_AREA` (100 px), the annotation, and every report of less than that
area (by more than :data:`AOT_AREA_EPSILON`) matched against it, are dilated about their centres
to that area keeping their aspect ratios; otherwise it is the plain IoU.  An annotation of zero
area matches nothing (eIoU 0: the code blanks its box, ``_remove_invalid_groundtruth``).  A
report and an object *match* at an eIoU of at least 0.2 (``DEFAULT_IOU_IS_MATCH_``) and *do not
match* below 0.02 (``DEFAULT_IOU_IS_NO_MATCH_``); in between is "don't care".  There is no
one-to-one assignment: every pair is judged on its own.

Boxes are ``(N, 4)`` arrays of ``x, y, w, h`` (top-left corner, size) in pixels.
"""

from __future__ import annotations

import numpy as np

MIN_SIDE = 10.0
"""Our rule: boxes are grown to at least this width and height (pixels) before the IoU."""
MATCH_IOU = 0.2
"""Our rule: the least IoU of grown boxes for a match."""

AOT_MIN_OBJECT_AREA = 100.0
"""AOT: annotations below this area (pixels) are dilated to it, and so are the reports of less."""
AOT_AREA_EPSILON = 1e-6
"""AOT ``EPSILON_``: a report is dilated when its area is below 100 px by more than this."""
AOT_MATCH_IOU = 0.2
"""AOT ``DEFAULT_IOU_IS_MATCH_``: a match from this eIoU up."""
AOT_NO_MATCH_IOU = 0.02
"""AOT ``DEFAULT_IOU_IS_NO_MATCH_``: no match below this eIoU; between the two is "don't care"."""


def _corners(boxes: np.ndarray) -> tuple[np.ndarray, ...]:
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    x, y, w, h = boxes.T
    return x, y, x + w, y + h


def iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Plain IoU of every box of ``a`` with every box of ``b``: an ``(len(a), len(b))`` array."""
    ax0, ay0, ax1, ay1 = (c[:, None] for c in _corners(a))
    bx0, by0, bx1, by1 = (c[None, :] for c in _corners(b))
    overlap = np.clip(np.minimum(ax1, bx1) - np.maximum(ax0, bx0), 0, None) * np.clip(
        np.minimum(ay1, by1) - np.maximum(ay0, by0), 0, None
    )
    union = (ax1 - ax0) * (ay1 - ay0) + (bx1 - bx0) * (by1 - by0) - overlap
    return np.where(union > 0, overlap / np.where(union > 0, union, 1.0), 0.0)


def _grow(boxes: np.ndarray, width: np.ndarray, height: np.ndarray) -> np.ndarray:
    """Boxes of the given sizes on the same centres."""
    x, y, w, h = np.asarray(boxes, dtype=np.float64).reshape(-1, 4).T
    return np.stack([x + (w - width) / 2, y + (h - height) / 2, width, height], axis=1)


def grown_iou(a: np.ndarray, b: np.ndarray, min_side: float = MIN_SIDE) -> np.ndarray:
    """Our rule: IoU after growing every box to at least ``min_side`` per side about its centre."""
    a, b = (np.asarray(x, dtype=np.float64).reshape(-1, 4) for x in (a, b))
    grown = [_grow(x, np.maximum(x[:, 2], min_side), np.maximum(x[:, 3], min_side)) for x in (a, b)]
    return iou(*grown)


def _dilate_to_area(boxes: np.ndarray, area: float) -> np.ndarray:
    """Boxes dilated about their centres to ``area``, aspect ratio kept (AOT's extension)."""
    w, h = boxes[:, 2], boxes[:, 3]
    width = np.sqrt(area * w / h)
    return _grow(boxes, width, area / width)


def extended_iou(gt: np.ndarray, reports: np.ndarray) -> np.ndarray:
    """AOT's extended IoU of every annotation (rows) with every report (columns).

    An annotation of area below :data:`AOT_MIN_OBJECT_AREA` is dilated to that area, and so is
    every report of smaller area paired with it; larger ones keep their boxes.  An annotation of
    zero area has eIoU 0 with every report.
    """
    gt, reports = (np.asarray(x, dtype=np.float64).reshape(-1, 4) for x in (gt, reports))
    result = iou(gt, reports)
    area = gt[:, 2] * gt[:, 3]
    result[area <= 0] = 0.0
    small_gt = (area > 0) & (area < AOT_MIN_OBJECT_AREA)
    if small_gt.any() and len(reports):
        small_report = reports[:, 2] * reports[:, 3] < AOT_MIN_OBJECT_AREA - AOT_AREA_EPSILON
        dilated = np.where(
            small_report[:, None], _dilate_to_area(reports, AOT_MIN_OBJECT_AREA), reports
        )
        result[small_gt] = iou(_dilate_to_area(gt[small_gt], AOT_MIN_OBJECT_AREA), dilated)
    return result
