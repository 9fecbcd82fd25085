"""The per-device section of bench/RESULTS.md: ``bench/test_devices_bench.py``'s numbers.

Every op's kernel time per fovea at batch 256 on each installed device, and the detector's frames
per second on the mosaic on each, beside the CMO baseline's (OpenCV) rate from the same run.
"""

from __future__ import annotations

import json
from pathlib import Path


def _entries(path: Path, kind: str) -> list[dict]:
    return [
        e for e in json.loads(path.read_text())["benchmarks"] if e["extra_info"]["kind"] == kind
    ]


def render_devices(path: Path) -> list[str]:
    """Markdown lines: ns per fovea-op by device, frames/s by device; none without the runs."""
    ops = _entries(path, "device-op")
    pipelines = _entries(path, "device-pipeline")
    if not ops and not pipelines:
        return []
    names: dict[str, str] = {}
    table: dict[str, dict[str, float]] = {}
    for entry in ops:
        info = entry["extra_info"]
        names[info["device"]] = info["device_name"]
        per_op = info["kernel_seconds_min"] / (info["launches"] * info["batch"]) * 1e9
        table.setdefault(info["op"], {})[info["device"]] = per_op
    for entry in pipelines:
        names[entry["extra_info"]["device"]] = entry["extra_info"]["device_name"]
    devices = list(names)
    lines = [
        "",
        "## Per device",
        "",
        "The same ops and detector on each installed OpenCL device, same machine, same run "
        f"(`bench/test_devices_bench.py`): {'; '.join(f'`{d}` {n}' for d, n in names.items())}. "
        "No GPU was available for this run.",
    ]
    if table:
        lines += [
            "",
            "Kernel time, ns per fovea-op at batch 256 (best of 7 rounds):",
            "",
            "| op | " + " | ".join(devices) + " |",
            "|---|" + "---:|" * len(devices),
        ]
        for op, row in table.items():
            cells = " | ".join(f"{row[d]:,.0f}" if d in row else "-" for d in devices)
            lines.append(f"| {op} | {cells} |")
    cmo = [e for e in _entries(path, "pipeline") if e["extra_info"]["detector"] == "cmo"]
    if pipelines:
        lines += [
            "",
            "The detector on the 4650 x 1280 mosaic (12 frames, best of 2 rounds), its soft-core "
            "mode as the detector chose it for the device:",
            "",
            "| device | mode | ms/frame | frames/s | vs CMO (OpenCV) |",
            "|---|---|---:|---:|---:|",
        ]
        cmo_seconds = cmo[0]["stats"]["min"] / cmo[0]["extra_info"]["frames"] if cmo else None
        for entry in pipelines:
            info = entry["extra_info"]
            seconds = entry["stats"]["min"] / info["frames"]
            ratio = f"{cmo_seconds / seconds:.2f}x" if cmo_seconds else "-"
            lines.append(
                f"| {info['device']} | {info['soft_core'].get('mode', '?')} | "
                f"{seconds * 1e3:,.1f} | {1 / seconds:,.1f} | {ratio} |"
            )
    return lines
