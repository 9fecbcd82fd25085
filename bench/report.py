"""Turn a pytest-benchmark JSON file into bench/RESULTS.md.

Usage: python -m bench.report RESULTS.json OUTPUT.md (from the checkout's root)

A run of the whole suite (``make bench``) writes OUTPUT.md anew.  A run of some benchmark modules
only (no per-op benchmarks in RESULTS.json) replaces the sections of OUTPUT.md it renders and
keeps the others, each replaced section naming the commands of its run.

Every ratio is between numbers of the same run: foveacl beside OpenCV on this machine, beside the
NumPy copy that bounds a standalone op's memory traffic, and beside the paper's FPGA as the cycle
model (foveacl.machine.cycle_model) gives it.  When ``make evaluation`` has written its reports
beside OUTPUT.md (``evaluation/SUITE/``), the detection results on the simulator's suites are
included.
"""

from __future__ import annotations

import csv
import json
import math
import platform
import sys
from collections import defaultdict
from pathlib import Path

import cv2
import pyopencl as cl

from bench.api_report import render_api
from bench.devices_report import render_devices
from foveacl import default_device
from foveacl.isa import load_program
from foveacl.machine.cycle_model import FpgaModel, Stream, frame_budget
from foveacl.profiling.catalogue import OPS
from foveacl.profiling.samples import sample_foveas

COMMAND = "make bench"
WINDOW_BINARY = (
    "binary.erode",
    "binary.erode(cross)",
    "binary.dilate",
    "binary.dilate(cross)",
    "binary.remove_single_pixels",
)
WINDOW_GRAY = (
    "gray.local_average",
    "gray.diffusion",
    *(f"gray.edge({o})" for o in (0, 45, 90, 135)),
)
BINARY_TARGET_NS = 100.0
GRAY_TARGET_NS = 5_000.0
TARGET_BATCH = 256
FLOOR_AIM = 0.70

Table = dict[str, dict[int, float]]


def load_softcore(path: Path) -> tuple[dict[tuple[str, int], tuple[float, float]], dict]:
    """((mode, batch) -> (wall s, kernel s)) of the paper program, and (unit -> s per fused op)."""
    runs, op_cost = {}, {}
    for entry in json.loads(path.read_text())["benchmarks"]:
        info = entry["extra_info"]
        if info["kind"] == "softcore":
            runs[info["mode"], info["batch"]] = (entry["stats"]["min"], info["kernel_seconds_min"])
        elif info["kind"] == "fused-op":
            op_cost[info["unit"]] = info["seconds_per_fovea_op"]
    return runs, op_cost


def render_softcore(runs: dict, op_cost: dict) -> list[str]:
    """The soft-core section: modes, foveas per frame beside the model, fused op costs."""
    if not runs:
        return []
    model, stream = FpgaModel(), Stream.parse("3x1920x1080@16.6")
    frame = stream.frame_seconds
    fpga_foveas = frame_budget(model, stream, 4, 50).foveas_per_frame
    lines = [
        "",
        "## Soft core: the paper program (4 gray + 50 binary ops a fovea)",
        "",
        "Foveas per frame for three 16.6 Hz HD streams (20.1 ms) from the kernel time of the fovea "
        f"units; the FPGA model gives {fpga_foveas}. Best of 5 runs.",
        "",
        "| mode | foveas | wall ms | kernel ms | kernel us per fovea | foveas per frame | "
        "vs FPGA |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for (mode, batch), (wall, kernel) in sorted(runs.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        per_frame = frame / (kernel / batch)
        lines.append(
            f"| {mode} | {batch} | {wall * 1e3:,.2f} | {kernel * 1e3:,.2f} | "
            f"{kernel / batch * 1e6:,.1f} | {per_frame:,.0f} | {per_frame / fpga_foveas:.1f}x |"
        )
    lines += ["", "Targets:", ""]
    batches = sorted({batch for _mode, batch in runs})
    for batch in batches:
        if ("fused", batch) in runs:
            per_frame = frame / (runs["fused", batch][1] / batch)
            lines.append(
                f"- fused, {batch} foveas: {per_frame:,.0f} foveas per frame, target >= 450 "
                f"(10x the FPGA): **{_verdict(per_frame, 450, at_least=True)}**"
            )
    if ("fused", 45) in runs and ("step", 45) in runs:
        speedup = runs["step", 45][0] / runs["fused", 45][0]
        lines.append(
            f"- fused over step on 45 foveas (wall time): {speedup:.1f}x, target >= 20x: "
            f"**{_verdict(speedup, 20, at_least=True)}**"
        )
    for unit, target in (("binary", 50e-9), ("gray", 5e-6)):
        if unit in op_cost:
            cost = op_cost[unit]
            lines.append(
                f"- one {unit} op inside a fused program: {cost * 1e9:,.0f} ns per fovea "
                f"(the difference of two programs), target <= {target * 1e9:,.0f} ns: "
                f"**{_verdict(cost, target)}**"
            )
    if "binary" in op_cost and "binary-pointwise" in op_cost:
        floor = op_cost["binary-pointwise"]
        lines.append(
            f"  - of it, a pointwise binary op (`binary.not`: the fovea's loads and stores and "
            f"its flags, no window) costs {floor * 1e9:,.0f} ns in the same run: the 3x3 "
            f"window's shifts and lane moves are the other "
            f"{(op_cost['binary'] - floor) * 1e9:,.0f} ns"
        )
    return lines


FPGA_PIXEL_CLOCK = 165e6
"""The FPGA preprocessor's pixel clock: one pixel a cycle (paper section 6)."""
PREPROCESSOR_TARGET_MPX = 660.0
"""Issue 14's target for the whole preprocessor chain: 4x the FPGA's pixel clock."""
PREPROCESSOR_AIM_MPX = 1_000.0
"""Issue 14's aim for it: 1 Gpx/s."""


def render_preprocessor(path: Path) -> list[str]:
    """The preprocessor section: Mpx/s of the whole chain beside OpenCV, the FPGA and the memory
    floor."""
    times: dict[tuple[str, str], tuple[float, int]] = {}
    floors: dict[tuple[str, str], dict] = {}
    for entry in json.loads(path.read_text())["benchmarks"]:
        info = entry["extra_info"]
        if info["kind"] == "preproc":
            times[info["frame"], info["chain"]] = (entry["stats"]["min"], info["pixels"])
        elif info["kind"] == "preproc-floor":
            floors[info["frame"], info["copy"]] = info
    if not times:
        return []
    lines = [
        "",
        "## Full-frame preprocessor: the whole chain per frame",
        "",
        "Contrast, edge density, space-variant threshold, tile counts, fovea placement and fovea "
        "DMA (up to 45 foveas into device memory), frame upload included; the OpenCV chain does "
        "the same arithmetic with cv2.filter2D, cv2.boxFilter, NumPy and the same placement. Best "
        "of 7 runs.",
        "",
        "| frame | foveacl ms | foveacl Mpx/s | OpenCV ms | OpenCV Mpx/s | foveacl / FPGA (165 "
        "Mpx/s) | time vs OpenCV |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    targets = []
    for frame in sorted({frame for frame, _chain in times}):
        ours, pixels = times.get((frame, "foveacl"), (float("nan"), 1))
        theirs, _ = times.get((frame, "opencv"), (float("nan"), 1))
        rate = pixels / ours / 1e6
        lines.append(
            f"| {frame} | {ours * 1e3:,.1f} | {rate:,.0f} | {theirs * 1e3:,.1f} | "
            f"{pixels / theirs / 1e6:,.0f} | {rate * 1e6 / FPGA_PIXEL_CLOCK:.2f}x | "
            f"{ours / theirs:.2f}x |"
        )
        target, aim = PREPROCESSOR_TARGET_MPX, PREPROCESSOR_AIM_MPX
        targets.append(
            f"- {frame}: {rate:,.0f} Mpx/s, issue 14's target >= {target:,.0f} (4x the FPGA): "
            f"**{_verdict(rate, target, at_least=True)}**, aim {aim:,.0f}: "
            f"**{_verdict(rate, aim, at_least=True)}**; {ours / theirs:.2f}x the OpenCV chain's "
            f"time, target <= 2x: **{_verdict(ours / theirs, 2.0)}**"
        )
    return [*lines, *_preprocessor_floor(times, floors), "", "Targets:", "", *targets]


def _preprocessor_floor(
    times: dict[tuple[str, str], tuple[float, int]], floors: dict[tuple[str, str], dict]
) -> list[str]:
    """The memory floor beside the chain: the bytes a pixel it must move at least, at the copy
    bandwidths measured in the same run."""
    if not floors:
        return []
    lines = [
        "",
        "The memory floor, same run: the bytes a pixel the chain must move at least (the "
        "upload's read and write, one read by the sweep, the packed candidates written and read "
        "back, the foveas read and written by the DMA; `chain_bytes` in "
        "`bench/test_preprocess_bench.py`), at the bandwidth of a copy of the frame's bytes "
        "(NumPy) and of its frame memory (clEnqueueCopyBuffer), each counted as its read and "
        "write. The share is the chain's rate over the floor's.",
        "",
        "| frame | bytes a pixel | copy | GB/s | floor Mpx/s | foveacl's share of the floor |",
        "|---|---:|---|---:|---:|---:|",
    ]
    for frame, copy in sorted(floors):
        info = floors[frame, copy]
        ours, pixels = times.get((frame, "foveacl"), (float("nan"), 1))
        floor = info["floor_mpx_per_second"]
        lines.append(
            f"| {frame} | {info['bytes_per_pixel']:.2f} | {copy} | "
            f"{info['bytes_per_second'] / 1e9:.1f} | {floor:,.0f} | "
            f"{pixels / ours / 1e6 / floor:.0%} |"
        )
    return lines


PAPER_FPS = 20.0
"""The paper's mosaic rate: 4650 x 1280 at 20 frames per second, 120 MB/s."""
DETECTOR_FPS = 80.0
"""Issue 14's target for the whole detector on the mosaic on 2 cores."""


def render_pipeline(path: Path) -> list[str]:
    """The detector section: frames per second of the whole pipeline, and where the time goes."""
    runs = _pipeline_runs(path, "pipeline")
    if not runs:
        return []
    program = load_program("detect")
    gray_ops = sum(i.op.unit == "gray" for i in program)
    binary_ops = sum(i.op.unit == "binary" for i in program)
    model = FpgaModel()
    budget = frame_budget(model, Stream.parse("4650x1280@20"), gray_ops, binary_ops)
    lines = [
        "",
        "## Detector pipeline: 4650 x 1280 mosaic frames, end to end",
        "",
        "Preprocessing, fovea DMA, the fused `detect` program (up to 45 foveas), labelling, the "
        "cloud-edge probe and the tracker, per frame, frames in memory (decoding excluded); the "
        "CMO baseline does its whole filter in OpenCV on the same frames and shares the tracker. "
        "Best of 5 rounds of 12 frames.",
        "",
        "| detector | ms/frame | frames/s | vs the paper's 20 frames/s | MB/s of mosaic |",
        "|---|---:|---:|---:|---:|",
    ]
    pixels = 4650 * 1280
    for name, (seconds, _info) in sorted(runs.items()):
        fps = 1 / seconds
        lines.append(
            f"| {name} | {seconds * 1e3:,.1f} | {fps:,.1f} | {fps / PAPER_FPS:.2f}x | "
            f"{fps * pixels / 1e6:,.0f} |"
        )
    lines += [
        "",
        f"FPGA budget model for the same program ({gray_ops} gray, {binary_ops} binary ops a "
        f"fovea): {model.fovea_seconds(gray_ops, binary_ops) * 1e6:,.0f} us a fovea on the busier "
        f"unit, {budget.foveas_per_frame} foveas in a 50 ms frame of the mosaic at 20 frames/s.",
    ]
    if "foveacl" in runs:
        seconds, info = runs["foveacl"]
        lines += _stage_table(info["stage_seconds_per_frame"])
        fps = 1 / seconds
        lines += [
            "",
            "Targets:",
            "",
            f"- {fps:,.1f} frames/s, target >= 20 (the paper's data rate): "
            f"**{_verdict(fps, 20, at_least=True)}**; aim 40: "
            f"**{_verdict(fps, 40, at_least=True)}**; issue 14's target >= {DETECTOR_FPS:.0f}: "
            f"**{_verdict(fps, DETECTOR_FPS, at_least=True)}**",
        ]
        if "cmo" in runs:
            lines.append(f"- {runs['cmo'][0] / seconds:.2f}x the CMO baseline's frame rate")
    return lines


def _pipeline_runs(path: Path, kind: str) -> dict[str, tuple[float, dict]]:
    """Per detector, the best seconds a frame of the pipeline benchmarks of ``kind``, and their
    extra info."""
    runs = {}
    for entry in json.loads(path.read_text())["benchmarks"]:
        info = entry["extra_info"]
        if info["kind"] == kind:
            runs[info["detector"]] = (entry["stats"]["min"] / info["frames"], info)
    return runs


def _stage_table(stages: dict[str, float]) -> list[str]:
    """Where foveacl's time goes, from a pipeline benchmark's seconds a frame per stage."""
    total = sum(stages.values())
    lines = ["", "Where foveacl's time goes (last round, ms a frame):", "",
             "| stage | ms/frame | share |", "|---|---:|---:|"]  # fmt: skip
    for stage, stage_seconds in stages.items():
        lines.append(f"| {stage} | {stage_seconds * 1e3:,.2f} | {stage_seconds / total:.0%} |")
    return lines


def render_clutter_pipeline(path: Path) -> list[str]:
    """The detector among cloud edges: frames per second of the whole pipeline on camera frames
    that give tens of objects a frame, and where the time goes."""
    runs = _pipeline_runs(path, "pipeline-clutter")
    if not runs:
        return []
    frames = next(iter(runs.values()))[1]["frames"]
    lines = [
        "",
        "## Detector pipeline among cloud edges: 960 x 1280 camera frames, end to end",
        "",
        f"The shipped detector and tracker (default parameters) on the first {frames} frames of a "
        "dev encounter rendered with the physics (fractal cumulus, terrain, sensor noise; the "
        "intruder still kilometres away): the cloud edges leave tens of objects a frame to probe, "
        "merge and track. Frames in memory, best of 5 rounds.",
        "",
        "| detector | objects a frame | ms/frame | frames/s | vs the paper's 20 frames/s |",
        "|---|---:|---:|---:|---:|",
    ]
    for name, (seconds, info) in sorted(runs.items()):
        fps = 1 / seconds
        lines.append(
            f"| {name} | {info['detections_per_frame']:,.0f} | {seconds * 1e3:,.1f} | "
            f"{fps:,.1f} | {fps / PAPER_FPS:.2f}x |"
        )
    if "foveacl" in runs:
        seconds, info = runs["foveacl"]
        lines += _stage_table(info["stage_seconds_per_frame"])
        if "cmo" in runs:
            lines += ["", f"- {runs['cmo'][0] / seconds:.2f}x the CMO baseline's frame rate"]
    return lines


SOAK_MAX_GROWTH = 0.05
"""Largest growth of the resident set size that a soak run may show (bench/test_soak_bench.py)."""


def render_soak(path: Path) -> list[str]:
    """The soak section: frame rate and resident set size over the long runs."""
    runs = [
        entry["extra_info"]
        for entry in json.loads(path.read_text())["benchmarks"]
        if entry["extra_info"].get("kind") == "soak"
    ]
    if not runs:
        return []
    lines = [
        "",
        "## Soak: memory over long runs",
        "",
        "`bench/test_soak_bench.py`: synthetic frames (sky gradient, drifting cloud edges, sensor "
        "noise, a crossing intruder) cycled so that tracks are confirmed, lost and made anew all "
        "run long. The resident set size is taken after the warm-up (kernel builds, caches, "
        "pools) and at the end.",
        "",
        "| run | frames | frames/s | RSS after warm-up (MiB) | RSS at the end (MiB) | largest "
        "(MiB) | growth |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    targets = []
    for run in runs:
        growth = run["rss_growth"]
        lines.append(
            f"| {run['what']} | {run['frames']:,} | {run['frames_per_second']:,.1f} | "
            f"{run['rss_warm_mib']:,.1f} | {run['rss_end_mib']:,.1f} | {run['rss_max_mib']:,.1f} "
            f"| {growth:+.2%} |"
        )
        targets.append(
            f"- {run['what']}: RSS growth {growth:+.2%}, target < {SOAK_MAX_GROWTH:.0%}: "
            f"**{_verdict(growth, SOAK_MAX_GROWTH)}**"
        )
    return [*lines, "", "Targets:", "", *targets]


SUITES = {
    "standard": "the standard suite: 12 encounters (3 geometries x 4 skies), 3200 m to 450 m",
    "long": "the long-range suite: 4 encounters from 5000 m to 2500 m",
    "test": "the test suite (physics): 24 encounters from 5-8 km to 450 m at 10-40 km visibility",
    "empty": "the empty suite (physics): 10,450 frames of cloud edges, terrain and glare, no "
    "intruder",
}


def _csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def _number(text: str) -> float:
    return float(text) if text not in ("", None) else math.nan


def _far_share(report: Path, name: str, min_visibility_km: float = 15.0) -> tuple[float, int]:
    """The share of encounters at visibility >= ``min_visibility_km`` confirmed at 2 km or more
    (``conditions.csv``), and how many encounters that is; NaN, 0 without conditions."""
    if not (report / "conditions.csv").is_file():
        return math.nan, 0
    confirmed = encounters = 0.0
    for row in _csv(report / "conditions.csv"):
        if row["set"] != name or row["condition"] != "visibility":
            continue
        if float(row["value"].split()[0]) >= min_visibility_km:
            count = int(row["encounters"])
            encounters += count
            confirmed += _number(row["confirmed >= 2 km"]) * count if count else 0.0
    return (confirmed / encounters if encounters else math.nan), int(encounters)


TARGET_SUITES = ("test", "empty")
"""The suites issue 11's targets are reported on (the others are kept for continuity)."""


def _percent(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{value:.0%}"


def _metres(value: float) -> str:
    return "n/a" if math.isnan(value) else f"{value:,.0f}"


def _suite_lines(report: Path, title: str, targets: bool) -> list[str]:
    """One suite's table and, with ``targets``, its verdicts against issue 11's targets."""
    sets = {row["set"]: row for row in _csv(report / "summary.csv")}
    lines = [
        "",
        f"### On {title}",
        "",
        "| set | detector | detected | at >= 2 km (V >= 15 km) | median first range (m) | "
        "TTC RMS 0.5-1 km | false tracks | frames | false tracks / 10k frames | "
        "false tracks / h |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    found = {}
    for name, row in sets.items():
        share, counted = _far_share(report, name)
        frames = sum(int(r["frames"]) for r in _csv(report / name / "metrics.csv")[:-1])
        false_tracks = int(_csv(report / name / "metrics.csv")[-1]["false tracks"])
        per_10k = false_tracks / frames * 1e4 if frames else math.nan
        first, ttc = _number(row["first range (m)"]), _number(row.get("TTC RMS", ""))
        found[name] = (share, per_10k, first, ttc, int(row["encounters"] or 0))
        lines.append(
            f"| {name} | {row['detector']} | {row['detected']} / {row['encounters']} | "
            f"{_percent(share)} of {counted} | {_metres(first)} | {_percent(ttc)} | "
            f"{false_tracks} | {frames:,} | {per_10k:.1f} | {_number(row['false tracks/h']):,.0f} |"
        )
    ours, cmo = found.get("default"), found.get("baseline-cmo")
    if ours is None or not targets:
        return lines
    lines.append("")
    if ours[4]:
        lines += [
            f"- confirmed at 2,000 m or more (visibility >= 15 km) in {ours[0]:.0%} of "
            f"encounters, target >= 90%: **{_verdict(ours[0], 0.9, at_least=True)}**",
            f"- median first confirmation {ours[2]:,.0f} m, target >= 3,000 m: "
            f"**{_verdict(ours[2], 3000.0, at_least=True)}**",
            f"- time to collision {ours[3]:.0%} RMS between 500 and 1,000 m, target <= 15%: "
            f"**{_verdict(ours[3], 0.15)}**",
        ]
    lines.append(
        f"- {ours[1]:.1f} false tracks per 10,000 frames, target <= 1: **{_verdict(ours[1], 1.0)}**"
    )
    if cmo is not None and ours[4]:
        beyond = ours[2] >= 1.1 * cmo[2] and ours[1] <= cmo[1]
        lines.append(
            f"- median first range {ours[2]:,.0f} m against CMO's {cmo[2]:,.0f} m "
            f"({ours[2] / cmo[2]:.2f}x), at {ours[1]:.1f} against {cmo[1]:.1f} false tracks per "
            f"10,000 frames; target >= 1.1x at no more false tracks: "
            f"**{'met' if beyond else 'MISSED'}**"
        )
    elif cmo is not None:
        lines.append(f"- CMO through the same tracker: {cmo[1]:.1f} false tracks per 10,000 frames")
    return lines


def render_evaluation(folder: Path) -> list[str]:
    """The detection section: ``make evaluation``'s reports, ours beside the CMO baseline."""
    lines = []
    for suite, title in SUITES.items():
        report = folder / suite
        if (report / "summary.csv").is_file():
            lines += _suite_lines(report, title, suite in TARGET_SUITES)
    if not lines:
        return []
    return [
        "",
        "## Detection on the simulator's suites (`make evaluation`)",
        "",
        "`foveacl simulate --suite NAME --out suites/NAME` (every default is tuned on `dev` only), "
        "then `foveacl evaluate suites/NAME "
        "--baseline cmo --out bench/evaluation/NAME`: foveacl's detector with its defaults "
        "(`default`) beside the CMO baseline (`baseline-cmo`), both through the same tracker; a "
        "first detection is the first frame a confirmed track is paired with the intruder. "
        "Tables, per-condition tables and plots (detection rate against range, per visibility; "
        "first-confirmation ranges; the trade-off): `bench/evaluation/NAME/`.",
        *lines,
    ]


def load(path: Path) -> tuple[Table, Table, dict[str, float], dict[int, float], dict]:
    """Wall and kernel ns per fovea-op, OpenCV ns per call, floor ns per fovea, machine info."""
    data = json.loads(path.read_text())
    wall: Table = defaultdict(dict)
    kernel: Table = defaultdict(dict)
    opencv: dict[str, float] = {}
    floor: dict[int, float] = {}
    for entry in data["benchmarks"]:
        info = entry["extra_info"]
        if info["kind"] not in ("foveacl", "opencv", "floor") or "launches" not in info:
            continue
        per_fovea = 1e9 / (info["launches"] * info["batch"])
        if info["kind"] == "foveacl":
            wall[info["op"]][info["batch"]] = entry["stats"]["min"] * per_fovea
            if "kernel_seconds_min" in info:
                kernel[info["op"]][info["batch"]] = info["kernel_seconds_min"] * per_fovea
        elif info["kind"] == "opencv":
            opencv[info["op"]] = entry["stats"]["min"] * per_fovea
        elif info["kind"] == "floor":
            floor[info["batch"]] = entry["stats"]["min"] * per_fovea
    return wall, kernel, opencv, floor, data.get("machine_info", {})


def _verdict(value: float, target: float, at_least: bool = False) -> str:
    """ "met" when value is at most (or, with at_least, at least) the target."""
    return "met" if (value >= target if at_least else value <= target) else "MISSED"


def _cells(row: dict[int, float], batches: list[int]) -> str:
    return " | ".join(f"{row[b]:,.0f}" if b in row else "-" for b in batches)


def _op_table(title: str, note: str, table: Table, batches, opencv, fpga) -> list[str]:
    lines = [
        f"## {title}",
        "",
        note,
        "",
        "| op | "
        + " | ".join(f"batch {b}" for b in batches)
        + f" | OpenCV ns/call | OpenCV / ours ({TARGET_BATCH}) | FPGA ns/op "
        f"| FPGA / ours ({TARGET_BATCH}) |",
        "|---|" + "---:|" * (len(batches) + 4),
    ]
    for spec in OPS:
        row = table.get(spec.name, {})
        ours, cv, model = row.get(TARGET_BATCH), opencv.get(spec.name), fpga[spec.name]
        ratios = (
            f"{cv:,.0f} | {cv / ours:.1f}x | {model:,.0f} | {model / ours:.1f}x"
            if ours and cv
            else "- | - | - | -"
        )
        lines.append(f"| {spec.name} | {_cells(row, batches)} | {ratios} |")
    return lines


def render(wall: Table, kernel: Table, opencv, floor, machine: dict) -> str:
    model = FpgaModel()
    samples = sample_foveas(256, seed=0)
    fpga = {spec.name: spec.fpga_seconds(model, samples) * 1e9 for spec in OPS}
    batches = sorted({b for row in wall.values() for b in row})
    device = default_device()
    cpu = machine.get("cpu", {})
    lines = [
        "# Benchmark results",
        "",
        f"Produced by `{COMMAND}` (pytest-benchmark, then `bench/report.py`); every ratio below is "
        "between numbers of this one run.",
        "",
        f"- CPU: {cpu.get('brand_raw', platform.processor() or 'unknown')}, "
        f"{cpu.get('count', '?')} cores",
        f"- OpenCL device: {device.name} ({device.device.version.strip()})",
        f"- pyopencl {cl.VERSION_TEXT}, OpenCV {cv2.__version__}, "
        f"Python {platform.python_version()}",
        "- A round queues launches of one op on a device-resident batch and waits once. "
        "**Kernel time** sums the launches' OpenCL profiling events; **wall time** is the round's "
        "duration, Python API overhead included. Both are divided by launches x foveas. Every "
        "figure is the best of 15 rounds: on a shared 2-core VM medians move by 30% between "
        "runs, minima much less, and the VM a run lands on moves every figure, OpenCV's too: "
        "compare the ratios of one run, not absolute times across runs.",
        "- OpenCV: per call on one 128x128 fovea, from rounds of back-to-back calls (float32 gray, "
        "uint8 binary; scikit-image for reconstruct).",
        "- FPGA: the paper's Spartan-6 from the cycle model (gray op 16,384 cycles at 150 MHz, "
        "binary op 129 cycles; reconstruct: the parallel iterations the sample masks need "
        "x 0.86 us).",
        "",
    ]
    lines += _op_table(
        "Kernel time, ns per fovea-op",
        "What the device spends on the op (OpenCL profiling events).",
        kernel,
        batches,
        opencv,
        fpga,
    )
    lines.append("")
    lines += _op_table(
        "Wall time, ns per fovea-op",
        "What a Python caller of the op API sees, host overhead included (about 10 us a call).",
        wall,
        batches,
        opencv,
        fpga,
    )
    pack = wall.get("binary.pack+unpack", {})
    if pack:
        lines += [
            "",
            f"binary.pack + unpack, host round trip (wall, ns per fovea): {_cells(pack, batches)} "
            f"at batches {', '.join(map(str, batches))}.",
        ]
    lines += [
        "",
        "## Binary 3x3 ops against the memory floor",
        "",
        "A standalone op moves 4 KiB per fovea (2 KiB in, 2 KiB out). The floor is a NumPy copy of "
        "that traffic in the same run; the fraction is floor / kernel time (aim: at least "
        f"{FLOOR_AIM:.0%}).",
        "",
        "| op | " + " | ".join(f"batch {b}" for b in batches) + " |",
        "|---|" + "---:|" * len(batches),
        f"| memory floor, ns | {_cells(floor, batches)} |",
    ]
    for name in WINDOW_BINARY:
        row = kernel.get(name, {})
        lines.append(
            f"| {name} | "
            + " | ".join(
                f"{row[b]:,.0f} ns ({floor[b] / row[b]:.0%})" if b in row and b in floor else "-"
                for b in batches
            )
            + " |"
        )
    lines += ["", f"## Targets (batch {TARGET_BATCH})", ""]
    blur = opencv.get("gray.local_average")
    for names, target, anchor in (
        (WINDOW_BINARY, BINARY_TARGET_NS, ""),
        (WINDOW_GRAY, GRAY_TARGET_NS, f"; one cv2.blur call {blur:,.0f} ns" if blur else ""),
    ):
        for name in names:
            k, w = kernel.get(name, {}).get(TARGET_BATCH), wall.get(name, {}).get(TARGET_BATCH)
            if k is not None and w is not None:
                lines.append(
                    f"- {name}: kernel {k:,.0f} ns per fovea-op (**{_verdict(k, target)}**, "
                    f"target <= {target:,.0f} ns, {fpga[name] / k:.1f}x the FPGA); wall "
                    f"{w:,.0f} ns (**{_verdict(w, target)}**){anchor}"
                )
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    results, output = Path(argv[1]), Path(argv[2])
    wall, kernel, opencv, floor, machine = load(results)
    runs, op_cost = load_softcore(results)
    sections = (
        render_softcore(runs, op_cost)
        + render_api(results)
        + render_preprocessor(results)
        + render_pipeline(results)
        + render_clutter_pipeline(results)
        + render_devices(results)
        + render_soak(results)
    )
    if wall:
        text = render(wall, kernel, opencv, floor, machine) + "\n".join(
            sections + render_evaluation(output.parent / "evaluation")
        )
    elif sections and output.is_file():
        text = merge_sections(output.read_text(), sections, _command(results, output))
    else:
        print(f"{results}: no foveacl benchmarks in the file", file=sys.stderr)
        return 1
    output.write_text(text.rstrip("\n") + "\n")
    print(f"wrote {output}")
    return 0


def _command(results: Path, output: Path) -> str:
    """The commands that made a partial run's sections: its benchmark modules, this report."""
    data = json.loads(results.read_text())
    modules = sorted({e["fullname"].split("::")[0] for e in data["benchmarks"]})
    machine = data.get("machine_info", {})
    cpu = machine.get("cpu", {})
    load = machine.get("load_average")
    shared = f", load average {load[1]:.1f} over the run's last 5 minutes" if load else ""
    return (
        f"python -m pytest {' '.join(modules)} --benchmark-json={results}; "
        f"python -m bench.report {results} {output}` (one run; CPU: "
        f"{cpu.get('brand_raw', platform.processor() or 'unknown')}, {cpu.get('count', '?')} "
        f"cores{shared}"
    )


def merge_sections(existing: str, sections: list[str], command: str) -> str:
    """``existing`` with each of its ``## `` sections that ``sections`` renders replaced (new
    ones added before the detection results), each marked with the ``command`` of its run."""

    def split(lines: list[str]) -> tuple[list[str], dict[str, list[str]]]:
        head, parts, current = [], {}, None
        for line in lines:
            if line.startswith("## "):
                current = parts.setdefault(line, [])
            (head if current is None else current).append(line)
        return head, parts

    head, old = split(existing.splitlines())
    _none, new = split(sections)
    for body in new.values():
        while body and not body[-1]:
            body.pop()
        body[1:1] = ["", f"This section: `{command})."]
        body.append("")
    merged = {}
    for heading, body in old.items():
        if heading.startswith("## Detection on") and heading not in new:
            merged.update({h: b for h, b in new.items() if h not in old})
        merged[heading] = new.get(heading, body)
    merged.update({h: b for h, b in new.items() if h not in merged})
    return "\n".join(head + [line for body in merged.values() for line in body])


if __name__ == "__main__":
    sys.exit(main(sys.argv))
