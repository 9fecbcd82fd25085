"""Fused mode within any device's local memory: a build per program, its slots placed in local or
global memory by what fits, the same bits and flags as the step and batched modes."""

from __future__ import annotations

import numpy as np
import pyopencl as cl
import pytest

from foveacl.isa import assemble, load_program
from foveacl.profiling.samples import sample_foveas
from foveacl.scheduler import SoftCore
from foveacl.softcore.fused_plan import LOCAL_RESERVE, SLOT_BYTES, plan_fused

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

OPENCL_MINIMUM = 32 * 1024
"""CL_DEVICE_LOCAL_MEM_SIZE that every OpenCL 1.2 device offers at least."""
BUDGETS = (OPENCL_MINIMUM, 48 * 1024, 160 * 1024, None)
"""Local memory the fused build may use: OpenCL's minimum, NVIDIA's 48 KiB, room for two gray
slots, and the device's own."""


def slots_and_flags(core: SoftCore, program: str, mode: str):
    instructions = load_program(program)
    report = core.run(instructions, mode)
    names = core.fused_plan(instructions).slots
    return {name: core.slot(name).to_numpy() for name in names}, report


@pytest.mark.parametrize("program", ["detect", "paper"])
def test_every_placement_gives_the_bits_of_batched_mode(device, program):
    x = sample_foveas(4, seed=9).gray
    expected, expected_report = slots_and_flags(SoftCore(x, device=device), program, "batched")
    placements = set()
    for budget in BUDGETS:
        core = SoftCore(x, device=device, local_memory=budget)
        slots, report = slots_and_flags(core, program, "fused")
        placements.add(report.fused_memory)
        for name, pixels in expected.items():
            np.testing.assert_array_equal(slots[name], pixels, err_msg=f"{budget}: {name}")
        for name, flags in expected_report.flags.items():
            np.testing.assert_array_equal(report.flags[name].change, flags.change, name)
            np.testing.assert_array_equal(report.flags[name].black, flags.black, name)
    assert len(placements) >= 3  # the budgets really moved slots between memories


def test_the_build_fits_the_local_memory_it_was_planned_for(device):
    program = load_program("detect")
    core = SoftCore(sample_foveas(1).gray, device=device, local_memory=OPENCL_MINIMUM)
    plan = core.fused_plan(program)
    assert plan.local_bytes <= OPENCL_MINIMUM - LOCAL_RESERVE
    assert not any(name.startswith("g") for name in plan.local)  # gray slots are 64 KiB each
    program_source = device.kernels.program("softcore/fused.cl", (), plan.prelude())
    kernel = cl.Kernel(program_source, "softcore_fused")
    used = kernel.get_work_group_info(cl.kernel_work_group_info.LOCAL_MEM_SIZE, device.device)
    assert used <= OPENCL_MINIMUM, f"the build takes {used} bytes of local memory"


def test_the_plan_holds_only_what_the_program_uses():
    plan = plan_fused(assemble("gray.threshold g2 -> b7 = 3\nbinary.erode b7 -> b9"), 1 << 20)
    assert plan.slots == ("g2", "b7", "b9") and plan.scratch == ()
    assert plan.live_in == {"g2", "b7", "b9"} and plan.written == {"b7", "b9"}
    assert plan.local_bytes == 64 * 1024 + 2 * 2048 + 128
    assert plan.prelude().count("case ") == 2 and "reconstruct" not in plan.prelude()
    assert SLOT_BYTES == {"g": 65536, "b": 2048}


@pytest.mark.parametrize("mode", ["step", "batched", "fused"])
def test_a_skipped_fovea_keeps_the_gray_slots_written_after_the_skip(device, mode):
    x = np.full((2, 128, 128), -3.0, np.float32)
    x[0, 5, 5] = 255
    x[1] = 100  # all below the level: fovea 1 is skipped before g1 is written
    program = assemble("gray.threshold g0 -> b0 = 250\ncontrol.skip_black b0\ngray.abs g0 -> g1")
    core = SoftCore(x, device=device)
    report = core.run(program, mode)
    np.testing.assert_array_equal(report.skipped, [False, True])
    np.testing.assert_array_equal(core.slot("g1").to_numpy(), np.stack([np.abs(x[0]), x[1] * 0]))
