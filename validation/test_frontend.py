"""The preprocessor front end: fovea placement, the fovea DMA, global adaptation, Preprocessor."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from foveacl.frontend.adaptation import GlobalAdaptation
from foveacl.frontend.placement import TILE, place_foveas
from foveacl.frontend.preprocessor import Preprocessor
from foveacl.profiling.samples import drifting_cumulus_frames
from validation.test_preprocess import sky_frame

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES


def covers(foveas: np.ndarray, x: float, y: float) -> bool:
    return any(fx <= x < fx + w and fy <= y < fy + h for fx, fy, w, h in foveas)


def test_every_candidate_tile_is_covered_by_an_aligned_fovea_inside_the_frame(rng):
    counts = np.zeros((20, 30), np.uint32)
    for ty, tx in rng.integers(0, (20, 30), size=(25, 2)):
        counts[ty, tx] = rng.integers(1, 200)
    placement = place_foveas(counts)
    for x, y, w, h in placement.foveas:
        assert x % TILE == 0 and y % TILE == 0 and w == h == 128
        assert 0 <= x <= 30 * TILE - 128 and 0 <= y <= 20 * TILE - 128
    for ty, tx in np.argwhere(counts > 0):
        assert covers(placement.foveas, tx * TILE + 1, ty * TILE + 1)
    assert list(placement.scores) == sorted(placement.scores, reverse=True)


def test_neighbouring_candidates_share_a_fovea():
    counts = np.zeros((10, 10), np.uint32)
    counts[2, 2], counts[3, 4], counts[4, 3] = 9, 5, 7  # all fit one 4 x 4-tile fovea
    placement = place_foveas(counts)
    assert len(placement) == 1 and placement.scores[0] == 21
    counts[9, 9] = 1  # far away: a second fovea
    assert len(place_foveas(counts)) == 2


def greedy_cover_by_definition(counts: np.ndarray, min_count: int, limit: int | None):
    """The placement rule of foveacl.frontend.placement written from its definition: every
    position of a fovea inside the tile grid that contains the seed, weighed afresh."""
    counts = np.where(counts >= min_count, counts, 0).astype(np.int64)
    uncovered = counts.copy()
    tiles_y, tiles_x = counts.shape
    positions = [
        (y, x) for y in range(max(tiles_y - 4, 0) + 1) for x in range(max(tiles_x - 4, 0) + 1)
    ]
    seeds = sorted(zip(*np.nonzero(counts), strict=True), key=lambda t: (-counts[t], t))
    foveas, scores = [], []
    for ty, tx in seeds:
        if limit is not None and len(foveas) >= limit:
            break
        if not uncovered[ty, tx]:
            continue
        y0, x0 = max(
            ((y, x) for y, x in positions if y <= ty < y + 4 and x <= tx < x + 4),
            key=lambda p: (
                uncovered[p[0] : p[0] + 4, p[1] : p[1] + 4].sum(),
                -abs(2 * (p[0] - ty) + 3) - abs(2 * (p[1] - tx) + 3),
                -p[0],
                -p[1],
            ),
        )
        uncovered[y0 : y0 + 4, x0 : x0 + 4] = 0
        foveas.append([x0 * TILE, y0 * TILE, 128, 128])
        scores.append(int(counts[y0 : y0 + 4, x0 : x0 + 4].sum()))
    ranked = np.argsort(-np.asarray(scores, np.int64), kind="stable")
    return np.asarray(foveas, np.int64).reshape(-1, 4)[ranked], np.asarray(scores)[ranked]


def test_placement_follows_its_rule_on_random_tile_counts(rng):
    for trial in range(150):
        shape = tuple(int(n) for n in rng.integers(1, (14, 24)))
        counts = np.zeros(shape, np.uint32)
        spots = rng.integers(0, shape, size=(int(rng.integers(0, counts.size + 1)), 2))
        counts[spots[:, 0], spots[:, 1]] = rng.integers(1, (3, 40, 900)[trial % 3], len(spots))
        min_count, limit = int(rng.integers(1, 3)), (None, 1, 4)[trial % 3]
        foveas, scores = greedy_cover_by_definition(counts, min_count, limit)
        placement = place_foveas(counts, min_count, limit)
        assert placement.foveas.tolist() == foveas.tolist(), (trial, shape)
        assert placement.scores.tolist() == scores.tolist(), (trial, shape)


def test_min_count_and_empty_frames():
    counts = np.zeros((6, 6), np.uint32)
    assert len(place_foveas(counts)) == 0
    counts[1, 1] = 2
    assert len(place_foveas(counts, min_count=3)) == 0 and len(place_foveas(counts)) == 1
    with pytest.raises(ValueError, match=r"min_count: expected at least 1"):
        place_foveas(counts, min_count=0)


def test_small_frames_get_a_fovea_at_the_origin():
    placement = place_foveas(np.ones((2, 3), np.uint32))
    assert placement.foveas.tolist() == [[0, 0, 128, 128]]


def test_adaptation_law_brackets_the_band():
    law = GlobalAdaptation(100.0, low=1, high=10, initial_step=32)
    assert law.update(50) == 132 and law.update(50) == 196  # out high: the step doubles
    assert law.update(0) == 164  # crossed: the step halves
    assert law.update(5) == 164  # in the band: g stays
    with pytest.raises(ValueError, match=r"band: expected 0 <= low <= high"):
        GlobalAdaptation(1.0, low=5, high=2)


def test_candidate_count_enters_the_band_within_5_frames_and_stays():
    frames, _intruder = drifting_cumulus_frames(25, seed=4)
    preprocessor = Preprocessor(640, 480, g=150.0)  # far too low: hundreds of candidates
    counts = [preprocessor.run(frame).locations for frame in frames]
    assert counts[0] > 10
    first_in_band = next(k for k, n in enumerate(counts) if 1 <= n <= 10)
    assert first_in_band < 5, counts
    assert all(1 <= n <= 10 for n in counts[first_in_band:]), counts


def test_the_intruder_is_inside_a_fovea_every_frame_once_adapted():
    frames, intruder = drifting_cumulus_frames(12, seed=2)
    preprocessor = Preprocessor(640, 480)
    found = [preprocessor.run(frame) for frame in frames]
    for candidates, (x, y) in list(zip(found, intruder, strict=True))[5:]:
        assert covers(candidates.foveas, x, y)


def test_targets_of_2_to_8_pixels_on_a_cloudy_frame_lie_in_foveas(rng):
    frame, centres = sky_frame(rng, 480, 640)
    candidates = Preprocessor(640, 480, g=120.0, adapt=False).run(frame)
    for x, y in centres:
        assert covers(candidates.foveas, x, y), (x, y)


@pytest.mark.parametrize("size", [(480, 640), (200, 333), (100, 90)])
def test_the_dma_cuts_the_foveas_out_exactly(size, rng):
    height, width = size
    frame = rng.integers(0, 256, size, dtype=np.uint8)
    candidates = Preprocessor(width, height, g=0.0, adapt=False).run(frame)
    assert len(candidates.foveas) >= 1 and candidates.batch.count == len(candidates.foveas)
    padded = cv2.copyMakeBorder(frame, 0, 128, 0, 128, cv2.BORDER_REPLICATE)
    batch = candidates.batch.to_numpy()
    for fovea, (x, y, w, h) in zip(batch, candidates.foveas, strict=True):
        np.testing.assert_array_equal(fovea, padded[y : y + h, x : x + w].astype(np.float32))


def test_outputs_have_the_documented_shapes(rng):
    frame, _ = sky_frame(rng, 300, 500)
    candidates = Preprocessor(500, 300, g=120.0, max_foveas=2, adapt=False).run(frame)
    assert candidates.tile_counts.shape == (10, 16)
    assert candidates.foveas.shape == (len(candidates.foveas), 4) and len(candidates.foveas) <= 2
    assert candidates.positions.shape == (len(candidates.foveas), 2)
    assert candidates.locations >= len(candidates.foveas)
    for (px, py), (x, y, w, h) in zip(candidates.positions, candidates.foveas, strict=True):
        assert x <= px < x + w and y <= py < y + h


def test_the_adaptive_method_runs_the_fpga_threshold(rng):
    frame, _centres = sky_frame(rng, 240, 320)
    candidates = Preprocessor(320, 240, method="adaptive", block=7, constant=12.0).run(frame)
    expected = cv2.adaptiveThreshold(
        frame, 1, cv2.ADAPTIVE_THRESH_MEAN_C, cv2.THRESH_BINARY_INV, 7, 12.0
    ).astype(bool)
    np.testing.assert_array_equal(candidates.mask, expected)


def test_bad_preprocessor_use():
    with pytest.raises(ValueError, match=r"frame: expected 480 x 640 pixels, got \(10, 10\)"):
        Preprocessor(640, 480).run(np.zeros((10, 10), np.uint8))
    with pytest.raises(ValueError, match=r"method: expected one of density, adaptive"):
        Preprocessor(64, 64, method="magic")
    with pytest.raises(ValueError, match=r"frame size: expected a positive width"):
        Preprocessor(0, 64)


def test_preprocessor_and_dma_on_their_own_unit_queues(rng, device):
    """As the soft core's "preprocessor" and "dma" units: two queues of one context."""
    preprocessor_unit, dma_unit = device.with_queue(), device.with_queue()
    frame, _ = sky_frame(rng, 240, 320)
    found = Preprocessor(
        320, 240, g=120.0, adapt=False, device=preprocessor_unit, dma_device=dma_unit
    ).run(frame)
    assert found.batch.device is dma_unit
    padded = cv2.copyMakeBorder(frame, 0, 128, 0, 128, cv2.BORDER_REPLICATE).astype(np.float32)
    for fovea, (x, y, w, h) in zip(found.batch.to_numpy(), found.foveas, strict=True):
        np.testing.assert_array_equal(fovea, padded[y : y + h, x : x + w])
