"""Pooled device memory (issue 14): batches, slots and results come from a pool of each queue."""

from __future__ import annotations

import numpy as np
import pytest

from foveacl import binary, gray
from foveacl.frontend.dma import cut_out
from foveacl.frontend.frame_memory import DeviceFrame
from foveacl.frontend.placement import Placement
from foveacl.runtime.batch import BinaryBatch, GrayBatch


@pytest.fixture
def pooled(device):
    if device.pool is None:
        pytest.skip(f"{device.name} keeps every buffer (Oclgrind): no pool")
    return device


def test_a_released_batch_gives_its_block_to_the_next_batch_of_its_size(pooled):
    first = GrayBatch.empty(3, pooled)
    block = first.buffer.int_ptr
    first.release()
    assert GrayBatch.empty(3, pooled).buffer.int_ptr == block


def test_a_block_another_queue_still_uses_is_not_handed_out_until_that_queue_is_done(pooled):
    unit = pooled.with_queue()
    source = BinaryBatch.empty(2, pooled)
    block = source.buffer.int_ptr
    target = BinaryBatch.empty(2, unit)
    binary.erode(source, out=target, device=unit)
    source.release()
    assert BinaryBatch.empty(2, pooled).buffer.int_ptr != block
    unit.finish()
    assert BinaryBatch.empty(2, pooled).buffer.int_ptr == block


@pytest.mark.parametrize("steps", [1, 2, 5])
def test_chained_binary_ops_give_the_bits_of_the_out_form(device, rng, steps):
    start = BinaryBatch.from_numpy(rng.random((6, 128, 128)) > 0.3, device)
    chained = start
    for _ in range(steps):
        chained = binary.dilate(binary.erode(chained))
    eroded, dilated = BinaryBatch.empty(6, device), BinaryBatch.empty(6, device)
    source = start
    for _ in range(steps):
        binary.erode(source, out=eroded)
        source = binary.dilate(eroded, out=dilated)
    np.testing.assert_array_equal(chained.to_numpy(), dilated.to_numpy())


def test_chained_gray_ops_give_the_bits_of_the_out_form(device, rng):
    start = GrayBatch.from_numpy(rng.random((4, 128, 128)).astype(np.float32) * 255, device)
    chained = start
    for _ in range(4):
        chained = gray.local_average(chained)
    ping, pong = GrayBatch.empty(4, device), GrayBatch.empty(4, device)
    gray.local_average(start, out=ping)
    for _ in range(3):
        gray.local_average(ping, out=pong)
        ping, pong = pong, ping
    np.testing.assert_array_equal(chained.to_numpy(), ping.to_numpy())


def test_a_fresh_target_with_flags_is_cleared_whatever_its_block_held(pooled):
    black = BinaryBatch.from_numpy(np.zeros((5, 128, 128), bool), pooled)
    white = BinaryBatch.from_numpy(np.ones((5, 128, 128), bool), pooled)
    block = white.buffer.int_ptr
    white.release()  # its block goes back to the pool, white
    result, flags = binary.erode(black, flags=True)
    assert result.buffer.int_ptr == block
    assert not flags.change.any()  # compared with a cleared target, not the white block
    assert flags.black.all()
    assert not result.to_numpy().any()


def test_fovea_cut_outs_of_any_count_share_one_block_of_the_frame_budget(pooled):
    frame = DeviceFrame.of(np.zeros((256, 384), np.uint8), pooled)
    blocks = []
    for count in (3, 1, 5):
        corners = np.array([[32 * i, 0, 128, 128] for i in range(count)])
        batch = cut_out(frame, Placement(corners, np.ones(count, np.int64)), pooled, 8)
        assert batch.count == count
        blocks.append(batch.buffer.int_ptr)
        batch.release()
    assert len(set(blocks)) == 1
