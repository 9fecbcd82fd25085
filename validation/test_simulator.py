"""The encounter simulator: deterministic frames, consistent ground truth, the standard suite."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from foveacl.cli import main
from foveacl.errors import InputValueError
from foveacl.sim import sequence
from foveacl.sim.geometry import GEOMETRIES, Encounter
from foveacl.sim.sequence import Camera, Scenario, render
from foveacl.sim.sky import SKIES
from foveacl.sim.suite import SUITES, render_suite
from validation.conftest import folder_files

SMALL = Camera(200, 240, 0.05)


def gt_rows(folder) -> list[list[int]]:
    text = (folder / "gt" / "gt.txt").read_text().split()
    return [[int(v) for v in row.split(",")] for row in text]


def test_same_seed_same_files_other_seed_other_files(tmp_path):
    scenario = Scenario(Encounter("headon", 1500), "cumulus", seed=7, camera=SMALL, frames=3)
    render(scenario, tmp_path / "a")
    render(scenario, tmp_path / "b")
    for name in ("000001.png", "000003.png"):
        assert (tmp_path / "a" / "img" / name).read_bytes() == (
            tmp_path / "b" / "img" / name
        ).read_bytes()
    assert (tmp_path / "a" / "meta.json").read_text() == (tmp_path / "b" / "meta.json").read_text()
    render(Scenario(Encounter("headon", 1500), "cumulus", seed=8, camera=SMALL, frames=3),
           tmp_path / "c")  # fmt: skip
    first = cv2.imread(str(tmp_path / "a" / "img" / "000001.png"))
    other = cv2.imread(str(tmp_path / "c" / "img" / "000001.png"))
    assert not np.array_equal(first, other)


@pytest.mark.parametrize("geometry", sorted(GEOMETRIES))
def test_ground_truth_boxes_hold_the_intruder(geometry, tmp_path):
    render(Scenario(Encounter(geometry, 1200), "clear", seed=1, frames=4), tmp_path)
    rows = gt_rows(tmp_path)
    assert [row[0] for row in rows] == [1, 2, 3, 4] and all(row[1] == 1 for row in rows)
    assert all(row[6:] == [1, 1, 1] for row in rows)
    for row in rows:
        frame, _, x, y, w, h = row[:6]
        image = cv2.imread(str(tmp_path / "img" / f"{frame:06d}.png"), cv2.IMREAD_GRAYSCALE)
        inside = image[y : y + h, x : x + w].astype(float)
        around = image[max(y - 10, 0) : y + h + 10, max(x - 10, 0) : x + w + 10].astype(float)
        assert abs(inside.mean() - np.median(around)) > 5  # darker or brighter than its sky


def test_a_2000_m_intruder_spans_about_six_pixels(tmp_path):
    render(Scenario(Encounter("headon", 2000), "clear", seed=2, frames=1), tmp_path)
    (row,) = gt_rows(tmp_path)
    assert 5 <= row[4] <= 7
    meta = json.loads((tmp_path / "meta.json").read_text())
    assert meta["frames"][0]["angular_size"] == pytest.approx(0.315, abs=0.001)


def test_metadata_follows_the_collision_course(tmp_path):
    meta = render(
        Scenario(Encounter("converging-above", 1000, 80.0), "overcast", camera=SMALL, fps=10,
                 end_range=600.0),
        tmp_path,
    )  # fmt: skip
    frames = meta["frames"]
    assert len(frames) == 51 and frames[0]["range"] == pytest.approx(1000)
    assert frames[-1]["range"] == pytest.approx(600, abs=1)
    for frame in frames:
        assert frame["time_to_collision"] == pytest.approx(frame["range"] / 80.0)
        assert frame["azimuth"] == pytest.approx(10.0) and frame["elevation"] == pytest.approx(4.0)
        assert set(frame["attitude"]) == {"yaw", "pitch", "roll"}
    ranges = [frame["range"] for frame in frames]
    assert ranges == sorted(ranges, reverse=True)
    shake = np.array([[f["attitude"][k] for k in ("yaw", "pitch", "roll")] for f in frames])
    assert 0 < shake.std() < 0.2  # degrees


@pytest.mark.parametrize("sky", SKIES)
def test_every_sky_renders(sky, tmp_path):
    render(Scenario(Encounter("headon", 2500), sky, seed=3, camera=SMALL, frames=1,
                    terrain=True, jpeg_quality=80), tmp_path)  # fmt: skip
    image = cv2.imread(str(tmp_path / "img" / "000001.png"), cv2.IMREAD_GRAYSCALE)
    assert image.shape == (240, 200) and 20 < image.mean() < 250


def tiny(frames: int, seed: int = 7) -> Scenario:
    return Scenario(Encounter("headon", 1500), "cumulus", seed=seed, camera=SMALL, frames=frames)


def test_a_render_replaces_an_earlier_one_whole(tmp_path):
    out = tmp_path / "run"
    render(tiny(frames=5), out)
    render(tiny(frames=2, seed=8), out)
    fresh = tmp_path / "fresh"
    render(tiny(frames=2, seed=8), fresh)
    # no frame of the longer render left among the new ones
    assert folder_files(out) == folder_files(fresh)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fresh", "run"]


def test_a_failed_render_leaves_the_earlier_folder_as_it_was(tmp_path, monkeypatch):
    out = tmp_path / "run"
    render(tiny(frames=3), out)
    earlier = folder_files(out)
    written, imwrite = [], cv2.imwrite

    def write_then_fail(path, image, *args):  # the first frame written, then the disk is full
        if written:
            raise OSError("disk full")
        written.append(path)
        return imwrite(path, image, *args)

    monkeypatch.setattr(sequence.cv2, "imwrite", write_then_fail)
    with pytest.raises(OSError, match="disk full"):
        render(tiny(frames=3, seed=8), out)
    assert folder_files(out) == earlier
    assert [p.name for p in tmp_path.iterdir()] == ["run"]  # nothing staged left beside it


def test_a_render_never_replaces_a_folder_of_other_files(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(InputValueError, match=r"a folder of other files \(no meta.json\)"):
        render(tiny(frames=1), tmp_path)
    assert folder_files(tmp_path) == {"notes.txt": b"mine"}
    suite = tmp_path / "suite"
    (suite / "headon-overcast").mkdir(parents=True)  # the standard suite's 4th sequence
    (suite / "headon-overcast" / "notes.txt").write_text("mine")
    with pytest.raises(InputValueError, match="headon-overcast: a folder of other files"):
        render_suite("standard", suite, camera=Camera(96, 96, 0.25), frames=1)
    # checked before any render
    assert folder_files(suite) == {"headon-overcast/notes.txt": b"mine"}


def test_the_standard_suite(tmp_path):
    scenarios = SUITES["standard"]
    assert len(scenarios) >= 12
    assert (
        len({s.encounter.geometry for s in scenarios}) >= 3 and len({s.sky for s in scenarios}) >= 4
    )
    assert all(s.encounter.start_range > 3000 and s.end_range < 500 for s in scenarios)
    folders = render_suite("standard", tmp_path, camera=Camera(96, 96, 0.25), fps=0.5)
    assert len({f.name for f in folders}) == len(scenarios)
    for folder in folders:
        meta = json.loads((folder / "meta.json").read_text())
        assert meta["frames"][0]["range"] > 3000 and meta["frames"][-1]["range"] < 500


def test_the_long_range_suite(tmp_path):
    folders = render_suite("long", tmp_path, camera=Camera(96, 96, 0.25), fps=0.5)
    assert len({f.name for f in folders}) == len(SUITES["long"]) == 4
    for folder in folders:
        meta = json.loads((folder / "meta.json").read_text())
        assert meta["frames"][0]["range"] == 5000 and 2300 < meta["frames"][-1]["range"] <= 2500


def test_simulate_command(tmp_path, capsys):
    out = tmp_path / "run"
    command = ["simulate", "--geometry", "crossing-right", "--sky", "broken", "--seed", "3",
               "--out", str(out), "--width", "160", "--height", "120", "--frames", "2"]  # fmt: skip
    assert main(command) == 0
    assert "rendered 2 frames" in capsys.readouterr().out
    assert sorted(p.name for p in (out / "img").iterdir()) == ["000001.png", "000002.png"]
    assert main(["simulate", "--out", str(tmp_path / "x"), "--range", "-5"]) == 2
    assert "ranges and speeds must be positive" in capsys.readouterr().err


def test_bad_scenarios():
    with pytest.raises(ValueError, match=r"geometry: expected one of"):
        Encounter("loop")
    with pytest.raises(ValueError, match=r"sky: expected one of"):
        render(Scenario(Encounter(), "fog", camera=SMALL, frames=1), "/tmp/never-written")
