"""Frame sources: image folders and videos, with every skipped frame counted and explained."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from foveacl.io.frames import open_frames


def write_video(path, frames: int, size=(64, 48), fps=25.0) -> None:
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, size)
    for index in range(frames):
        writer.write(np.full((size[1], size[0], 3), 5 * index, np.uint8))
    writer.release()


def test_a_folder_is_read_in_name_order_and_numbered_from_one(tmp_path):
    for name, value in (("b.png", 20), ("a.png", 10), ("c.pgm", 30)):
        cv2.imwrite(str(tmp_path / name), np.full((8, 9), value, np.uint8))
    (tmp_path / "notes.txt").write_text("not a frame")
    source = open_frames(tmp_path)
    frames = list(source)
    assert [n for n, _ in frames] == [1, 2, 3]
    assert [int(f[0, 0]) for _, f in frames] == [10, 20, 30]
    assert source.fps == 20.0 and source.count == 3 and source.skipped == []


def test_bad_files_in_a_folder_are_skipped_counted_and_explained(tmp_path):
    cv2.imwrite(str(tmp_path / "1.png"), np.zeros((8, 9), np.uint8))
    (tmp_path / "2.png").write_bytes(b"not a png")
    cv2.imwrite(str(tmp_path / "3.png"), np.zeros((9, 9), np.uint8))
    cv2.imwrite(str(tmp_path / "4.png"), np.zeros((8, 9, 3), np.uint8))  # BGR: converted
    source = open_frames(tmp_path, fps=10)
    assert [n for n, _ in source] == [1, 4]
    assert [s.frame for s in source.skipped] == [2, 3]
    assert "2.png: cannot be decoded" in source.skipped[0].reason
    assert "9x9 differs from the first frame's 9x8" in source.skipped[1].reason
    assert source.fps == 10


def test_a_folder_without_a_usable_frame_is_an_error(tmp_path):
    (tmp_path / "1.png").write_bytes(b"broken")
    with pytest.raises(ValueError, match=r"no usable frame.*1 skipped"):
        list(open_frames(tmp_path))


@pytest.mark.parametrize("make, message", [
    (lambda p: p.mkdir(), "holds no image file"),
    (lambda p: None, "no such video file or image folder"),
    (lambda p: p.write_text("hello"), "OpenCV cannot open this video"),
])  # fmt: skip
def test_inputs_that_cannot_be_opened(tmp_path, make, message):
    path = tmp_path / "input.mp4"
    make(path)
    with pytest.raises(ValueError, match=message):
        open_frames(path)


def test_fps_must_be_positive(tmp_path):
    with pytest.raises(ValueError, match="fps"):
        open_frames(tmp_path, fps=0)


def test_a_video_gives_its_frames_and_frame_rate(tmp_path):
    write_video(tmp_path / "v.avi", 12)
    source = open_frames(tmp_path / "v.avi")
    frames = list(source)
    assert len(frames) == 12 and frames[0][1].shape == (48, 64) and frames[0][1].dtype == np.uint8
    assert source.fps == 25.0 and source.count == 12 and source.skipped == []
    assert open_frames(tmp_path / "v.avi", fps=5).fps == 5


def test_a_truncated_video_is_reported(tmp_path):
    write_video(tmp_path / "v.avi", 30)
    data = (tmp_path / "v.avi").read_bytes()
    (tmp_path / "cut.avi").write_bytes(data[: len(data) // 2])
    source = open_frames(tmp_path / "cut.avi")
    decoded = len(list(source))
    assert decoded < 30
    (skip,) = source.skipped
    assert skip.frame == decoded + 1
    assert f"decoded {decoded} of 30 frames" in skip.reason
