"""The report's tables: per parameter set one row per sequence and a total, and a summary.

The MOT columns are motmetrics' (``compute_many`` with its ``OVERALL`` row for the total); MOTP
is given as the mean IoU of the paired grown boxes (1 - motmetrics' mean distance).  Counts add
up over sequences, and the total's rates are taken from the summed counts; its first-detection
range and time to collision are the medians over all encounters detected.

The issue's targets have their own columns: ``confirmed >= 2 km`` (the share of encounters first
confirmed at 2,000 m or more), ``false tracks/10k frames``, and ``TTC RMS`` (the root mean square of
the time-to-collision estimates' relative errors between 500 and 1,000 m, with ``TTC scored`` the
paired reports it is taken over and ``TTC missing`` those there without an estimate).
:func:`condition_rows` gives the same per sky, visibility and intruder (the sequences'
:attr:`~foveacl.evaluation.truth.GroundTruth.conditions`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import motmetrics as mm
import numpy as np

from foveacl.evaluation.aot import aot_metrics
from foveacl.evaluation.metrics import Encounter, SequenceEvaluation
from foveacl.evaluation.outcome import Outcome
from foveacl.evaluation.sweep import ParameterSet

MOT_COLUMNS = {
    "mota": "MOTA",
    "motp": "MOTP",
    "idf1": "IDF1",
    "idp": "IDP",
    "idr": "IDR",
    "precision": "precision",
    "recall": "recall",
    "num_switches": "ID switches",
    "num_fragmentations": "fragmentations",
    "mostly_tracked": "MT",
    "mostly_lost": "ML",
    "num_false_positives": "FP",
    "num_misses": "FN",
}
"""motmetrics' metric names and their column headers."""
SUMMARY_COLUMNS = (
    "MOTA", "IDF1", "precision", "recall", "FA/h", "false tracks/h", "false tracks/10k frames",
    "encounters", "detected", "confirmed >= 2 km", "first range (m)", "first TTC (s)", "TTC RMS",
    "EDR", "HFAR", "AFDR", "FPPI", "detector s", "job s",
)  # fmt: skip
"""The total row's columns that the summary shows for each parameter set."""
TOTAL = "total"
FAR_RANGE = 2000.0
"""The range (m) at which the issue asks for a confirmation: 20 s at 100 m/s."""
CONDITION_KEYS = ("sky", "visibility", "intruder")
"""The conditions :func:`condition_rows` groups by, in this order."""


@dataclass(frozen=True)
class SetReport:
    """One parameter set: its table, encounters, summed range bins and failed jobs."""

    parameters: ParameterSet
    rows: list[dict[str, object]]
    encounters: list[Encounter]
    range_bins: dict[float, tuple[int, int]]
    failures: list[tuple[str, str]]
    outcomes: list[Outcome]

    @property
    def total(self) -> dict[str, object]:
        """The total row (empty when every job failed)."""
        return self.rows[-1] if self.rows else {}


@dataclass(frozen=True)
class Report:
    """Every parameter set's report and the summary across them."""

    detector: str | None
    sets: list[SetReport]
    summary: list[dict[str, object]]

    @property
    def failures(self) -> list[tuple[str, str, str]]:
        """(parameter set, sequence, error) of every failed job."""
        return [(s.parameters.name, seq, error) for s in self.sets for seq, error in s.failures]


def _median(values: Sequence[float]) -> float:
    return float(np.median(values)) if len(values) else math.nan


def _ratio(numerator: float, denominator: float) -> float:
    return numerator / denominator if denominator else math.nan


def _bin_header(edge: float, width: float) -> str:
    return f"DR {edge:g}-{edge + width:g} m"


def _row(
    name: str,
    mot: dict[str, float],
    parts: Sequence[SequenceEvaluation],
    outcomes: Sequence[Outcome],
    bins: dict[float, tuple[int, int]],
    width: float,
) -> dict[str, object]:
    """One table row over ``parts`` (one sequence, or all of them for the total)."""
    encounters = [e for part in parts for e in part.encounters]
    false_alarms = sum(p.false_alarms for p in parts)
    hours = sum(p.hours for p in parts)
    frames = sum(p.frames for p in parts)
    row: dict[str, object] = {"sequence": name, "frames": frames}
    row["objects"] = sum(p.objects for p in parts)
    row["reports"] = sum(p.reports for p in parts)
    for key, header in MOT_COLUMNS.items():
        row[header] = 1.0 - mot[key] if key == "motp" else mot[key]
    row["FA/frame"] = _ratio(false_alarms, frames)
    row["FA/h"] = _ratio(false_alarms, hours)
    row["tracks"] = sum(p.tracks for p in parts)
    row["false tracks"] = sum(p.false_tracks for p in parts)
    row["false tracks/h"] = _ratio(row["false tracks"], hours)
    row["false tracks/10k frames"] = _ratio(1e4 * row["false tracks"], frames)
    row.update(_encounter_columns(encounters))
    ttc_errors = np.array([error for p in parts for error in p.ttc_errors])
    row["TTC RMS"] = float(np.sqrt(np.mean(ttc_errors**2))) if len(ttc_errors) else math.nan
    row["TTC scored"] = len(ttc_errors)
    row["TTC missing"] = sum(p.ttc_missing for p in parts)
    for edge in bins:
        hits, total = (sum(p.range_bins.get(edge, (0, 0))[k] for p in parts) for k in (0, 1))
        row[_bin_header(edge, width)] = _ratio(hits, total)
    row.update(aot_metrics(p.aot for p in parts))
    row["skipped"] = sum(o.skipped for o in outcomes)
    row["detector s"] = sum(o.detector_seconds for o in outcomes)
    row["job s"] = sum(o.seconds for o in outcomes)
    return row


def _encounter_columns(encounters: Sequence[Encounter]) -> dict[str, object]:
    """Encounters, those detected, the share confirmed at :data:`FAR_RANGE` or more, and the
    median first range and time to collision of those detected."""
    found = [e for e in encounters if e.detected]
    return {
        "encounters": len(encounters),
        "detected": len(found),
        "confirmed >= 2 km": _ratio(sum(e.first_range >= FAR_RANGE for e in found),
                                    len(encounters)),
        "first range (m)": _median([e.first_range for e in found]),
        "first TTC (s)": _median([e.first_ttc for e in found]),
    }  # fmt: skip


def summed_range_bins(parts: Sequence[SequenceEvaluation]) -> dict[float, tuple[int, int]]:
    """The sequences' range bins added up: lower edge -> (paired boxes, annotated boxes)."""
    bins: dict[float, tuple[int, int]] = {}
    for part in parts:
        for edge, (hits, total) in part.range_bins.items():
            old = bins.get(edge, (0, 0))
            bins[edge] = (old[0] + hits, old[1] + total)
    return dict(sorted(bins.items()))


def condition_groups(report: SetReport, key: str) -> dict[str, list[SequenceEvaluation]]:
    """The set's evaluated sequences by their value of condition ``key``, values in order."""
    parts = [o.evaluation for o in report.outcomes if o.evaluation is not None]
    values = sorted({p.conditions[key] for p in parts if key in p.conditions})
    return {value: [p for p in parts if p.conditions.get(key) == value] for value in values}


def condition_rows(report: SetReport) -> list[dict[str, object]]:
    """Per sky, visibility and intruder value of the set's sequences: sequences, frames, the
    encounter columns, false tracks and their rates; none when no sequence names a condition."""
    rows = []
    for key in CONDITION_KEYS:
        for value, mine in condition_groups(report, key).items():
            frames = sum(p.frames for p in mine)
            false_tracks = sum(p.false_tracks for p in mine)
            row: dict[str, object] = {
                "set": report.parameters.name,
                "condition": key,
                "value": value,
                "sequences": len(mine),
                "frames": frames,
            }
            row.update(_encounter_columns([e for p in mine for e in p.encounters]))
            row["false tracks"] = false_tracks
            row["false tracks/h"] = _ratio(false_tracks, sum(p.hours for p in mine))
            row["false tracks/10k frames"] = _ratio(1e4 * false_tracks, frames)
            rows.append(row)  # fmt: skip
    return rows


def _mot_metrics(parts: Sequence[SequenceEvaluation]) -> dict[str, dict[str, float]]:
    """motmetrics' metrics per sequence name and ``OVERALL``.

    motmetrics weighs each sequence's MOTP by its pairs for the overall one, and a sequence
    without a pair has MOTP NaN, which would make the overall NaN: the overall MOTP is taken over
    the sequences with pairs.
    """
    calculator = mm.metrics.create()
    metrics = [*MOT_COLUMNS, "num_detections"]
    mot = calculator.compute_many(
        [p.events for p in parts], metrics=metrics, names=[p.name for p in parts],
        generate_overall=True,
    ).to_dict(orient="index")  # fmt: skip
    paired = [p for p in parts if mot[p.name]["num_detections"] > 0]
    if paired and len(paired) < len(parts):
        mot["OVERALL"]["motp"] = calculator.compute_many(
            [p.events for p in paired], metrics=["motp"], names=[p.name for p in paired],
            generate_overall=True,
        ).loc["OVERALL", "motp"]  # fmt: skip
    return mot


def set_report(parameters: ParameterSet, outcomes: Sequence[Outcome], width: float) -> SetReport:
    """The table of one parameter set from its jobs' outcomes (``width``: the range bins')."""
    done = [o for o in outcomes if o.evaluation is not None]
    parts = [o.evaluation for o in done]
    bins = summed_range_bins(parts)
    rows = []
    if parts:
        mot = _mot_metrics(parts)
        rows = [_row(o.sequence, mot[o.sequence], [o.evaluation], [o], bins, width) for o in done]
        rows.append(_row(TOTAL, mot["OVERALL"], parts, done, bins, width))
    failures = [(o.sequence, o.error) for o in outcomes if o.error is not None]
    encounters = [e for p in parts for e in p.encounters]
    return SetReport(parameters, rows, encounters, bins, failures, list(outcomes))


def build_report(
    detector: str | None,
    sets: Sequence[ParameterSet],
    outcomes: Sequence[Outcome],
    range_bin: float,
) -> Report:
    """Group the outcomes by parameter set and build every table."""
    reports = [
        set_report(s, [o for o in outcomes if o.set_name == s.name], range_bin) for s in sets
    ]
    varied = list(dict.fromkeys(key for s in sets for key in s.varied))
    summary = []
    for report in reports:
        row: dict[str, object] = {
            "set": report.parameters.name,
            "detector": report.parameters.detector or detector or "results",
        }
        row.update({key: report.parameters.varied.get(key, "") for key in varied})
        row["sequences"] = len(report.outcomes) - len(report.failures)
        row["failed"] = len(report.failures)
        row.update({key: report.total.get(key, math.nan) for key in SUMMARY_COLUMNS})
        summary.append(row)
    return Report(detector, reports, summary)
