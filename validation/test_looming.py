"""A track's looming (:mod:`foveacl.track.looming`) and the tracker's use of it: among clutter a
track that holds its bearing with the clouds is confirmed only once it grows."""

from __future__ import annotations

import math

import numpy as np
import pytest

from foveacl.detect.detection import BackgroundMotion, Detection
from foveacl.frontend.rig import CameraRig
from foveacl.track.looming import CURVATURE_MIN_POINTS, DEVIATION_FLOOR, Curvature, Looming
from foveacl.track.params import TrackerParams
from foveacl.track.relative_motion import background_rates
from foveacl.track.tracker import Tracker

FPS = 20.0
RIG = CameraRig.single(400, 400)


def _approach_contrast(t: float, start_range: float = 3000.0, speed: float = 100.0) -> float:
    """An unresolved aircraft's contrast at time ``t``: proportional to 1 / R^2."""
    return -40.0 * (start_range / (start_range - speed * t)) ** 2


def test_an_approach_grows_at_two_over_its_time_to_collision(rng):
    looming = Looming(window_s=4.0)
    for frame in range(80):
        t = frame / FPS
        looming.add(t, _approach_contrast(t) * math.exp(rng.normal(0, 0.1)))
    growth = looming.growth()
    range_now = 3000.0 - 100.0 * 79 / FPS
    expected = 2 * 100.0 / np.mean([range_now, range_now + 400])  # over the 4 s window
    assert growth.slope == pytest.approx(expected, rel=0.25)
    assert growth.z > 5 and growth.points == 80


def test_a_slowly_wandering_contrast_does_not_read_as_growth(rng):
    """A cloud fragment's contrast wanders about its level (AR(1), correlation 0.95 a frame, 0.15
    standard deviation in ln): its residuals are correlated, and count as few measurements."""
    phi, sigma = 0.95, 0.15
    corrected = plain = 0
    for _ in range(100):
        looming = Looming(window_s=4.0)
        level = rng.normal(0, sigma)
        for frame in range(200):
            level = phi * level + sigma * math.sqrt(1 - phi**2) * rng.normal()
            looming.add(frame / FPS, 30 * math.exp(level))
        growth = looming.growth()
        corrected += growth.z >= 3 and growth.slope >= 0.05
        times, values = np.asarray(looming.samples).T
        slope, intercept = np.polyfit(times, values, 1)
        residuals = values - slope * times - intercept
        spread = ((times - times.mean()) ** 2).sum()
        error = math.sqrt((residuals**2).sum() / (len(times) - 2) / spread)
        plain += slope / error >= 3 and slope >= 0.05
    assert corrected <= 10 < plain


def test_too_few_points_have_no_growth():
    looming = Looming(window_s=4.0)
    for frame in range(3):
        looming.add(frame / FPS, 10 + frame)
    assert looming.growth().z == 0.0
    assert math.isinf(looming.growth().sigma)


def test_the_bend_of_a_parabola_is_its_second_derivative():
    looming = Looming(window_s=4.0)
    for frame in range(80):
        t = frame / FPS
        looming.add(t, 10 * math.exp(0.1 * t + 0.02 * t * t))
    bend = looming.curvature()
    assert bend.value == pytest.approx(0.04, abs=1e-9)
    assert bend.sigma < 1e-6


def test_an_approach_bends_up_as_half_its_growth_squared(rng):
    """``ln|c| = -2 ln(tau - t)``: the bend is ``2 / tau^2``, half the square of the slope
    ``2 / tau``; with noise the bend's standard error covers the difference."""
    looming = Looming(window_s=8.0)
    for frame in range(160):
        t = frame / FPS
        looming.add(t, _approach_contrast(t, start_range=1800.0) * math.exp(rng.normal(0, 0.05)))
    slope, bend = looming.growth().slope, looming.curvature()
    tau = (1800.0 - 100.0 * 4.0) / 100.0  # at the window's middle
    assert bend.value == pytest.approx(2 / tau**2, abs=2 * bend.sigma)
    assert not bend.below_looming(slope, 2.0)


def test_too_few_points_have_no_bend():
    looming = Looming(window_s=4.0)
    for frame in range(CURVATURE_MIN_POINTS - 1):
        looming.add(frame / FPS, 10 + frame)
    assert math.isinf(looming.curvature().sigma)
    assert not looming.curvature().below_looming(0.2, 1.0)


def test_a_bend_below_an_approach_is_below_by_its_standard_errors():
    """Against a slope of 0.2/s an approach bends up by 0.02/s^2."""
    assert Curvature(-0.01, 0.01).below_looming(0.2, 2.0)
    assert not Curvature(-0.01, 0.01).below_looming(0.2, 4.0)
    assert not Curvature(0.021, 0.0).below_looming(0.2, 0.0)
    assert Curvature(-1e-6, 0.0).below_looming(-0.5, 0.0)  # a fall looms as no growth at all


@pytest.mark.parametrize("noise, deviation", [(2.0, 2.0), (6.0, 2.0), (1.0, 4.0)])
def test_the_scatter_is_the_contrasts_noise_in_ring_deviations(rng, noise, deviation):
    looming = Looming(window_s=8.0)
    for frame in range(160):
        t = frame / FPS
        looming.add(t, _approach_contrast(t) + rng.normal(0, noise), deviation)
    assert looming.scatter() == pytest.approx(noise / deviation, rel=0.15)


def test_without_ring_deviations_or_points_there_is_no_scatter():
    looming = Looming(window_s=8.0)
    for frame in range(3):
        looming.add(frame / FPS, -30.0 - frame, 2.0)
    assert looming.scatter() is None  # 3 points
    looming.add(3 / FPS, -40.0, None)
    assert looming.scatter() is None  # one detection without a ring deviation
    flat = Looming(window_s=8.0)
    for frame in range(10):
        flat.add(frame / FPS, -30.0 + (-1) ** frame, 0.0)
    # |c| 29, 31, 29, ...: second differences of 4, and the floor for the deviation
    assert flat.scatter() == pytest.approx(4.0 / math.sqrt(6.0) / DEVIATION_FLOOR)


def test_the_window_keeps_only_recent_contrasts():
    looming = Looming(window_s=1.0)
    for frame in range(100):
        looming.add(frame / FPS, 10.0)
    assert looming.growth().points == 20


def _clutter_run(
    params: TrackerParams | None, contrast, rate_px: float = 0.0, frames: int = 160,
    texture=lambda frame: 0.3, surroundings: float = 3.0, ring_deviation: float | None = None,
):  # fmt: skip
    """A point at (200 + rate t, 200) among clouds (``surroundings`` 3; clear sky: 0.3), the
    camera still; ``contrast(t)`` its contrast (None: not detected in that frame),
    ``texture(frame)`` its own background's (flat sky: 0.3), ``ring_deviation`` the detector's
    (None: not reported).  Returns the frames with a confirmed track."""
    tracker = Tracker(RIG, FPS, params)
    confirmed = []
    for frame in range(1, frames + 1):
        background = BackgroundMotion(0.0, 0.0, texture(frame), 0.0, 0.0, surroundings)
        value = contrast(frame / FPS)
        seen = [] if value is None else [
            Detection(200 + rate_px * frame, 200, 2, 2, value, 10, background, ring_deviation)
        ]  # fmt: skip
        if tracker.update(frame, seen):
            confirmed.append(frame)
    return confirmed


def test_among_clutter_a_point_that_holds_its_bearing_and_does_not_grow_is_never_confirmed():
    assert _clutter_run(None, lambda t: -30.0) == []


def test_among_clutter_an_approaching_point_is_confirmed_once_it_grows():
    """From 2 km at 100 m/s ln|c| grows at 0.1/s and more: confirmed once the window holds
    growth_min_hits detections, within a few seconds more for the standard error."""
    confirmed = _clutter_run(None, lambda t: _approach_contrast(t, start_range=2000.0))
    hits = TrackerParams().growth_min_hits
    assert confirmed and hits <= confirmed[0] <= hits + 60


def test_in_front_of_texture_growth_must_be_the_stronger(rng):
    """The same noisy approach, its own background textured (texture 3, the cloud behind it) in
    every frame, in every third frame, or never: where the share reaches textured_growth_share
    its growth is held to textured_growth_sigmas, and it is confirmed later, or with the defaults
    not at all."""
    params = TrackerParams(textured_growth_share=0.5, textured_growth_sigmas=12.0)
    strict = TrackerParams()  # the defaults: share 0.5, and growth in front of texture never
    noise = np.exp(rng.normal(0, 0.1, 302))

    def approach(params, texture):
        return _clutter_run(
            params, lambda t: _approach_contrast(t, 2000.0) * noise[round(t * FPS)],
            texture=texture, frames=300,
        )  # fmt: skip

    flat = approach(params, lambda frame: 0.3)
    behind = approach(params, lambda frame: 3.0)
    sometimes = approach(params, lambda frame: 3.0 if frame % 3 == 0 else 0.3)
    assert flat and sometimes and behind
    assert flat[0] == sometimes[0] < behind[0]  # a third textured is under the share
    assert approach(strict, lambda frame: 3.0) == []
    assert approach(strict, lambda frame: 0.3)[0] == flat[0]


def test_among_clutter_growth_must_be_the_stronger(rng):
    """The same noisy approach on flat sky with clouds about it or with clear sky about it: among
    clutter its growth is held to cluttered_growth_sigmas, so it is confirmed later; with the
    rule off (cluttered_growth_sigmas at growth_sigmas) at the same frame either way."""
    noise = np.exp(rng.normal(0, 0.1, 302))

    def approach(params, surroundings):
        return _clutter_run(
            params, lambda t: _approach_contrast(t, 2000.0) * noise[round(t * FPS)],
            frames=300, surroundings=surroundings,
        )  # fmt: skip

    among, clear = approach(None, 3.0), approach(None, 0.3)
    assert among and clear and clear[0] < among[0]
    off = TrackerParams(cluttered_growth_sigmas=TrackerParams().growth_sigmas)
    assert approach(off, 3.0)[0] == approach(off, 0.3)[0] == clear[0]


def test_a_fragment_that_wanders_for_long_and_then_grows_a_little_is_not_confirmed():
    """Over its window a fragment grows as fast as an approach, but not over its 20 s of life."""
    confirmed = _clutter_run(
        None, lambda t: -30.0 * (1.0 if t < 16 else math.exp(0.12 * (t - 16))), frames=440
    )
    assert confirmed == []


def _forming_fragment(seed: int):
    """A fragment's contrast as its cloud forms about it: ln|c| rises at 0.4/s and levels off
    within about 6 s (by 2.4 in all), with noise of 0.05 in ln."""
    noise = np.exp(np.random.default_rng(seed).normal(0, 0.05, 2000))
    return lambda t: -10.0 * math.exp(2.4 * (1 - math.exp(-t / 6.0))) * noise[round(t * FPS)]


def test_a_growth_that_levels_off_is_not_an_approach():
    """On clear sky a forming fragment passes the growth test once its window holds 40
    detections (2 s); its bend down, there already and clearer as the window fills, tells it
    from an approach, whose bend is up."""
    seeds = range(8)
    off = TrackerParams(growth_curvature_sigmas=math.inf)
    run = lambda params, seed: _clutter_run(  # noqa: E731
        params, _forming_fragment(seed), frames=600, surroundings=0.3
    )
    assert all(run(off, seed) for seed in seeds)  # without the bend: every one confirmed
    assert sum(bool(run(None, seed)) for seed in seeds) <= 2


@pytest.mark.parametrize("noise_sigma", [0.05, 0.1])
def test_the_bend_costs_a_noisy_approach_little(noise_sigma):
    """The same noise on an approach from 2 km: confirmed with and without the bend's test, at
    the same frame for most noise draws; where the noise bends the window down for a while (1 in
    6 at 1 standard error), up to a second later."""
    off = TrackerParams(growth_curvature_sigmas=math.inf)
    delays = []
    for seed in range(8):
        noise = np.exp(np.random.default_rng(seed).normal(0, noise_sigma, 302))
        contrast = lambda t, n=noise: _approach_contrast(t, 2000.0) * n[round(t * FPS)]  # noqa: E731
        with_bend = _clutter_run(None, contrast, frames=300, surroundings=0.3)
        without = _clutter_run(off, contrast, frames=300, surroundings=0.3)
        assert with_bend and without
        delays.append(with_bend[0] - without[0])
    assert min(delays) >= 0 and max(delays) <= FPS * 1.25
    assert delays.count(0) >= 6, delays


@pytest.mark.parametrize("seed", range(4))
def test_a_growth_that_scatters_beyond_the_noise_is_not_an_approach(seed):
    """An approach from 2 km on clear sky, its contrast's noise 2 gray levels and its ring's
    deviation 2: confirmed at once (growth_min_hits).  The same growth scattering by 6 (a
    fragment whose shape changes from frame to frame) grows past the z asked a little later, but
    is 3 ring deviations of scatter: not confirmed by default, only with ``growth_scatter`` off;
    nor is a ring deviation missing (the detector reports none) a reason to refuse it."""
    jitter = np.random.default_rng(seed).normal(0, 1, 400)
    hits = TrackerParams().growth_min_hits

    def run(params, noise, deviation=2.0):
        def contrast(t):
            return _approach_contrast(t, start_range=2000.0) + noise * jitter[round(t * FPS)]

        return _clutter_run(
            params, contrast, frames=300, surroundings=0.3, ring_deviation=deviation
        )

    approach = run(None, 2.0)
    assert approach and approach[0] <= hits + 5
    assert run(None, 6.0) == []
    off = run(TrackerParams(growth_scatter=math.inf), 6.0)
    unreported = run(None, 6.0, deviation=None)
    assert off and unreported and off[0] == unreported[0] > approach[0]


def _far_approach_range(surroundings: float, seed: int) -> float:
    """The range (m) at which an aircraft seen from 4 km is confirmed: closing at 100 m/s, its
    contrast 30 gray levels at 1 km times ``(1 km / R)^2`` and Koschmieder's transmission at 20 km
    visibility, plus noise of 1.5 (under 1.5 standard deviations beyond 3 km), the ring's
    deviation the same noise, detected in every frame where ``|c| > 1``; NaN when it is not
    confirmed before 300 m."""

    def distance(t: float) -> float:
        return 4000.0 - 100.0 * t

    frames = round((distance(0.0) - 300.0) / 100.0 * FPS)  # to 300 m
    noise = np.random.default_rng(seed).normal(0, 1.5, frames)  # frames 1 to `frames`

    def contrast(t: float) -> float | None:
        transmission = math.exp(-3.912 * (distance(t) - 1000.0) / 20000.0)
        value = 30.0 * (1000.0 / distance(t)) ** 2 * transmission + noise[round(t * FPS) - 1]
        return value if abs(value) > 1 else None

    confirmed = _clutter_run(
        None, contrast, frames=frames, surroundings=surroundings, ring_deviation=1.5
    )
    return distance(confirmed[0] / FPS) if confirmed else math.nan


@pytest.mark.parametrize("surroundings, nearest", [(0.3, 1800.0), (3.0, 1600.0)])
def test_an_aircraft_tracked_from_far_is_confirmed_by_its_growth_near_2_km(surroundings, nearest):
    """The growth test's own reach, with a front end that sees the aircraft in every frame from
    4 km: ``min_growth`` (0.10 a second: ``2 / tau + 3.912 v / V`` reaches it at tau 25 s, 2.5 km)
    and then ``growth_sigmas`` (7; 10 among clutter) standard errors.  Clear sky: 1.9-2.2 km;
    among clutter: 1.7-2.0 km.  A rule that asks more of tracks tested for long (a cloudlet's
    growth wanders and crosses a threshold in the end) takes false tracks off ``dev`` at no cost
    there, where the intruders are tracked only from 1-1.5 km, but costs this aircraft 400-1,000 m
    (``bench/evaluation/dev-sweeps.md``): this test keeps that cost in sight."""
    ranges = [_far_approach_range(surroundings, seed) for seed in range(4)]
    assert all(nearest <= distance <= 2500.0 for distance in ranges), ranges


def test_lifelong_growth_is_the_slope_since_the_first_detection():
    looming = Looming(window_s=1.0)
    for frame in range(100):
        looming.add(frame / FPS, 10 * math.exp(0.05 * frame / FPS))
    assert looming.lifelong_slope() == pytest.approx(0.05)
    assert looming.growth().points == 20


def test_motion_against_the_camera_alone_confirms_only_where_its_share_allows():
    """A point on flat sky among clouds, 0.5 deg/s against the camera, holding its contrast: by
    default its motion against the camera confirms it; with a share of 0 (a wisp drifting with
    the wind moves so) only a textured background's motion does."""
    hits = TrackerParams().against_background_hits
    moving = lambda params, texture: _clutter_run(  # noqa: E731
        params, lambda t: -30.0, rate_px=0.5, texture=lambda frame: texture
    )
    confirmed = moving(None, 0.3)
    assert confirmed and confirmed[0] <= hits
    assert moving(TrackerParams(camera_motion_share=0.0), 0.3) == []
    # against a textured background of its own the same motion is evidence at any share (at the
    # sky's chi-square: the stronger one in front of texture is the next test's)
    textured = moving(TrackerParams(camera_motion_share=0.0, textured_motion_chi2=64.0), 3.0)
    assert textured and textured[0] <= hits


@pytest.mark.parametrize(
    "deg_s, texture, params, expected",
    [
        (0.6, 3.0, TrackerParams(textured_motion_chi2=64.0), True),  # the rule off
        (0.6, 3.0, TrackerParams(), False),  # chi-square at most (0.6 / 0.05)^2 = 144 < 256
        (1.2, 3.0, TrackerParams(), True),  # up to 576
        (1.2, 3.0, TrackerParams(textured_motion_chi2=math.inf), False),
        (0.6, 0.3, TrackerParams(), True),  # flat sky: against_background_chi2 (64)
    ],
)
def test_in_front_of_texture_motion_must_be_the_stronger(deg_s, texture, params, expected):
    """A point that holds its contrast and drifts against its background.  In front of texture
    (its own background textured, terrain or a cloud's evolving edge) its motion confirms it
    only at ``textured_motion_chi2`` (256): the rate tolerance (0.05 deg/s) caps the chi-square
    of 0.6 deg/s at 144, above ``against_background_chi2`` (64) but below that.  On flat sky the
    same drift against the camera confirms it."""
    rate_px = deg_s / (RIG.deg_per_px[0] * FPS)
    confirmed = _clutter_run(
        params, lambda t: -30.0, rate_px=rate_px, frames=300, texture=lambda frame: texture
    )
    assert bool(confirmed) is expected, confirmed
    if expected:
        assert confirmed[0] <= 2 * TrackerParams().against_background_hits


def test_a_flat_background_without_textured_neighbours_takes_the_cameras_motion():
    flat = Detection(100, 100, 2, 2, -20, 10, BackgroundMotion(9.0, 9.0, 0.2, 1.0, -0.5, 3.0))
    cloud = Detection(300, 300, 2, 2, 20, 10, BackgroundMotion(2.0, 0.0, 4.0, 1.0, -0.5, 4.0))
    rates = background_rates([flat, cloud], RIG, FPS, TrackerParams())
    deg = RIG.deg_per_px
    assert rates[0][:2] == pytest.approx((1.0 * deg[0] * FPS, 0.5 * deg[1] * FPS), rel=1e-3)
    assert rates[1][:2] == pytest.approx((2.0 * deg[0] * FPS, 0.0), abs=1e-6)
    assert rates[0].camera and not rates[1].camera  # the cloud's own motion is no camera's
