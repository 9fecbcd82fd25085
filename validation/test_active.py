"""Ops on an active subset of foveas: only those are written, the others keep their content."""

from __future__ import annotations

import numpy as np
import pytest

from foveacl import BinaryBatch, GrayBatch, binary, gray
from foveacl.ops import reference

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

MASK = np.array([True, False, True, True, False])


@pytest.fixture
def gray_operands(rng):
    x = rng.uniform(0, 255, (5, 128, 128)).astype(np.float32)
    return x, GrayBatch.from_numpy(x)


@pytest.fixture
def binary_operands(rng):
    x = rng.random((5, 128, 128)) < 0.5
    return x, BinaryBatch.from_numpy(x)


GRAY_OPS = {
    "local_average": (gray.local_average, reference.local_average),
    "diffusion": (lambda b, **k: gray.diffusion(b, 3, **k), lambda x: reference.diffusion(x, 3)),
    "edge": (lambda b, **k: gray.edge(b, 135, **k), lambda x: reference.edge(x, 135)),
    "add": (lambda b, **k: gray.add(b, b, **k), lambda x: x + x),
    "mul": (lambda b, **k: gray.mul(b, 0.5, **k), lambda x: x * np.float32(0.5)),
    "abs": (gray.abs, np.abs),
}

BINARY_OPS = {
    "erode": (binary.erode, reference.erode),
    "dilate_cross": (
        lambda b, **k: binary.dilate(b, cross=True, **k),
        lambda x: reference.dilate(x, True),
    ),
    "remove_single_pixels": (binary.remove_single_pixels, reference.remove_single_pixels),
    "reconstruct": (lambda b, **k: binary.reconstruct(b, b, **k), lambda x: x),
    "xor": (lambda b, **k: binary.logic_xor(b, b, **k), np.zeros_like),
    "not": (binary.logic_not, np.logical_not),
}


@pytest.mark.parametrize("name", GRAY_OPS)
def test_gray_ops_touch_only_active_foveas(name, gray_operands):
    x, batch = gray_operands
    ours, ref = GRAY_OPS[name]
    before = np.full_like(x, -7.0)
    out = GrayBatch.from_numpy(before)
    assert ours(batch, out=out, active=MASK) is out
    result = out.to_numpy()
    np.testing.assert_allclose(result[MASK], ref(x)[MASK], rtol=0, atol=1e-3)
    np.testing.assert_array_equal(result[~MASK], before[~MASK])


@pytest.mark.parametrize("name", BINARY_OPS)
def test_binary_ops_touch_only_active_foveas(name, binary_operands, rng):
    x, batch = binary_operands
    ours, ref = BINARY_OPS[name]
    before = rng.random(x.shape) < 0.5
    out = BinaryBatch.from_numpy(before)
    _, flags = ours(batch, out=out, active=np.flatnonzero(MASK), flags=True)
    result = out.to_numpy()
    np.testing.assert_array_equal(result[MASK], ref(x)[MASK])
    np.testing.assert_array_equal(result[~MASK], before[~MASK])
    assert not flags.change[~MASK].any() and not flags.black[~MASK].any()


def test_threshold_on_active_foveas(gray_operands):
    x, batch = gray_operands
    out = BinaryBatch.zeros(5)
    _, flags = gray.threshold(batch, 100.0, out=out, active=MASK, flags=True)
    result = out.to_numpy()
    np.testing.assert_array_equal(result[MASK], (x > 100.0)[MASK])
    assert not result[~MASK].any()
    np.testing.assert_array_equal(flags.change, MASK)


def test_an_empty_active_set_launches_nothing(binary_operands):
    _, batch = binary_operands
    out = BinaryBatch.zeros(5)
    _, flags = binary.dilate(batch, out=out, active=np.zeros(5, bool), flags=True)
    assert not out.to_numpy().any() and not flags.change.any()


@pytest.mark.parametrize(
    "active,match",
    [
        (np.ones(4, bool), r"active: a mask of 5 foveas"),
        ([0, 5], r"active: indices must lie in 0..4"),
        ([1, 1], r"active: an index is repeated"),
        ([[0]], r"active: expected a bool mask or a 1-D array"),
    ],
)
def test_bad_active_sets(active, match, binary_operands):
    _, batch = binary_operands
    with pytest.raises(ValueError, match=match):
        binary.erode(batch, out=BinaryBatch.zeros(5), active=active)


def test_active_needs_out(binary_operands):
    _, batch = binary_operands
    with pytest.raises(ValueError, match=r"active: needs out="):
        binary.erode(batch, active=MASK)
