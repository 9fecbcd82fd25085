"""The camera's own motion from the frames (:mod:`foveacl.frontend.ego_motion`) and the
background probe that searches each detection's background about it
(:mod:`foveacl.detect.background`)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from foveacl.detect.background import BackgroundProbe
from foveacl.detect.detection import Detection
from foveacl.errors import InputValueError
from foveacl.frontend.ego_motion import EgoMotion, probe_grid
from foveacl.frontend.motion_rule import background_motion
from foveacl.machine.dimensions import MOTION_SEARCH

WIDTH, HEIGHT = 320, 240


def _scene(rng: np.random.Generator) -> np.ndarray:
    """A textured scene larger than the frame, to pan across."""
    field = cv2.GaussianBlur(rng.random((HEIGHT + 200, WIDTH + 200)).astype(np.float32), (0, 0), 3)
    return ((field - field.min()) / (field.max() - field.min()) * 200 + 20).astype(np.uint8)


def _view(scene: np.ndarray, x: int, y: int) -> np.ndarray:
    """The frame of a camera whose view starts at (x, y) of the scene: the scene appears to move
    by (-x, -y)."""
    return scene[100 + y : 100 + y + HEIGHT, 100 + x : 100 + x + WIDTH].copy()


def _frames_of_a_turn(rng, dx: int, dy: int, count: int) -> list[np.ndarray]:
    scene = _scene(rng)
    return [_view(scene, -dx * n, -dy * n) for n in range(count)]


def test_the_grid_covers_the_frame():
    grid = probe_grid(960, 1280)
    assert 40 <= len(grid) <= 56
    assert grid[:, 0].min() > 0 and grid[:, 0].max() < 960
    assert grid[:, 1].min() > 0 and grid[:, 1].max() < 1280
    with pytest.raises(InputValueError, match="count"):
        probe_grid(960, 1280, 0)


def test_a_turn_faster_than_the_search_range_is_followed(rng):
    step = MOTION_SEARCH - 1  # a frame's step inside the search; its prior carries it on
    frames = _frames_of_a_turn(rng, step, -1, 6)
    ego = EgoMotion(WIDTH, HEIGHT)
    for number in range(1, 6):
        grid = background_motion(frames[number], frames[number - 1], ego.probes, ego.prior())
        assert ego.update(number, grid, 1)
    assert ego.last == pytest.approx((step, -1), abs=0.1)
    assert ego.between(1, 5) == (4 * step, -4)  # beyond the search range about no motion
    assert ego.prior(4) == (4 * step, -4)


def test_on_flat_sky_the_last_displacement_is_kept(rng):
    ego = EgoMotion(WIDTH, HEIGHT, last=(2.0, 0.0))
    flat = [np.clip(150 + rng.normal(0, 1.5, (HEIGHT, WIDTH)), 0, 255).astype(np.uint8)]
    flat.append(np.clip(150 + rng.normal(0, 1.5, (HEIGHT, WIDTH)), 0, 255).astype(np.uint8))
    grid = background_motion(flat[1], flat[0], ego.probes, ego.prior())
    assert not ego.update(1, grid, 1)
    assert ego.last == (2.0, 0.0)
    assert ego.between(0, 3) == (6, 0)


def test_each_detections_background_is_measured_through_a_turn(rng):
    step = MOTION_SEARCH - 1
    frames = _frames_of_a_turn(rng, step, 0, 9)
    background = BackgroundProbe(WIDTH, HEIGHT, 4, background_motion)

    def earlier(number: int):
        return lambda back: (max(number - back, 0), frames[max(number - back, 0)])

    detection = Detection(x=160.0, y=120.0, width=3, height=3, contrast=-20.0, score=20.0)
    measured = []
    for number in range(1, 9):
        found = background.measure(number, frames[number], earlier(number), [detection])
        measured.append(found[0].background)
    last = measured[-1]
    assert (last.dx, last.dy) == pytest.approx((step, 0.0), abs=0.1)  # 4 * 3 px back
    assert last.texture > 1.0
