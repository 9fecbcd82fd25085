"""Bad input on the command line ends with status 2 and one line, never a traceback (issue 13)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from foveacl.cli import main


@pytest.fixture
def files(tmp_path, monkeypatch):
    """Bad and good files to point the commands at, in the working folder."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "binary.toml").write_bytes(b"\x80\x81 not text")
    (tmp_path / "nan.json").write_text('{"spacing_deg": NaN}')
    (tmp_path / "binary.fovea").write_bytes(b"\x89PNG\r\n")
    np.save(tmp_path / "float64.npy", np.zeros((3, 5)))
    (tmp_path / "empty.npy").write_bytes(b"")
    (tmp_path / "img").mkdir()
    for index in range(3):
        cv2.imwrite(str(tmp_path / "img" / f"{index:03d}.png"), np.full((64, 64), 200, np.uint8))
    return tmp_path


CASES = [
    (["detect", "img", "--params", "binary.toml"], "binary.toml: not valid TOML: not UTF-8"),
    (["detect", "img", "--rig", "nan.json"], "rig: spacing_deg: expected a finite number"),
    (["detect", "img", "--rig", "binary.toml"], "rig: cannot read binary.toml"),
    (["detect", "img", "--fps", "inf"], "fps: expected a positive finite frame rate, got inf"),
    (["detect", "img", "--out", "/tmp"], "--out /tmp: is a folder; name a file"),
    (["detect", "img", "--report", "/proc/r.json"], "--report /proc/r.json: cannot write"),
    (["run", "paper", "--foveas", "empty.npy", "--out", "o.npz"], "--foveas: cannot read"),
    (["run", "binary.fovea", "--foveas", "float64.npy", "--out", "o.npz"],
     "program: cannot read binary.fovea as text"),
    (["run", "paper", "--foveas", "float64.npy", "--out", "/tmp"], "--out /tmp: is a folder"),
    (["trace", "binary.fovea", "--out", "t.json"], "program: cannot read binary.fovea"),
    (["budget", "--stream", "10x10@5", "--program", "binary.fovea"], "cannot read binary.fovea"),
    (["evaluate", "img", "--out", "binary.toml"], "--out binary.toml: is a file; name a folder"),
]  # fmt: skip


@pytest.mark.parametrize("argv, message", CASES, ids=[" ".join(a[:4]) for a, _ in CASES])
def test_bad_input_is_one_line_and_status_2(files, capsys, argv, message):
    assert main(argv) == 2
    error = capsys.readouterr().err
    assert error.startswith("foveacl: error: ") and error.count("\n") == 1, error
    assert message in error
    assert [p.name for p in files.iterdir() if ".partial" in p.name] == []


@pytest.mark.parametrize("argv", [
    ["ops", "--min-time", "nan"], ["ops", "--min-time", "inf"],
    ["evaluate", "img", "--range-bin", "inf"], ["detect", "img", "--size", "64x0"],
])  # fmt: skip
def test_non_finite_or_malformed_numbers_are_usage_errors(files, capsys, argv):
    with pytest.raises(SystemExit) as stopped:
        main(argv)
    assert stopped.value.code == 2
    assert "Traceback" not in capsys.readouterr().err


def test_detect_takes_the_frame_size_it_is_given(files, capsys):
    cv2.imwrite(str(files / "img" / "003.png"), np.full((32, 48), 200, np.uint8))
    assert main(["detect", "img", "--size", "48x32", "--report", "r.json"]) == 0
    assert "3 skipped" in capsys.readouterr().err
