"""Bad input gets a clear ValueError naming the argument and what was expected."""

from __future__ import annotations

import numpy as np
import pytest

from foveacl import BinaryBatch, GrayBatch, binary, gray

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

GOOD_GRAY = np.zeros((2, 128, 128), np.float32)
GOOD_BINARY = np.zeros((2, 128, 128), bool)


@pytest.mark.parametrize(
    "x,match",
    [
        (np.zeros((2, 64, 64), np.float32), r"x: expected shape \(N, 128, 128\)"),
        (np.zeros((128,), np.float32), r"x: expected shape"),
        (np.zeros((0, 128, 128), np.float32), r"x: empty batch"),
        (np.zeros((1, 128, 128), np.float64), r"x: expected dtype float32 or uint8, got float64"),
        (np.zeros((1, 128, 128), np.int16), r"x: expected dtype float32 or uint8"),
        ([[0.0] * 128] * 128, r"x: expected a numpy array or a GrayBatch, got list"),
    ],
)
def test_gray_shape_and_dtype(x, match):
    with pytest.raises(ValueError, match=match):
        gray.local_average(x)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_gray_non_finite_pixels(bad):
    x = GOOD_GRAY.copy()
    x[1, 7, 9] = bad
    with pytest.raises(ValueError, match=r"x: 1 pixel\(s\) are NaN or infinite.*fovea 1, row 7"):
        gray.local_average(x)


def test_mismatched_batch_sizes():
    with pytest.raises(ValueError, match=r"b: a batch of 3 foveas, expected 2 to match a"):
        gray.add(GOOD_GRAY, np.zeros((3, 128, 128), np.float32))
    with pytest.raises(ValueError, match=r"mask: a batch of 1 foveas, expected 2"):
        binary.reconstruct(GOOD_BINARY, GOOD_BINARY[:1])


@pytest.mark.parametrize(
    "call,match",
    [
        (lambda: gray.threshold(GOOD_GRAY, float("nan")), r"level: expected a finite number"),
        (lambda: gray.add(GOOD_GRAY, "1"), r"b: expected a real number, got str"),
        (lambda: gray.mul(GOOD_GRAY, np.inf), r"b: expected a finite number"),
        (lambda: gray.edge(GOOD_GRAY, 30), r"orientation: expected one of \(0, 45, 90, 135\)"),
        (lambda: gray.diffusion(GOOD_GRAY, steps=0), r"steps: expected an integer >= 1"),
        (lambda: gray.diffusion(GOOD_GRAY, steps=1.5), r"steps: expected an integer >= 1"),
        (lambda: gray.diffusion(GOOD_GRAY, rate=np.nan), r"rate: expected a finite number"),
    ],
)
def test_bad_scalars(call, match):
    with pytest.raises(ValueError, match=match):
        call()


@pytest.mark.parametrize(
    "x,match",
    [
        (np.zeros((2, 128, 128), np.float32), r"x: expected dtype bool, got float32; use x > 0"),
        (np.full((128, 128), 255, np.uint8), r"x: a binary fovea holds 0 and 1 only.*use x > 0"),
        (np.zeros((3, 128, 127), bool), r"x: expected shape"),
    ],
)
def test_binary_shape_dtype_values(x, match):
    with pytest.raises(ValueError, match=match):
        binary.erode(x)


def test_wrong_kind_of_batch():
    with pytest.raises(ValueError, match=r"x: expected a binary operand, got a GrayBatch"):
        binary.erode(GrayBatch.from_numpy(GOOD_GRAY))
    with pytest.raises(ValueError, match=r"x: expected a gray operand, got a BinaryBatch"):
        gray.abs(BinaryBatch.from_numpy(GOOD_BINARY))


def test_out_must_fit_and_must_not_alias_a_source():
    batch = BinaryBatch.from_numpy(GOOD_BINARY)
    with pytest.raises(ValueError, match=r"out: holds 3 foveas, the operands 2"):
        binary.erode(batch, out=BinaryBatch.zeros(3))
    with pytest.raises(ValueError, match=r"out: must not be one of the operands"):
        binary.erode(batch, out=batch)
    with pytest.raises(ValueError, match=r"out: expected a GrayBatch, got BinaryBatch"):
        gray.abs(GOOD_GRAY, out=BinaryBatch.zeros(2))


def test_words_of_the_wrong_shape():
    with pytest.raises(ValueError, match=r"words: expected uint32 of shape \(N, 128, 4\)"):
        BinaryBatch.from_words(np.zeros((1, 128, 2), np.uint32))


def test_unpack_needs_a_batch():
    with pytest.raises(ValueError, match=r"batch: expected a BinaryBatch, got ndarray"):
        binary.unpack(GOOD_BINARY)
