"""The op-API section of bench/RESULTS.md: ``bench/test_api_bench.py``'s numbers.

The chained and ``out=`` forms at batch 256 on each CPU runtime, the call overhead of one fovea
against a bare enqueue, and the anchors of the same pixels, each figure a ratio of this one run.
"""

from __future__ import annotations

import json
from pathlib import Path

CHAINED_TARGET = 1.2
CALL_TARGET = 2.0
ANCHORS = (
    ("opencv-fovea", "OpenCV per fovea"),
    ("opencv-mosaic", "OpenCV, one 2048x2048 mosaic"),
    ("pyclesperanto-mosaic", "pyclesperanto, 2048x2048 mosaic"),
    ("floor", "memory floor"),
)


def _per_unit(entry: dict) -> float:
    """Best seconds of a round divided by the foveas (or calls) it covers, in ns."""
    info = entry["extra_info"]
    return entry["stats"]["min"] / (info.get("foveas") or info["calls"]) * 1e9


def render_api(path: Path) -> list[str]:
    """Markdown lines of the section; none without the runs."""
    entries = [e for e in json.loads(path.read_text())["benchmarks"]]
    forms = {
        (e["extra_info"]["op"], e["extra_info"]["device"], form): e["extra_info"][f"{form}_seconds"]
        / e["extra_info"]["foveas"]
        * 1e9
        for e in entries
        if e["extra_info"]["kind"] == "api-forms"
        for form in ("out", "chained")
    }
    if not forms:
        return []
    anchors = {
        (e["extra_info"]["op"], e["extra_info"]["anchor"]): _per_unit(e)
        for e in entries
        if e["extra_info"]["kind"] == "api-anchor"
    }
    calls = {
        (e["extra_info"]["op"], form): e["extra_info"][f"{form}_seconds"]
        / e["extra_info"]["calls"]
        * 1e9
        for e in entries
        if e["extra_info"]["kind"] == "api-calls"
        for form in ("bare", "op")
    }
    names = {
        e["extra_info"]["device"]: e["extra_info"]["device_name"]
        for e in entries
        if e["extra_info"]["kind"] == "api-forms"
    }
    ops = sorted({op for op, _device, _form in forms})
    devices = list(names)
    lines = [
        "",
        "## The op API as users call it: 256 foveas of 128x128, and one",
        "",
        "`bench/test_api_bench.py`, one run: ns per fovea, best of 15 rounds of 16 launches "
        "waited once, both forms in every round (their order alternating); the chained form "
        "makes a fresh result a call (from the queue's memory pool), the `out=` form writes one "
        "batch. Devices: "
        f"{'; '.join(f'`{d}` {n}' for d, n in names.items())}.",
        "",
        "| op | device | `op(x, out=y)` | `x = op(x)` | chained / out= |",
        "|---|---|---:|---:|---:|",
    ]
    targets = []
    for op in ops:
        for device in devices:
            out, chained = forms.get((op, device, "out")), forms.get((op, device, "chained"))
            if out is None or chained is None:
                continue
            ratio = chained / out
            lines.append(f"| {op} | {device} | {out:,.0f} | {chained:,.0f} | {ratio:.2f}x |")
            targets.append(
                f"- {op} on {device}: chained {ratio:.2f}x the out= form, target <= "
                f"{CHAINED_TARGET}x: **{'met' if ratio <= CHAINED_TARGET else 'MISSED'}**"
            )
    home = devices[0]
    lines += [
        "",
        f"Anchors on the same pixels, same run (ns per fovea; ours: the out= form on `{home}`; "
        "the mosaic calls cover the 256 foveas as one image; the floor is a NumPy copy of the "
        "op's traffic, 2 KiB in and out a binary fovea, 64 KiB a gray one):",
        "",
        "| op | ours | " + " | ".join(title for _key, title in ANCHORS) + " |",
        "|---|---:|" + "---:|" * len(ANCHORS),
    ]
    for op in ops:
        ours = forms.get((op, home, "out"))
        cells = []
        for key, _title in ANCHORS:
            value = anchors.get((op, key))
            cells.append(
                "-" if value is None or not ours else f"{value:,.0f} ({value / ours:.1f}x)"
            )
        lines.append(f"| {op} | {ours:,.0f} | " + " | ".join(cells) + " |")
    lines += ["", "(x: the anchor's time over ours; the floor's below 1x is the share of the "
              "memory limit ours reaches.)"]  # fmt: skip
    if calls:
        lines += [
            "",
            "One fovea a call, rounds of 512 back-to-back calls waited once, both in every round "
            "(us a call): the op API on device-resident batches with `out=` against a bare "
            "pyopencl enqueue of the same kernel, a cached `cl.Kernel` whose arguments were set "
            "once:",
            "",
            "| op | bare enqueue | op API | op API / bare |",
            "|---|---:|---:|---:|",
        ]
        for op in ops:
            bare, api = calls.get((op, "bare")), calls.get((op, "op"))
            if bare is None or api is None:
                continue
            lines.append(f"| {op} | {bare / 1e3:,.1f} | {api / 1e3:,.1f} | {api / bare:.1f}x |")
            targets.append(
                f"- {op}, one fovea: the op API's call {api / bare:.1f}x a bare enqueue, target "
                f"<= {CALL_TARGET}x: **{'met' if api / bare <= CALL_TARGET else 'MISSED'}**"
            )
    return [*lines, "", "Targets:", "", *targets]
