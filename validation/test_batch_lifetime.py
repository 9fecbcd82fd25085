"""Batches have a lifetime (``release()``, ``with``), and wrong types are TypeErrors: issue 13."""

from __future__ import annotations

import numpy as np
import pyopencl as cl
import pytest

from foveacl import BinaryBatch, GrayBatch, InputTypeError, InputValueError, binary, gray
from foveacl.runtime.device import DeviceContext
from foveacl.runtime.kernel_cache import KernelCache
from foveacl.scheduler import SoftCore

FOVEAS = np.arange(2 * 128 * 128, dtype=np.float32).reshape(2, 128, 128) % 251


def test_a_released_batch_refuses_every_use():
    batch = GrayBatch.from_numpy(FOVEAS)
    batch.release()
    assert batch.released and "released" in repr(batch)
    for use in (
        batch.to_numpy,
        lambda: gray.local_average(batch),
        lambda: gray.add(FOVEAS, batch),
        lambda: gray.abs(FOVEAS, out=batch),
        lambda: SoftCore(batch),
    ):
        with pytest.raises(InputValueError, match=r"GrayBatch of 2 foveas: used after release\(\)"):
            use()
    batch.release()  # twice is allowed


def test_a_batch_is_a_context_manager():
    with BinaryBatch.from_numpy(FOVEAS > 100) as mask:
        np.testing.assert_array_equal(binary.erode(mask).to_numpy(), binary.erode(FOVEAS > 100))
    assert mask.released
    for use in (mask.to_numpy, mask.to_words, lambda: binary.dilate(mask)):
        with pytest.raises(InputValueError, match=r"BinaryBatch of 2 foveas: used after release"):
            use()


def test_releasing_a_result_while_its_launch_may_still_run_is_safe():
    source = GrayBatch.from_numpy(FOVEAS)
    result = gray.local_average(source)
    source.release()  # the launch holds its own reference until the queue is done
    np.testing.assert_allclose(result.to_numpy(), gray.local_average(FOVEAS), atol=1e-4)


@pytest.mark.parametrize("count", [2.5, "2", None, True])
def test_a_count_that_is_not_an_integer_is_a_type_error(count):
    with pytest.raises(InputTypeError, match=r"count: expected an integer"):
        GrayBatch.empty(count)
    with pytest.raises(TypeError):
        BinaryBatch.zeros(count)


def test_a_count_below_one_is_a_value_error():
    with pytest.raises(InputValueError, match=r"count: expected an integer >= 1, got 0"):
        GrayBatch.empty(0)


def test_two_contexts_on_one_device_are_named_apart(device):
    context = cl.Context([device.device])
    other = DeviceContext(context, device.device, cl.CommandQueue(context), KernelCache(context))
    assert other.name == device.name and other.label != device.label
    there = GrayBatch.from_numpy(FOVEAS, other)
    with pytest.raises(InputValueError) as raised:
        gray.local_average(there, device=device)
    message = str(raised.value)
    assert f"(context {other.number})" in message and f"(context {device.number})" in message
    with pytest.raises(InputValueError, match=r"out: lives on .*\(context \d+\), the operands"):
        gray.abs(FOVEAS, out=there)
    with pytest.raises(InputValueError, match=r"different devices: b on .*\(context"):
        gray.add(GrayBatch.from_numpy(FOVEAS), there)


def test_unit_queues_share_their_context_number(device):
    assert device.with_queue().number == device.number
