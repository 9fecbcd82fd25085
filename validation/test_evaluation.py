"""The evaluation framework's loaders, matching rules, metrics and sweep files (no detector run)."""

from __future__ import annotations

import json
import math
import warnings

import cv2
import numpy as np
import pytest

from foveacl.evaluation.aot import AotRule, aot_counts, aot_metrics
from foveacl.evaluation.evaluation import evaluate
from foveacl.evaluation.groundtruth import discover, load_aot, load_sequence
from foveacl.evaluation.matching import MATCH_IOU, extended_iou, grown_iou, iou
from foveacl.evaluation.metrics import Rule, evaluate_sequence
from foveacl.evaluation.plots import detection_rate_by_condition_plot, detection_rate_plot
from foveacl.evaluation.results import load_results
from foveacl.evaluation.sweep import plan

FPS = 10.0


def write_sequence(folder, boxes, frames=20, size=(64, 48), ranges=None):
    """A hand-made sequence folder: blank frames, ``boxes`` (frame, id, x, y, w, h) as gt.txt,
    range ``1000 - 20 (k - 1)`` m at frame k unless given, closing at 100 m/s."""
    (folder / "img").mkdir(parents=True)
    (folder / "gt").mkdir()
    for k in range(1, frames + 1):
        cv2.imwrite(str(folder / "img" / f"{k:06d}.png"), np.zeros(size[::-1], np.uint8))
    lines = [",".join(str(v) for v in box) + ",1,1,1" for box in boxes]
    (folder / "gt" / "gt.txt").write_text("\n".join(lines) + "\n")
    ranges = ranges or [1000.0 - 20 * k for k in range(frames)]
    meta = {
        "fps": FPS,
        "camera": {"width": size[0], "height": size[1], "deg_per_px": 0.1},
        "frames": [
            {"frame": k + 1, "range": r, "time_to_collision": r / 100.0}
            for k, r in enumerate(ranges)
        ],
    }
    (folder / "meta.json").write_text(json.dumps(meta, indent=1))
    return folder


def intruder(frames: range | None = None):
    """A 3 x 2 pixel intruder drifting right from frame 3 to 20 (or over ``frames``)."""
    return [(k, 1, 10 + k, 20, 3, 2) for k in frames or range(3, 21)]


def as_rows(boxes, track=7):
    return np.array([[f, track, x, y, w, h, 1, -1, -1, -1] for f, _i, x, y, w, h in boxes], float)


# --- matching ---------------------------------------------------------------------------------


def test_grown_iou_matches_few_pixel_boxes_that_plain_iou_misses():
    truth = np.array([[20, 20, 2, 2]])
    near, far = np.array([[23, 21, 3, 3]]), np.array([[29, 20, 2, 2]])
    assert iou(truth, near)[0, 0] == 0
    assert grown_iou(truth, near)[0, 0] >= MATCH_IOU > grown_iou(truth, far)[0, 0]
    wing = np.array([[0, 10, 11, 1]])  # a head-on wing: 11 x 1 pixels
    assert grown_iou(wing, np.array([[3, 8, 5, 5]]))[0, 0] == pytest.approx(100 / 110)


def test_aot_extended_iou_dilates_small_boxes_to_100_pixels_keeping_aspect():
    truth = np.array([[10, 10, 4, 4], [0, 0, 20, 10]])  # 16 px: dilated; 200 px: plain IoU
    reports = np.array([[11, 11, 2, 2], [0, 0, 20, 5]])
    eiou = extended_iou(truth, reports)
    assert eiou[0, 0] == pytest.approx(1.0)  # both dilated to 10 x 10 on the same centre
    # a report of 100 px or more is not dilated: the 4 x 4 box grown to 10 x 10 against 20 x 5
    assert eiou[0, 1] == pytest.approx(0.0)
    assert eiou[1, 1] == pytest.approx(iou(truth[1:], reports[1:])[0, 0]) == pytest.approx(0.5)


# --- ground truth and results: good input --------------------------------------------------------


def test_a_perfect_result_scores_one_and_no_false_alarm(tmp_path):
    gt = load_sequence(write_sequence(tmp_path / "seq", intruder()))
    result = evaluate_sequence(gt, as_rows(intruder()))
    report = evaluate(tmp_path / "seq", results=_results(tmp_path, {"seq": intruder()}), workers=1)
    total = report.sets[0].total
    assert total["MOTA"] == 1.0 and total["IDF1"] == 1.0 and total["MOTP"] == pytest.approx(1.0)
    assert total["FP"] == total["FN"] == total["false tracks"] == 0
    assert total["FA/frame"] == total["FA/h"] == 0.0
    assert result.range_bins == {500.0: (18, 18)}  # frames 3-20: 960 ... 620 m
    assert {k: v for k, v in total.items() if k.startswith("DR ")} == {"DR 500-1000 m": 1.0}
    (encounter,) = result.encounters
    assert encounter.first_frame == 3 and encounter.first_range == 960.0
    assert encounter.first_ttc == pytest.approx(9.6)


def _results(tmp_path, boxes_by_sequence, extra=()):
    folder = tmp_path / "results"
    folder.mkdir(exist_ok=True)
    for name, boxes in boxes_by_sequence.items():
        lines = [",".join(f"{v:g}" for v in row) for row in as_rows(boxes)] + list(extra)
        (folder / f"{name}.txt").write_text("\n".join(lines) + "\n")
    return folder


def test_range_bins_count_the_frames_with_the_intruder_in_view(tmp_path):
    ranges = [1200.0 - 50 * k for k in range(20)]  # 1200 m at frame 1 ... 250 m at frame 20
    gt = load_sequence(write_sequence(tmp_path / "seq", intruder(), ranges=ranges))
    seen = [b for b in intruder() if b[0] % 2 == 0]  # every other frame
    result = evaluate_sequence(gt, as_rows(seen), Rule(range_bin=500.0))
    # frames 3-20 are at 1100 ... 250 m: 1000-1500: frames 3-5, 500-1000: 6-15, 0-500: 16-20
    assert result.range_bins == {0.0: (3, 5), 500.0: (5, 10), 1000.0: (1, 3)}


def test_first_detection_is_the_first_paired_frame_and_false_alarms_are_counted(tmp_path):
    gt = load_sequence(write_sequence(tmp_path / "seq", intruder()))
    rows = as_rows([b for b in intruder() if b[0] >= 8 and b[0] != 10])
    stray = np.array([[5, 3, 50, 40, 3, 3, 1, -1, -1, -1], [6, 3, 51, 40, 3, 3, 1, -1, -1, -1]])
    result = evaluate_sequence(gt, np.vstack([rows, stray]))
    (encounter,) = result.encounters
    meta = json.loads((tmp_path / "seq" / "meta.json").read_text())
    assert encounter.first_frame == 8 and encounter.first_range == meta["frames"][7]["range"]
    assert result.false_alarms == 2 and result.false_tracks == 1 and result.tracks == 2
    confirmed = evaluate_sequence(gt, rows, Rule(confirm_frames=3)).encounters[0]
    assert confirmed.first_frame == 13  # 8, 9 paired, 10 missed, then 11, 12, 13
    assert confirmed.first_range == meta["frames"][12]["range"]


def test_a_never_detected_encounter_has_no_first_range(tmp_path):
    gt = load_sequence(write_sequence(tmp_path / "seq", intruder()))
    (encounter,) = evaluate_sequence(gt, np.empty((0, 10))).encounters
    assert not encounter.detected and math.isnan(encounter.first_range)
    assert encounter.visible_from == 960.0 and encounter.closest == 620.0


def test_a_folder_of_sequences_is_found_in_name_order(tmp_path):
    for name in ("b", "a"):
        write_sequence(tmp_path / "root" / name, intruder())
    (tmp_path / "root" / "notes").mkdir()
    assert [gt.name for gt in discover(tmp_path / "root")] == ["a", "b"]


# --- bad input ---------------------------------------------------------------------------------


def test_missing_ground_truth_names_the_file(tmp_path):
    folder = write_sequence(tmp_path / "seq", intruder())
    (folder / "gt" / "gt.txt").unlink()
    with pytest.raises(ValueError, match=r"no ground truth file .*gt/gt\.txt"):
        discover(folder)


@pytest.mark.parametrize(
    "line,match",
    [
        ("4,1,10,abc,3,2,1,1,1", r"gt\.txt:2: expected frame,id,x,y,w,h numbers"),
        ("4,1,10", r"gt\.txt:2: expected frame,id,x,y,w,h numbers"),
        ("21,1,10,10,3,2,1,1,1", r"gt\.txt:2: frame 21 is outside the sequence's frames 1 to 20"),
        ("4,1,10,10,0,2,1,1,1", r"gt\.txt:2: the box's w and h must be positive"),
        ("4,1.5,10,10,3,2,1,1,1", r"gt\.txt:2: frame and id must be integers"),
        ("3,1,10,10,3,2,1,1,1", r"gt\.txt:2: object 1 twice in frame 3"),
    ],
)
def test_malformed_ground_truth_line_names_file_and_line(tmp_path, line, match):
    folder = write_sequence(tmp_path / "seq", intruder(range(3, 4)))
    with open(folder / "gt" / "gt.txt", "a") as handle:
        handle.write(line + "\n")
    with pytest.raises(ValueError, match=match):
        load_sequence(folder)


def test_malformed_meta_json_names_file_and_line(tmp_path):
    folder = write_sequence(tmp_path / "seq", intruder())
    (folder / "meta.json").write_text('{"fps": 10,\n "camera": oops}\n')
    with pytest.raises(ValueError, match=r"meta\.json:2: not valid JSON"):
        load_sequence(folder)
    (folder / "meta.json").write_text('{"fps": 10, "camera": {"width": 64, "height": 48}}')
    with pytest.raises(ValueError, match=r"meta\.json: expected fps, camera .*KeyError: 'frames'"):
        load_sequence(folder)


def test_frames_of_mixed_sizes_name_the_odd_frame(tmp_path):
    folder = write_sequence(tmp_path / "seq", intruder())
    cv2.imwrite(str(folder / "img" / "000007.png"), np.zeros((40, 64), np.uint8))
    with pytest.raises(ValueError, match=r"img/000007\.png: a 64x40 frame; the sequence's frames"):
        load_sequence(folder)


def test_an_image_count_other_than_meta_json_frames_is_an_error(tmp_path):
    folder = write_sequence(tmp_path / "seq", intruder())
    (folder / "img" / "000020.png").unlink()
    with pytest.raises(ValueError, match=r"holds 19 images, .*meta\.json describes 20 frames"):
        load_sequence(folder)


def test_an_empty_folder_is_an_error(tmp_path):
    with pytest.raises(ValueError, match=r"no sequences: expected a folder with gt/gt\.txt"):
        discover(tmp_path)


@pytest.mark.parametrize(
    "line,match",
    [
        ("21,1,10,20,3,2,1,-1,-1,-1", r"a\.txt:2: frame 21 is outside the sequence's frames 1 t"),
        ("0,1,10,20,3,2,1,-1,-1,-1", r"a\.txt:2: frame 0 is outside"),
        ("4,1,10,20", r"a\.txt:2: expected frame,id,x,y,w,h\[,conf\] numbers"),
        ("4.5,1,10,20,3,2,1,-1,-1,-1", r"a\.txt:2: frame and id must be integers"),
        ("4,1,10,20,-3,2,1,-1,-1,-1", r"a\.txt:2: the box's w and h must be positive"),
        ("3,1,10,20,3,2,1,-1,-1,-1", r"a\.txt:2: track 1 twice in frame 3"),
    ],
)
def test_bad_result_line_names_file_and_line(tmp_path, line, match):
    path = tmp_path / "a.txt"
    path.write_text(f"3,1,10,20,3,2,1,-1,-1,-1\n{line}\n")
    with pytest.raises(ValueError, match=match):
        load_results(path, frames=20)


def test_a_missing_result_file_is_an_error_before_any_job(tmp_path):
    write_sequence(tmp_path / "root" / "a", intruder())
    (tmp_path / "results").mkdir()
    with pytest.raises(ValueError, match=r"no result file a\.txt for sequence a"):
        evaluate(tmp_path / "root", results=tmp_path / "results", workers=1)


def test_result_rows_read_back(tmp_path):
    path = tmp_path / "a.txt"
    path.write_text("3,1,10,20,3,2,0.5,-1,-1,-1\n\n4,2,11,20,3,2\n")
    rows = load_results(path, frames=20)
    assert rows.shape == (2, 10) and rows[0, 6] == 0.5 and rows[1, 6] == 1.0


# --- the AOT dataset and its metrics -------------------------------------------------------------

AOT_FRAMES = 60


def aot_box(k):
    """Airplane1's box in frame k: 4 x 3 pixels, moving right."""
    return [100.0 + k, 80.0, 4.0, 3.0]


def write_aot(folder):
    """A groundtruth.json of one 60-frame 10 Hz flight: Airplane1 planned, closing from 640 m
    (frame 1) by 8 m a frame to 168 m; Bird1 (unplanned, no range) in frames 1-10."""
    entities = []
    for k in range(1, AOT_FRAMES + 1):
        image = {"time": 1_000 + k, "blob": {"frame": k}, "flight_id": "f1",
                 "img_name": f"{1_566_000_000_000_000_000 + k}f1.png"}  # fmt: skip
        plane = {**image, "id": "Airplane1", "bb": aot_box(k), "labels": {"is_above_horizon": 1}}
        plane["blob"] = {"frame": k, "range_distance_m": 640.0 - 8 * (k - 1)}
        entities.append(plane)
        if k <= 10:
            entities.append({**image, "id": "Bird1", "bb": [20.0, 20.0, 3.0, 3.0]})
    entities.append({"time": 2_000, "blob": {"frame": 61}, "flight_id": "f1",
                     "img_name": f"{1_566_000_000_000_000_061}f1.png"})  # fmt: skip
    sample = {"metadata": {"fps": 10.0, "number_of_frames": 61,
                           "resolution": {"width": 320, "height": 240}},
              "entities": entities}  # fmt: skip
    (folder / "ImageSets").mkdir(parents=True)
    path = folder / "ImageSets" / "groundtruth.json"
    path.write_text(json.dumps({"metadata": {"version": "1.0"}, "samples": {"f1": sample}}))
    return path


def aot_results(track_from):
    """Track 1 on Airplane1 from ``track_from``; false track 2 (frames 1, 2); track 3 on the
    bird ("don't care": no false positive); track 4 near the airplane in frame 5, neither a match
    nor a false positive."""
    rows = [[k, 1, *aot_box(k)] for k in range(track_from, AOT_FRAMES + 1)]
    rows += [[1, 2, 250, 200, 4, 4], [2, 2, 251, 200, 4, 4]]
    rows += [[k, 3, 20, 20, 3, 3] for k in range(1, 11)]
    rows += [[5, 4, 113.7, 79.5, 4, 4]]
    return np.array([[*r, 1, -1, -1, -1] for r in rows], float)


def test_aot_groundtruth_json_is_read_per_flight(tmp_path):
    write_aot(tmp_path)
    (gt,) = discover(tmp_path)
    assert gt.name == "f1" and gt.frames == 61 and gt.fps == 10.0
    assert gt.objects == ("Airplane1", "Bird1") and len(gt.boxes) == 70
    assert gt.boxes[0].tolist() == [1, 0, *aot_box(1)]  # bb is [left, top, w, h]
    assert gt.range[0] == 640.0 and np.isnan(gt.range[gt.boxes[:, 1] == 1]).all()
    assert gt.images is None


@pytest.mark.parametrize("track_from,edr", [(11, 1.0), (45, 0.0)])
def test_aot_metrics_on_a_synthetic_flight(tmp_path, track_from, edr):
    (gt,) = load_aot(write_aot(tmp_path))
    rows = aot_results(track_from)
    neutral = extended_iou(np.array([aot_box(5)]), rows[rows[:, 1] == 4, 2:6])[0, 0]
    assert 0.02 < neutral < 0.2  # the "don't care" band
    metrics = aot_metrics([aot_counts(gt, rows)])
    assert metrics["FPPI"] == pytest.approx(2 / 61)  # track 2's two reports over 61 images
    assert metrics["HFAR"] == pytest.approx(1 / (61 / 10 / 3600))  # one false track
    assert metrics["AFDR"] == pytest.approx((AOT_FRAMES - track_from + 1) / AOT_FRAMES)
    # from frame 11 the 30-frame window is half full at frame 25 (448 m, before 300 m);
    # from frame 45 only at frame 59 (176 m) and 58 frames into the encounter: too late
    assert metrics["EDR"] == edr


def test_aot_encounters_must_come_within_330_m(tmp_path):
    (gt,) = load_aot(write_aot(tmp_path))
    counts = aot_counts(gt, aot_results(11), AotRule(min_range_upper_bound=150.0))
    assert counts.encounters == 0 and math.isnan(aot_metrics([counts])["EDR"])


def test_aot_results_are_evaluated_through_the_folder(tmp_path):
    write_aot(tmp_path / "aot")
    results = tmp_path / "results"
    results.mkdir()
    lines = [",".join(f"{v:g}" for v in row) for row in aot_results(11)]
    (results / "f1.txt").write_text("\n".join(lines) + "\n")
    total = evaluate(tmp_path / "aot", results=results, workers=1).sets[0].total
    assert total["EDR"] == 1.0 and total["FPPI"] == pytest.approx(2 / 61)
    assert total["encounters"] == 1 and total["first range (m)"] == 560.0  # frame 11


def test_malformed_aot_entity_names_flight_and_entity(tmp_path):
    path = write_aot(tmp_path)
    document = json.loads(path.read_text())
    document["samples"]["f1"]["entities"][4]["bb"] = [1, 2, 3]
    path.write_text(json.dumps(document))
    with pytest.raises(ValueError, match=r"samples\['f1'\]\.entities\[4\]: object 'Airplane1'"):
        load_aot(path)
    path.write_text('{"samples":\n  {"f1": }}')
    with pytest.raises(ValueError, match=r"groundtruth\.json:2: not valid JSON"):
        load_aot(path)


# --- sweep files ---------------------------------------------------------------------------------


def write(path, text):
    path.write_text(text)
    return path


def test_a_grid_makes_every_combination_one_set(tmp_path):
    sweep = write(
        tmp_path / "s.toml",
        'detector = "cmo"\n[params]\nmax_coast = 5\n[grid]\nthreshold = [10.0, 30.0]\n'
        "length = [3, 5, 7]\n",
    )
    params = write(tmp_path / "p.toml", "max_area = 100\nmax_coast = 8\n")
    chosen = plan(params_file=params, sweep_file=sweep)
    assert chosen.detector == "cmo" and len(chosen.sets) == 6
    assert [s.name for s in chosen.sets[:2]] == ["set1", "set2"]
    assert chosen.sets[1].varied == {"threshold": 10.0, "length": 5}
    last = {"max_area": 100, "max_coast": 5, "threshold": 30.0, "length": 7}
    assert chosen.sets[5].params == last
    assert plan("cmo").sets[0].name == "default"


@pytest.mark.parametrize(
    "text,match",
    [
        ('detector = "cmo"\n[params]\nmax_coast = 5\n[grid]\n# spelt wrong\ntreshold = [1.0]\n',
         r"s\.toml:6: detector 'cmo' has no parameter 'treshold'; its parameters: .*threshold"),
        ('detector = "cmo"\n[params]\n\nno_such = 1\n', r"s\.toml:4: detector 'cmo' has no para"),
        ('detector = "cmo"\n[grid]\nthreshold = 10.0\n', r"s\.toml:3: threshold: expected a non-"),
        ('detector = "cmo"\n[grid]\nlength = [5, "7"]\n', r"s\.toml:3: parameter 'length': exp"),
        ('detector = "cmo"\ngird = 1\n', r"s\.toml:2: unknown key 'gird'"),
        ('\ndetector = "yolo"\n', r"s\.toml:2: detector: expected one of foveacl, cmo"),
        ("[grid\n", r"s\.toml: not valid TOML"),
    ],
)  # fmt: skip
def test_bad_sweep_names_file_and_line(tmp_path, text, match):
    with pytest.raises(ValueError, match=match):
        plan(sweep_file=write(tmp_path / "s.toml", text))


def test_a_baseline_set_comes_from_the_sweep_or_the_option(tmp_path):
    sweep = write(tmp_path / "s.toml", '[grid]\nmin_snr = [4.0, 6.0]\n[baseline]\n'
                  'detector = "cmo"\nthreshold = 25.0\n')  # fmt: skip
    chosen = plan(sweep_file=sweep)
    assert [s.name for s in chosen.sets] == ["set1", "set2", "baseline-cmo"]
    assert chosen.sets[-1].detector == "cmo" and chosen.sets[-1].params == {"threshold": 25.0}
    assert chosen.sets[0].detector is None and chosen.detector == "foveacl"
    assert plan(baseline="cmo").sets[-1] == plan(baseline="cmo").sets[-1]
    assert [s.name for s in plan(baseline="cmo").sets] == ["default", "baseline-cmo"]
    bad = write(tmp_path / "b.toml", '[baseline]\ndetector = "cmo"\nmin_snr = 4.0\n')
    with pytest.raises(ValueError, match=r"b\.toml:3: detector 'cmo' has no parameter 'min_snr'"):
        plan(sweep_file=bad)
    nameless = write(tmp_path / "n.toml", "\n[baseline]\nthreshold = 25.0\n")
    with pytest.raises(ValueError, match=r"n\.toml:2: expected a table \[baseline\] with detec"):
        plan(sweep_file=nameless)
    with pytest.raises(ValueError, match="detector: expected one of"):
        plan(baseline="yolo")


def test_bad_parameter_file_names_file_and_line(tmp_path):
    params = write(tmp_path / "p.toml", "threshold = 10.0\nlenght = 5\n")
    with pytest.raises(ValueError, match=r"p\.toml:2: detector 'cmo' has no parameter 'lenght'"):
        plan("cmo", params_file=params)
    sweep = write(tmp_path / "s.toml", 'detector = "foveacl"\n')
    with pytest.raises(ValueError, match=r"s\.toml:1: detector 'foveacl' here, but --detector"):
        plan("cmo", sweep_file=sweep)


def test_a_detector_needs_the_flights_images(tmp_path):
    write_aot(tmp_path)
    with pytest.raises(ValueError, match=r"flight f1 has no images to detect on"):
        evaluate(tmp_path, detector="cmo", workers=1)


def test_a_report_on_a_distractor_is_no_false_alarm(tmp_path):
    """gt.txt's consider 0 (a distractor: a far aircraft, a bird) is not counted either way."""
    folder = write_sequence(tmp_path / "seq", intruder())
    bird = [f"{k},2,40,10,2,2,0,3,1" for k in range(5, 15)]
    with open(folder / "gt" / "gt.txt", "a") as gt_file:
        gt_file.write("\n".join(bird) + "\n")
    gt = load_sequence(folder)
    assert gt.objects == ("1",) and len(gt.ignored) == 10
    on_bird = np.array([[k, 4, 40, 10, 2, 2, 1, -1, -1, -1] for k in range(5, 15)], float)
    stray = np.array([[16, 5, 55, 40, 3, 3, 1, -1, -1, -1]], float)
    result = evaluate_sequence(gt, np.vstack([as_rows(intruder()), on_bird, stray]))
    assert result.false_alarms == 1 and result.false_tracks == 1  # the stray only
    assert result.encounters[0].first_frame == 3


def test_an_empty_sky_reads_with_null_ranges(tmp_path):
    folder = write_sequence(tmp_path / "empty", [])
    meta = json.loads((folder / "meta.json").read_text())
    for entry in meta["frames"]:
        entry["range"] = entry["time_to_collision"] = None
    (folder / "meta.json").write_text(json.dumps(meta))
    gt = load_sequence(folder)
    assert len(gt.boxes) == 0 and np.isnan(gt.range).all()
    result = evaluate_sequence(gt, np.array([[3, 1, 5, 5, 3, 3, 1, -1, -1, -1]], float))
    assert result.false_tracks == 1 and result.encounters == ()


def test_an_empty_skys_plots_draw_without_a_legend_or_a_warning(tmp_path):
    """No encounter, so no line has a label: matplotlib warns of a legend without artists."""
    write_sequence(tmp_path / "sky", [])
    stray = [(3, 1, 5, 5, 3, 3)]
    report = evaluate(tmp_path / "sky", results=_results(tmp_path, {"sky": stray}), workers=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for plot in (detection_rate_plot(report, 500.0),
                     detection_rate_by_condition_plot(report, 500.0, "visibility")):  # fmt: skip
            assert plot.startswith(b"\x89PNG")


# --- the targets: time to collision, confirmations at 2 km, conditions -----------------


def test_time_to_collision_estimates_are_scored_between_500_and_1000_m(tmp_path):
    """Frames 3-20 are at 960 to 620 m (true TTC 9.6 to 6.2 s): an estimate 10% long everywhere
    scores an RMS of 0.1; frames without an estimate are counted apart; a 900 m floor for the
    scored ranges keeps only frames 3-8."""
    gt = load_sequence(write_sequence(tmp_path / "seq", intruder()))
    rows = as_rows(intruder())
    rows[:, 7] = 1.1 * gt.time_to_collision
    rows[-4:, 7] = -1
    result = evaluate_sequence(gt, rows)
    assert len(result.ttc_errors) == 14 and result.ttc_missing == 4
    assert np.sqrt(np.mean(np.square(result.ttc_errors))) == pytest.approx(0.1)
    near = evaluate_sequence(gt, rows, Rule(ttc_ranges=(900.0, 1000.0)))
    assert len(near.ttc_errors) == 4 and near.ttc_missing == 0


def test_a_result_file_carries_the_time_to_collision_in_its_eighth_column(tmp_path):
    path = tmp_path / "seq.txt"
    path.write_text("3,7,13,20,3,2,1,9.5,-1,-1\n4,7,14,20,3,2,1,-1,-1,-1\n5,7,15,20,3,2\n")
    assert load_results(path, 20)[:, 7].tolist() == [9.5, -1.0, -1.0]


def test_the_conditions_of_a_sequence_come_from_its_meta_and_group_the_tables(tmp_path):
    from foveacl.evaluation.tables import condition_rows

    for name, sky, visibility in (("a", "broken", 10000), ("b", "clear", 30000)):
        folder = write_sequence(tmp_path / "suite" / name, intruder())
        meta = json.loads((folder / "meta.json").read_text())
        meta.update(sky=sky, visibility_m=visibility, intruder={"kind": "glider"})
        (folder / "meta.json").write_text(json.dumps(meta))
    assert load_sequence(tmp_path / "suite" / "a").conditions == {
        "sky": "broken", "visibility": "10 km", "intruder": "glider"
    }  # fmt: skip
    report = evaluate(
        tmp_path / "suite", results=_results(tmp_path, {"a": intruder(), "b": []}), workers=1
    )
    rows = {(r["condition"], r["value"]): r for r in condition_rows(report.sets[0])}
    assert set(rows) == {("sky", "broken"), ("sky", "clear"), ("visibility", "10 km"),
                         ("visibility", "30 km"), ("intruder", "glider")}  # fmt: skip
    assert rows["sky", "broken"]["detected"] == 1 and rows["sky", "clear"]["detected"] == 0
    assert rows["intruder", "glider"]["encounters"] == 2
    assert report.sets[0].total["confirmed >= 2 km"] == 0.0  # first seen at 960 m
