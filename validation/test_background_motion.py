"""The background-motion probe (kernels/dma/motion_probe.cl) against its NumPy rule, the frame
history it reads, and the tracker's test of a track's motion against its background."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from foveacl.detect.detection import BackgroundMotion, Detection
from foveacl.frontend.frame_history import FrameHistory
from foveacl.frontend.frame_memory import DeviceFrame
from foveacl.frontend.motion_probe import motion_probe
from foveacl.frontend.motion_rule import background_motion
from foveacl.frontend.rig import CameraRig
from foveacl.track.params import TrackerParams
from foveacl.track.tracker import Tracker


def _textured(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    field = cv2.GaussianBlur(rng.random(shape).astype(np.float32), (0, 0), 2.5)
    return (field - field.min()) / (field.max() - field.min()) * 220 + 15


def _shifted(field: np.ndarray, dx: float, dy: float) -> np.ndarray:
    """``field`` moved by (dx, dy) pixels: now(p) = before(p - d)."""
    matrix = np.float32([[1, 0, dx], [0, 1, dy]])
    height, width = field.shape
    return cv2.warpAffine(field, matrix, (width, height), borderMode=cv2.BORDER_REPLICATE)


@pytest.mark.parametrize("shape", [(120, 160), (37, 45), (300, 7)])
@pytest.mark.parametrize("prior", [(0, 0), (7, -3), (-40, 2)])
def test_the_kernel_equals_its_numpy_rule_bit_for_bit(shape, prior, rng):
    before = rng.integers(0, 256, shape, dtype=np.uint8)
    now = np.roll(before, (1, 2), axis=(0, 1))
    now[rng.random(shape) < 0.1] = 0  # some noise
    height, width = shape
    probes = np.column_stack([
        rng.uniform(-3, width + 3, 40), rng.uniform(-3, height + 3, 40), rng.uniform(0, 6, 40),
    ]).astype(np.float32)  # fmt: skip
    ours = motion_probe(DeviceFrame.of(now), DeviceFrame.of(before), probes, prior)
    np.testing.assert_array_equal(ours, background_motion(now, before, probes, prior))


def test_the_search_is_about_the_prior(rng):
    before = _textured((200, 240), rng)
    now = _shifted(before, 11.0, -6.0)  # beyond the search range about no motion
    probes = np.array([[120, 100, 3]], np.float32)
    frames = DeviceFrame.of(now.astype(np.uint8)), DeviceFrame.of(before.astype(np.uint8))
    np.testing.assert_allclose(motion_probe(*frames, probes, (10, -5))[0, :2], [11, -6], atol=0.2)
    assert abs(motion_probe(*frames, probes)[0, 0] - 11) > 5


@pytest.mark.parametrize("dx,dy", [(2.3, -1.2), (-0.4, 0.7), (0.0, 0.0), (-3.4, 3.1)])
def test_the_probe_measures_a_textured_backgrounds_displacement(dx, dy, rng):
    before = _textured((200, 240), rng)
    now = _shifted(before, dx, dy)
    probes = np.array([[120, 100, 3], [60, 50, 2], [180, 150, 5]], np.float32)
    found = motion_probe(
        DeviceFrame.of(now.astype(np.uint8)), DeviceFrame.of(before.astype(np.uint8)), probes
    )
    np.testing.assert_allclose(found[:, :2], np.tile([dx, dy], (3, 1)), atol=0.2)
    assert (found[:, 3] - found[:, 2] > 5).all()  # textured: the best shift stands out


def test_flat_sky_has_no_texture(rng):
    before = np.clip(150 + rng.normal(0, 1.5, (100, 100)), 0, 255).astype(np.uint8)
    now = np.clip(150 + rng.normal(0, 1.5, (100, 100)), 0, 255).astype(np.uint8)
    found = background_motion(now, before, np.array([[50, 50, 3]], np.float32))
    assert found[0, 3] - found[0, 2] < 0.5


def test_the_object_itself_is_left_out_of_its_background(rng):
    before = _textured((120, 120), rng)
    now = _shifted(before, 2.0, 0.0)
    now[57:64, 57:64] = 0  # a dark object that does not move with its background
    before[57:64, 57:64] = 0
    probes = np.array([[60, 60, 6]], np.float32)
    found = background_motion(now.astype(np.uint8), before.astype(np.uint8), probes)
    np.testing.assert_allclose(found[0, :2], [2.0, 0.0], atol=0.2)


def test_the_frame_history_keeps_the_last_frames_by_number(device):
    frame = DeviceFrame.allocate(40, 30, device)
    history = FrameHistory(frame, depth=3)
    assert history.earlier(1, 2) is None
    for number in (1, 2, 3, 5, 6):  # frame 4 skipped
        frame.upload(np.full((30, 40), number, np.uint8))
        history.remember(number)
    then, kept = history.earlier(7, 2)
    assert then == 5
    copy = np.empty((kept.rows, kept.pitch), np.uint8)
    import pyopencl as cl

    cl.enqueue_copy(device.queue, copy, kept.buffer)
    assert (copy[:30, :40] == 5).all()
    assert history.earlier(7, 10)[0] == 3  # the oldest kept
    with pytest.raises(ValueError, match="depth: expected at least 1"):
        FrameHistory(frame, depth=0)


RIG = CameraRig.single(400, 400)


def _run(
    tracker: Tracker, frames: int, target_rate_px: float, background_px: float, texture: float
):
    """A point at (200 + rate t, 200) whose background moves ``background_px`` per frame."""
    reports = []
    for frame in range(1, frames + 1):
        detection = Detection(
            200 + target_rate_px * frame, 200, 2, 2, -30, 10,
            BackgroundMotion(background_px, 0.0, texture),
        )  # fmt: skip
        reports.append(tracker.update(frame, [detection]))
    return [frame for frame, found in enumerate(reports, 1) if found]


def test_a_point_moving_with_its_textured_background_is_never_confirmed():
    confirmed = _run(Tracker(RIG, 20.0), 80, 0.3, 0.3, 5.0)
    assert confirmed == []


def test_a_point_holding_its_bearing_against_a_drifting_background_is_confirmed():
    # 1 deg/s against it: 20 times the rate tolerance, above the 16 of them that the
    # chi-square asks in front of texture (textured_motion_chi2, 256)
    confirmed = _run(Tracker(RIG, 20.0), 80, 0.0, 1.0, 5.0)
    hits = TrackerParams().against_background_hits  # the test is taken on that many
    assert confirmed and hits <= confirmed[0] <= hits + 20


def test_by_default_a_point_on_flat_sky_needs_more_than_its_detections():
    # an isolated cloudlet on clear sky holds its bearing and persists like an aircraft
    assert _run(Tracker(RIG, 20.0), 20, 0.3, 0.3, 0.1) == []


def test_on_flat_sky_the_m_of_n_rule_alone_confirms_where_asked():
    confirmed = _run(Tracker(RIG, 20.0, TrackerParams(clear_surroundings=0.5)), 20, 0.3, 0.3, 0.1)
    assert confirmed[0] == 4


def test_the_background_test_can_be_turned_off():
    params = TrackerParams(background_texture=float("inf"), clear_surroundings=0.5)
    confirmed = _run(Tracker(RIG, 20.0, params), 20, 0.3, 0.3, 5.0)
    assert confirmed[0] == 4
