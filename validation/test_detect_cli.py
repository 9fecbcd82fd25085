"""``foveacl detect`` end to end: outputs, reports, bad input and a run that stops part-way."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pyopencl as cl
import pytest

from foveacl.cli import main
from foveacl.detect.fovea import FoveaDetector
from foveacl.frontend.rig import CameraRig
from foveacl.sim.geometry import Encounter
from foveacl.sim.sequence import Camera, Scenario, render
from validation.quick_confirm import m_of_n_file

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    folder = tmp_path_factory.mktemp("encounter")
    camera = Camera(192, 160, 0.05)
    render(Scenario(Encounter("headon", 2000), "clear", seed=2, camera=camera, frames=24), folder)
    return folder / "img"


def quick(folder) -> list[str]:
    """The arguments that confirm the short clear-sky encounter by M-of-N."""
    return ["--params", str(m_of_n_file(folder))]


def read_rows(path) -> np.ndarray:
    return np.loadtxt(path, delimiter=",", ndmin=2)


def test_tracks_report_overlay_and_contact_sheet(frames, tmp_path, capsys):
    out = tmp_path / "tracks.txt"
    status = main([
        "detect", str(frames), "--params", str(m_of_n_file(tmp_path)), "--out", str(out),
        "--report", str(tmp_path / "report.json"),
        "--overlay", str(tmp_path / "overlay"), "--contact-sheet", str(tmp_path / "sheet.png"),
    ])  # fmt: skip
    assert status == 0
    rows = read_rows(out)
    assert rows.shape[1] == 10 and set(rows[:, 1]) == {1} and (rows[:, 8:] == -1).all()
    report = json.loads((tmp_path / "report.json").read_text())
    ttc = rows[:, 7]  # the track's time to collision, -1 while it has none
    assert ((ttc == -1) | (ttc > 0)).all()
    last = report["tracks"][0]["time_to_collision"]  # the report's, of the last frame
    assert ttc[-1] == (pytest.approx(last, abs=1e-3) if last else -1)
    assert report["frames"] == 24 and report["skipped"] == [] and report["stopped"] is None
    assert report["rows"] == len(rows) and [t["id"] for t in report["tracks"]] == [1]
    assert set(report["stage_seconds"]) >= {"preprocess", "fovea_program", "tracking"}
    assert len(list((tmp_path / "overlay").glob("*.png"))) == 24
    sheet = cv2.imread(str(tmp_path / "sheet.png"))
    assert sheet is not None and sheet.shape[1] == 6 * 128
    summary = capsys.readouterr().err
    assert "24 frames, 0 skipped" in summary and "track 1" in summary


def test_tracks_go_to_standard_output_by_default(frames, capsys, tmp_path):
    assert main(["detect", str(frames), "--detector", "cmo", *quick(tmp_path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines and all(len(line.split(",")) == 10 for line in lines)


def test_tracks_as_the_aot_results_json(frames, tmp_path, capsys):
    mot, aot = tmp_path / "tracks.txt", tmp_path / "result.json"
    assert (
        main(["detect", str(frames), "--detector", "cmo", *quick(tmp_path), "--out", str(mot)]) == 0
    )
    assert main(["detect", str(frames), "--detector", "cmo", *quick(tmp_path), "--format", "aot",
                 "--out", str(aot)]) == 0  # fmt: skip
    rows, names = read_rows(mot), sorted(path.name for path in frames.iterdir())
    entries = json.loads(aot.read_text())
    written = [
        [names.index(entry["img_name"]) + 1, d["track_id"], d["x"] - d["w"] / 2,
         d["y"] - d["h"] / 2, d["w"], d["h"], d["s"]]
        for entry in entries for d in entry["detections"]
    ]  # fmt: skip
    assert len(rows) and np.allclose(written, rows[:, :7], atol=0.006)  # the rows' 2 decimals
    video = tmp_path / "flight.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10, (192, 160))
    writer.write(cv2.imread(str(frames / names[0])))
    writer.release()
    capsys.readouterr()
    assert main(["detect", str(video), "--format", "aot"]) == 2
    assert "--format aot names each detection's image" in capsys.readouterr().err


def test_an_overlay_video(frames, tmp_path):
    video = tmp_path / "overlay.avi"
    assert main(["detect", str(frames), "--detector", "cmo", "--overlay", str(video)]) == 0
    capture = cv2.VideoCapture(str(video))
    assert capture.isOpened() and int(capture.get(cv2.CAP_PROP_FRAME_COUNT)) == 24


def test_a_parameter_file_and_a_bad_one(frames, tmp_path, capsys):
    params = tmp_path / "p.toml"
    params.write_text("confirm_hits = 6\nconfirm_window = 6\nclear_surroundings = 0.5\n")
    out = tmp_path / "tracks.txt"
    assert main(["detect", str(frames), "--params", str(params), "--out", str(out)]) == 0
    assert read_rows(out)[0, 0] >= 6  # six hits in a row before the first row
    params.write_text("confirm_hitz = 6\n")
    assert main(["detect", str(frames), "--params", str(params)]) == 2
    assert "parameter 'confirm_hitz' does not exist" in capsys.readouterr().err


def test_skipped_images_are_counted_and_reported(frames, tmp_path, capsys):
    folder = tmp_path / "img"
    folder.mkdir()
    for path in sorted(frames.glob("*.png"))[:12]:
        (folder / path.name).write_bytes(path.read_bytes())
    (folder / "000005.png").write_bytes(b"truncated")
    cv2.imwrite(str(folder / "000007.png"), np.zeros((10, 10), np.uint8))
    report = tmp_path / "report.json"
    assert main(["detect", str(folder), "--report", str(report), "--out", str(tmp_path / "t")]) == 0
    skipped = json.loads(report.read_text())["skipped"]
    assert [s["frame"] for s in skipped] == [5, 7]
    assert "cannot be decoded" in skipped[0]["reason"] and "differs" in skipped[1]["reason"]
    assert "2 skipped" in capsys.readouterr().err


@pytest.mark.parametrize("make, message", [
    (lambda p: p.mkdir(), "holds no image file"),
    (lambda p: p.write_text("not a video"), "OpenCV cannot open this video"),
])  # fmt: skip
def test_inputs_that_cannot_be_read(tmp_path, capsys, make, message):
    path = tmp_path / "input.mp4"
    make(path)
    assert main(["detect", str(path)]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("error", [cl.RuntimeError, RuntimeError])
def test_a_device_failing_part_way_keeps_the_tracks_so_far(
    frames, tmp_path, monkeypatch, capsys, error
):
    detect = FoveaDetector.detect
    calls = []

    def failing(self, frame, number=None):
        calls.append(1)
        if len(calls) == 15:
            raise error("clEnqueueNDRangeKernel failed: OUT_OF_RESOURCES")
        return detect(self, frame, number)

    monkeypatch.setattr(FoveaDetector, "detect", failing)
    out, report = tmp_path / "tracks.txt", tmp_path / "report.json"
    status = main(
        ["detect", str(frames), *quick(tmp_path), "--out", str(out), "--report", str(report)]
    )
    assert status == 2
    assert "stopped after 14 frames" in capsys.readouterr().err
    rows = read_rows(out)
    assert len(rows) and rows[:, 0].max() <= 14
    written = json.loads(report.read_text())
    assert written["frames"] == 14 and "OUT_OF_RESOURCES" in written["stopped"]
    assert [t["id"] for t in written["tracks"]] == [1] and written["tracks"][0]["last_frame"] == 14
    assert not list(tmp_path.glob("*.partial"))


def test_an_empty_sky_gives_no_rows_and_says_so(tmp_path, capsys):
    folder = tmp_path / "sky"
    folder.mkdir()
    rng = np.random.default_rng(0)
    for index in range(1, 6):
        sky = np.clip(rng.normal(200, 2, (96, 128)), 0, 255).astype(np.uint8)
        cv2.imwrite(str(folder / f"{index:03d}.png"), sky)
    out, sheet = tmp_path / "tracks.txt", tmp_path / "sheet.png"
    assert main(["detect", str(folder), "--out", str(out), "--contact-sheet", str(sheet)]) == 0
    assert out.read_text() == ""
    assert cv2.imread(str(sheet)) is not None
    assert "5 frames, 0 skipped" in capsys.readouterr().err


def test_a_rig_file_maps_the_tracks_and_must_fit_the_frames(frames, tmp_path, capsys):
    rig = CameraRig.single(192, 160, 0.05)
    path = tmp_path / "rig.json"
    path.write_text(rig.to_json())
    report = tmp_path / "report.json"
    assert (
        main(["detect", str(frames), *quick(tmp_path), "--rig", str(path), "--report", str(report)])
        == 0
    )
    (track,) = json.loads(report.read_text())["tracks"]
    assert abs(track["first_azimuth"]) < 0.5 and abs(track["first_elevation"]) < 0.5
    capsys.readouterr()
    path.write_text(CameraRig().to_json())  # the paper's 4650 x 1280 mosaic
    assert main(["detect", str(frames), "--rig", str(path)]) == 2
    assert "rig: its mosaic is 4650x1280, the frames are 192x160" in capsys.readouterr().err
