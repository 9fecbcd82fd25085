"""Turn a pytest-benchmark JSON file into bench/RESULTS.md.

Usage: python bench/report.py RESULTS.json OUTPUT.md

Every ratio is between numbers of the same run: foveacl beside OpenCV on this machine, beside the
NumPy copy that bounds a standalone op's memory traffic, and beside the paper's FPGA as the cycle
model (host.fpga_model) gives it.
"""

from __future__ import annotations

import json
import platform
import sys
from collections import defaultdict
from pathlib import Path

import cv2
import pyopencl as cl

from host import default_device
from host.catalogue import OPS
from host.fpga_model import FpgaModel
from host.samples import sample_foveas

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


def load(path: Path) -> tuple[Table, Table, dict[str, float], dict[int, float], dict]:
    """Wall and kernel ns per fovea-op, OpenCV ns per call, floor ns per fovea, machine info."""
    data = json.loads(path.read_text())
    wall: Table = defaultdict(dict)
    kernel: Table = defaultdict(dict)
    opencv: dict[str, float] = {}
    floor: dict[int, float] = {}
    for entry in data["benchmarks"]:
        info = entry["extra_info"]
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


def _verdict(value: float, target: float) -> str:
    return "met" if value <= target else "MISSED"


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
        "figure is the best of 15 rounds: on this shared 2-core VM medians move by 30% between "
        "runs (OpenCV's 3x3 blur alone between 12 and 24 us a call), minima much less.",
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
    wall, kernel, opencv, floor, machine = load(Path(argv[1]))
    if not wall:
        print(f"{argv[1]}: no foveacl benchmarks in the file", file=sys.stderr)
        return 1
    Path(argv[2]).write_text(render(wall, kernel, opencv, floor, machine))
    print(f"wrote {argv[2]}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
