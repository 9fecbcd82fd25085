"""Run every kernel of the suite once, on small batches, and check the results.

Run by test_oclgrind.py under ``oclgrind --data-races --uninitialized``; Oclgrind interprets each
kernel and reports invalid accesses, races and uninitialised reads in its log.  Exits non-zero when
a result is wrong or the device is not Oclgrind's.  Arguments, if any, name the ops to run.
"""

from __future__ import annotations

import sys

import numpy as np

from foveacl import BinaryBatch, GrayBatch, binary, default_device, gray
from foveacl.detect.cloud_edge import ring_probe
from foveacl.frontend import preproc_kernels
from foveacl.frontend.frame_memory import DeviceFrame
from foveacl.frontend.motion_probe import motion_probe
from foveacl.frontend.motion_rule import background_motion
from foveacl.frontend.placement import place_foveas
from foveacl.frontend.preprocessor import Preprocessor
from foveacl.isa import assemble
from foveacl.machine.dimensions import CENTRE_SURROUND
from foveacl.ops import reference
from foveacl.scheduler import SoftCore

FUSED = assemble("""
gray.local_average g0 -> g1
gray.sub g1, g0 -> g2
gray.threshold g2 -> b0 = 6
gray.edge g0 -> g3 = 45
binary.remove_single_pixels b0 -> b1
control.skip_black b1
repeat
binary.dilate b1 -> b2
binary.and b2, b0 -> b1 until !change
binary.reconstruct b1, b0 -> b3
binary.xor b3, b1 -> b4
""")


def fused(x: np.ndarray, local_memory: int | None = None) -> BinaryBatch:
    """The fused program; with ``local_memory``, built for that much (its gray slots global)."""
    core = SoftCore(x, local_memory=local_memory)
    core.run(FUSED, "fused")
    return core.slot("b4")


def lanes(x: np.ndarray, a: np.ndarray, marker: np.ndarray) -> _Result:
    """PEs in the GPU's NDRange shape (128 work-items a fovea): window, pointwise, the status
    lines' reduction across lanes and the reconstruction's barriers."""
    device = default_device().with_work_items(128)
    g, p = GrayBatch.from_numpy(x, device), BinaryBatch.from_numpy(a, device)
    m = BinaryBatch.from_numpy(marker, device)
    eroded, flags = binary.erode(p, flags=True)
    grown, grown_flags = binary.reconstruct(m, p, flags=True)
    parts = [gray.local_average(g).to_numpy() > 100, gray.threshold(g, 100.0).to_numpy(),
             eroded.to_numpy(), grown.to_numpy(), flags.black, grown_flags.change]  # fmt: skip
    return _Result(np.concatenate([np.ravel(part) for part in parts]))


def lanes_reference(x: np.ndarray, a: np.ndarray, marker: np.ndarray) -> np.ndarray:
    eroded, grown = reference.erode(a), reference.reconstruct(marker, a)
    parts = [reference.local_average(x) > 100, x > 100, eroded, grown,
             ~eroded.any(axis=(1, 2)), (grown != 0).any(axis=(1, 2))]  # fmt: skip
    return np.concatenate([np.ravel(part) for part in parts])


def fused_reference(x: np.ndarray) -> np.ndarray:
    core = SoftCore(x)
    core.run(FUSED, "batched")
    return core.slot("b4").to_numpy()


class _Result:
    """The to_numpy() interface of a batch, for a host array."""

    def __init__(self, array: np.ndarray) -> None:
        self.array = array

    def to_numpy(self) -> np.ndarray:
        return self.array


def preprocessed(frame: np.ndarray) -> _Result:
    masks = [
        preproc_kernels.candidates(frame, 1.5, 60.0).mask,
        preproc_kernels.adaptive_threshold(frame, 5, 2.5, invert=True).mask,
        preproc_kernels.candidates(frame, 1.5, 60.0, polarity="both").mask,
    ]
    counts = preproc_kernels.candidates(frame, 1.5, 60.0).tile_counts
    found = Preprocessor(70, 45, g=60.0, a=1.5, adapt=False).run(frame)
    foveas = found.batch.to_numpy().ravel() if found.batch is not None else np.zeros(0)
    return _Result(np.concatenate([np.stack(masks).ravel(), counts.ravel() > 0, foveas]))


def preprocessed_reference(frame: np.ndarray) -> np.ndarray:
    import cv2

    contrast = cv2.filter2D(
        frame, cv2.CV_16S, CENTRE_SURROUND.astype(np.float32),
        borderType=cv2.BORDER_REPLICATE,
    )  # fmt: skip
    density = cv2.boxFilter(np.abs(contrast.astype(np.float64)), -1, (7, 7), normalize=False,
                            borderType=cv2.BORDER_REPLICATE)  # fmt: skip
    level = np.float32(1.5) * (density.astype(np.float32) / np.float32(49)) + np.float32(60)
    candidates = contrast.astype(np.float32) > level
    either = np.abs(contrast.astype(np.float32)) > level
    adaptive = cv2.adaptiveThreshold(frame, 1, cv2.ADAPTIVE_THRESH_MEAN_C,
                                     cv2.THRESH_BINARY_INV, 5, 2.5).astype(bool)  # fmt: skip
    padded = np.zeros((64, 96), bool)
    padded[: frame.shape[0], : frame.shape[1]] = candidates
    counts = padded.reshape(2, 32, 3, 32).sum(axis=(1, 3))
    found = place_foveas(counts)
    wide = cv2.copyMakeBorder(frame, 0, 128, 0, 128, cv2.BORDER_REPLICATE).astype(np.float32)
    foveas = [wide[y : y + 128, x : x + 128] for x, y, _w, _h in found.foveas]
    flat = np.stack(foveas).ravel() if foveas else np.zeros(0)
    masks = np.stack([candidates, adaptive, either]).ravel()
    return np.concatenate([masks, counts.ravel() > 0, flat])


def main() -> int:
    device = default_device()
    if "oclgrind" not in device.device.platform.name.lower():
        print(f"expected the Oclgrind platform, got {device.name}", file=sys.stderr)
        return 3
    rng = np.random.default_rng(7)
    x = rng.integers(0, 256, (2, 128, 128)).astype(np.float32)
    y = rng.integers(0, 256, (2, 128, 128)).astype(np.float32)
    a = rng.random((2, 128, 128)) < 0.5
    b = rng.random((2, 128, 128)) < 0.6
    frame = rng.integers(0, 256, (45, 70), dtype=np.uint8)
    frame_before = np.roll(frame, (1, -2), axis=(0, 1))
    probes = np.array([[35, 22, 6], [2.5, 44.5, 9], [69.2, 7.7, 3.5]], np.float32)
    marker = np.zeros_like(a)
    marker[:, 60:64, 60:64] = True
    g, g2 = GrayBatch.from_numpy(x), GrayBatch.from_numpy(y)
    p, q, m = BinaryBatch.from_numpy(a), BinaryBatch.from_numpy(b), BinaryBatch.from_numpy(marker)
    checks = {
        "local_average": (lambda: gray.local_average(g), lambda: reference.local_average(x)),
        "diffusion": (lambda: gray.diffusion(g, 2), lambda: reference.diffusion(x, 2)),
        "edge": (lambda: gray.edge(g, 45), lambda: reference.edge(x, 45)),
        "threshold": (lambda: gray.threshold(g, 100.0), lambda: x > 100.0),
        "threshold_map": (lambda: gray.threshold(g, g2, flags=True)[0], lambda: x > y),
        "add": (lambda: gray.add(g, g2), lambda: x + y),
        "sub": (lambda: gray.sub(g, 3.0), lambda: x - 3.0),
        "mul": (lambda: gray.mul(g, g2), lambda: x * y),
        "abs": (lambda: gray.abs(gray.sub(g, g2)), lambda: np.abs(x - y)),
        "erode": (lambda: binary.erode(p, flags=True)[0], lambda: reference.erode(a)),
        "erode_cross": (lambda: binary.erode(p, cross=True), lambda: reference.erode(a, True)),
        "dilate": (lambda: binary.dilate(p), lambda: reference.dilate(a)),
        "dilate_cross": (
            lambda: binary.dilate(p, cross=True, flags=True)[0],
            lambda: reference.dilate(a, True),
        ),
        "remove_single_pixels": (
            lambda: binary.remove_single_pixels(p),
            lambda: reference.remove_single_pixels(a),
        ),
        "reconstruct": (
            lambda: binary.reconstruct(m, q, flags=True)[0],
            lambda: reference.reconstruct(marker, b),
        ),
        "and": (lambda: binary.logic_and(p, q, flags=True)[0], lambda: a & b),
        "or": (lambda: binary.logic_or(p, q), lambda: a | b),
        "xor": (lambda: binary.logic_xor(p, q), lambda: a ^ b),
        "not": (lambda: binary.logic_not(p), lambda: ~a),
        "pack/unpack": (lambda: binary.pack(a), lambda: a),
        "ring_probe": (
            lambda: _Result(ring_probe(DeviceFrame.of(frame), probes)),
            lambda: reference.ring_probe(frame, probes),
        ),
        "motion_probe": (
            lambda: _Result(
                motion_probe(DeviceFrame.of(frame), DeviceFrame.of(frame_before), probes)
            ),
            lambda: background_motion(frame, frame_before, probes),
        ),
        "fused program": (lambda: fused(x), lambda: fused_reference(x)),
        "fused program in 32 KiB": (lambda: fused(x, 32 * 1024), lambda: fused_reference(x)),
        "NDRange lanes": (lambda: lanes(x, a, marker), lambda: lanes_reference(x, a, marker)),
        "preprocessor": (lambda: preprocessed(frame), lambda: preprocessed_reference(frame)),
        "active foveas": (
            lambda: binary.erode(p, out=BinaryBatch.from_numpy(b), active=[1], flags=True)[0],
            lambda: np.stack([b[0], reference.erode(a)[1]]),
        ),
    }
    only = sys.argv[1:] or list(checks)
    wrong = []
    for name in only:
        ours, expected = checks[name]
        print(f"running {name}", file=sys.stderr, flush=True)
        if not np.array_equal(ours().to_numpy(), expected()):
            wrong.append(name)
    print(f"ran {len(only)} ops under {device.name}; wrong: {wrong or 'none'}")
    return 1 if wrong else 0


if __name__ == "__main__":
    sys.exit(main())
