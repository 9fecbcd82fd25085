"""A soft core kept across frames (issue 14): queues, slots and programs reused, the bits of a
fresh core every frame."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from foveacl import GrayBatch
from foveacl.detect.fovea import FoveaDetector
from foveacl.isa import assemble, load_program
from foveacl.profiling.samples import sample_foveas
from foveacl.scheduler import MODES, SoftCore
from foveacl.sim.geometry import Encounter
from foveacl.sim.sequence import Camera, Scenario, render

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

# reads g3 before it writes it (a slot to clear), skips the foveas without seeds
LEFTOVERS = assemble("""
gray.add g0, g3 -> g1
gray.threshold g1 -> b0 = 100
gray.threshold g0 -> b1 = 250
control.skip_black b1
gray.abs g0 -> g2
repeat
binary.dilate b1 -> b2
binary.and b2, b0 -> b1 until !change
""")
DIRTY = assemble("""
gray.abs g0 -> g3
gray.threshold g0 -> b5 = 10
binary.not b5 -> b2
""")


def _state(core: SoftCore) -> dict[str, np.ndarray]:
    slots = {f"g{i}": s for i, s in enumerate(core.gray_slots)}
    slots |= {f"b{i}": s for i, s in enumerate(core.binary_slots)}
    return {name: slot.to_numpy() for name, slot in slots.items()}


def _frames(count: int, seed: int) -> np.ndarray:
    gray = sample_foveas(count, seed=seed).gray.copy()
    gray[1] = 20.0  # no seed: skipped
    return gray


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("program", [LEFTOVERS, load_program("detect")], ids=["left", "detect"])
def test_a_loaded_core_gives_the_slots_and_flags_of_a_fresh_one(device, mode, program):
    kept = SoftCore(GrayBatch.from_numpy(_frames(7, 1), device), capacity=9)
    kept.run(DIRTY, mode)
    kept.run(program, mode)
    for count, seed in ((5, 2), (9, 3)):
        foveas = _frames(count, seed)
        kept.load(GrayBatch.from_numpy(foveas, device))
        report = kept.run(program, mode)
        fresh = SoftCore(GrayBatch.from_numpy(foveas, device))
        expected = fresh.run(program, mode)
        assert kept.count == count
        for name, pixels in _state(fresh).items():
            np.testing.assert_array_equal(_state(kept)[name], pixels, err_msg=name)
        for slot, flags in expected.flags.items():
            np.testing.assert_array_equal(report.flags[slot].change, flags.change, err_msg=slot)
        np.testing.assert_array_equal(report.skipped, expected.skipped)


def test_a_core_keeps_its_queues_and_slot_memory_from_load_to_load(device):
    core = SoftCore(GrayBatch.from_numpy(_frames(4, 1), device), capacity=8)
    queues = {name: unit.queue for name, unit in core.units.items()}
    blocks = [slot.buffer.int_ptr for slot in (*core.gray_slots[1:], *core.binary_slots)]
    core.load(GrayBatch.from_numpy(_frames(6, 2), device))
    core.run(load_program("detect"), "fused")
    assert {name: unit.queue for name, unit in core.units.items()} == queues
    assert [s.buffer.int_ptr for s in (*core.gray_slots[1:], *core.binary_slots)] == blocks


def test_a_load_of_more_foveas_than_the_slots_hold_grows_them(device):
    core = SoftCore(GrayBatch.from_numpy(_frames(2, 1), device))
    foveas = _frames(5, 4)
    core.load(GrayBatch.from_numpy(foveas, device))
    core.run(LEFTOVERS, "fused")
    fresh = SoftCore(GrayBatch.from_numpy(foveas, device))
    fresh.run(LEFTOVERS, "fused")
    np.testing.assert_array_equal(core.slot("b1").to_numpy(), fresh.slot("b1").to_numpy())


def test_the_detector_keeps_one_core_and_detects_what_a_fresh_core_a_frame_does(
    device, tmp_path, monkeypatch
):
    camera = Camera(384, 256, 0.05)
    render(
        Scenario(Encounter("headon", 2500), "broken", seed=7, camera=camera, frames=12), tmp_path
    )
    frames = [cv2.imread(str(p), cv2.IMREAD_GRAYSCALE) for p in sorted(tmp_path.glob("img/*"))]
    kept = FoveaDetector(384, 256, device=device)
    detections = [kept.detect(frame) for frame in frames]
    core = kept._soft_core
    assert core is not None
    kept.detect(frames[0])
    assert kept._soft_core is core

    def fresh_core(self, foveas):
        return SoftCore(foveas)

    monkeypatch.setattr(FoveaDetector, "_core", fresh_core)
    fresh = FoveaDetector(384, 256, device=device)
    assert [fresh.detect(frame) for frame in frames] == detections
    assert sum(map(len, detections)) > 0  # a comparison of something
