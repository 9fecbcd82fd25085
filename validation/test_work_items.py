"""The PE kernels' two work-item shapes, on every device under test: a single work-item per fovea
(CPUs, FPGAs) and an NDRange work-group of lanes per fovea (GPUs: 128), the same bits and flags."""

from __future__ import annotations

import numpy as np
import pyopencl as cl
import pytest

from foveacl import BinaryBatch, binary, gray
from foveacl.isa import load_program
from foveacl.profiling.catalogue import OPS, DeviceSamples
from foveacl.profiling.samples import sample_foveas
from foveacl.runtime.device import GPU_WORK_ITEMS
from foveacl.runtime.launch import work_items_defines
from foveacl.scheduler import SoftCore

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

LANES = (2, 32, GPU_WORK_ITEMS)
"""NDRange shapes tested beside the single work-item one: fewer lanes than strips, one lane a
binary beat, and the GPU shape."""


@pytest.fixture(scope="module")
def samples():
    return sample_foveas(5, seed=4)


@pytest.mark.parametrize("lanes", LANES)
def test_every_pe_gives_the_same_bits_in_either_shape(device, samples, lanes):
    single = DeviceSamples.upload(samples, device)
    shaped = DeviceSamples.upload(samples, device.with_work_items(lanes))
    for spec in OPS:
        np.testing.assert_array_equal(
            spec.run(shaped).to_numpy(), spec.run(single).to_numpy(), err_msg=spec.name
        )


@pytest.mark.parametrize("lanes", LANES)
def test_flags_and_active_foveas_in_either_shape(device, samples, lanes):
    shaped = device.with_work_items(lanes)
    results = []
    for unit in (device, shaped):
        masks = BinaryBatch.from_numpy(samples.binary, unit)
        kept = BinaryBatch.from_numpy(samples.binary_other, unit)
        eroded, erode_flags = binary.erode(masks, out=kept, active=[0, 3], flags=True)
        grown, grow_flags = binary.reconstruct(
            BinaryBatch.from_numpy(samples.marker, unit), masks, flags=True
        )
        level, level_flags = gray.threshold(samples.gray, 200.0, device=unit, flags=True)
        arrays = (eroded.to_numpy(), grown.to_numpy(), level)
        results.append((arrays, (erode_flags, grow_flags, level_flags)))
    (arrays, flags), (shaped_arrays, shaped_flags) = results
    for ours, theirs in zip(shaped_arrays, arrays, strict=True):
        np.testing.assert_array_equal(ours, theirs)
    for ours, theirs in zip(shaped_flags, flags, strict=True):
        for name in ("white", "black", "change"):
            np.testing.assert_array_equal(getattr(ours, name), getattr(theirs, name), name)


def test_a_program_runs_batched_in_the_gpu_shape(device, samples):
    program = load_program("detect")
    slots = {}
    for unit in (device, device.with_work_items(GPU_WORK_ITEMS)):
        core = SoftCore(samples.gray, device=unit)
        assert core.units["gray"].work_items == unit.work_items  # the units keep the shape
        core.run(program, "batched")
        slots[unit.work_items] = [core.slot(f"b{k}").to_numpy() for k in range(13)]
    for k, (ours, theirs) in enumerate(zip(*slots.values(), strict=True)):
        np.testing.assert_array_equal(ours, theirs, err_msg=f"b{k}")


def test_pe_kernels_are_built_for_their_shape(device):
    for kernel_file, name in (("binary/erode.cl", "binary_erode"), ("gray/edge.cl", "gray_edge")):
        for lanes in (1, GPU_WORK_ITEMS):
            built = device.kernels.kernel(kernel_file, name, work_items_defines(lanes))
            size = built.get_work_group_info(
                cl.kernel_work_group_info.COMPILE_WORK_GROUP_SIZE, device.device
            )
            assert tuple(size) == (lanes, 1, 1) and device.kernels.work_group_width(built) == lanes


def test_a_shape_is_one_to_128_lanes(device):
    with pytest.raises(ValueError, match=r"work_items: 1 or a power of two to 128, got 3"):
        device.with_work_items(3)
