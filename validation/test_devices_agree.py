"""Every device under test gives the bits of the first one: every op on integer-valued and on
random float foveas, the fused detector program and the full-frame preprocessor.

No bound is needed: the kernels build with ``FP_CONTRACT OFF`` and correctly rounded division on
every device (``kernels/common/foveacl.h``, ``foveacl.runtime.kernel_cache.BASE_OPTIONS``), so no
compiler fuses a multiply-add, and PoCL, Intel's CPU runtime and its FPGA emulator agree to the
bit on every float op.  Runs once, on all of ``FOVEACL_TEST_DEVICES`` together.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from foveacl import open_device
from foveacl.cli import main
from foveacl.frontend.preprocessor import Preprocessor
from foveacl.isa import load_program
from foveacl.profiling.catalogue import OPS, DeviceSamples
from foveacl.profiling.samples import drifting_cumulus_frames, sample_foveas
from foveacl.scheduler import SoftCore
from foveacl.sim.geometry import Encounter
from foveacl.sim.sequence import Camera, Scenario, render
from validation.conftest import TEST_DEVICES
from validation.quick_confirm import m_of_n_file

FIRST, OTHERS = TEST_DEVICES[0], TEST_DEVICES[1:]
needs_two = pytest.mark.skipif(
    not OTHERS, reason="one device under test: FOVEACL_TEST_DEVICES names one, nothing to compare"
)


def float_samples():
    """The sample foveas with random float gray pixels (not integer-valued), -20 .. 280."""
    samples = sample_foveas(6, seed=5)
    rng = np.random.default_rng(3)
    noise = [(rng.random(samples.gray.shape) * 300 - 20).astype(np.float32) for _ in range(2)]
    return dataclasses.replace(samples, gray=noise[0], gray_other=noise[1])


def every_op(spec: str, samples) -> dict[str, np.ndarray]:
    on_device = DeviceSamples.upload(samples, open_device(spec))
    return {op.name: op.run(on_device).to_numpy() for op in OPS}


@needs_two
@pytest.mark.parametrize("other", OTHERS)
@pytest.mark.parametrize("kind", ["sky", "float"])
def test_every_op_gives_the_first_devices_bits(other, kind):
    samples = sample_foveas(6, seed=5) if kind == "sky" else float_samples()
    expected, ours = every_op(FIRST, samples), every_op(other, samples)
    for name, pixels in expected.items():
        np.testing.assert_array_equal(ours[name], pixels, err_msg=f"{other}: {name}")


def fused_and_preprocessed(spec: str) -> list[np.ndarray]:
    device = open_device(spec)
    core = SoftCore(sample_foveas(8, seed=6).gray, device=device)
    core.run(load_program("detect"), "fused")
    frame = drifting_cumulus_frames(1, 640, 480, seed=4)[0][0]
    found = Preprocessor(640, 480, g=60.0, device=device).run(frame)
    return [core.slot(f"b{k}").to_numpy() for k in range(13)] + [
        found.tile_counts,
        found.foveas,
        found.batch.to_numpy(),
    ]


@needs_two
@pytest.mark.parametrize("other", OTHERS)
def test_the_fused_program_and_the_preprocessor_agree(other):
    expected = fused_and_preprocessed(FIRST)
    for ours, theirs in zip(fused_and_preprocessed(other), expected, strict=True):
        np.testing.assert_array_equal(ours, theirs)


@needs_two
@pytest.mark.parametrize("other", OTHERS)
def test_foveacl_detect_gives_the_same_tracks_on_every_device(other, tmp_path_factory, capsys):
    frames = tmp_path_factory.mktemp("encounter")
    camera = Camera(192, 160, 0.05)
    render(Scenario(Encounter("headon", 2000), "clear", seed=2, camera=camera, frames=24), frames)
    outputs = {}
    for spec in (FIRST, other):
        out = tmp_path_factory.mktemp(spec)
        args = [
            "detect",
            str(frames / "img"),
            "--device",
            spec,
            "--out",
            str(out / "tracks.txt"),
            "--params",
            str(m_of_n_file(out)),
        ]
        assert main([*args, "--report", str(out / "report.json")]) == 0
        outputs[spec] = (
            (out / "tracks.txt").read_text(),
            json.loads((out / "report.json").read_text()),
        )
    (tracks, report), (other_tracks, other_report) = outputs.values()
    assert tracks and other_tracks == tracks
    assert other_report["soft_core"]["device"] == open_device(other).name
    assert other_report["soft_core"]["mode"] == report["soft_core"]["mode"] == "fused"
