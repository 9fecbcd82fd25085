"""The AOT challenge's data and submissions: ``groundtruth.json`` in the official schema with its
quirks, the results JSON (centre convention, ids, unknown images, thresholds), ``blob.frame``,
back-to-back objects, the two rule sets, part folders, partial and prefixed image folders, and
``foveacl evaluate GT --results result.json --aot-rules official --out R`` writing ``aot.json``.

Every expected number is worked out by hand in the comments beside it, from the rules as
``foveacl.evaluation.aot`` states them.
"""

from __future__ import annotations

import json
import math
import re

import cv2
import numpy as np
import pytest

from foveacl.cli import main
from foveacl.evaluation.aot import AotRule, aot_counts, aot_summary
from foveacl.evaluation.evaluation import evaluate
from foveacl.evaluation.groundtruth import discover, load_aot
from foveacl.evaluation.metrics import evaluate_sequence
from foveacl.evaluation.results import load_aot_results
from foveacl.io.aotjson import read_results, results_json

FLIGHT = "280dc81adbb3420cab502fb88d6abf84"
T0 = 1_550_844_897_919_368_155
"""A 19-digit timestamp (ns), as the dataset's ``time`` and image names start with."""
OFFICIAL, PUBLISHED = AotRule(rules="official"), AotRule(rules="published")


def image_name(frame: int, flight: str = FLIGHT) -> str:
    return f"{T0 + 100_000_000 * frame}{flight}.png"


def plane(frame, name, box, distance=None, horizon=1, flight=FLIGHT):
    """An entity of a labelled object, as the dataset writes them."""
    blob = {"frame": frame} if distance is None else {"frame": frame, "range_distance_m": distance}
    return {"time": T0 + 100_000_000 * frame, "blob": blob, "id": name, "bb": list(box),
            "labels": {"is_above_horizon": horizon}, "flight_id": flight,
            "img_name": image_name(frame, flight)}  # fmt: skip


def empty(frame, flight=FLIGHT):
    """An entity without ``id``: an image without objects."""
    return {"time": T0 + 100_000_000 * frame, "blob": {"frame": frame}, "flight_id": flight,
            "img_name": image_name(frame, flight)}  # fmt: skip


def write_groundtruth(folder, entities, flight=FLIGHT, frames=None):
    """``folder/ImageSets/groundtruth.json`` of one flight, written as Python writes JSON (a NaN
    is a bare ``NaN``), with the metadata the dataset has."""
    frames = frames or len({e["img_name"] for e in entities})
    metadata = {"data_path": f"train1/{flight}/", "fps": 10.0, "number_of_frames": frames,
                "duration": 100.0 * frames,
                "resolution": {"height": 2048, "width": 2448}}  # fmt: skip
    document = {"metadata": {"version": "1.0"},
                "samples": {flight: {"metadata": metadata, "entities": entities}}}  # fmt: skip
    (folder / "ImageSets").mkdir(parents=True, exist_ok=True)
    path = folder / "ImageSets" / "groundtruth.json"
    path.write_text(json.dumps(document))
    return path


def detection(box, track=None, score=0.9, field="track_id"):
    """A detection of the results JSON for a top-left ``box``: x, y its centre."""
    x, y, w, h = box
    found = {"n": "airborne", "x": x + w / 2, "y": y + h / 2, "w": w, "h": h, "s": score}
    return found if track is None else {**found, field: track}


def write_results(path, entries):
    path.write_text(json.dumps([{"img_name": n, "detections": d} for n, d in entries]))
    return path


def box(frame):
    """A 4 x 3 pixel aircraft moving right."""
    return (1000.0 + frame, 500.0, 4.0, 3.0)


# --- groundtruth.json with its real quirks ---------------------------------------------------


def test_the_official_schema_with_its_quirks_is_read(tmp_path):
    entities = [empty(1), empty(2)]
    entities += [plane(f, "Airplane1", box(f), 900.0 - 10 * f, -1) for f in (3, 4, 5, 9, 10)]
    bird = {**plane(4, "Bird1", (20, 20, 0.0, 3.0)), "labels": {}}  # zero area, no range key
    nan_bird = plane(5, "Bird1", (21, 20, 3, 3), math.nan)  # a bare NaN range
    path = write_groundtruth(tmp_path, [*entities, bird, nan_bird], frames=10)  # 6-8 dropped
    text = path.read_text()
    assert '"range_distance_m": NaN' in text and re.search(r'"time": \d{19},', text)
    (gt,) = discover(tmp_path)
    assert gt.name == FLIGHT and gt.frames == 7 and gt.fps == 10.0
    assert gt.frame_numbers.tolist() == [1, 2, 3, 4, 5, 9, 10]
    assert gt.image_names[0] == image_name(1) and gt.images is None and gt.image_files == ()
    assert gt.objects == ("Airplane1", "Bird1") and len(gt.boxes) == 7
    birds = gt.boxes[:, 1] == 1
    assert np.isnan(gt.range[birds]).all()
    assert gt.range[~birds].tolist() == [870, 860, 850, 810, 800]
    assert gt.boxes[birds][0].tolist() == [4, 1, 20, 20, 0, 3]  # kept, with its zero width
    assert (gt.horizon[~birds] == -1).all()
    assert np.isnan(gt.horizon[birds][0]) and gt.horizon[birds][1] == 1  # "labels": {}
    assert len(gt.labelled().boxes) == 6  # our own metrics see no label of zero area


def test_blob_frame_against_the_image_order_warns(tmp_path):
    entities = [plane(1, "Airplane1", box(1)), {**empty(2), "blob": {"frame": 1}}, empty(3)]
    write_groundtruth(tmp_path, entities)
    with pytest.warns(UserWarning, match=r"blob\.frame does not increase with the image names"):
        (gt,) = load_aot(tmp_path / "ImageSets" / "groundtruth.json")
    assert gt.frame_numbers.tolist() == [1, 1, 3]


@pytest.mark.parametrize(
    "change, match",
    [
        (lambda e: e["blob"].pop("frame"), r"entities\[0\]: .*expected blob\.frame"),
        (lambda e: e.update(bb=[1, 2, -3, 4]), r"entities\[0\]: object 'Airplane1': expected bb"),
        (lambda e: e["blob"].update(range_distance_m="far"), r"entities\[0\]: object 'Airplane1'"),
        (
            lambda e: e["labels"].update(is_above_horizon=2),
            r"entities\[0\]: object 'Airplane1': expected a range of at least 0 m",
        ),
    ],
)
def test_a_malformed_entity_names_file_flight_and_entity(tmp_path, change, match):
    entities = [plane(1, "Airplane1", box(1), 500.0), empty(2)]
    change(entities[0])
    path = write_groundtruth(tmp_path, entities)
    with pytest.raises(ValueError, match=rf"groundtruth\.json: samples\['{FLIGHT}'\]\.{match}"):
        load_aot(path)


# --- dropped frames and back-to-back objects --------------------------------------------------


def encounter_with_a_gap(folder, gap=True):
    """Airplane1 at blob frames 80-160, at 600 m closing 5 m a frame; frames 110-114 dropped
    (or, with ``gap=False``, the same images numbered without the gap)."""
    frames = [f for f in range(80, 161) if not 110 <= f <= 114]
    entities = [
        {**plane(f, "Airplane1", box(f), 600.0 - 5 * (f - 80)), "blob": {
            "frame": f if gap else 80 + k, "range_distance_m": 600.0 - 5 * (f - 80)}}
        for k, f in enumerate(frames)
    ]  # fmt: skip
    (gt,) = load_aot(write_groundtruth(folder, entities))
    return gt


def rows_of(gt, frames_and_boxes, track=1, score=1.0):
    """MOTChallenge rows from (frame, box) pairs; the frame is the one of ``image_name``."""
    index = {name: k + 1 for k, name in enumerate(gt.image_names)}
    return np.array(
        [[index[image_name(f)], track, *b, score, -1, -1, -1] for f, b in frames_and_boxes],
        dtype=float,
    ).reshape(-1, 10)


@pytest.mark.parametrize("rule", [OFFICIAL, PUBLISHED])
def test_dropped_frames_split_an_encounter_by_blob_frame(tmp_path, rule):
    # track 1 matches at frames 90-109 and 115-125.  Without the gap the 76 annotations are one
    # encounter, and its 30-annotation window (indices 0-29, frames 80-109) holds 20 >= 15
    # matches at frame 109 (455 m >= 300 m): detected.  With blob.frame the 6-frame jump splits
    # it: 80-109 (30 annotations, closest 455 m > 330 m: not valid) and 115-160 (46, down to
    # 200 m: valid), whose windows hold at most 11 matches: not detected.
    matched = [(f, box(f)) for f in [*range(90, 110), *range(115, 126)]]
    for gap, detected in ((True, 0), (False, 1)):
        gt = encounter_with_a_gap(tmp_path / str(gap), gap)
        counts = aot_counts(gt, rows_of(gt, matched), rule)
        assert (counts.encounters, counts.encounters_detected) == (1, detected)


def back_to_back(folder):
    """Airplane1 at frames 1-40 (800 m closing 5 m a frame: within 700 m from frame 21), then
    Helicopter1 from frame 42 to 90 (600 m closing 8 m a frame, to 216 m)."""
    entities = [plane(f, "Airplane1", box(f), 800.0 - 5 * (f - 1)) for f in range(1, 41)]
    entities += [empty(41)]
    entities += [plane(f, "Helicopter1", box(f), 600.0 - 8 * (f - 42)) for f in range(42, 91)]
    (gt,) = load_aot(write_groundtruth(folder, entities))
    return gt


def test_back_to_back_objects_make_one_official_encounter(tmp_path):
    gt = back_to_back(tmp_path)
    rows = np.vstack([
        rows_of(gt, [(f, box(f)) for f in range(21, 41)], track=5),
        rows_of(gt, [(f, box(f)) for f in range(42, 51)], track=6),
    ])  # fmt: skip
    # published: Airplane1 within 700 m has 20 annotations (< 30: not valid); Helicopter1's 49
    # are valid, and track 6 matches 9 of them (< 15): 0 of 1.
    published = aot_counts(gt, rows, PUBLISHED)
    assert (published.encounters, published.encounters_detected) == (1, 0)
    # official: frame 42 follows frame 40 by 2 <= 3 frames, so frames 21-40 and 42-90 are one
    # encounter of 69 annotations; at its 30th frame (51) the window holds track 5's 20
    # matches: detected, at 528 m (Helicopter1 at frame 51).
    official = aot_counts(gt, rows, OFFICIAL)
    assert (official.encounters, official.encounters_detected) == (1, 1)
    assert official.range_limit == 700.0  # the encounter's farthest annotation: frame 21


# --- the results JSON ------------------------------------------------------------------------


def test_results_json_centres_ids_and_unknown_images(tmp_path):
    entities = [plane(f, "Airplane1", box(f), 500.0) for f in (1, 2)] + [empty(3)]
    write_groundtruth(tmp_path, entities)
    truth = discover(tmp_path)
    entries = [(image_name(1), [detection(box(1), 7), detection((50, 60, 2, 2), "A")]),
               (image_name(2), [detection(box(2), "A")]),
               ("1550844897919368155elsewhere.png", [detection(box(1), 9)])]  # fmt: skip
    path = write_results(tmp_path / "result.json", entries)
    with pytest.warns(UserWarning, match=r"1 of 4 detections are on images that the ground truth"):
        (rows,) = load_aot_results(path, truth).values()
    # x, y are centres: the top-left corner is x - w/2, y - h/2; ids that are not all integers
    # are numbered by first appearance (7 -> 1, "A" -> 2)
    assert rows[:, :6].tolist() == [[1, 1, *box(1)], [1, 2, 50, 60, 2, 2], [2, 2, *box(2)]]
    assert rows[:, 6].tolist() == [0.9] * 3
    no_ids = read_results(write_results(tmp_path / "r2.json", [(image_name(1), [
        detection(box(1)), detection(box(1))])]))  # fmt: skip
    assert no_ids.id_field == "" and no_ids.tracks.tolist() == [1, 2]  # each its own track
    objects = read_results(write_results(tmp_path / "r3.json", [(image_name(1), [
        detection(box(1), 4, field="object_id")])]))  # fmt: skip
    assert objects.id_field == "object_id" and objects.tracks.tolist() == [4]


@pytest.mark.parametrize(
    "entries, match",
    [
        ('{"img_name": 1}', r"expected a JSON list"),
        ('[{"img_name": "a.png"}]', r"\[0\]: expected \{img_name: str, detections"),
        ('[{"img_name": "a.png", "detections": [{"x": 1, "y": 2, "w": 3, "h": 4}]}]',
         r"\[0\]\.detections\[0\]: expected numbers x, y, w, h, s"),
        ('[{"img_name": "a.png", "detections": [{"x": 1, "y": 2, "w": 0, "h": 4, "s": 1}]}]',
         r"w and h must be positive"),
        ('[{"img_name": "a.png", "detections": [{"x": 1, "y": 2, "w": 3, "h": 4, "s": 1, '
         '"track_id": 1}, {"x": 1, "y": 2, "w": 3, "h": 4, "s": 1}]}]',
         r"\[0\]\.detections\[1\]: no track_id, which other detections of the file have"),
        ('[{"img_name": "a.png",\n "detections": [}]', r"result\.json:2: not valid JSON"),
    ],
)  # fmt: skip
def test_a_malformed_results_json_names_file_and_entry(tmp_path, entries, match):
    path = tmp_path / "result.json"
    path.write_text(entries)
    with pytest.raises(ValueError, match=match):
        read_results(path)


def test_detect_writes_what_evaluate_reads():
    rows = np.array([[1, 3, 10, 20, 4, 2, 0.5, -1, -1, -1], [3, 3, 12, 20, 4, 2, 0.75, -1, -1, -1]])
    names = ["a.png", "b.png", "c.png"]
    document = json.loads(results_json(rows, names))
    assert [e["img_name"] for e in document] == ["a.png", "c.png"]
    assert document[0]["detections"] == [
        {"n": "airborne", "x": 12.0, "y": 21.0, "w": 4.0, "h": 2.0, "s": 0.5, "track_id": 3}
    ]
    assert results_json(np.zeros((0, 10)), names) == b"[]\n"


def test_score_threshold_and_track_length_leave_reports_out(tmp_path):
    gt = encounter_with_a_gap(tmp_path)  # blob frames 80-109, 115-160: 76 images
    far = (5.0, 5.0, 3.0, 3.0)  # on no object: every report there is false
    seven = [(f, far) for f in range(105, 118) if not 110 <= f <= 114]
    eight = [(f, far) for f in (80, 81, 82)]
    rows = np.vstack([rows_of(gt, seven, track=7, score=0.9), rows_of(gt, eight, 8, 0.2)])

    def false(rule: AotRule) -> tuple[int, int]:
        counts = aot_counts(gt, rows, rule)
        return counts.false_positives, counts.false_tracks

    assert false(PUBLISHED) == (8 + 3, 2)  # track 7 at 105-109 and 115-117
    assert false(AotRule(min_score=0.5)) == (8, 1)
    # 5 frames into its track by blob.frame: track 7 from frame 109 (1 + 109 - 105 = 5) on;
    # track 8 reaches only 3
    assert false(AotRule(min_track_length=5)) == (4, 1)


# --- image folders, part folders, and the official numbers end to end ------------------------


def write_images(folder, names):
    folder.mkdir(parents=True)
    for name in names:
        cv2.imwrite(str(folder / name), np.zeros((2048, 2448), np.uint8))  # the flight's size


def detector_on_present_images(images, *, detector, params, device, fps):
    """A stand-in detector: one false report in each image it is given."""
    count = len(list(images.glob("*.png")))
    rows = [[k, 1, 5, 5, 3, 3, 1, -1, -1, -1] for k in range(1, count + 1)]
    return np.array(rows, dtype=float).reshape(-1, 10), 0, 0.0


def test_partial_and_prefixed_image_folders(tmp_path):
    entities = [plane(f, "Airplane1", box(f), 500.0) for f in range(1, 6)]
    write_groundtruth(tmp_path, entities)
    present = [image_name(f) for f in (2, 3, 5)]  # a partial download, in a prefixed folder
    write_images(tmp_path / "Images" / f"part1{FLIGHT}", present)
    (gt,) = discover(tmp_path)
    assert gt.images == tmp_path / "Images" / f"part1{FLIGHT}"
    assert [p is not None for p in gt.image_files] == [False, True, True, False, True]
    seen = gt.with_images_only()
    assert seen.frames == 3 and seen.frame_numbers.tolist() == [2, 3, 5]
    assert seen.boxes[:, 0].tolist() == [1, 2, 3] and seen.boxes[:, 2].tolist() == [
        1002,
        1003,
        1005,
    ]
    report = evaluate(tmp_path, detector="cmo", workers=1, runner=detector_on_present_images)
    total = report.sets[0].total
    assert total["frames"] == 3 and total["FPPI"] == 1.0  # one false report in each of 3 frames
    (tmp_path / "Images" / f"part1{FLIGHT}" / "1550844897919368155other.png").write_bytes(
        (tmp_path / "Images" / f"part1{FLIGHT}" / present[0]).read_bytes()
    )
    with pytest.raises(ValueError, match=r"holds 1550844897919368155other\.png that .* does not"):
        discover(tmp_path)


def test_ground_truth_spread_over_part_folders(tmp_path):
    write_groundtruth(tmp_path / "part1", [empty(1, "f1")], flight="f1")
    write_groundtruth(tmp_path / "part2", [empty(1, "f2"), empty(2, "f2")], flight="f2")
    assert [(gt.name, gt.frames) for gt in discover(tmp_path)] == [("f1", 1), ("f2", 2)]
    write_groundtruth(tmp_path / "part3", [empty(1, "f1")], flight="f1")
    with pytest.raises(ValueError, match=r"sequence f1 is in both .*part1.* and .*part3"):
        discover(tmp_path)


def official_flight(folder):
    """60 images at 10 Hz: Airplane1 (above the horizon) closing from 640 m by 8 m a frame to
    168 m; Airplane2 at 680 m in frames 1-10 (a planned object too short for an encounter); an
    image without objects (61); a zero-area bird in frame 30."""
    entities = [plane(f, "Airplane1", box(f), 640.0 - 8 * (f - 1), 1) for f in range(1, 61)]
    entities += [plane(f, "Airplane2", (300.0, 300.0, 5, 5), 680.0, -1) for f in range(1, 11)]
    entities += [plane(30, "Bird1", (700.0, 700.0, 0.0, 4.0)), empty(61)]
    return write_groundtruth(folder / "gt", entities)


def test_cli_evaluates_a_results_json_by_the_official_rules(tmp_path, capsys):
    official_flight(tmp_path)
    entries = [(image_name(f), [detection(box(f), 1)]) for f in range(11, 61)]  # 50 of Airplane1
    entries += [
        (image_name(1), [detection((900.0, 900.0, 4, 4), 2)]),  # a false report
        (image_name(30), [detection((700.0, 700.0, 4, 4), 3)]),
    ]  # on the zero-area bird
    results = write_results(tmp_path / "result.json", entries)
    out = tmp_path / "R"
    command = ["evaluate", str(tmp_path / "gt"), "--results", str(results), "--out", str(out)]
    command += ["--no-overlays", "--workers", "1"]
    assert main([*command, "--aot-rules", "official"]) == 0
    aot = json.loads((out / "aot.json").read_text())
    assert aot["rules"] == "official" and aot["flights"] == 1 and aot["images"] == 61
    # the bird's box has no area, so the report on it is false as well: 2 false reports, tracks
    assert aot["FPPI"] == pytest.approx(2 / 61) and aot["false_tracks"] == 2
    assert aot["HFAR"] == pytest.approx(2 / (2 / 60))  # two minutes a flight
    # AFDR out to the valid encounter's farthest annotation, 640 m: Airplane2 (680 m) is left out
    assert aot["AFDR_range_limit_m"] == 640.0 and aot["planned"] == 60
    assert aot["AFDR"] == pytest.approx(50 / 60)
    # from frame 11 the first window (frames 1-30) holds 20 matches, at frame 30 (408 m):
    # detected; above the horizon
    assert (aot["EDR"], aot["encounters"], aot["encounters_detected"]) == (1.0, 1, 1)
    assert aot["EDR_by_horizon"]["above"] == {"encounters": 1, "detected": 1, "EDR": 1.0}
    assert aot["EDR_by_horizon"]["below"] == {"encounters": 0, "detected": 0, "EDR": 0.0}
    assert aot["ranking"]["detection_tracking"]["within_budget"] is False  # HFAR 60 > 0.5
    assert aot["per_flight"][FLIGHT]["EDR"] == 1.0 and aot["sets"][0]["set"] == "results"
    assert "AOT (official rules): EDR 1 (1/1)" in capsys.readouterr().out
    assert main(command) == 0
    published = json.loads((out / "aot.json").read_text())
    assert published["rules"] == "published"
    assert published["HFAR"] == pytest.approx(2 / (61 / 10 / 3600))  # the frames' own hours
    assert published["AFDR"] == pytest.approx(50 / 70)  # out to 700 m: Airplane2 counts
    assert published["EDR_by_horizon"]["below"]["EDR"] is None  # nothing to divide by


def test_a_report_on_a_zero_area_box_is_no_match_in_either_metric(tmp_path):
    (gt,) = load_aot(official_flight(tmp_path))
    on_bird = np.array([[30, 3, 700.0, 700.0, 4, 4, 1, -1, -1, -1]])
    evaluation = evaluate_sequence(gt, on_bird)
    assert evaluation.false_alarms == 1 and evaluation.aot.false_positives == 1
    summary = aot_summary([aot_counts(gt, on_bird, OFFICIAL)])
    assert summary["ranking"]["detection_only"]["within_budget"] is False  # FPPI 1/61
    assert math.isclose(summary["FPPI"], 1 / 61)
