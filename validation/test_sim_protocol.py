"""The protocol's suites: dev and test encounters, the empty sky, rendered in parallel."""

from __future__ import annotations

import json

import pytest

from foveacl.cli import main
from foveacl.sim.geometry import Encounter
from foveacl.sim.physics import Physics
from foveacl.sim.protocol import folder_name, frames_of
from foveacl.sim.sequence import Camera, Scenario, render
from foveacl.sim.suite import SUITES, render_suite

TINY = Camera(64, 48, 0.25)


def gt_rows(folder) -> list[list[int]]:
    text = (folder / "gt" / "gt.txt").read_text().split()
    return [[int(v) for v in row.split(",")] for row in text]


@pytest.mark.parametrize("name", ["dev", "test"])
def test_the_encounter_suites(name):
    scenarios = SUITES[name]
    assert len(scenarios) >= 24
    assert len({folder_name(s) for s in scenarios}) == len(scenarios)
    assert len({s.encounter.geometry for s in scenarios}) >= 5
    assert {s.sky for s in scenarios} >= {"clear", "cumulus", "broken", "stratocumulus",
                                          "overcast", "glare"}  # fmt: skip
    assert {s.physics.intruder for s in scenarios} == {"cessna", "glider", "twin"}
    assert {s.physics.visibility_m for s in scenarios} >= {10_000.0, 20_000.0, 40_000.0}
    for s in scenarios:
        assert 5000 <= s.encounter.start_range <= 8000 and 400 <= s.end_range <= 500
        assert 60 <= s.encounter.closing_speed <= 200 and s.frame_count <= 1001
        assert s.physics.intruder is not None and abs(s.physics.turn.rate_deg_s) <= 3
    clouds = ("broken", "cumulus", "stratocumulus", "overcast")
    lit_on_cloud = [s for s in scenarios if s.physics.lit and s.sky in clouds
                    and s.encounter.geometry.endswith("above")]  # fmt: skip
    dark_on_terrain = [s for s in scenarios if not s.physics.lit and s.terrain
                       and s.encounter.geometry == "converging-below"]  # fmt: skip
    assert lit_on_cloud and dark_on_terrain
    assert any(s.physics.turn.rate_deg_s for s in scenarios)
    assert any(s.physics.distant_aircraft or s.physics.birds for s in scenarios)


def test_dev_test_and_empty_seeds_are_disjoint():
    seeds = {name: {s.seed for s in SUITES[name]} for name in ("dev", "test", "empty")}
    assert not seeds["dev"] & seeds["test"]
    assert not (seeds["dev"] | seeds["test"]) & seeds["empty"]
    assert not seeds["dev"] & {s.seed for s in SUITES["standard"] + SUITES["long"]}


def test_the_empty_suite_has_ten_thousand_frames_and_no_intruder(tmp_path):
    scenarios = SUITES["empty"]
    assert frames_of(scenarios) >= 10_000
    assert all(s.physics.intruder is None for s in scenarios)
    assert {"cumulus", "broken", "glare"} <= {s.sky for s in scenarios}
    assert all(s.terrain for s in scenarios)
    assert any(s.physics.turn.rate_deg_s and s.physics.turn.period_s is None for s in scenarios)
    folders = render_suite("empty", tmp_path, workers=2, camera=TINY, frames=3)
    assert len(folders) == len(scenarios) and all(f.parent == tmp_path for f in folders)
    for folder in folders:
        assert all(row[6] == 0 for row in gt_rows(folder))  # distractors only
        meta = json.loads((folder / "meta.json").read_text())
        assert meta["intruder"] is None and len(list((folder / "img").iterdir())) == 3


def test_a_distant_intruder_has_a_box_in_every_frame(tmp_path):
    render(Scenario(Encounter("headon", 8000, 190), "clear", seed=5, camera=Camera(160, 120),
                    frames=4, physics=Physics(intruder="cessna")), tmp_path)  # fmt: skip
    rows = gt_rows(tmp_path)
    assert [row[0] for row in rows] == [1, 2, 3, 4] and all(row[4:6] <= [3, 3] for row in rows)


def test_simulate_a_suite_in_parallel(tmp_path, capsys):
    out = tmp_path / "dev"
    command = ["simulate", "--suite", "dev", "--workers", "2", "--out", str(out), "--width", "48",
               "--height", "32", "--deg-per-px", "0.5", "--frames", "1"]  # fmt: skip
    assert main(command) == 0
    assert "rendered 24 sequences of suite 'dev'" in capsys.readouterr().out
    folders = sorted(p.name for p in out.iterdir())
    assert len(folders) == 24 and "headon-clear-haze-v10-cessna-dark-s1000" in folders


def test_simulate_one_physical_sequence(tmp_path, capsys):
    out = tmp_path / "one"
    command = ["simulate", "--physics", "--sky", "stratocumulus", "--terrain", "--visibility", "15",
               "--intruder", "twin", "--lit", "--turn-rate", "2", "--turn-period", "10",
               "--birds", "1", "--out", str(out), "--width", "120", "--height", "90",
               "--frames", "2"]  # fmt: skip
    assert main(command) == 0
    assert "rendered 2 frames" in capsys.readouterr().out
    meta = json.loads((out / "meta.json").read_text())
    assert meta["visibility_m"] == 15_000 and meta["intruder"]["kind"] == "twin"
    assert sorted(p.name for p in (out / "img").iterdir()) == ["000001.jpg", "000002.jpg"]
