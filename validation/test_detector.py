"""The detectors and the pipeline: a simulated intruder is found, tracked and reported."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from foveacl.detect.cmo import CmoDetector, CmoParams
from foveacl.detect.fovea import FoveaDetector, FoveaParams, merge_boxes
from foveacl.detect.labelling import label_foveas
from foveacl.frontend.rig import CameraRig
from foveacl.parameters import DETECTORS, detector_defaults, load_params, split_params
from foveacl.pipeline import Pipeline, detect_sequence
from foveacl.sim.geometry import Encounter
from foveacl.sim.sequence import Camera, Scenario, render
from validation.quick_confirm import M_OF_N

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

SIZE = (256, 192)


@pytest.fixture(scope="module")
def encounter(tmp_path_factory):
    """40 frames (2 s) of a head-on intruder from 2200 m against cumulus."""
    folder = tmp_path_factory.mktemp("encounter")
    camera = Camera(*SIZE, 0.05)
    render(Scenario(Encounter("headon", 2200), "cumulus", seed=5, camera=camera, frames=40), folder)
    truth = np.loadtxt(folder / "gt" / "gt.txt", delimiter=",", ndmin=2)
    return folder, truth


def sky_with_cloud(fragment_column: int, seed: int = 3) -> np.ndarray:
    """Flat sky, a cloud filling columns 160 on, a dark object, and a bright 2 x 2 fragment."""
    rng = np.random.default_rng(seed)
    frame = np.full((SIZE[1], SIZE[0]), 200.0) + rng.normal(0, 2, (SIZE[1], SIZE[0]))
    frame[:, 160:] = 240 + rng.normal(0, 2, (SIZE[1], 96))
    frame[99:101, 60:63] = 160  # a dark object on the sky
    frame[40:42, fragment_column : fragment_column + 2] = 240  # a fragment left of the edge
    return np.clip(frame, 0, 255).astype(np.uint8)


@pytest.mark.parametrize("detector", DETECTORS)
def test_the_intruder_is_confirmed_and_followed(encounter, detector):
    folder, truth = encounter
    result = detect_sequence(folder / "img", detector=detector, params=M_OF_N)
    assert result.frames == 40 and result.skipped == [] and result.fps == 20.0
    assert result.rows.shape[1] == 10 and (result.rows[:, 8:] == -1).all()
    ttc = result.rows[:, 7]  # the track's time to collision, -1 while it has none
    assert ((ttc == -1) | (ttc > 0)).all()
    estimates = {(t.frame, t.track_id): t.time_to_collision for t in result.tracks}
    for frame, track, value in zip(result.rows[:, 0], result.rows[:, 1], ttc, strict=True):
        estimate = estimates[int(frame), int(track)]
        assert value == pytest.approx(estimate) or (value == -1 and not estimate > 0)
    ids = set(result.rows[:, 1].astype(int))
    assert ids == {1}, f"expected one confirmed track, got {ids}"
    assert result.rows[0, 0] <= 8  # confirmed within 8 frames (4 of 6 needed)
    centres = result.rows[:, 2:4] + result.rows[:, 4:6] / 2
    for (frame, *_), centre in zip(result.rows, centres, strict=True):
        (row,) = truth[truth[:, 0] == frame]
        assert np.abs(centre - (row[2:4] + row[4:6] / 2)).max() <= 4
    assert len(result.rows) >= 30  # followed through the last frame, coasting over misses
    assert result.rows[-1, 0] == 40


def test_the_run_is_deterministic(encounter):
    folder, _ = encounter
    first = detect_sequence(folder / "img", params={"max_foveas": 8})
    again = detect_sequence(folder / "img", params={"max_foveas": 8})
    np.testing.assert_array_equal(first.rows, again.rows)


def test_reports_carry_what_collision_avoidance_needs(encounter):
    folder, _ = encounter
    result = detect_sequence(folder / "img", params=M_OF_N)
    last = result.tracks[-1]
    # head-on: straight ahead, near-constant bearing, growing
    assert abs(last.azimuth) < 0.5 and abs(last.elevation) < 0.5
    assert abs(last.azimuth_rate) < 1 and abs(last.elevation_rate) < 1
    assert last.angular_size > 0 and last.hits >= 20


def found_in_six_frames(params: FoveaParams, frame: np.ndarray) -> list[list[tuple]]:
    """What the detector finds frame by frame while its global adaptation moves."""
    detector = FoveaDetector(*SIZE, params)
    return [sorted((d.x, d.y) for d in detector.detect(frame)) for _ in range(6)]


def test_a_fragment_beside_a_cloud_edge_is_rejected_by_the_ring_test():
    # 4 pixels off the edge: beyond the program's 2-pixel halo, inside the 6-pixel ring
    frame = sky_with_cloud(fragment_column=154)
    assert found_in_six_frames(FoveaParams(), frame) == [[(61.5, 100.5)]] * 6
    loose = found_in_six_frames(FoveaParams(max_ring_std=255, min_snr=0), frame)
    assert loose == [[(61.5, 100.5), (155.0, 41.0)]] * 6


@pytest.mark.parametrize("column", [156, 157])
def test_a_fragment_touching_a_cloud_edge_is_never_a_detection(column):
    frame = sky_with_cloud(fragment_column=column)
    assert found_in_six_frames(FoveaParams(), frame) == [[(61.5, 100.5)]] * 6


def test_the_dark_object_has_its_contrast():
    detector = FoveaDetector(*SIZE)
    (found,) = detector.detect(sky_with_cloud(fragment_column=154))
    assert found.contrast == pytest.approx(-40, abs=4)
    assert found.width == 3 and found.height in (2, 3)  # 3 x 2, or closed to 3 x 3
    # the ring's deviation, which the tracker takes as the contrast's noise scale: the score
    # is |contrast| / (1 + deviation)
    assert found.ring_deviation is not None and found.ring_deviation >= 0
    assert found.score == pytest.approx(abs(found.contrast) / (1 + found.ring_deviation))


def test_cmo_keeps_small_objects_and_drops_straight_edges():
    frame = np.full((64, 64), 100, np.uint8)
    frame[:, 40:] = 180  # a straight vertical edge
    frame[20:22, 10:12] = 60  # a dark 2x2 object
    frame[50, 20] = 150  # a bright pixel
    detector = CmoDetector(64, 64, CmoParams(threshold=10))
    response, dark = detector.response(frame)
    assert response[:, 38:42].max() == 0  # the edge answers one direction only
    assert response[20, 10] == 40 and dark[20, 10]
    assert response[50, 20] == 50 and not dark[50, 20]
    found = detector.detect(frame)
    assert [(d.x, d.y, d.contrast) for d in found] == [(20.5, 50.5, 50.0), (11.0, 21.0, -40.0)]
    assert all(d.ring_deviation is None for d in found)  # CMO measures no ring


def test_cmo_rejects_an_even_structuring_element():
    with pytest.raises(ValueError, match="length"):
        CmoDetector(64, 64, CmoParams(length=4))


def test_every_parameter_has_a_default_and_unknown_ones_are_named():
    defaults = detector_defaults("foveacl")
    assert {"max_ring_std", "contrast", "confirm_hits", "max_coast"} <= set(defaults)
    cmo = detector_defaults("cmo")
    assert "threshold" in cmo and "max_ring_std" not in cmo
    with pytest.raises(ValueError, match=r"parameter 'max_ringstd' does not exist.*max_ring_std"):
        split_params("foveacl", {"max_ringstd": 3})
    with pytest.raises(ValueError, match="detector: expected one of foveacl, cmo"):
        detector_defaults("yolo")
    with pytest.raises(ValueError, match=r"'max_foveas': expected int, like its default 45"):
        split_params("foveacl", {"max_foveas": 4.5})
    with pytest.raises(ValueError, match="confirm_hits"):
        split_params("foveacl", {"confirm_hits": 9})
    detector, tracker = split_params("cmo", {"threshold": 12, "max_coast": 3})
    assert detector.threshold == 12.0 and tracker.max_coast == 3


def test_parameter_files(tmp_path):
    good = tmp_path / "p.toml"
    good.write_text("max_ring_std = 6.5\nconfirm_hits = 3\n")
    assert load_params(good) == {"max_ring_std": 6.5, "confirm_hits": 3}
    (tmp_path / "table.toml").write_text("[detector]\na = 1\n")
    with pytest.raises(ValueError, match=r"table \[detector\]"):
        load_params(tmp_path / "table.toml")
    (tmp_path / "bad.toml").write_text("a = = 1\n")
    with pytest.raises(ValueError, match=r"bad\.toml: not valid TOML"):
        load_params(tmp_path / "bad.toml")
    with pytest.raises(ValueError, match="cannot read"):
        load_params(tmp_path / "missing.toml")


def test_a_rig_must_match_the_frames():
    with pytest.raises(ValueError, match="rig: its mosaic is 4650x1280"):
        Pipeline(*SIZE, detector="cmo", rig=CameraRig())


def test_an_unknown_soft_core_mode_is_named():
    with pytest.raises(ValueError, match="mode: expected one of step, batched, fused"):
        FoveaDetector(*SIZE, FoveaParams(mode="turbo"))


def test_a_program_must_end_on_a_binary_slot(tmp_path):
    program = tmp_path / "gray.fovea"
    program.write_text("gray.local_average g0 -> g1\n")
    with pytest.raises(ValueError, match="must write a binary slot"):
        FoveaDetector(*SIZE, FoveaParams(program=str(program)))


def assert_labelled_as_one_call_a_fovea(
    objects: np.ndarray, labelled: tuple[np.ndarray, np.ndarray, np.ndarray], at_least: int
) -> None:
    """``labelled`` (label_foveas's stats, centroids and foveas) is what one call of
    cv2.connectedComponentsWithStats a fovea gives, in its order, and holds over ``at_least``
    objects."""
    stats, centroids, fovea = labelled
    expected = []
    for index, fovea_objects in enumerate(objects):
        _n, _labels, one_stats, one_centroids = cv2.connectedComponentsWithStats(
            fovea_objects.view(np.uint8), connectivity=8
        )
        expected += [(index, s, c) for s, c in zip(one_stats[1:], one_centroids[1:], strict=True)]
    assert len(stats) == len(expected) > at_least
    assert np.array_equal(fovea, [index for index, _s, _c in expected])
    assert np.array_equal(stats, np.array([s for _i, s, _c in expected]))
    assert np.array_equal(centroids, np.array([c for _i, _s, c in expected]))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_stacked_labelling_matches_one_call_a_fovea(seed: int) -> None:
    """label_foveas gives every fovea's objects as cv2 does fovea by fovea: stats, exact
    centroids and order, on random objects that touch every border and each other."""
    rng = np.random.default_rng(seed)
    objects = rng.random((9, 128, 128)) < 0.08
    objects[3] = False  # a fovea without objects
    objects[5, :, 0] = objects[5, 0, :] = objects[5, -1, :] = True  # border-long objects
    assert_labelled_as_one_call_a_fovea(objects, label_foveas(objects), at_least=1000)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_labelling_of_sparse_objects_matches_one_call_a_fovea(seed: int) -> None:
    """Sparse objects, as the fovea program leaves them: runs of busy rows starting on even and
    odd rows, one or many empty rows apart, at the foveas' top and bottom; stats, exact centroids
    and OpenCV's label order (its 2 x 2 blocks) as one call a fovea gives them."""
    rng = np.random.default_rng(seed)
    objects = np.zeros((12, 128, 128), bool)
    for fovea in range(12):
        for _blob in range(int(rng.integers(0, 9))):
            y, x = rng.integers(0, 128, 2)
            h, w = rng.integers(1, 5, 2)
            objects[fovea, y : y + h, x : x + w] = rng.random((h, w))[: 128 - y, : 128 - x] < 0.8
    objects[1, 0, 5] = objects[1, 127, 9] = objects[1, 1, 40] = True  # the first and last rows
    objects[2, 10, 3] = objects[2, 11, 4] = objects[2, 11, 0] = True  # 8-connected across blocks
    objects[2, 13, 1] = objects[2, 12, 7] = True  # one empty row apart, odd and even starts
    labelled = label_foveas(objects.view(np.uint8) if seed == 2 else objects)
    assert_labelled_as_one_call_a_fovea(objects, labelled, at_least=20)


def merged_one_by_one(boxes: list[list[float]], gap: float) -> list[list[float]]:
    """The merge of foveacl.detect.fovea.merge_boxes by its definition: each box walks every
    box merged so far, in order, and unites with each one less than ``gap`` apart."""
    merged: list[list[float]] = []
    for box in boxes:
        kept = []
        for other in merged:
            apart = max(other[0] - box[2], box[0] - other[2], other[1] - box[3], box[1] - other[3])
            if apart < gap:
                strongest = box if abs(box[4]) >= abs(other[4]) else other
                box = [
                    min(box[0], other[0]), min(box[1], other[1]),
                    max(box[2], other[2]), max(box[3], other[3]),
                    strongest[4], max(box[5], other[5]), *strongest[6:],
                ]  # fmt: skip
            else:
                kept.append(other)
        merged = [*kept, box]
    return merged


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_merging_boxes_follows_its_definition(seed: int) -> None:
    """merge_boxes as its definition: clusters of boxes that merge (a grown box reaching later
    ones), lone boxes, boxes exactly the gap apart."""
    rng = np.random.default_rng(seed)
    centres = rng.integers(0, 2000, (40, 2))
    corners = [
        np.concatenate([xy, xy + rng.integers(1, 6, 2)]).tolist()
        for xy in (centres[rng.integers(0, 40, 400)] + rng.integers(-25, 25, (400, 2)))
    ]
    boxes = [[*c, float(rng.normal()), float(rng.random())] for c in corners]
    boxes += [[3000, 0, 3004, 4, 1.0, 0.5], [3010, 0, 3012, 2, -2.0, 0.1]]  # 6 apart: gap 6
    # two boxes whose union reaches a third near neither of them: before them, and after them
    corner = [
        [4000, 0, 4002, 2, 1.0, 0.1],
        [4004, 4, 4006, 6, 2.0, 0.2],
        [4008, -3, 4009, -2, 3.0, 0.3],
    ]
    boxes += corner + [
        [x0 + 20, y0, x1 + 20, *rest] for x0, y0, x1, *rest in corner[2:] + corner[:2]
    ]
    merged = merge_boxes(boxes, 6.0)
    assert 40 < len(merged) < len(boxes)
    assert merged == merged_one_by_one(boxes, 6.0)
    assert [4000, -3, 4009, 6, 3.0, 0.3] in merged  # the third joined the union
    assert [4028, -3, 4029, -2, 3.0, 0.3] in merged  # came first: alone


def test_a_merged_box_keeps_the_stronger_objects_ring_deviation() -> None:
    """What follows the score (the detector's ring deviation) goes with the stronger contrast."""
    boxes = [
        [0, 0, 4, 4, -20.0, 3.0, 1.5],
        [5, 0, 8, 3, 30.0, 2.0, 4.0],
        [50, 0, 52, 2, 9.0, 1.0, 2.0],
    ]
    assert merge_boxes(boxes, 4.0) == [[0, 0, 8, 4, 30.0, 3.0, 4.0], [50, 0, 52, 2, 9.0, 1.0, 2.0]]
    assert merge_boxes(boxes, 4.0) == merged_one_by_one(boxes, 4.0)


def test_merging_many_lone_boxes_keeps_them_and_their_order() -> None:
    """A frame of lone objects (clutter far apart) comes out as it went in; no boxes, none."""
    boxes = [[x, y, x + 3, y + 2, -float(x), 1.0] for x in range(0, 3000, 30) for y in (0, 100)]
    assert merge_boxes(boxes, 4.0) == boxes
    assert merge_boxes([], 4.0) == []


def test_stacked_labelling_of_no_objects_is_empty() -> None:
    stats, centroids, fovea = label_foveas(np.zeros((4, 128, 128), bool))
    assert stats.shape == (0, 5) and centroids.shape == (0, 2) and fovea.shape == (0,)
