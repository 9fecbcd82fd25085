"""The loss funnel (``foveacl.evaluation.funnel``, ``foveacl funnel``): at which stage of the
detector an annotated intruder is lost."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from foveacl.cli import main
from foveacl.detect.detection import Detection
from foveacl.detect.fovea import FoveaDetector
from foveacl.detect.params import FoveaParams
from foveacl.detect.stages import StageRecord
from foveacl.errors import InputValueError
from foveacl.evaluation.funnel import FUNNEL_STAGES, funnel, funnel_csv, intruder_stages
from foveacl.evaluation.groundtruth import load_sequence
from foveacl.sim.geometry import Encounter
from foveacl.sim.sequence import Camera, Scenario, render
from foveacl.track.report import TrackReport
from validation.quick_confirm import m_of_n_file
from validation.test_evaluation import write_sequence

BOX = np.array([40.0, 30.0, 4.0, 2.0])  # x, y, w, h: the intruder spans x 40-44, y 30-32


def report_at(x: float, y: float) -> TrackReport:
    """A confirmed track's report centred on (x, y)."""
    return TrackReport(
        track_id=1, frame=1, coasting=False, x=x, y=y, width=3, height=2, confidence=1,
        azimuth=0, elevation=0, azimuth_rate=0, elevation_rate=0, angular_size=0.1,
        angular_growth=math.nan, time_to_collision=math.nan, time_to_collision_sigma=math.inf,
        hits=4, age=6,
    )  # fmt: skip


def record(
    candidate=None, foveas=(), probes=(), accepted=(), detections=(), size=(64, 96)
) -> StageRecord:
    """A hand-made stage record of a ``size`` (H, W) frame."""
    mask = np.zeros(size, bool)
    if candidate is not None:
        mask[candidate[1], candidate[0]] = True
    probes = np.array(probes, np.float32).reshape(-1, 3)
    return StageRecord(
        g=150.0, candidates=mask, foveas=np.array(foveas, int).reshape(-1, 4), probes=probes,
        ring_deviation=np.zeros(len(probes), np.float32),
        contrast=np.zeros(len(probes), np.float32), accepted=np.array(accepted, bool),
        detections=[Detection(x, y, 3, 2, -30, 5) for x, y in detections],
    )  # fmt: skip


def test_nothing_near_the_intruder_reaches_no_stage():
    far = record(candidate=(90, 60), foveas=[(0, 0, 32, 32)], probes=[(80, 10, 6)],
                 accepted=[True], detections=[(80, 10)])  # fmt: skip
    assert intruder_stages(far, [report_at(80, 10)], BOX, near=6) == dict.fromkeys(
        FUNNEL_STAGES, False
    )


@pytest.mark.parametrize(("offset", "near", "reached"), [(5, 6, True), (5, 4, False), (0, 0, True)])
def test_each_stage_counts_what_lies_within_near_of_the_box(offset, near, reached):
    # every point `offset` pixels right of the box's right side (x 44), on its middle row
    x = 44 + offset
    frame = record(candidate=(x, 31), probes=[(x, 31, 6)], accepted=[True], detections=[(x, 31)])
    stages = intruder_stages(frame, [report_at(x, 31)], BOX, near=near)
    assert stages == {**dict.fromkeys(FUNNEL_STAGES, reached), "fovea": False}


def test_the_stages_are_asked_independently():
    # a fovea over the intruder that found no candidate there, an object the tests rejected
    frame = record(foveas=[(32, 0, 128, 128)], probes=[(42, 31, 6)], accepted=[False])
    stages = intruder_stages(frame, [], BOX, near=6)
    assert [s for s in FUNNEL_STAGES if stages[s]] == ["fovea", "object"]


def test_a_fovea_counts_when_it_holds_the_box_centre():
    for fovea, holds in [((42, 0, 128, 128), True), ((43, 0, 128, 128), False)]:
        stages = intruder_stages(record(foveas=[fovea]), [], BOX, near=6)
        assert stages["fovea"] is holds  # the centre is x 42, y 31


def test_the_funnel_bins_annotated_frames_by_range(tmp_path):
    # 20 frames at 1000 - 20 (k - 1) m; the intruder annotated in frames 3 to 20
    boxes = [(k, 1, 10 + k, 20, 3, 2) for k in range(3, 21)]
    gt = load_sequence(write_sequence(tmp_path / "s", boxes))

    def frames():  # detected in the odd frames; nothing near it in the others
        for k in range(1, 21):
            seen = [(10 + k + 1.5, 21)] if k % 2 else []
            yield k, record(detections=seen, size=(48, 64)), []

    bins = funnel(gt, frames(), range_bin=100.0)
    # frame k at 1000 - 20 (k - 1) m: frames 3-6 in the 900 bin, 7-11 in 800, ..., 18-20 in 600
    assert {edge: b.frames for edge, b in bins.items()} == {900: 4, 800: 5, 700: 5, 600: 4}
    assert {edge: b.reached["detected"] for edge, b in bins.items()} == {
        900: 2, 800: 3, 700: 2, 600: 2,
    }  # fmt: skip
    assert all(b.reached["candidate"] == 0 and b.mean_g == 150.0 for b in bins.values())
    lines = funnel_csv(bins, 100.0).splitlines()
    assert lines[0].split(",")[:4] == ["range_low", "range_high", "frames", "mean_g"]
    assert lines[1].startswith("600,700,4,150.000,")
    with pytest.raises(InputValueError, match="range_bin"):
        funnel(gt, frames(), range_bin=0)


on_each_device = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES


def flat_sky_with_objects() -> np.ndarray:
    """Flat noisy sky with a dark object on it, and a cloud from column 160 with a bright
    fragment 4 pixels left of its edge (the ring test rejects it)."""
    rng = np.random.default_rng(3)
    frame = np.full((192, 256), 200.0) + rng.normal(0, 2, (192, 256))
    frame[:, 160:] = 240 + rng.normal(0, 2, (192, 96))
    frame[99:101, 60:63] = 160
    frame[40:42, 154:156] = 240
    return np.clip(frame, 0, 255).astype(np.uint8)


@on_each_device
def test_the_detector_records_what_each_stage_kept():
    detector = FoveaDetector(256, 192, FoveaParams(), record_stages=True)
    assert detector.last_stages is None
    for _ in range(6):  # the global adaptation settles
        detections = detector.detect(flat_sky_with_objects())
    stages = detector.last_stages
    # the detections before step 6 measured their background's motion
    assert [replace(d, background=None) for d in detections] == stages.detections
    assert stages.candidates.shape == (192, 256)
    dark = intruder_stages(stages, [], np.array([60.0, 99.0, 3.0, 2.0]), near=2)
    fragment = intruder_stages(stages, [], np.array([154.0, 40.0, 2.0, 2.0]), near=2)
    assert dark == {**dict.fromkeys(FUNNEL_STAGES, True), "confirmed": False}
    assert fragment["object"] and not fragment["accepted"] and not fragment["detected"]
    rejected = stages.accepted == 0
    assert (stages.ring_deviation[rejected] > 8).any()  # by the cloud-edge test
    quiet = FoveaDetector(256, 192, FoveaParams())
    quiet.detect(flat_sky_with_objects())
    assert quiet.last_stages is None  # recorded only when asked


@on_each_device
def test_funnel_command_writes_its_tables(tmp_path):
    folder = tmp_path / "encounter"
    camera = Camera(192, 160, 0.05)
    render(Scenario(Encounter("headon", 2000), "clear", seed=2, camera=camera, frames=24), folder)
    out = tmp_path / "funnel"
    params = m_of_n_file(tmp_path)
    assert main([
        "funnel", str(folder), "--out", str(out), "--params", str(params), "--range-bin", "1000",
    ]) == 0  # fmt: skip
    header, *rows = (out / "funnel.csv").read_text().splitlines()
    bins = [dict(zip(header.split(","), row.split(","), strict=True)) for row in rows]
    # 24 frames from 2,000 m at 100 m/s: the first in the 2-3 km bin, the others below
    assert [(b["range_low"], b["frames"]) for b in bins] == [("1000", "23"), ("2000", "1")]
    counts = {stage: sum(int(b[stage]) for b in bins) for stage in FUNNEL_STAGES}
    # an intruder on clear sky: a candidate and detected in most frames, confirmed by 4 of 6
    assert int(counts["detected"]) >= 18 and int(counts["confirmed"]) >= 12
    assert "24 of 24 frames processed" in (out / "funnel.md").read_text()
    assert main(["funnel", str(folder), "--out", str(folder)]) == 2  # an input is no output
