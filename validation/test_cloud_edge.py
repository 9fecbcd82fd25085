"""The cloud-edge probe against its float32 NumPy reference (OpenCV has no ring statistic)."""

from __future__ import annotations

import numpy as np
import pytest

from foveacl.detect.cloud_edge import ring_probe
from foveacl.frontend.frame_memory import DeviceFrame
from foveacl.ops import reference

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES


def probe(frame: np.ndarray, probes) -> np.ndarray:
    return ring_probe(DeviceFrame.of(frame), np.asarray(probes, np.float32))


@pytest.mark.parametrize("shape", [(128, 128), (45, 70), (200, 333)])
def test_ring_probe_is_bit_exact_against_its_float32_reference(shape, rng):
    frame = rng.integers(0, 256, shape, dtype=np.uint8)
    count = 400
    probes = np.column_stack([
        rng.uniform(-8, shape[1] + 8, count), rng.uniform(-8, shape[0] + 8, count),
        rng.uniform(0.5, 24, count),
    ]).astype(np.float32)  # fmt: skip
    probes[:100] = np.round(probes[:100])  # centres on pixels, whole radii: ties in the rounding
    np.testing.assert_array_equal(probe(frame, probes), reference.ring_probe(frame, probes))


def test_ring_probe_tells_a_cloud_edge_from_flat_sky():
    sky = np.full((128, 256), 200, np.uint8)
    sky[:, 192:] = 120  # a vertical cloud edge at column 192
    sky[64, 64] = sky[64, 192] = 150  # a dark object on flat sky, and one on the edge
    mean, deviation, low, high = probe(sky, [[64, 64, 6], [192, 64, 6]]).T
    # 17 of the 32 ring pixels lie in columns >= 192 (cos >= -0.08): about half in cloud
    np.testing.assert_array_equal(mean, [200, (17 * 120 + 15 * 200) / 32])
    assert deviation[0] == 0
    np.testing.assert_allclose(deviation[1], 80 * np.sqrt(17 / 32 * 15 / 32), rtol=1e-6)
    np.testing.assert_array_equal(low, [150, 120])
    np.testing.assert_array_equal(high, [200, 200])


def test_ring_probe_replicates_the_frame_border():
    ramp = np.tile(np.arange(100, dtype=np.uint8), (50, 1))
    stats = probe(ramp, [[0, 25, 10]])
    assert stats[0, 2] == 0 and stats[0, 3] == 1  # the core's left column is clamped to column 0
    np.testing.assert_array_equal(stats, reference.ring_probe(ramp, [[0, 25, 10]]))


@pytest.mark.parametrize(
    "probes, message",
    [
        (np.zeros((3, 4)), "shape"),
        (np.array([[1, 1, np.nan]]), "finite"),
        (np.array([[1, 1, 0]]), "radius"),
    ],
)
def test_ring_probe_rejects_bad_probes(probes, message):
    with pytest.raises(ValueError, match=message):
        probe(np.zeros((32, 32), np.uint8), probes)


def test_ring_probe_without_probes_returns_an_empty_table():
    assert probe(np.zeros((32, 32), np.uint8), np.zeros((0, 3))).shape == (0, 4)
