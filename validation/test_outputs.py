"""Outputs are transactions: every output path checked before any frame is read, results staged
beside their targets, and a failed run leaves the earlier files as they were (issue 13)."""

from __future__ import annotations

import json
import os
import signal

import cv2
import numpy as np
import pytest

from foveacl import InputValueError
from foveacl.cli import main
from foveacl.cli.detect_report import EvenSample
from foveacl.io import outputs as outputs_module
from foveacl.io.outputs import Outputs
from foveacl.sim.geometry import Encounter
from foveacl.sim.sequence import Camera, Scenario, render
from validation.quick_confirm import m_of_n_file

READ_ONLY = "/proc"
"""A folder that takes no new file, for root too (the suite may run as root, who ignores modes)."""


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    folder = tmp_path_factory.mktemp("encounter")
    camera = Camera(192, 160, 0.05)
    render(Scenario(Encounter("headon", 2000), "clear", seed=2, camera=camera, frames=16), folder)
    return folder / "img"


@pytest.fixture
def earlier(frames, tmp_path):
    """A first run's tracks and report, whose bytes a failed second run must not change."""
    out, report = tmp_path / "t.txt", tmp_path / "report.json"
    quick = ["--params", str(m_of_n_file(tmp_path))]
    assert main(["detect", str(frames), *quick, "--out", str(out), "--report", str(report)]) == 0
    assert out.read_text().count("\n") > 3
    return {path: path.read_bytes() for path in (out, report)}


def unchanged(files: dict) -> bool:
    return all(path.read_bytes() == data for path, data in files.items())


def leftovers(folder) -> list:
    return [p.name for p in folder.iterdir() if ".partial" in p.name]


def run_again(frames, files, *extra, source=None):
    out, report = files
    return main(["detect", str(source or frames), "--out", str(out), "--report", str(report),
                 *extra])  # fmt: skip


@pytest.mark.parametrize("extra, message", [
    (["--device", "nosuch"], "no OpenCL platform or device matches 'nosuch'"),
    (["--fps", "inf"], "fps: expected a positive finite frame rate"),
    (["--fps", "nan"], "fps: expected a positive finite frame rate"),
    (["--overlay", f"{READ_ONLY}/overlay.mp4"], f"--overlay {READ_ONLY}/overlay.mp4: cannot write"),
    (["--contact-sheet", f"{READ_ONLY}/sheet.png"], "--contact-sheet"),
])  # fmt: skip
def test_a_failed_run_leaves_the_earlier_outputs_as_they_were(
    frames, earlier, tmp_path, capsys, extra, message
):
    capsys.readouterr()
    assert run_again(frames, list(earlier), *extra) == 2
    error = capsys.readouterr().err
    assert message in error and "Traceback" not in error and error.count("\n") == 1
    assert unchanged(earlier) and leftovers(tmp_path) == []


@pytest.mark.parametrize("text, message", [
    ("max_foveas = -5", "max_foveas: expected 0 or more, got -5"),
    ('mode = "turbo"', "mode: expected one of step, batched, fused"),
    ('program = "nosuch"', "'nosuch' is neither a program file nor a built-in program"),
    ("band_low = 30\nband_high = 10", "band_low: expected 0 <= band_low <= band_high"),
    ("a = nan", "parameter 'a': expected a finite number"),
])  # fmt: skip
def test_a_bad_parameter_value_leaves_the_earlier_outputs(frames, earlier, tmp_path, capsys,
                                                          text, message):  # fmt: skip
    params = tmp_path / "p.toml"
    params.write_text(text + "\n")
    capsys.readouterr()
    assert run_again(frames, list(earlier), "--params", str(params)) == 2
    error = capsys.readouterr().err
    assert message in error and error.count("\n") == 1
    assert unchanged(earlier)


def test_a_folder_without_a_usable_frame_leaves_the_earlier_outputs(earlier, tmp_path, capsys):
    empty = tmp_path / "img"
    empty.mkdir()
    (empty / "000001.png").write_bytes(b"")
    capsys.readouterr()
    assert run_again(None, list(earlier), source=empty) == 2
    error = capsys.readouterr().err
    assert "no usable frame" in error and "earlier files are as they were" in error
    assert unchanged(earlier) and leftovers(tmp_path) == []


@pytest.mark.parametrize("option", ["--out", "--report", "--contact-sheet"])
def test_an_output_that_is_a_folder_is_refused_before_any_frame(frames, tmp_path, capsys, option):
    folder = tmp_path / "folder"
    folder.mkdir()
    assert main(["detect", str(frames), option, str(folder)]) == 2
    error = capsys.readouterr().err
    assert f"{option} {folder}: is a folder" in error and "Traceback" not in error
    assert "foveacl detect:" not in error  # no summary: no frame was read


def test_an_output_in_a_missing_folder_is_refused(frames, tmp_path, capsys):
    assert main(["detect", str(frames), "--out", str(tmp_path / "no" / "t.txt")]) == 2
    assert "its folder" in capsys.readouterr().err


def test_two_outputs_on_one_path_are_refused(frames, tmp_path, capsys):
    same = tmp_path / "x.txt"
    same.write_text("keep")
    assert main(["detect", str(frames), "--out", str(same), "--report", str(same)]) == 2
    assert f"--report {same}: is another output of this run" in capsys.readouterr().err
    assert same.read_text() == "keep"


def test_an_output_on_an_input_frame_is_refused(frames, capsys):
    first = sorted(frames.glob("*.png"))[0]
    before = first.read_bytes()
    for option in ("--out", "--report", "--contact-sheet"):
        assert main(["detect", str(frames), option, str(first)]) == 2
        assert f"{option} {first}: is an input of this run" in capsys.readouterr().err
    assert main(["detect", str(frames), "--overlay", str(frames)]) == 2
    assert "is an input of this run" in capsys.readouterr().err
    assert first.read_bytes() == before


def test_an_overlay_folder_gets_whole_pngs_only_at_the_end(frames, tmp_path):
    overlay = tmp_path / "overlay"
    overlay.mkdir()
    (overlay / "notes.txt").write_text("mine")
    assert main(["detect", str(frames), "--detector", "cmo", "--overlay", str(overlay)]) == 0
    pngs = sorted(overlay.glob("*.png"))
    assert len(pngs) == 16 and all(cv2.imread(str(p)) is not None for p in pngs)
    assert (overlay / "notes.txt").read_text() == "mine" and leftovers(tmp_path) == []


def test_a_part_way_failure_still_writes_the_frames_done(frames, tmp_path, monkeypatch, capsys):
    """A device failing after some frames: the tracks, report and overlay of the frames before
    are written (README: "the tracks of the frames before are written whole")."""
    from foveacl.detect.cmo import CmoDetector

    detect, calls = CmoDetector.detect, []

    def failing(self, frame, number=None):
        calls.append(1)
        if len(calls) == 9:
            raise RuntimeError("device lost")
        return detect(self, frame, number)

    monkeypatch.setattr(CmoDetector, "detect", failing)
    video, report = tmp_path / "o.avi", tmp_path / "r.json"
    code = main(["detect", str(frames), "--detector", "cmo", "--overlay", str(video),
                 "--report", str(report)])  # fmt: skip
    assert code == 2 and "stopped after 8 frames" in capsys.readouterr().err
    capture = cv2.VideoCapture(str(video))
    assert int(capture.get(cv2.CAP_PROP_FRAME_COUNT)) == 8
    assert json.loads(report.read_text())["frames"] == 8


@pytest.mark.parametrize("make, message", [
    (lambda p: p.mkdir(), "is a folder"),
    (lambda p: None, "its folder"),
])  # fmt: skip
def test_run_and_trace_check_out_before_they_start(tmp_path, capsys, make, message):
    np.save(tmp_path / "in.npy", np.zeros((2, 128, 128), np.float32))
    out = tmp_path / "out.npz" if message != "its folder" else tmp_path / "none" / "out.npz"
    make(out)
    assert main(["run", "paper", "--foveas", str(tmp_path / "in.npy"), "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert main(["trace", "paper", "--frames", "1", "--foveas", "2", "--out", str(out)]) == 2
    error = capsys.readouterr().err
    assert message in error and "Traceback" not in error


def test_run_refuses_to_overwrite_its_input(tmp_path, capsys):
    source = tmp_path / "in.npy"
    np.save(source, np.zeros((2, 128, 128), np.float32))
    before = source.read_bytes()
    assert main(["run", "paper", "--foveas", str(source), "--out", str(source)]) == 2
    assert "is an input of this run" in capsys.readouterr().err
    assert source.read_bytes() == before


def test_a_committed_file_is_readable_by_others(tmp_path):
    with Outputs() as outputs:
        staged = outputs.file("--out", tmp_path / "t.txt")
        staged.write(b"x")
        outputs.commit()
    assert (tmp_path / "t.txt").stat().st_mode & 0o044  # not mkstemp's 0600


def test_an_uncommitted_run_removes_its_staged_files(tmp_path):
    with pytest.raises(KeyError), Outputs() as outputs:
        outputs.file("--out", tmp_path / "t.txt").write(b"half")
        outputs.folder("--overlay", tmp_path / "overlay")
        raise KeyError("the run failed")
    assert list(tmp_path.iterdir()) == []


def test_a_whole_folder_replaces_only_an_earlier_one_of_its_kind(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("keep")
    with pytest.raises(InputValueError, match=r"a folder of other files \(no summary.md\)"):
        Outputs().folder("--out", mine, marker="summary.md")
    with pytest.raises(InputValueError, match=r"holds .*, an input of this run"):
        Outputs([mine / "thesis.tex"]).folder("--out", tmp_path, marker="summary.md")
    report = tmp_path / "report"
    report.mkdir()
    (report / "summary.md").write_text("old")
    (report / "stale.csv").write_text("old")
    with Outputs() as outputs:
        staged = outputs.folder("--out", report, marker="summary.md")
        (staged.temporary / "summary.md").write_text("new")
        outputs.commit()
    assert [p.name for p in report.iterdir()] == ["summary.md"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine", "report"]


def test_the_contact_sheet_sample_is_even_and_bounded():
    sample = EvenSample(24)
    for item in range(10_000):
        sample.offer(item)
        assert len(sample.items) < 48
    picked = sample.spread()
    assert len(picked) == 24 and picked[0] == 0
    gaps = np.diff(picked)
    assert gaps.max() <= 2 * gaps.min() and picked[-1] > 9_000


def test_a_signal_during_a_commit_takes_effect_once_it_is_done(tmp_path, monkeypatch):
    target = tmp_path / "report"
    target.mkdir()
    (target / "index.json").write_text("earlier")
    outputs = Outputs()
    staged = outputs.folder("--out", target, marker="index.json")
    (staged.temporary / "index.json").write_text("new")
    replace, signalled = os.replace, []

    def replace_then_signal(source, destination):  # SIGINT between the whole folder's renames
        replace(source, destination)
        if not signalled:
            signalled.append(destination)
            signal.raise_signal(signal.SIGINT)

    monkeypatch.setattr(outputs_module.os, "replace", replace_then_signal)
    with pytest.raises(KeyboardInterrupt):
        outputs.commit()
    assert signalled, "the commit renamed nothing"
    assert (target / "index.json").read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["report"]
