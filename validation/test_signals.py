"""Interrupts: SIGINT and SIGTERM stop ``detect`` after the current frame and keep what the
frames done give; ``evaluate`` takes its workers down with it, and ``simulate --suite`` too,
keeping the sequences done; SIGKILL never leaves a half-written file at a final path (issue 13).
Every command runs in a session of its own, which the test ends whatever happens."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from foveacl import Interrupted
from foveacl.cli import main
from foveacl.evaluation.evaluation import evaluate
from foveacl.evaluation.groundtruth import discover
from foveacl.evaluation.report import write_reports
from foveacl.runtime.host_cpu import RUNTIME_NOTICE
from foveacl.sim.geometry import Encounter
from foveacl.sim.sequence import Camera, Scenario, render
from validation.conftest import folder_files
from validation.quick_confirm import m_of_n_file

FOVEACL = [sys.executable, "-c", "import sys; from foveacl.cli import main; sys.exit(main())"]
FRAMES = 1500


@pytest.fixture(scope="module")
def video(tmp_path_factory) -> Path:
    """A long video of a dark dot crossing a textured sky (192 x 160)."""
    path = tmp_path_factory.mktemp("video") / "flight.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 20, (192, 160))
    rng = np.random.default_rng(0)
    for index in range(FRAMES):
        frame = np.clip(rng.normal(200, 3, (160, 192)), 0, 255).astype(np.uint8)
        frame[70:73, 20 + index % 150 : 23 + index % 150] = 150
        writer.write(cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR))
    writer.release()
    return path


def start(arguments: list[str], cwd: Path) -> subprocess.Popen:
    return subprocess.Popen(
        FOVEACL + arguments, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True,
    )  # fmt: skip


def own_stderr(err: str) -> str:
    """``err`` without the lines OpenCL runtimes print while loading (:data:`RUNTIME_NOTICE`)."""
    return "".join(line for line in err.splitlines(True) if not line.startswith(RUNTIME_NOTICE))


def in_session(session: int) -> list[int]:
    """The processes of a session (ours: the command and whatever it started)."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                if os.getsid(int(entry)) == session:
                    found.append(int(entry))
            except OSError:  # ended meanwhile
                continue
    return found


def end_session(process: subprocess.Popen) -> None:
    """SIGKILL whatever is left of the session the test started."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)
    process.communicate()


def wait_for(condition, seconds: float = 60.0) -> None:
    deadline = time.monotonic() + seconds
    while not condition():
        assert time.monotonic() < deadline, "the command did not get going in time"
        time.sleep(0.05)


def staged(folder: Path, name: str) -> list[Path]:
    return sorted(folder.glob(f".{name}.*partial*"))


def overlay_started(folder: Path) -> bool:
    """The staged overlay holds some frames already."""
    parts = staged(folder, "overlay.mp4")
    return bool(parts) and parts[0].stat().st_size > 20000


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_detect_stops_after_the_current_frame_and_keeps_the_frames_done(
    video, tmp_path, signum, status
):
    outputs = ["--out", "t.txt", "--report", "r.json", "--overlay", "overlay.mp4"]
    quick = ["--params", str(m_of_n_file(tmp_path))]
    process = start(
        ["detect", str(video), *outputs, *quick, "--contact-sheet", "sheet.png"], tmp_path
    )
    try:
        wait_for(lambda: overlay_started(tmp_path))
        process.send_signal(signum)
        _out, err = process.communicate(timeout=120)
    finally:
        end_session(process)
    assert process.returncode == status, err
    assert "Traceback" not in err
    name = signal.Signals(signum).name
    (line,) = [text for text in err.splitlines() if text.startswith("foveacl:")]
    report = json.loads((tmp_path / "r.json").read_text())
    frames = report["frames"]
    assert line == (f"foveacl: detect: stopped by {name} after {frames} frames; the outputs of "
                    "those frames were written")  # fmt: skip
    assert 0 < frames < FRAMES and report["stopped"] == f"stopped by {name} after {frames} frames"
    rows = np.loadtxt(tmp_path / "t.txt", delimiter=",", ndmin=2)
    assert len(rows) and rows[:, 0].max() == frames
    capture = cv2.VideoCapture(str(tmp_path / "overlay.mp4"))
    assert capture.isOpened() and int(capture.get(cv2.CAP_PROP_FRAME_COUNT)) == frames
    assert capture.read()[0]
    assert cv2.imread(str(tmp_path / "sheet.png")) is not None
    assert list(tmp_path.glob(".*partial*")) == []


def test_sigkill_leaves_no_half_written_file_at_a_final_path(video, tmp_path):
    (tmp_path / "t.txt").write_text("an earlier run's tracks\n")
    process = start(["detect", str(video), "--detector", "cmo", "--out", "t.txt",
                     "--report", "r.json", "--overlay", "overlay"], tmp_path)  # fmt: skip
    try:
        wait_for(lambda: len(list((staged(tmp_path, "overlay") or [tmp_path])[0].glob("*"))) > 50)
        process.send_signal(signal.SIGKILL)
        process.communicate(timeout=60)
    finally:
        end_session(process)
    assert (tmp_path / "t.txt").read_text() == "an earlier run's tracks\n"
    assert not (tmp_path / "r.json").exists() and not (tmp_path / "overlay").exists()
    (pngs,) = staged(tmp_path, "overlay")  # the half-done work sits under .partial names only
    assert all(".partial" in p.name or cv2.imread(str(p)) is not None for p in pngs.iterdir())


def test_a_signal_in_any_other_command_is_one_line_and_its_status(monkeypatch, capsys):
    def interrupted(args):
        raise Interrupted(signal.SIGTERM)

    monkeypatch.setattr("foveacl.cli.devices.run", interrupted)
    assert main(["devices"]) == 143
    assert capsys.readouterr().err == "foveacl: devices: stopped by SIGTERM before it finished\n"


@pytest.fixture(scope="module")
def sequences(tmp_path_factory) -> Path:
    """Two short encounters."""
    root = tmp_path_factory.mktemp("sequences")
    for index, sky in enumerate(("clear", "cumulus")):
        render(Scenario(Encounter("headon", 900.0), sky, seed=index, camera=Camera(128, 96, 0.1),
                        fps=10, frames=30), root / f"s{index}")  # fmt: skip
    return root


def earlier_report(sequences: Path, folder: Path) -> dict[str, bytes]:
    """A report folder from the ground truth as results (a perfect tracker), and its files."""
    results = folder.parent / "results"
    results.mkdir()
    for gt in discover(sequences):
        lines = [f"{int(f)},{int(o) + 1},{x:g},{y:g},{w:g},{h:g},1,-1,-1,-1"
                 for f, o, x, y, w, h in gt.boxes]  # fmt: skip
        (results / f"{gt.name}.txt").write_text("\n".join(lines) + "\n")
    assert main(["evaluate", str(sequences), "--results", str(results), "--out", str(folder),
                 "--workers", "1", "--no-overlays"]) == 0  # fmt: skip
    return folder_files(folder)


def test_a_failed_evaluation_leaves_the_earlier_report(sequences, tmp_path, capsys):
    report = tmp_path / "report"
    files = earlier_report(sequences, report)
    capsys.readouterr()
    assert main(["evaluate", str(sequences), "--device", "nosuch", "--out", str(report)]) == 2
    error = capsys.readouterr().err
    assert "no OpenCL platform or device matches 'nosuch'" in error and "Traceback" not in error
    assert folder_files(report) == files
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report", "results"]


def test_write_reports_replaces_an_earlier_report_whole(sequences, tmp_path):
    report = tmp_path / "report"
    earlier_report(sequences, report)
    (report / "stale.csv").write_text("from a run long ago")
    results = evaluate(sequences, results=tmp_path / "results", overlays=False)
    written = write_reports(results, report, 500.0)
    assert not (report / "stale.csv").exists() and all(path.is_file() for path in written)
    assert {path.parent for path in written} <= {report, report / "results"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report", "results"]


def test_evaluate_out_must_be_a_folder(sequences, tmp_path, capsys):
    out = tmp_path / "report"
    out.write_text("a file")
    assert main(["evaluate", str(sequences), "--out", str(out), "--detector", "cmo"]) == 2
    assert f"--out {out}: is a file; name a folder" in capsys.readouterr().err
    assert out.read_text() == "a file"


@pytest.mark.parametrize("signum, status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_evaluate_takes_its_workers_down_and_keeps_the_earlier_report(
    sequences, tmp_path, signum, status
):
    report = tmp_path / "report"
    files = earlier_report(sequences, report)
    sweep = tmp_path / "results" / "sweep.toml"  # 20 jobs: the workers are busy for a while
    sweep.write_text(f"[grid]\ncontrast = {[8.0 + k for k in range(10)]}\n")
    process = start(["evaluate", str(sequences), "--workers", "2", "--no-overlays",
                     "--sweep", str(sweep), "--out", str(report)], tmp_path)  # fmt: skip
    try:
        wait_for(lambda: len(in_session(process.pid)) >= 4)  # the command, 2 workers, tracker
        time.sleep(1.0)
        process.send_signal(signum)
        _out, err = process.communicate(timeout=120)
        wait_for(lambda: in_session(process.pid) == [], seconds=20)
    finally:
        end_session(process)
    assert process.returncode == status, err
    name = signal.Signals(signum).name
    assert own_stderr(err) == f"foveacl: evaluate: stopped by {name} before it finished\n"
    assert folder_files(report) == files
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report", "results"]


@pytest.mark.parametrize(
    "signum, status, to_group",
    [(signal.SIGTERM, 143, False), (signal.SIGINT, 130, True)],
    ids=["SIGTERM to the command", "Ctrl-C to the terminal's group"],
)
def test_a_stopped_suite_render_keeps_the_sequences_done_whole_and_nothing_partial(
    tmp_path, signum, status, to_group
):
    out = tmp_path / "suite"
    process = start(["simulate", "--suite", "standard", "--workers", "2", "--out", str(out),
                     "--width", "96", "--height", "96", "--frames", "250"], tmp_path)  # fmt: skip

    def finished() -> list[Path]:  # a staged render (".NAME...") holds meta.json before it lands
        return [p for p in out.glob("*/meta.json") if not p.parent.name.startswith(".")]

    try:
        wait_for(lambda: out.is_dir() and finished())
        done_then = len(finished())
        if to_group:
            os.killpg(process.pid, signum)  # the workers get it too, as from a terminal
        else:
            process.send_signal(signum)
        _out, err = process.communicate(timeout=60)
        wait_for(lambda: in_session(process.pid) == [], seconds=20)  # the workers ended with it
    finally:
        end_session(process)
    assert process.returncode == status, err
    name = signal.Signals(signum).name
    assert own_stderr(err) == f"foveacl: simulate: stopped by {name} before it finished\n"
    done = sorted(out.iterdir())
    assert all(not folder.name.startswith(".") for folder in done), "a staged render was left"
    # the renders under way were ended, not waited for (the one finishing beside it may land)
    assert done_then <= len(done) <= done_then + 1
    for folder in done:
        meta = json.loads((folder / "meta.json").read_text())
        assert len(list((folder / "img").iterdir())) == len(meta["frames"]) == 250
