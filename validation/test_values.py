"""Values: NaN and infinity refused wherever a parameter is read, diffusion held to its stable
range and a step bound, and a frame folder sized by most of its first frames (issue 13)."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from foveacl import InputTypeError, InputValueError, gray
from foveacl.detect.params import SOFTCORE_MODES, CmoParams, FoveaParams
from foveacl.frontend.adaptation import GlobalAdaptation
from foveacl.frontend.preprocessor import Preprocessor
from foveacl.frontend.rig import CameraRig
from foveacl.io.frames import open_frames
from foveacl.parameters import load_params, split_params
from foveacl.pipeline import check_detector
from foveacl.scheduler import MODES

FOVEAS = np.random.default_rng(0).uniform(0, 255, (2, 128, 128)).astype(np.float32)


@pytest.mark.parametrize("rate", [10.0, 0.26, -0.01])
def test_diffusion_refuses_an_unstable_rate(rate):
    with pytest.raises(InputValueError, match=r"rate: .* is outside 0\.\.0\.25.*unstable=True"):
        gray.diffusion(FOVEAS, 1, rate)


def test_diffusion_runs_an_unstable_rate_when_asked():
    once = gray.diffusion(FOVEAS, 1, 10.0, unstable=True)
    assert np.isfinite(once).all() and np.ptp(once) > np.ptp(FOVEAS)  # it sharpens
    with pytest.raises(InputValueError, match=r"rate: expected a finite number"):
        gray.diffusion(FOVEAS, 1, np.inf, unstable=True)


@pytest.mark.parametrize("steps", [10**9, 128 * 128 + 1])
def test_diffusion_steps_have_a_bound(steps):
    with pytest.raises(InputValueError, match=r"steps: expected an integer >= 1 and <= 16384"):
        gray.diffusion(FOVEAS, steps)


@pytest.mark.parametrize("setting", [{"a": np.nan}, {"g": np.nan}, {"a": np.inf}, {"g": -np.inf}])
def test_the_preprocessor_refuses_non_finite_constants(setting):
    with pytest.raises(InputValueError, match=rf"{next(iter(setting))}: expected a finite number"):
        Preprocessor(256, 192, **setting)


@pytest.mark.parametrize("size", [(1280.5, 960), (256, "192"), (None, 192)])
def test_the_preprocessor_size_must_be_integers(size):
    with pytest.raises(InputTypeError, match=r"frame size: expected integers"):
        Preprocessor(*size)


@pytest.mark.parametrize("setting, kind", [
    ({"max_foveas": 4.5}, InputTypeError), ({"max_foveas": -5}, InputValueError),
    ({"min_count": 0}, InputValueError), ({"band": (5, 2)}, InputValueError),
    ({"band": 3}, InputTypeError), ({"constant": np.nan}, InputValueError),
])  # fmt: skip
def test_the_preprocessor_checks_its_budget_and_band(setting, kind):
    with pytest.raises(kind):
        Preprocessor(256, 192, method="adaptive" if "constant" in setting else "density", **setting)


@pytest.mark.parametrize("field, value", [
    ("a", np.nan), ("g", np.inf), ("contrast", -np.inf), ("min_snr", float("nan")),
])  # fmt: skip
def test_detector_parameters_refuse_non_finite_values(field, value):
    with pytest.raises(InputValueError, match=rf"{field}: expected a finite number"):
        FoveaParams(**{field: value})


@pytest.mark.parametrize("record, field, value", [
    (FoveaParams, "max_foveas", 4.5), (FoveaParams, "mode", 3), (FoveaParams, "a", "2"),
    (FoveaParams, "band_low", True), (CmoParams, "length", 5.0), (CmoParams, "threshold", None),
])  # fmt: skip
def test_detector_parameters_of_the_wrong_type_are_type_errors(record, field, value):
    with pytest.raises(InputTypeError, match=rf"{field}: expected"):
        record(**{field: value})


@pytest.mark.parametrize("values, message", [
    ({"max_foveas": -5}, r"max_foveas: expected 0 or more, got -5"),
    ({"mode": "turbo"}, r"mode: expected one of step, batched, fused, auto, got 'turbo'"),
    ({"band_low": 20, "band_high": 10}, r"band_low: expected 0 <= band_low <= band_high"),
    ({"program": "nosuch"}, r"program: 'nosuch' is neither a program file nor a built-in"),
    ({"length": 4}, r"length: expected an odd length"),
])  # fmt: skip
def test_bad_values_are_found_before_the_first_frame(values, message):
    detector = "cmo" if "length" in values else "foveacl"
    with pytest.raises(InputValueError, match=message):
        check_detector(detector, values)


def test_the_parameter_records_know_the_soft_core_modes():
    assert SOFTCORE_MODES == MODES


@pytest.mark.parametrize("text", ["a = nan", "g = inf", "contrast = -inf"])
def test_a_parameter_file_refuses_non_finite_values(tmp_path, text):
    path = tmp_path / "p.toml"
    path.write_text(text + "\n")
    with pytest.raises(InputValueError, match=r"expected a finite number"):
        split_params("foveacl", load_params(path))


@pytest.mark.parametrize("settings, kind, message", [
    ({"spacing_deg": float("nan")}, InputValueError, r"rig: spacing_deg: expected a finite"),
    ({"camera_fov_deg": float("inf")}, InputValueError, r"rig: camera_fov_deg: expected a fin"),
    ({"cameras": 2.5}, InputTypeError, r"rig: cameras: expected an integer"),
    ({"vertical_fov_deg": "66"}, InputTypeError, r"rig: vertical_fov_deg: expected a number"),
    ({"camera_fov_deg": 0}, InputValueError, r"rig: fields of view must be positive"),
    ([1, 2], InputValueError, r"holds no JSON object"),
])  # fmt: skip
def test_a_rig_file_refuses_bad_values(tmp_path, settings, kind, message):
    path = tmp_path / "rig.json"
    path.write_text(json.dumps(settings))  # json writes NaN and Infinity as Python reads them
    with pytest.raises(kind, match=message):
        CameraRig.from_json(path)


@pytest.mark.parametrize("fps", [float("inf"), float("nan"), -1.0])
def test_a_frame_rate_must_be_positive_and_finite(tmp_path, fps):
    with pytest.raises(InputValueError, match=r"fps: expected a positive finite frame rate"):
        open_frames(tmp_path, fps=fps)


def frame_folder(tmp_path, shapes) -> object:
    for index, shape in enumerate(shapes, start=1):
        cv2.imwrite(str(tmp_path / f"{index:03d}.png"), np.full(shape, index, np.uint8))
    return tmp_path


def test_one_odd_first_frame_does_not_drop_the_good_ones(tmp_path):
    source = open_frames(frame_folder(tmp_path, [(20, 30)] + [(40, 50)] * 6))
    assert [n for n, _ in source] == [2, 3, 4, 5, 6, 7]
    (skip,) = source.skipped
    assert skip.frame == 1
    assert "size 30x20 differs from the size of 4 of the first 5 frames, 50x40" in skip.reason


def test_a_tie_among_the_first_frames_goes_to_the_earliest_size(tmp_path):
    source = open_frames(frame_folder(tmp_path, [(8, 8), (9, 9), (9, 9), (8, 8)]))
    assert [n for n, _ in source] == [1, 4]
    assert "differs from the first frame's 8x8" in source.skipped[0].reason


def test_a_given_size_decides(tmp_path):
    source = open_frames(frame_folder(tmp_path, [(40, 50)] * 3 + [(20, 30)]), size=(30, 20))
    assert [n for n, _ in source] == [4]
    assert "differs from the given size 30x20" in source.skipped[0].reason


@pytest.mark.parametrize("size, kind", [((0, 5), InputValueError), ((2.5, 5), InputTypeError),
                                        ("30x20", InputTypeError)])  # fmt: skip
def test_a_bad_size_is_refused(tmp_path, size, kind):
    with pytest.raises(kind, match=r"size: expected"):
        open_frames(tmp_path, size=size)


@pytest.mark.parametrize("setting", [{"g": np.nan}, {"max_step": np.inf}])
def test_the_global_adaptation_refuses_non_finite_settings(setting):
    with pytest.raises(InputValueError, match=r"expected a finite number"):
        GlobalAdaptation(**{"g": 150.0, **setting})
