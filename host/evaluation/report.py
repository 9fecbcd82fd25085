"""Writing the report folder, whole or not at all: it is built in a temporary folder beside
``OUT`` and takes the place of the earlier report only when every file is written (see
:class:`foveacl.io.outputs.Outputs`).  An existing ``OUT`` must be an earlier report (it holds
``summary.md``) or empty: a folder of other files is never replaced.

Layout of ``OUT``:

- ``summary.md``, ``summary.csv``: one row per parameter set (its grid values and totals), and
  in the Markdown the failed jobs with their errors (also in ``failures.csv`` when there are any);
- ``aot.json``: the AOT challenge's metrics (:func:`~foveacl.evaluation.aot.aot_summary`) of the
  first parameter set at the top level (``EDR``, ``HFAR``, ``AFDR``, ``FPPI``, their counts, EDR
  per horizon class, the ranking budget), the rules they were taken by, per flight its own, and
  in ``sets`` those of every set; a value over nothing is ``null``;
- ``conditions.md``, ``conditions.csv`` (where the sequences name their sky, visibility or
  intruder): per set and condition value, encounters, confirmations at 2 km and more, the median
  first range and false tracks (:func:`~foveacl.evaluation.tables.condition_rows`);
- ``detection_rate_vs_range.png``, ``detection_rate_by_visibility.png``,
  ``first_detection_range.png``, ``tradeoff.png`` (false tracks per hour against the median
  first range);
- ``SET/metrics.md``, ``SET/metrics.csv``: one row per sequence and a ``total`` row;
- ``SET/encounters.csv``: every encounter's first detection;
- ``SET/params.json``: the parameters given to the detector;
- ``SET/overlays/SEQUENCE.png``: each sequence's contact sheet.

In the CSV files a missing value (a rate over nothing) is empty; in the Markdown it is ``n/a``.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path

from foveacl.evaluation.aot import AotRule, aot_summary
from foveacl.evaluation.plots import (
    detection_rate_by_condition_plot,
    detection_rate_plot,
    first_detection_plot,
    tradeoff_plot,
)
from foveacl.evaluation.tables import Report, SetReport, condition_rows
from foveacl.io.files import write_atomically
from foveacl.io.outputs import Outputs

REPORT_MARKER = "summary.md"
"""The file that makes a folder an earlier report, which a new report may replace."""


def _text(value: object) -> str:
    """A cell for Markdown."""
    if isinstance(value, float):
        if math.isnan(value):
            return "n/a"
        return f"{value:.0f}" if abs(value) >= 100 else f"{value:.3f}"
    return str(value).replace("|", "\\|")


def markdown_table(rows: Sequence[dict[str, object]]) -> str:
    """A GitHub-flavoured Markdown table of rows with the same keys."""
    if not rows:
        return "(no rows)\n"
    headers = list(rows[0])
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(_text(row.get(h, "")) for h in headers) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def csv_table(rows: Sequence[dict[str, object]]) -> str:
    """CSV of rows with the same keys; NaN is an empty cell."""
    buffer = io.StringIO()
    if rows:
        writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow(
                {k: "" if isinstance(v, float) and math.isnan(v) else v for k, v in row.items()}
            )
    return buffer.getvalue()


def _failures_section(failures: Sequence[tuple[str, ...]]) -> str:
    if not failures:
        return ""
    lines = ["", f"## Failed jobs ({len(failures)})", ""]
    lines += [f"- {' / '.join(where)}: {error}" for *where, error in failures]
    return "\n".join(lines) + "\n"


def _write_set(report: SetReport, folder: Path) -> list[Path]:
    (folder / "overlays").mkdir(parents=True, exist_ok=True)
    name = report.parameters.name
    files = {
        "metrics.md": f"# Parameter set {name}\n\n{markdown_table(report.rows)}"
        + _failures_section(report.failures),
        "metrics.csv": csv_table(report.rows),
        "encounters.csv": csv_table([asdict(e) for e in report.encounters]),
        "params.json": json.dumps(report.parameters.params, indent=1, default=str) + "\n",
    }
    written = []
    for file, text in files.items():
        write_atomically(folder / file, text.encode())
        written.append(folder / file)
    for outcome in report.outcomes:
        if outcome.overlay is not None:
            path = folder / "overlays" / f"{outcome.sequence}.png"
            write_atomically(path, outcome.overlay)
            written.append(path)
    return written


def _json_safe(value: object) -> object:
    """``value`` with every NaN as None (JSON has no NaN)."""
    if isinstance(value, dict):
        return {key: _json_safe(item) for key, item in value.items()}
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


def _set_aot(report: SetReport) -> dict[str, object]:
    counts = {o.sequence: o.evaluation.aot for o in report.outcomes if o.evaluation is not None}
    flights = {name: aot_summary([c]) for name, c in counts.items()}
    return {
        "set": report.parameters.name, **aot_summary(counts.values()),
        "per_flight": {name: {k: v for k, v in f.items() if k != "ranking"}
                       for name, f in flights.items()},
    }  # fmt: skip


def aot_document(report: Report, rule: AotRule) -> dict[str, object]:
    """What ``aot.json`` holds (see the module docstring)."""
    sets = [_set_aot(s) for s in report.sets]
    settings = {"rules": rule.rules, "min_score": rule.min_score}
    settings["min_track_length"] = rule.min_track_length
    return _json_safe({**settings, **(sets[0] if sets else {}), "sets": sets})


def write_reports(
    report: Report, out: str | Path, range_bin: float, aot_rule: AotRule | None = None
) -> list[Path]:
    """Write every table and plot into the folder ``out``, whole or not at all; return the files.

    ``aot_rule`` is the rule the AOT metrics were taken by, for ``aot.json`` (default
    :class:`~foveacl.evaluation.aot.AotRule`).

    Raises
    ------
    InputValueError
        ``out`` is a file, a folder of other files than a report, or cannot be written.
    """
    out = Path(out)
    with Outputs() as outputs:
        folder = outputs.folder("out", out, marker=REPORT_MARKER)
        written = write_report_files(report, folder.temporary, range_bin, aot_rule)
        outputs.commit()
    return [out / path.relative_to(folder.temporary) for path in written]


def write_report_files(
    report: Report, folder: Path, range_bin: float, aot_rule: AotRule | None = None
) -> list[Path]:
    """Write every table and plot into ``folder`` (a fresh one, staged); return the files."""
    written = []
    for set_report in report.sets:
        written += _write_set(set_report, folder / set_report.parameters.name)
    title = f"# Evaluation of {report.detector}" if report.detector else "# Evaluation of results"
    baselines = [s.parameters.name for s in report.sets if s.parameters.detector]
    if baselines:
        title += f" beside {', '.join(baselines)}"
    files = {
        REPORT_MARKER: (
            f"{title}\n\n{markdown_table(report.summary)}{_failures_section(report.failures)}"
        ).encode(),
        "summary.csv": csv_table(report.summary).encode(),
        "aot.json": (
            json.dumps(aot_document(report, aot_rule or AotRule()), indent=1) + "\n"
        ).encode(),
        "detection_rate_vs_range.png": detection_rate_plot(report, range_bin),
        "detection_rate_by_visibility.png": detection_rate_by_condition_plot(
            report, range_bin, "visibility"
        ),
        "first_detection_range.png": first_detection_plot(report),
        "tradeoff.png": tradeoff_plot(report),
    }
    conditions = [row for s in report.sets for row in condition_rows(s)]
    if conditions:
        files["conditions.md"] = (
            f"# Per sky, visibility and intruder\n\n{markdown_table(conditions)}"
        ).encode()
        files["conditions.csv"] = csv_table(conditions).encode()
    if report.failures:
        rows = [{"set": s, "sequence": q, "error": e} for s, q, e in report.failures]
        files["failures.csv"] = csv_table(rows).encode()
    for file, data in files.items():
        write_atomically(folder / file, data)
        written.append(folder / file)
    return written
