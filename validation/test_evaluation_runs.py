"""``foveacl evaluate`` end to end: result folders, sweeps with the CMO detector, failing jobs,
local worker processes against a Dask ``LocalCluster``, and the report files; and the evaluation's
layering: no OpenCL loaded (the detector comes in as a runner; .importlinter states the
static contract, validation/test_lint.py checks it)."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import cv2
import distributed
import pytest

from foveacl.cli import main
from foveacl.errors import InputValueError
from foveacl.evaluation.evaluation import evaluate
from foveacl.evaluation.groundtruth import discover
from foveacl.pipeline import run_on_sequence
from foveacl.sim.geometry import Encounter
from foveacl.sim.sequence import Camera, Scenario, render

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

SWEEP = (
    'detector = "cmo"\n[params]\nmax_coast = 5\nclear_surroundings = 0.5\n'
    "[grid]\nthreshold = [12.0, 40.0]\n"
)
"""Two CMO thresholds; 20-frame encounters confirm by M-of-N on clear sky
(:mod:`validation.quick_confirm`)."""
PLOTS = ("detection_rate_vs_range.png", "first_detection_range.png", "tradeoff.png")
OPENCL = (
    "pyopencl", "foveacl.runtime", "foveacl.ops", "foveacl.scheduler", "foveacl.pipeline",
    "foveacl.frontend.preprocessor",
)  # fmt: skip
"""Modules (and packages) of the OpenCL side that the evaluation must not import."""
ENTRY_MODULES = ("foveacl.evaluation.evaluation", "foveacl.evaluation.report",
                 "foveacl.evaluation.jobs")  # fmt: skip


@pytest.fixture(scope="module")
def sequences(tmp_path_factory):
    """Two tiny rendered encounters (160 x 128 pixels, 20 frames at 10 Hz)."""
    root = tmp_path_factory.mktemp("sequences")
    for name, sky in (("clear", "clear"), ("cumulus", "cumulus")):
        scenario = Scenario(
            Encounter("headon", 900.0), sky, seed=3, camera=Camera(160, 128, 0.1), fps=10,
            frames=20,
        )  # fmt: skip
        render(scenario, root / name)
    return root


def ground_truth_as_results(sequences, folder):
    """A result folder holding every sequence's ground truth (a perfect tracker)."""
    folder.mkdir()
    for gt in discover(sequences):
        lines = [f"{int(f)},{int(o) + 1},{x:g},{y:g},{w:g},{h:g},1,-1,-1,-1" for f, o, x, y, w, h
                 in gt.boxes]  # fmt: skip
        (folder / f"{gt.name}.txt").write_text("\n".join(lines) + "\n")
    return folder


def read_csv(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def is_png(path):
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and cv2.imread(str(path)) is not None


def test_cli_evaluates_a_result_folder_and_writes_the_report(sequences, tmp_path, capsys):
    results = ground_truth_as_results(sequences, tmp_path / "results")
    out = tmp_path / "report"
    assert main(["evaluate", str(sequences), "--results", str(results), "--out", str(out),
                 "--workers", "1"]) == 0  # fmt: skip
    printed = capsys.readouterr().out
    assert "| set | detector | sequences | failed | MOTA | IDF1 |" in printed
    assert "| results | results | 2 | 0 | 1.000 | 1.000 |" in printed
    rows = read_csv(out / "results" / "metrics.csv")
    assert [row["sequence"] for row in rows] == ["clear", "cumulus", "total"]
    assert all(float(row["MOTA"]) == 1.0 and float(row["IDF1"]) == 1.0 for row in rows)
    assert all(row["FP"] == "0" and float(row["FA/h"]) == 0.0 for row in rows)
    assert all(float(row["MOTP"]) == pytest.approx(1.0) for row in rows)
    summary = read_csv(out / "summary.csv")
    assert len(summary) == 1 and float(summary[0]["recall"]) == 1.0
    for name in PLOTS:
        assert is_png(out / name), name
    for sequence in ("clear", "cumulus"):
        assert is_png(out / "results" / "overlays" / f"{sequence}.png")
    assert "| total |" in (out / "results" / "metrics.md").read_text()
    encounters = read_csv(out / "results" / "encounters.csv")
    assert {row["sequence"] for row in encounters} == {"clear", "cumulus"}


def test_cli_bad_input_is_exit_2_naming_file_and_line(sequences, tmp_path, capsys):
    results = ground_truth_as_results(sequences, tmp_path / "results")
    with open(results / "cumulus.txt", "a") as handle:
        handle.write("21,1,10,10,3,3,1,-1,-1,-1\n")
    assert main(["evaluate", str(sequences), "--results", str(results), "--out",
                 str(tmp_path / "out")]) == 2  # fmt: skip
    error = capsys.readouterr().err
    assert "foveacl: error: " in error and "cumulus.txt:" in error
    assert "frame 21 is outside the sequence's frames 1 to 20" in error
    sweep = tmp_path / "s.toml"
    sweep.write_text('detector = "cmo"\n[grid]\nthreshhold = [1.0]\n')
    assert main(["evaluate", str(sequences), "--sweep", str(sweep)]) == 2
    assert "s.toml:3: detector 'cmo' has no parameter 'threshhold'" in capsys.readouterr().err
    assert main(["evaluate", str(sequences), "--results", str(results), "--sweep", str(sweep)]) == 2
    assert "--results evaluates result files: drop --sweep" in capsys.readouterr().err


def test_a_sweep_with_a_failing_job_finishes_the_others(sequences, tmp_path, capsys):
    sweep = tmp_path / "s.toml"
    sweep.write_text('detector = "cmo"\n[grid]\nlength = [5, 4]\n')  # CMO rejects an even length
    out = tmp_path / "report"
    code = main(["evaluate", str(sequences), "--sweep", str(sweep), "--out", str(out),
                 "--workers", "1", "--no-overlays"])  # fmt: skip
    assert code == 1
    error = capsys.readouterr().err
    assert "job set2 / cumulus failed: ValueError: length: expected an odd" in error
    assert [row["sequence"] for row in read_csv(out / "set1" / "metrics.csv")][-1] == "total"
    summary = {row["set"]: row for row in read_csv(out / "summary.csv")}
    assert summary["set1"]["failed"] == "0" and summary["set1"]["sequences"] == "2"
    assert summary["set2"]["failed"] == "2" and summary["set2"]["MOTA"] == ""
    failures = read_csv(out / "failures.csv")
    assert [(row["set"], row["sequence"]) for row in failures] == [
        ("set2", "clear"), ("set2", "cumulus"),
    ]  # fmt: skip
    assert "## Failed jobs (2)" in (out / "summary.md").read_text()
    for name in PLOTS:
        assert is_png(out / name)


def comparable(report):
    """Every table cell but the timings, NaN made comparable."""

    def cell(value):
        return "nan" if isinstance(value, float) and math.isnan(value) else value

    tables = [[{k: cell(v) for k, v in row.items() if not k.endswith(" s")} for row in s.rows]
              for s in report.sets]  # fmt: skip
    return tables, [s.encounters for s in report.sets], report.failures


def test_local_workers_and_a_dask_cluster_give_the_same_sweep(sequences, tmp_path):
    sweep = tmp_path / "s.toml"
    sweep.write_text(SWEEP)
    local = evaluate(sequences, sweep_file=sweep, workers=2, overlays=False, runner=run_on_sequence)
    assert not local.failures and len(local.sets) == 2
    assert local.sets[0].total["detected"] == 2  # both intruders tracked at 12 grey levels
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    ) as cluster:
        remote = evaluate(
            sequences, sweep_file=sweep, scheduler=cluster.scheduler_address, overlays=False,
            runner=run_on_sequence,
        )  # fmt: skip
    assert comparable(remote) == comparable(local)


def test_a_baseline_runs_beside_the_sweep(sequences, tmp_path, capsys):
    sweep = tmp_path / "s.toml"
    sweep.write_text(
        SWEEP + '[baseline]\ndetector = "foveacl"\nmax_ring_std = 7.5\nclear_surroundings = 0.5\n'
    )
    out = tmp_path / "report"
    code = main(["evaluate", str(sequences), "--sweep", str(sweep), "--out", str(out),
                 "--workers", "1", "--no-overlays"])  # fmt: skip
    assert code == 0
    summary = {row["set"]: row for row in read_csv(out / "summary.csv")}
    assert list(summary) == ["set1", "set2", "baseline-foveacl"]
    assert [row["detector"] for row in summary.values()] == ["cmo", "cmo", "foveacl"]
    assert summary["baseline-foveacl"]["detected"] == "2"
    params = (out / "baseline-foveacl" / "params.json").read_text()
    assert '"max_ring_std": 7.5' in params and '"threshold"' not in params
    assert "Evaluation of cmo beside baseline-foveacl" in (out / "summary.md").read_text()


def test_running_a_detector_needs_a_runner(sequences, tmp_path):
    sweep = tmp_path / "s.toml"
    sweep.write_text(SWEEP)
    with pytest.raises(InputValueError, match=r"pass runner=foveacl\.pipeline\.run_on_sequence"):
        evaluate(sequences, sweep_file=sweep, workers=1)


def test_importing_the_evaluation_loads_no_opencl():
    script = f"import json, sys, {', '.join(ENTRY_MODULES)}\nprint(json.dumps(list(sys.modules)))"
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    loaded = json.loads(done.stdout)
    assert [m for m in loaded if any(m == o or m.startswith(f"{o}.") for o in OPENCL)] == []
