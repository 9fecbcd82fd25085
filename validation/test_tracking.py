"""The tracker: its Kalman filter, track life, association, rates and time to collision."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from foveacl.detect.detection import Detection
from foveacl.frontend.rig import CameraRig
from foveacl.track.approach import fit_approach
from foveacl.track.kalman import KalmanBank
from foveacl.track.params import TrackerParams
from foveacl.track.tracker import Tracker

FPS = 20.0
DEG_PER_PX = 0.05
RIG = CameraRig.single(960, 1280, DEG_PER_PX)


def detection(x: float, y: float, width: float = 6, height: float = 3) -> Detection:
    return Detection(x, y, width, height, -30.0, 1.0)


def shake(rng: np.random.Generator, frames: int) -> np.ndarray:
    """Camera shake in pixels per frame (x, y): the simulator's 0.03 deg, 0.5 s OU process."""
    decay = math.exp(-1.0 / (FPS * 0.5))
    step = 0.03 * math.sqrt(1 - decay**2)
    angles = np.zeros((frames, 2))
    for k in range(1, frames):
        angles[k] = decay * angles[k - 1] + step * rng.normal(size=2)
    return angles / DEG_PER_PX


def straight(rng: np.random.Generator, frames: int, start, velocity_px, noise_px=0.5):
    """Detections of a target moving at a constant pixel velocity, with centroid noise."""
    k = np.arange(frames)[:, None]
    truth = np.asarray(start, float) + k * np.asarray(velocity_px, float)
    return truth, truth + rng.normal(0, noise_px, truth.shape)


# --- the Kalman filter ---------------------------------------------------------------------------


def test_kalman_filter_without_process_noise_is_the_least_squares_line(rng):
    """With no process noise and a vague prior the filter's estimate is the fitted line."""
    t = np.arange(30) / FPS
    truth = np.stack([1.0 + 2.0 * t, -3.0 - 0.5 * t], axis=1)
    measured = truth + rng.normal(0, 0.05, truth.shape)
    kf = KalmanBank(0.05**2, 1e4, 0.0)
    kf.add(measured[:1])
    for z in measured[1:]:
        kf.predict(1 / FPS)
        kf.update([0], z)
    design = np.stack([np.ones_like(t), t - t[-1]], axis=1)
    (az0, az_rate), *_ = np.linalg.lstsq(design, measured[:, 0], rcond=None)
    (el0, el_rate), *_ = np.linalg.lstsq(design, measured[:, 1], rcond=None)
    np.testing.assert_allclose(kf.state[0], [az0, el0, az_rate, el_rate], atol=1e-6)


def test_kalman_filter_innovations_are_consistent(rng):
    """On data from its own model the normalized innovations average 2 (2 degrees of freedom)."""
    q, r, dt = 1.0, 0.058**2, 1 / FPS
    truth = np.array([0.0, 0.0, 2.0, -1.0])
    kf = KalmanBank(r, 5.0, q)
    kf.add(truth[None, :2])
    nis = []
    for _ in range(2000):
        truth[:2] += truth[2:] * dt
        truth[2:] += rng.normal(0, math.sqrt(q * dt), 2)  # a random walk of the rates
        kf.predict(dt)
        z = truth[:2] + rng.normal(0, math.sqrt(r), 2)
        nis.append(float(kf.mahalanobis2([0], z)[0, 0]))
        kf.update([0], z)
    assert np.mean(nis[100:]) == pytest.approx(2.0, rel=0.1)


def _textbook_predict(state, covariance, q, dt):
    """The 4 x 4 constant-velocity filter's prediction as the textbook writes it: the reference
    of the bank's closed forms."""
    transition = np.eye(4)
    transition[0, 2] = transition[1, 3] = dt
    noise = np.kron([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]], np.eye(2)) * q
    return transition @ state, transition @ covariance @ transition.T + noise


def _textbook_update(state, covariance, r, measured):
    """The 4 x 4 filter's update by a measured direction, Joseph form, as the textbook has it."""
    h = np.eye(2, 4)
    gain = covariance @ h.T @ np.linalg.inv(h @ covariance @ h.T + r * np.eye(2))
    joseph = np.eye(4) - gain @ h
    return (
        state + gain @ (measured - h @ state),
        joseph @ covariance @ joseph.T + gain @ (r * np.eye(2)) @ gain.T,
    )


def test_kalman_bank_is_the_textbook_filter_for_every_row(rng):
    """Filters added at different times, updated on different frames and reordered by ``keep``
    follow the 4 x 4 textbook filter: state, covariance and Mahalanobis distances."""
    r, q, rate_sigma, dt = 0.06**2, 1.0, 10.0, 1 / FPS
    bank = KalmanBank(r, rate_sigma, q)
    reference: list[tuple[np.ndarray, np.ndarray]] = []
    for step in range(120):
        bank.predict(dt)
        reference = [_textbook_predict(state, covariance, q, dt) for state, covariance in reference]
        probe = rng.normal(0, 1, (3, 2))
        expected = [
            [(z - x[:2]) @ np.linalg.inv(c[:2, :2] + r * np.eye(2)) @ (z - x[:2]) for z in probe]
            for x, c in reference
        ]
        distances = bank.mahalanobis2(np.arange(len(bank)), probe)
        np.testing.assert_allclose(distances, np.reshape(expected, (-1, 3)), rtol=1e-9)
        measured = rng.normal(0, 1, (len(bank), 2))
        hit = np.flatnonzero(rng.random(len(bank)) < 0.7)
        bank.update(hit, measured[hit])
        for index in hit:
            reference[index] = _textbook_update(*reference[index], r, measured[index])
        if step % 10 == 9:  # drop a third of the filters, reverse the order of the rest
            kept = [i for i in range(len(bank)) if i % 3][::-1]
            bank.keep(kept)
            reference = [reference[i] for i in kept]
        new = rng.normal(0, 1, (int(rng.integers(0, 3)), 2))
        assert bank.add(new).tolist() == list(range(len(reference), len(reference) + len(new)))
        start = np.diag([r, r, rate_sigma**2, rate_sigma**2])
        reference += [(np.array([*z, 0.0, 0.0]), start) for z in new]
    assert len(bank) > 5
    for row, (state, covariance) in enumerate(reference):
        np.testing.assert_allclose(bank.state[row], state, rtol=1e-9, atol=1e-12)
        p, c, v = bank.blocks[row]
        block = np.kron([[p, c], [c, v]], np.eye(2))
        np.testing.assert_allclose(block, covariance, rtol=1e-9, atol=1e-15)


# --- time to collision from angular growth -------------------------------------------------------


def test_fit_approach_on_exact_sizes():
    times = np.arange(40) / FPS
    sizes = 10 / (1000 - 100 * times)  # 1 / size linear in time: 10 s to go at t = 0
    fit = fit_approach(times, sizes, now=times[-1])
    assert fit.time_to_collision == pytest.approx(10 - times[-1], rel=1e-9)
    assert fit.time_to_collision_sigma < 1e-6
    assert fit.angular_size == pytest.approx(sizes[-1], rel=1e-9)
    assert fit.angular_growth == pytest.approx(10 * 100 / (1000 - 100 * times[-1]) ** 2, rel=1e-6)


def test_fit_approach_ignores_outliers(rng):
    times = np.arange(60) / FPS
    sizes = 0.5 / (800 - 100 * times) * (1 + rng.normal(0, 0.01, 60))
    sizes[::12] *= 2.0  # boxes merged with a cloud edge
    fit = fit_approach(times, sizes, now=3.0)
    assert fit.time_to_collision == pytest.approx(5.0, rel=0.05)


@pytest.mark.parametrize(
    ("count", "growth"), [(5, 1.0), (30, 0.0), (30, -1.0)], ids=["few", "constant", "shrinking"]
)
def test_fit_approach_not_estimable(count, growth):
    times = np.arange(count) / FPS
    sizes = 0.3 * (1 + growth * 0.05 * times)
    fit = fit_approach(times, sizes, now=times[-1], min_points=10)
    assert math.isnan(fit.time_to_collision) and fit.time_to_collision_sigma == math.inf
    assert fit.angular_size == pytest.approx(sizes[-1], rel=1e-3)
    if count < 10:
        assert math.isnan(fit.angular_growth)
    else:
        assert np.sign(fit.angular_growth) == np.sign(growth) or growth == 0


def quantized_box(centre: float, extent: float) -> tuple[float, int]:
    """Centre and size of the box of pixels whose centres the object covers (at least 1)."""
    first, last = math.ceil(centre - extent / 2 - 0.5), math.floor(centre + extent / 2 - 0.5)
    if last < first:
        return math.floor(centre) + 0.5, 1
    return (first + last) / 2, last - first + 1


def test_time_to_collision_of_a_simulated_approach():
    """A 10 m x 3 m head-on aircraft closing at 100 m/s from 2000 m, in integer boxes.

    The boxes' quantization (about 0.3 pixel per side, correlated over frames by the shake) on an
    11 x 3 pixel box at 1000 m that grows by 0.85 pixel a second limits the relative error there to
    about 5-8% for a 3 s window, falling as the range closes; the bounds leave a margin on that.
    """
    rows = []
    for seed in range(6):
        rng = np.random.default_rng(seed)
        frames = 371  # 2000 m down to 150 m
        jitter = shake(rng, frames)
        tracker = Tracker(RIG, FPS)
        for k in range(frames):
            distance = 2000.0 - 100.0 * k / FPS
            span, tall = (
                math.degrees(2 * math.atan(s / 2 / distance)) / DEG_PER_PX for s in (10, 3)
            )
            x, width = quantized_box(480.3 + jitter[k, 0], span)
            y, height = quantized_box(640.7 + jitter[k, 1], tall)
            reports = tracker.update(k + 1, [detection(x, y, width, height)])
            if distance <= 1000:
                (report,) = reports
                assert report.track_id == 1
                rows.append((distance, report.time_to_collision, report.time_to_collision_sigma))
    distance, ttc, sigma = np.array(rows).T
    error = ttc - distance / 100.0
    relative = error / (distance / 100.0)
    bands = {(800, 1000): 0.12, (500, 800): 0.08, (150, 500): 0.04}
    measured = {}
    for (near, far), bound in bands.items():
        band = (distance > near) & (distance <= far)
        measured[near, far] = float(np.sqrt(np.mean(relative[band] ** 2)))
        assert measured[near, far] < bound, measured
    within_1, within_2 = np.mean(np.abs(error) <= sigma), np.mean(np.abs(error) <= 2 * sigma)
    print(f"rms relative TTC error by range band {measured}; max {np.max(np.abs(relative)):.3f};"
          f" |error| <= sigma {within_1:.2f}, <= 2 sigma {within_2:.2f}")  # fmt: skip
    assert np.all(np.isfinite(ttc)) and np.max(np.abs(relative)) < 0.35
    assert within_1 > 0.5 and within_2 > 0.85


# --- track life ----------------------------------------------------------------------------------


def test_a_straight_target_is_confirmed_after_confirm_hits_frames(rng):
    params = TrackerParams()
    tracker = Tracker(RIG, FPS, params)
    _truth, measured = straight(rng, 100, (200, 500), (1.5, -0.5))
    for frame, (x, y) in enumerate(measured, start=1):
        reports = tracker.update(frame, [detection(x, y)])
        if frame < params.confirm_hits:
            assert reports == []
        else:
            (report,) = reports
            assert (report.track_id, report.frame, report.coasting) == (1, frame, False)
            assert (report.hits, report.age) == (frame, frame)
            assert (report.x, report.y) == (x, y) and (report.width, report.height) == (6, 3)
            assert report.confidence == pytest.approx(min(frame, params.confirm_window) / 6)


@pytest.mark.parametrize("bias", [0.0, 0.9])
def test_angular_size_is_the_rms_of_the_box_in_degrees(bias):
    tracker = Tracker(RIG, FPS, TrackerParams(size_bias_px=bias))
    for frame in range(1, 5):
        reports = tracker.update(frame, [detection(300, 300, 6, 3)])
    (report,) = reports  # too few sizes for a fit: the last one, growth and TTC unknown
    expected = DEG_PER_PX * math.sqrt(((6 - bias) ** 2 + (3 - bias) ** 2) / 2)
    assert report.angular_size == pytest.approx(expected)
    assert math.isnan(report.angular_growth) and math.isnan(report.time_to_collision)
    assert report.time_to_collision_sigma == math.inf


def test_fast_traffic_is_confirmed_on_one_track(rng):
    """25 deg/s, an aircraft passing 230 m off at 100 m/s: 25 pixels a frame across the frame."""
    tracker = Tracker(RIG, FPS)
    _truth, measured = straight(rng, 36, (20, 600), (25.0, 1.0))
    ids = []
    for frame, (x, y) in enumerate(measured, start=1):
        ids += [report.track_id for report in tracker.update(frame, [detection(x, y)])]
    assert ids == [1] * (36 - 3)  # from the 4th frame on


@pytest.mark.parametrize("missing", [10, 11])
def test_coasting_keeps_the_id_through_max_coast_frames_and_no_longer(rng, missing):
    params = TrackerParams()
    assert params.max_coast == 10
    tracker = Tracker(RIG, FPS, params)
    truth, measured = straight(rng, 80, (200, 500), (2.0, 1.0))
    gap = range(31, 31 + missing)
    ids = set()
    for frame, (x, y) in enumerate(measured, start=1):
        reports = tracker.update(frame, [] if frame in gap else [detection(x, y)])
        if frame in gap and missing <= params.max_coast:
            (report,) = reports
            assert report.coasting and report.confidence < 1
            assert np.hypot(*(np.array([report.x, report.y]) - truth[frame - 1])) < 6
            assert (report.width, report.height) == (6, 3)
        elif frame == gap[-1]:  # one frame too many: the track has ended
            assert reports == []
        ids.update(r.track_id for r in reports)
    assert ids == ({1} if missing <= params.max_coast else {1, 2})


@pytest.mark.parametrize("edge", ["left", "right", "bottom"])
def test_a_track_predicted_out_of_the_frame_ends_instead_of_coasting(rng, edge):
    """A target that leaves the view (a bird crossing out): its track coasts while its
    prediction is in the frame and ends at the first frame it is not; no report lies outside."""
    width, height = RIG.mosaic_width, RIG.mosaic_height
    start, velocity = {
        "left": ((60.0, 500.0), (-4.0, 0.5)),
        "right": ((width - 80.0, 300.0), (4.0, 0.0)),
        "bottom": ((400.0, height - 80.0), (1.0, 4.0)),
    }[edge]
    _truth, measured = straight(rng, 60, start, velocity, noise_px=0.2)
    tracker, seen, last_inside = Tracker(RIG, FPS), [], 0
    for frame, (x, y) in enumerate(measured, start=1):
        inside = -0.5 <= x < width - 0.5 and -0.5 <= y < height - 0.5
        last_inside = frame if inside else last_inside
        reports = tracker.update(frame, [detection(x, y)] if inside else [])
        seen += [(frame, r.x, r.y, r.coasting) for r in reports]
    assert seen and last_inside < 40  # confirmed, and out of the frame well before the end
    assert all(-0.5 <= x < width - 0.5 and -0.5 <= y < height - 0.5 for _, x, y, _ in seen)
    assert max(frame for frame, *_ in seen) <= last_inside + 1  # not 10 frames of coasting
    coasted = [frame for frame, *_, coasting in seen if coasting]
    assert len(coasted) <= 1


def test_skipped_frame_numbers_are_frames_without_detections(rng):
    _truth, measured = straight(rng, 60, (200, 500), (2.0, 1.0))
    stepped, skipping = Tracker(RIG, FPS), Tracker(RIG, FPS)
    for frame, (x, y) in enumerate(measured, start=1):
        empty = 21 <= frame <= 28
        by_step = stepped.update(frame, [] if empty else [detection(x, y)])
        if not empty:
            assert skipping.update(frame, [detection(x, y)]) == by_step


def test_random_clutter_confirms_almost_no_tracks_and_the_target_is_tracked():
    """5 false detections a frame, uniform on 960 x 1280, with a real target detected 80%.

    A track is the target's if it was ever reported within 5 pixels of it, otherwise false.  Where
    the target is missed and a false detection falls in its gate, the track can be pulled off and
    the target confirmed again under a new id (a few percent of such runs), hence two ids allowed.
    """
    rng = np.random.default_rng(7)
    tracker = Tracker(RIG, FPS)
    frames = 1000
    truth, measured = straight(rng, frames, (100, 300), (0.5, 0.2))
    confirmed, target_ids, target_frames = set(), set(), set()
    for frame in range(1, frames + 1):
        detections = [
            detection(rng.uniform(0, 960), rng.uniform(0, 1280), rng.integers(1, 5), 2)
            for _ in range(5)
        ]
        if rng.random() < 0.8:
            detections.append(detection(*measured[frame - 1]))
        for report in tracker.update(frame, detections):
            confirmed.add(report.track_id)
            if np.hypot(report.x - truth[frame - 1, 0], report.y - truth[frame - 1, 1]) < 5:
                target_ids.add(report.track_id)
                target_frames.add(frame)
    false_ids = confirmed - target_ids
    print(f"false confirmed tracks in {frames} frames: {len(false_ids)}; target ids {target_ids};"
          f" target reported in {len(target_frames)} frames")  # fmt: skip
    assert len(false_ids) <= 1
    assert 1 <= len(target_ids) <= 2 and len(target_frames) >= 0.95 * frames


@pytest.mark.parametrize("b_velocity", [(1.5, 2.5), (2.5, 1.0)], ids=["steep", "shallow"])
def test_two_crossing_targets_keep_their_ids(rng, b_velocity):
    """Two targets cross at (480, 640); within 5 pixels of each other the detector sees one blob."""
    tracker = Tracker(RIG, FPS)
    frames = 100
    a_truth, a_measured = straight(rng, frames, (330, 640), (3.0, 0.0))
    b_start = np.array([480, 640]) - 50 * np.array(b_velocity)
    b_truth, b_measured = straight(rng, frames, b_start, b_velocity)
    ids: dict[str, set[int]] = {"a": set(), "b": set()}
    for frame in range(1, frames + 1):
        a, b = a_measured[frame - 1], b_measured[frame - 1]
        merged = np.hypot(*(a_truth[frame - 1] - b_truth[frame - 1])) < 5
        detections = [detection(*(a + b) / 2)] if merged else [detection(*a), detection(*b)]
        for report in tracker.update(frame, detections):
            position = np.array([report.x, report.y])
            to_a, to_b = (np.hypot(*(position - t[frame - 1])) for t in (a_truth, b_truth))
            if not merged:
                ids["a" if to_a < to_b else "b"].add(report.track_id)
    assert ids == {"a": {1}, "b": {2}}


def test_rates_signs_and_directions(rng):
    """A target moving at +2 deg/s in azimuth (right) and -1 deg/s in elevation (down)."""
    tracker = Tracker(RIG, FPS)
    velocity = np.array([2.0, 1.0]) / DEG_PER_PX / FPS  # pixels a frame: right and down
    truth, measured = straight(rng, 120, (300, 400), velocity)
    measured += shake(rng, 120)
    rates = []
    for frame, (x, y) in enumerate(measured, start=1):
        reports = tracker.update(frame, [detection(x, y)])
        if frame > 40:
            (report,) = reports
            azimuth, elevation = RIG.to_angles(*truth[frame - 1])
            assert report.azimuth == pytest.approx(azimuth, abs=0.15)  # shake: 0.03 deg std
            assert report.elevation == pytest.approx(elevation, abs=0.15)
            rates.append((report.azimuth_rate, report.elevation_rate))
    rates = np.array(rates)
    np.testing.assert_allclose(rates.mean(axis=0), [2.0, -1.0], atol=0.15)
    assert np.max(np.abs(rates - [2.0, -1.0])) < 0.8


# --- bad input -----------------------------------------------------------------------------------


@pytest.mark.parametrize("fps", [0, -20.0, math.nan, math.inf])
def test_bad_frame_rate(fps):
    with pytest.raises(ValueError, match="fps: expected a positive"):
        Tracker(RIG, fps)


@pytest.mark.parametrize(
    ("change", "name"),
    [
        ({"confirm_hits": 0}, "confirm_hits"),
        ({"confirm_window": 0}, "confirm_window"),
        ({"confirm_hits": 7, "confirm_window": 6}, "confirm_hits"),
        ({"confirm_hits": 2.5}, "confirm_hits"),
        ({"max_coast": -1}, "max_coast"),
        ({"gate": 0.0}, "gate"),
        ({"measurement_sigma_deg": -0.05}, "measurement_sigma_deg"),
        ({"process_noise": math.nan}, "process_noise"),
        ({"ttc_window_s": 0.0}, "ttc_window_s"),
        ({"ttc_min_points": 2}, "ttc_min_points"),
        ({"size_bias_px": 1.0}, "size_bias_px"),
        ({"textured_growth_share": 1.5}, "textured_growth_share"),
        ({"textured_growth_sigmas": -1.0}, "textured_growth_sigmas"),
        ({"textured_motion_chi2": -1.0}, "textured_motion_chi2"),
        ({"textured_motion_chi2": math.nan}, "textured_motion_chi2"),
        ({"growth_scatter": -1.0}, "growth_scatter"),
        ({"growth_scatter": math.nan}, "growth_scatter"),
        ({"cluttered_growth_share": -0.1}, "cluttered_growth_share"),
        ({"cluttered_growth_sigmas": -1.0}, "cluttered_growth_sigmas"),
        ({"growth_curvature_sigmas": -1.0}, "growth_curvature_sigmas"),
        ({"growth_curvature_sigmas": math.nan}, "growth_curvature_sigmas"),
        ({"growth_sigmas": math.inf}, "growth_sigmas"),  # only the tests that turn off take inf
    ],
)
def test_bad_parameters(change, name):
    with pytest.raises(ValueError, match=f"^{name}: expected"):
        TrackerParams(**change)


def test_bad_frames_and_detections():
    tracker = Tracker(RIG, FPS)
    for frame in (0, -1, 2.0, True):
        with pytest.raises(ValueError, match="frame: expected an integer above"):
            tracker.update(frame, [])
    tracker.update(5, [detection(10, 10)])
    for frame in (5, 4):
        with pytest.raises(ValueError, match="frame: expected an integer above the previous"):
            tracker.update(frame, [])
    good = detection(10, 10)
    for field, value in [
        ("x", math.nan),
        ("width", math.inf),
        ("score", math.nan),
        ("contrast", "12"),
    ]:
        bad = dataclasses.replace(good, **{field: value})
        with pytest.raises(ValueError, match=rf"detections\[1\]\.{field}: expected a finite"):
            tracker.update(6, [good, bad])
    for value in (-1.0, math.nan, "2"):
        bad = dataclasses.replace(good, ring_deviation=value)
        with pytest.raises(ValueError, match=r"detections\[0\]\.ring_deviation: expected None"):
            tracker.update(6, [bad])
    with pytest.raises(ValueError, match=r"detections\[0\]: expected a box of at least 1"):
        tracker.update(6, [dataclasses.replace(good, height=0.5)])
    with pytest.raises(ValueError, match=r"detections\[0\]: expected a Detection"):
        tracker.update(6, [(10, 10, 3, 3, -20, 1)])
    assert tracker.update(6, [good]) == []  # rejected frames changed nothing
