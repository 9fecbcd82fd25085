"""Where the intruder is lost: the share of frames it reaches each stage of the detector, by range.

A detection rate against range says how often the intruder was found; the funnel says why it was
not.  For every frame in which an object of known range is annotated, :func:`intruder_stages` asks
of the detector's :class:`~foveacl.detect.stages.StageRecord` and the tracker's reports whether
the object reached each of :data:`FUNNEL_STAGES`:

``candidate``
    a preprocessor candidate pixel within ``near`` pixels of its box;
``fovea``
    its box's centre inside a fovea that was cut out;
``object``
    an object of the fovea program (that fits ``max_area`` and ``max_length``) within ``near``
    pixels of its box;
``accepted``
    such an object that passed the cloud-edge and contrast tests;
``detected``
    a detection of the frame (merged, the tracker's input) within ``near`` pixels of its box;
``confirmed``
    a confirmed track's report (updated or coasting) within ``near`` pixels of its box.

"Within ``near`` pixels of its box" is measured from a point (a candidate pixel, an object's
centroid, a detection's or report's centre) to the nearest point of the annotated box, 0 inside
it.  The stages are asked independently: a fovea may cover an intruder that is no candidate (a
fovea placed for the cloud beside it), so a share may exceed the one before it.  :func:`funnel`
bins the frames by range; :func:`funnel_table` and :func:`funnel_csv` write the bins.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from foveacl.detect.stages import StageRecord
from foveacl.errors import InputValueError
from foveacl.evaluation.truth import GroundTruth
from foveacl.track.report import TrackReport

FUNNEL_STAGES = ("candidate", "fovea", "object", "accepted", "detected", "confirmed")
"""The stages of the funnel, in the detector's order (see the module's text)."""


@dataclass
class FunnelBin:
    """The frames of one range bin, and in how many of them the intruder reached each stage.

    Attributes
    ----------
    range_low : float
        The bin's lower edge, metres (it holds ``range_low <= range < range_low + bin``).
    frames : int
        Annotated intruder boxes in the bin, one per object and frame.
    reached : dict of str to int
        Per stage of :data:`FUNNEL_STAGES`, the boxes that reached it.
    g_total : float
        The sum over those frames of the preprocessor's global constant (its mean is
        :attr:`mean_g`): how high the global adaptation held the threshold.
    """

    range_low: float
    frames: int = 0
    reached: dict[str, int] = field(default_factory=lambda: dict.fromkeys(FUNNEL_STAGES, 0))
    g_total: float = 0.0

    @property
    def mean_g(self) -> float:
        """The mean global constant over the bin's frames (NaN for an empty bin)."""
        return self.g_total / self.frames if self.frames else math.nan

    def share(self, stage: str) -> float:
        """The share of the bin's boxes that reached ``stage`` (NaN for an empty bin)."""
        return self.reached[stage] / self.frames if self.frames else math.nan


def _distance_to_box(x: np.ndarray, y: np.ndarray, box: np.ndarray) -> np.ndarray:
    """The distance from each point to the box ``(x, y, w, h)`` (top-left corner), 0 inside."""
    left, top, width, height = box
    dx = np.maximum(np.maximum(left - x, x - (left + width)), 0.0)
    dy = np.maximum(np.maximum(top - y, y - (top + height)), 0.0)
    return np.hypot(dx, dy)


def _any_near(x: np.ndarray, y: np.ndarray, box: np.ndarray, near: float) -> bool:
    return bool(len(x)) and bool((_distance_to_box(x, y, box) <= near).any())


def intruder_stages(
    record: StageRecord, tracks: Sequence[TrackReport], box: np.ndarray, near: float
) -> dict[str, bool]:
    """Whether the annotated object in ``box`` (``x, y, w, h``, top-left corner) reached each
    stage of :data:`FUNNEL_STAGES` in one frame (see the module's text)."""
    box = np.asarray(box, np.float64)
    height, width = record.candidates.shape
    # the candidate pixels of the box grown by `near`, then their exact distances
    x0, y0 = max(math.floor(box[0] - near), 0), max(math.floor(box[1] - near), 0)
    x1 = min(math.ceil(box[0] + box[2] + near) + 1, width)
    y1 = min(math.ceil(box[1] + box[3] + near) + 1, height)
    rows, columns = np.nonzero(record.candidates[y0 : max(y1, y0), x0 : max(x1, x0)])
    centre_x, centre_y = box[0] + box[2] / 2, box[1] + box[3] / 2
    foveas = np.asarray(record.foveas, np.float64).reshape(-1, 4)
    inside = (
        (foveas[:, 0] <= centre_x) & (centre_x < foveas[:, 0] + foveas[:, 2])
        & (foveas[:, 1] <= centre_y) & (centre_y < foveas[:, 1] + foveas[:, 3])
    )  # fmt: skip
    probes = np.asarray(record.probes, np.float64).reshape(-1, 3)
    accepted = probes[np.asarray(record.accepted, bool)]
    detections = np.array([(d.x, d.y) for d in record.detections], np.float64).reshape(-1, 2)
    reports = np.array([(t.x, t.y) for t in tracks], np.float64).reshape(-1, 2)  # centres
    return {
        "candidate": _any_near(columns + x0, rows + y0, box, near),
        "fovea": bool(inside.any()),
        "object": _any_near(probes[:, 0], probes[:, 1], box, near),
        "accepted": _any_near(accepted[:, 0], accepted[:, 1], box, near),
        "detected": _any_near(detections[:, 0], detections[:, 1], box, near),
        "confirmed": _any_near(reports[:, 0], reports[:, 1], box, near),
    }


def funnel(
    gt: GroundTruth,
    frames: Iterable[tuple[int, StageRecord, Sequence[TrackReport]]],
    *,
    range_bin: float = 500.0,
    near: float = 6.0,
    bins: dict[float, FunnelBin] | None = None,
) -> dict[float, FunnelBin]:
    """The funnel of one sequence: its frames' stage records against its ground truth.

    Parameters
    ----------
    gt : GroundTruth
        The sequence's annotations; only boxes of an object with a known range count.
    frames : iterable of (int, StageRecord, sequence of TrackReport)
        Per frame processed, its number, the detector's record and the confirmed tracks'
        reports (:func:`foveacl.pipeline.stage_records`).
    range_bin : float
        Width of the range bins, metres.
    near : float
        How far from a box a candidate, object, detection or report may lie, pixels.
    bins : dict, optional
        Bins to add to (several sequences into one funnel); returned.

    Returns
    -------
    dict of float to FunnelBin
        By the bins' lower edges.

    Raises
    ------
    InputValueError
        A bin width that is not positive, or a ``near`` that is negative.
    """
    if not range_bin > 0:
        raise InputValueError(f"range_bin: expected a positive width in metres, got {range_bin}")
    if not near >= 0:
        raise InputValueError(f"near: expected 0 pixels or more, got {near}")
    bins = {} if bins is None else bins
    known = np.isfinite(gt.range)
    for number, record, tracks in frames:
        for index in np.flatnonzero(known & (gt.boxes[:, 0] == number)):
            edge = math.floor(gt.range[index] / range_bin) * range_bin
            counts = bins.setdefault(edge, FunnelBin(edge))
            counts.frames += 1
            counts.g_total += record.g
            stages = intruder_stages(record, tracks, gt.boxes[index, 2:6], near)
            for stage, reached in stages.items():
                counts.reached[stage] += reached
    return bins


def funnel_table(bins: dict[float, FunnelBin], range_bin: float) -> str:
    """The funnel as a Markdown table, farthest range first: per bin its boxes, the mean global
    constant and the share of boxes that reached each stage."""
    header = ["range (m)", "frames", "mean g", *FUNNEL_STAGES]
    lines = ["| " + " | ".join(header) + " |", "|---|" + "---:|" * (len(header) - 1)]
    for edge in sorted(bins, reverse=True):
        counts = bins[edge]
        shares = [f"{counts.share(stage):.0%}" for stage in FUNNEL_STAGES]
        lines.append(
            f"| {edge:,.0f}-{edge + range_bin:,.0f} | {counts.frames:,} | {counts.mean_g:.0f} | "
            + " | ".join(shares) + " |"
        )  # fmt: skip
    return "\n".join(lines) + "\n"


def funnel_csv(bins: dict[float, FunnelBin], range_bin: float) -> str:
    """The funnel as CSV, nearest range first: the bin's edges, its boxes, the mean global
    constant, then per stage the boxes that reached it."""
    lines = [",".join(["range_low", "range_high", "frames", "mean_g", *FUNNEL_STAGES])]
    for edge in sorted(bins):
        counts = bins[edge]
        reached = [str(counts.reached[stage]) for stage in FUNNEL_STAGES]
        lines.append(
            ",".join([f"{edge:g}", f"{edge + range_bin:g}", str(counts.frames),
                      f"{counts.mean_g:.3f}", *reached])
        )  # fmt: skip
    return "\n".join(lines) + "\n"
