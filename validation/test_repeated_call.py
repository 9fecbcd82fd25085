"""The op API's fast path for a repeated ``op(x, out=y)`` on batches (issue 14): the same results
as the checked path (OpenCV's, through :mod:`foveacl.ops.reference`), on every device, and the
same errors."""

from __future__ import annotations

import numpy as np
import pytest

from foveacl import BinaryBatch, GrayBatch, InputTypeError, InputValueError, binary, gray
from foveacl.ops import reference


@pytest.fixture
def masks(rng):
    return rng.random((3, 128, 128)) < 0.8, rng.random((3, 128, 128)) < 0.8


def test_a_repeated_call_binds_a_kernel_and_stays_exact(device, masks):
    first, _ = masks
    source, target = BinaryBatch.from_numpy(first, device), BinaryBatch.empty(3, device)
    for _ in range(4):
        assert binary.erode(source, out=target) is target
    assert target.last_call is not None and target.last_call.kernel is not None
    np.testing.assert_array_equal(target.to_numpy(), reference.erode(first))


def test_the_bound_call_reads_the_source_as_it_is_now(device, masks):
    first, second = masks
    source, target = BinaryBatch.from_numpy(first, device), BinaryBatch.empty(3, device)
    other = BinaryBatch.from_numpy(second, device)
    for _ in range(3):
        binary.erode(source, out=target)
    binary.logic_or(other, other, out=source)  # the source's content changes under the binding
    binary.erode(source, out=target)
    np.testing.assert_array_equal(target.to_numpy(), reference.erode(second))


def test_another_source_or_op_into_the_same_target_is_not_the_bound_call(device, masks):
    first, second = masks
    a, b = BinaryBatch.from_numpy(first, device), BinaryBatch.from_numpy(second, device)
    target = BinaryBatch.empty(3, device)
    for _ in range(3):
        binary.erode(a, out=target)
    binary.erode(b, out=target)
    np.testing.assert_array_equal(target.to_numpy(), reference.erode(second))
    binary.dilate(b, out=target)
    np.testing.assert_array_equal(target.to_numpy(), reference.dilate(second))


def test_a_changed_immediate_is_not_the_bound_call(device, rng):
    pixels = rng.random((2, 128, 128)).astype(np.float32)
    source, target = GrayBatch.from_numpy(pixels, device), BinaryBatch.empty(2, device)
    for _ in range(3):
        gray.threshold(source, 0.25, out=target)
    gray.threshold(source, 0.75, out=target)
    np.testing.assert_array_equal(target.to_numpy(), pixels > np.float32(0.75))
    added = GrayBatch.empty(2, device)
    for level in (1.0, 1.0, 1.0, -2.5):
        gray.add(source, level, out=added)
    np.testing.assert_array_equal(added.to_numpy(), pixels + np.float32(-2.5))


def test_a_released_operand_of_the_bound_call_still_raises(device, masks):
    first, _ = masks
    source, target = BinaryBatch.from_numpy(first, device), BinaryBatch.empty(3, device)
    for _ in range(3):
        binary.erode(source, out=target)
    source.release()
    with pytest.raises(InputValueError, match=r"BinaryBatch of 3 foveas: used after release"):
        binary.erode(source, out=target)
    fresh = BinaryBatch.from_numpy(first, device)
    for _ in range(3):
        binary.erode(fresh, out=target)
    target.release()
    assert target.last_call is None
    with pytest.raises(InputValueError, match=r"BinaryBatch of 3 foveas: used after release"):
        binary.erode(fresh, out=target)


def test_numpy_operands_never_take_the_fast_path(device, masks):
    """A numpy array may change between calls: each call uploads it again."""
    first, second = masks
    pixels, target = first.copy(), BinaryBatch.empty(3, device)
    for _ in range(3):
        binary.erode(pixels, out=target)
    assert target.last_call is None
    pixels[...] = second
    binary.erode(pixels, out=target)
    np.testing.assert_array_equal(target.to_numpy(), reference.erode(second))


def test_a_target_of_the_wrong_kind_is_refused_after_a_bound_call(device, masks):
    first, _ = masks
    source, target = BinaryBatch.from_numpy(first, device), BinaryBatch.empty(3, device)
    for _ in range(3):
        binary.erode(source, out=target)
    with pytest.raises(InputTypeError, match="out: expected a GrayBatch, got BinaryBatch"):
        gray.local_average(GrayBatch.empty(3, device), out=target)
    with pytest.raises(InputValueError, match="out: must not be one of the operands"):
        binary.erode(target, out=target)
