"""The report's PNG plots (matplotlib, no display needed): each function returns the PNG's bytes.

- :func:`detection_rate_plot`: detection rate against range, one line per parameter set;
- :func:`detection_rate_by_condition_plot`: the same, one line per set and value of a condition
  (the visibility: the issue's curves per visibility);
- :func:`first_detection_plot`: the first-detection range of every encounter, one marker per set;
- :func:`tradeoff_plot`: false tracks per hour against the median first-detection range, one
  point per parameter set: the sweep's trade-off curve;
- :func:`overlay_sheet`: a contact sheet of one sequence: the frame with the most reports whole,
  then crops around the intruder across the sequence, annotations in green, reports in red.
"""

from __future__ import annotations

import io
import math

import cv2
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from foveacl.evaluation.groundtruth import GroundTruth
from foveacl.evaluation.metrics import SequenceEvaluation
from foveacl.evaluation.tables import Report, condition_groups, summed_range_bins

CROP = 96
"""Side in pixels of the crops around the intruder."""
CROPS = 5
"""Crops on a contact sheet."""
TRUTH, REPORT = "#00c000", "#ff2020"


def _png(figure: Figure) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=100)
    return buffer.getvalue()


def _legend(axes) -> None:
    """A legend of the labelled lines, where there are some and at most 12 (an empty suite's
    plot has none: matplotlib would warn)."""
    handles, _labels = axes.get_legend_handles_labels()
    if 0 < len(handles) <= 12:
        axes.legend(fontsize="small")


def detection_rate_plot(report: Report, range_bin: float) -> bytes:
    """Detection rate per range bin, every parameter set."""
    figure = Figure(figsize=(7, 4.5), layout="constrained")
    axes = figure.subplots()
    for s in report.sets:
        _plot_rates(axes, s.range_bins, range_bin, s.parameters.name)
    axes.set(xlabel="range (km)", ylabel="detection rate", ylim=(-0.03, 1.03))
    axes.set_title(f"Detection rate per {range_bin:g} m of range, frames with the intruder in view")
    axes.grid(alpha=0.3)
    _legend(axes)
    return _png(figure)


def detection_rate_by_condition_plot(report: Report, range_bin: float, key: str) -> bytes:
    """Detection rate per range bin, one line per parameter set and value of condition ``key``
    (:attr:`~foveacl.evaluation.truth.GroundTruth.conditions`); empty axes when none names it."""
    figure = Figure(figsize=(7, 4.5), layout="constrained")
    axes = figure.subplots()
    for s in report.sets:
        for value, parts in condition_groups(s, key).items():
            bins = summed_range_bins(parts)
            _plot_rates(axes, bins, range_bin, f"{s.parameters.name}, {key} {value}")
    axes.set(xlabel="range (km)", ylabel="detection rate", ylim=(-0.03, 1.03))
    axes.set_title(f"Detection rate per {range_bin:g} m of range, by {key}")
    axes.grid(alpha=0.3)
    _legend(axes)
    return _png(figure)


def _plot_rates(axes, bins: dict[float, tuple[int, int]], range_bin: float, label: str) -> None:
    """One line of detection rate per range bin (km at the bins' centres); none when no bin
    holds an annotation."""
    edges = [e for e, (_hits, total) in bins.items() if total]
    if edges:
        axes.plot([(e + range_bin / 2) / 1000 for e in edges],
                  [bins[e][0] / bins[e][1] for e in edges], marker="o", label=label)  # fmt: skip


def first_detection_plot(report: Report) -> bytes:
    """First-detection range of every encounter, one marker series per set: hollow at the
    closest range for encounters it never detected; a grey dash at the range the object came
    into view."""
    figure = Figure(figsize=(max(7, 0.6 * _encounter_count(report)), 4.5), layout="constrained")
    axes = figure.subplots()
    labels = list(
        dict.fromkeys(f"{e.sequence}/{e.object}" for s in report.sets for e in s.encounters)
    )
    for number, s in enumerate(report.sets):
        x = [labels.index(f"{e.sequence}/{e.object}") for e in s.encounters]
        shift = (number - (len(report.sets) - 1) / 2) * 0.6 / max(len(report.sets), 1)
        found = [e.detected for e in s.encounters]
        ranges = [e.first_range if e.detected else e.closest for e in s.encounters]
        axes.plot(
            [k + shift for k in x], [e.visible_from for e in s.encounters], "_", color="0.6",
            markersize=12,
        )  # fmt: skip
        line = axes.plot(
            [k + shift for k, f in zip(x, found, strict=True) if f],
            [r for r, f in zip(ranges, found, strict=True) if f],
            "o", label=s.parameters.name,
        )[0]  # fmt: skip
        axes.plot(
            [k + shift for k, f in zip(x, found, strict=True) if not f],
            [r for r, f in zip(ranges, found, strict=True) if not f],
            "o", markerfacecolor="none", color=line.get_color(),
        )  # fmt: skip
    axes.set_xticks(range(len(labels)), labels, rotation=45, ha="right", fontsize="small")
    axes.set(ylabel="range (m)")
    axes.set_title("First-detection range per encounter (hollow: never detected; grey: in view)")
    axes.grid(alpha=0.3)
    _legend(axes)
    return _png(figure)


def _encounter_count(report: Report) -> int:
    return len({(e.sequence, e.object) for s in report.sets for e in s.encounters})


def tradeoff_plot(report: Report) -> bytes:
    """False tracks per hour against the median first-detection range, one point per set."""
    figure = Figure(figsize=(7, 4.5), layout="constrained")
    axes = figure.subplots()
    points = [
        (s.total["false tracks/h"], s.total["first range (m)"], s.parameters.name)
        for s in report.sets
        if s.total and not math.isnan(s.total["first range (m)"])
    ]
    if points:
        points.sort()
        axes.plot([p[0] for p in points], [p[1] for p in points], "o-")
        for false_tracks, distance, name in points:
            axes.annotate(name, (false_tracks, distance), fontsize="small",
                          xytext=(4, 4), textcoords="offset points")  # fmt: skip
    axes.set(xlabel="false tracks per hour", ylabel="median first-detection range (m)")
    axes.set_title("Trade-off across the sweep: one point per parameter set")
    axes.grid(alpha=0.3)
    return _png(figure)


def _frames_to_show(gt: GroundTruth, rows: np.ndarray, first: set[int]) -> tuple[int, list[int]]:
    """The frame with most reports (or the first), and up to CROPS annotated frames: spread over
    the sequence, first detections included; only frames that have an image."""
    with_image = np.array([path is not None for path in gt.image_files])
    busiest = int(np.argmax(with_image)) + 1
    frames, counts = np.unique(rows[:, 0].astype(int), return_counts=True)
    counts = np.where(with_image[frames - 1], counts, 0)
    if len(rows) and counts.max() > 0:
        busiest = int(frames[np.argmax(counts)])
    annotated = np.unique(gt.boxes[:, 0].astype(int))
    annotated = annotated[with_image[annotated - 1]]
    first = {frame for frame in first if with_image[frame - 1]}
    spread = max(CROPS - len(first), 1)
    if len(annotated) > spread:
        annotated = annotated[np.linspace(0, len(annotated) - 1, spread).round().astype(int)]
    return busiest, sorted({int(f) for f in annotated} | first)[:CROPS]


def _draw_boxes(
    axes, boxes: np.ndarray, color: str, labels: np.ndarray | None = None, pad: float = 0.0
) -> None:
    """Rectangles around pixel boxes, ``pad`` pixels out (so that equal boxes both show)."""
    for k, (x, y, w, h) in enumerate(boxes):
        corner = (x - 0.5 - pad, y - 0.5 - pad)
        axes.add_patch(Rectangle(corner, w + 2 * pad, h + 2 * pad, fill=False, color=color, lw=1))
        if labels is not None:
            label = f"{int(labels[k])}"
            axes.text(x + w, y, label, color=color, fontsize=7, va="bottom", clip_on=True)


def overlay_sheet(gt: GroundTruth, rows: np.ndarray, evaluation: SequenceEvaluation) -> bytes:
    """A contact sheet of the sequence with annotations (green) and reports (red, track id)."""
    found = {e.first_frame for e in evaluation.encounters if e.detected}
    busiest, crops = _frames_to_show(gt, rows, found)
    figure = Figure(figsize=(3 * (1 + len(crops)), 3.4), layout="constrained")
    panels = np.atleast_1d(figure.subplots(1, 1 + len(crops)))
    for axes, frame in zip(panels, [busiest, *crops], strict=True):
        image = cv2.imread(str(gt.image_files[frame - 1]), cv2.IMREAD_GRAYSCALE)
        truth = gt.boxes[gt.boxes[:, 0] == frame]
        reports = rows[rows[:, 0] == frame]
        axes.imshow(image, cmap="gray", vmin=0, vmax=255)
        _draw_boxes(axes, truth[:, 2:6], TRUTH, pad=2.0)
        _draw_boxes(axes, reports[:, 2:6], REPORT, reports[:, 1])
        title = f"frame {frame}: {len(reports)} reports"
        if axes is not panels[0] and len(truth):
            x, y, w, h = truth[0, 2:6]
            cx, cy = x + w / 2, y + h / 2
            axes.set_xlim(cx - CROP / 2, cx + CROP / 2)
            axes.set_ylim(cy + CROP / 2, cy - CROP / 2)
            distance = gt.range[np.flatnonzero(gt.boxes[:, 0] == frame)[0]]
            title = f"frame {frame}" + ("" if math.isnan(distance) else f", {distance:.0f} m")
            title += " (first detection)" if frame in found else ""
        axes.set_title(title, fontsize=8)
        axes.set_xticks([])
        axes.set_yticks([])
    figure.suptitle(f"{gt.name}: annotations green, reports red", fontsize=9)
    return _png(figure)
