"""Camera rigs: the paper's geometry, pixel-angle mapping, and mosaics from five frames."""

from __future__ import annotations

import numpy as np
import pytest

from foveacl.frontend.rig import PAPER_RIG, CameraRig


def test_the_papers_rig():
    assert PAPER_RIG.horizontal_fov_deg == pytest.approx(239.0)
    assert (PAPER_RIG.mosaic_width, PAPER_RIG.mosaic_height) == (4650, 1280)
    dx, dy = PAPER_RIG.deg_per_px
    assert dx == pytest.approx(0.05, abs=0.002) and dy == pytest.approx(0.05, abs=0.002)
    assert PAPER_RIG.camera_fov_deg - PAPER_RIG.spacing_deg == pytest.approx(1.5)  # the overlap
    assert [PAPER_RIG.camera_azimuth_deg(c) for c in (0, 2, 4)] == [-95.0, 0.0, 95.0]


def test_pixels_and_angles_round_trip():
    x = np.array([0, 100.5, 2324.5, 4649])
    y = np.array([0, 639.5, 1279, 300])
    azimuth, elevation = PAPER_RIG.to_angles(x, y)
    assert azimuth[2] == pytest.approx(0.0, abs=1e-9) and elevation[1] == pytest.approx(0.0)
    assert azimuth[0] == pytest.approx(-119.5, abs=0.03) and elevation[0] == pytest.approx(
        33, abs=0.03
    )
    back_x, back_y = PAPER_RIG.to_pixels(azimuth, elevation)
    np.testing.assert_allclose(back_x, x, atol=1e-9)
    np.testing.assert_allclose(back_y, y, atol=1e-9)


def test_mosaic_puts_a_camera_pixel_at_its_azimuth():
    rig = PAPER_RIG
    frames = [np.full((1280, 960), 40 * (c + 1), np.uint8) for c in range(5)]
    # a bright column at the optical axis of camera 3
    frames[3][:, 479:481] = 255
    mosaic = rig.build_mosaic(frames)
    assert mosaic.shape == (1280, 4650) and mosaic.dtype == np.uint8
    axis_x, _ = rig.to_pixels(rig.camera_azimuth_deg(3), 0)
    column = int(np.argmax(mosaic[640]))
    assert abs(column - axis_x) <= 1
    centres = [int(rig.to_pixels(rig.camera_azimuth_deg(c), 0)[0]) for c in (0, 1, 2, 4)]
    assert [int(mosaic[100, x]) for x in centres] == [40, 80, 120, 200]
    changes = np.flatnonzero(np.diff(mosaic[100].astype(int)) != 0)
    for left in range(4):  # a seam in the middle of each overlap
        middle = (rig.camera_azimuth_deg(left) + rig.camera_azimuth_deg(left + 1)) / 2
        seam_x, _ = rig.to_pixels(middle, 0)
        assert np.min(np.abs(changes - seam_x)) <= 1


def test_single_camera_rig_and_configuration_files(tmp_path):
    single = CameraRig.single(960, 1280)
    assert single.horizontal_fov_deg == pytest.approx(48.0) and single.deg_per_px[0] == 0.05
    frame = np.arange(960 * 1280, dtype=np.uint64).reshape(1280, 960) % 251
    np.testing.assert_array_equal(single.build_mosaic([frame.astype(np.uint8)]), frame)
    path = tmp_path / "rig.json"
    path.write_text('{"cameras": 3, "mosaic_width": 2800}')
    rig = CameraRig.from_json(path)
    assert rig.cameras == 3 and rig.horizontal_fov_deg == pytest.approx(144.0)
    path.write_text(rig.to_json())
    assert CameraRig.from_json(path) == rig


@pytest.mark.parametrize(
    "text,match",
    [
        ('{"lenses": 2}', r"rig: unknown keys \['lenses'\]"),
        ("not json", r"rig: cannot read"),
        ('{"spacing_deg": 60}', r"leave gaps"),
        ('{"cameras": 0}', r"must be positive"),
    ],
)
def test_bad_rig_files(tmp_path, text, match):
    path = tmp_path / "rig.json"
    path.write_text(text)
    with pytest.raises(ValueError, match=match):
        CameraRig.from_json(path)


def test_bad_mosaic_input():
    with pytest.raises(ValueError, match=r"the rig has 5 cameras, got 2 frames"):
        PAPER_RIG.build_mosaic([np.zeros((1280, 960), np.uint8)] * 2)
    with pytest.raises(ValueError, match=r"frames\[1\]: expected uint8 \(1280, 960\)"):
        PAPER_RIG.build_mosaic([np.zeros((1280, 960), np.uint8)] + [np.zeros((10, 10))] * 4)
