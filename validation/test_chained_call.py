"""The op API's fast path for the chained form ``x = op(x)`` on batches (issue 14): the results of
the checked path (OpenCV's, through :mod:`foveacl.ops.reference`), on every device, and its errors
wherever the call is wrong."""

from __future__ import annotations

import numpy as np
import pytest

from foveacl import BinaryBatch, GrayBatch, InputTypeError, InputValueError, binary, gray
from foveacl.ops import execute, reference


def refuse_the_checked_path(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make the checked path fail: a call that reaches it was not served by the fast path."""

    def refuse(*args, **kwargs):
        raise AssertionError("the checked path ran")

    monkeypatch.setattr(execute, "resolve", refuse)


def test_a_chain_of_ops_on_batches_takes_the_fast_path_and_stays_exact(device, rng, monkeypatch):
    pixels = rng.random((3, 128, 128)).astype(np.float32)
    other = rng.random((3, 128, 128)) < 0.5
    checked = gray.local_average(gray.local_average(pixels, device=device), device=device)
    x = GrayBatch.from_numpy(pixels, device)
    refuse_the_checked_path(monkeypatch)
    mask = gray.threshold(x, 0.5)  # gray in, binary out: the target's kind is the row's
    assert isinstance(mask, BinaryBatch) and mask.device is device
    for _ in range(3):
        mask = binary.erode(mask)
    mask = binary.logic_and(mask, BinaryBatch.from_numpy(other, device))
    blurred = gray.local_average(gray.local_average(x))
    expected = pixels > np.float32(0.5)
    for _ in range(3):
        expected = reference.erode(expected)
    np.testing.assert_array_equal(mask.to_numpy(), expected & other)
    np.testing.assert_array_equal(blurred.to_numpy(), checked)  # the same kernel, bit for bit


def test_calls_the_fast_path_does_not_serve_get_the_checked_paths_errors(device, rng):
    pixels = rng.random((3, 128, 128)) < 0.5
    x, y = BinaryBatch.from_numpy(pixels, device), BinaryBatch.from_numpy(pixels[:2], device)
    with pytest.raises(InputValueError, match="b: a batch of 2 foveas, expected 3 to match a"):
        binary.logic_and(x, y)
    with pytest.raises(InputTypeError, match="expected a gray operand, got a BinaryBatch"):
        gray.local_average(x)
    y.release()
    with pytest.raises(InputValueError, match=r"BinaryBatch of 2 foveas: used after release"):
        binary.erode(y)
    mixed = binary.logic_or(x, pixels)  # a numpy operand: uploaded by the checked path
    assert isinstance(mixed, BinaryBatch)
    np.testing.assert_array_equal(mixed.to_numpy(), pixels)
