"""Full-frame preprocessor kernels against OpenCV, bit for bit on their integer paths."""

from __future__ import annotations

import sys
import warnings

import cv2
import numpy as np
import pytest

from foveacl.frontend import preproc_kernels as preprocess
from foveacl.frontend.frame_input import check_frame
from foveacl.machine.dimensions import CENTRE_SURROUND, POLARITIES, TILE

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

SIZES = [(64, 64), (37, 100), (33, 65), (1, 1), (130, 7), (480, 640)]


def reference_contrast(frame: np.ndarray, kernel: np.ndarray = CENTRE_SURROUND) -> np.ndarray:
    return cv2.filter2D(
        frame, cv2.CV_16S, kernel.astype(np.float32), borderType=cv2.BORDER_REPLICATE
    )


def reference_candidates(
    frame: np.ndarray, a: float, g: float, polarity: str = "dark"
) -> np.ndarray:
    contrast = reference_contrast(frame)
    density = cv2.boxFilter(
        np.abs(contrast.astype(np.float64)), -1, (7, 7), normalize=False,
        borderType=cv2.BORDER_REPLICATE,
    )  # fmt: skip
    level = np.float32(a) * (density.astype(np.float32) / np.float32(49)) + np.float32(g)
    signed = contrast.astype(np.float32)
    return (np.abs(signed) if polarity == "both" else signed) > level


def tile_sums(mask: np.ndarray) -> np.ndarray:
    rows, cols = -(-mask.shape[0] // TILE), -(-mask.shape[1] // TILE)
    padded = np.zeros((rows * TILE, cols * TILE), bool)
    padded[: mask.shape[0], : mask.shape[1]] = mask
    return padded.reshape(rows, TILE, cols, TILE).sum(axis=(1, 3))


def sky_frame(rng, height=240, width=320, target=-50) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """A cloudy sky with small targets of 2 to 8 pixels, ``target`` levels off the sky (dark by
    default), and the targets' centres."""
    yy = np.linspace(0, 1, height, dtype=np.float32)[:, None]
    sky = 140 + 70 * yy + np.zeros((height, width), np.float32)
    clouds = cv2.GaussianBlur(rng.random((height, width)).astype(np.float32), (0, 0), 12)
    clouds = (clouds - clouds.mean()) / clouds.std()
    sky += 45 * np.clip(clouds, 0, None)
    centres = []
    for size in (2, 3, 5, 8):
        y, x = int(rng.integers(10, height - 10 - size)), int(rng.integers(10, width - 10 - size))
        sky[y : y + size, x : x + size] += target
        centres.append((x + size // 2, y + size // 2))
    sky += rng.normal(0, 1.5, sky.shape)
    return np.clip(np.rint(sky), 0, 255).astype(np.uint8), centres


@pytest.mark.parametrize("size", SIZES)
def test_contrast_is_filter2d(size, rng):
    frame = rng.integers(0, 256, size, dtype=np.uint8)
    np.testing.assert_array_equal(preprocess.contrast(frame), reference_contrast(frame))


def test_contrast_with_another_kernel(rng):
    kernel = np.zeros((7, 7), np.int16)
    kernel[3, 2], kernel[3, 4] = -1, 1  # a horizontal derivative
    frame = rng.integers(0, 256, (50, 77), dtype=np.uint8)
    np.testing.assert_array_equal(
        preprocess.contrast(frame, kernel), reference_contrast(frame, kernel)
    )


@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize("a,g", [(1.5, 100.0), (0.0, 0.0), (3.0, -20.5)])
@pytest.mark.parametrize("polarity", POLARITIES)
def test_candidates_and_tile_counts(size, a, g, polarity, rng):
    frame = rng.integers(0, 256, size, dtype=np.uint8)
    result = preprocess.candidates(frame, a, g, polarity=polarity)
    expected = reference_candidates(frame, a, g, polarity)
    np.testing.assert_array_equal(result.mask, expected)
    np.testing.assert_array_equal(result.tile_counts, tile_sums(expected))


@pytest.mark.parametrize("block", [3, 5, 7])
@pytest.mark.parametrize("constant,invert", [(5, False), (2.5, False), (-3, False), (2.5, True),
                                             (0, True)])  # fmt: skip
def test_adaptive_threshold_is_opencvs(block, constant, invert, rng):
    frame = rng.integers(0, 256, (77, 131), dtype=np.uint8)
    kind = cv2.THRESH_BINARY_INV if invert else cv2.THRESH_BINARY
    expected = cv2.adaptiveThreshold(
        frame, 1, cv2.ADAPTIVE_THRESH_MEAN_C, kind, block, constant
    ).astype(bool)
    result = preprocess.adaptive_threshold(frame, block, constant, invert=invert)
    np.testing.assert_array_equal(result.mask, expected)
    np.testing.assert_array_equal(result.tile_counts, tile_sums(expected))


def test_dark_targets_on_a_cloudy_sky_are_candidates(rng):
    frame, centres = sky_frame(rng)
    np.testing.assert_array_equal(preprocess.contrast(frame), reference_contrast(frame))
    result = preprocess.candidates(frame, 1.0, 120.0)
    np.testing.assert_array_equal(result.mask, reference_candidates(frame, 1.0, 120.0))
    for x, y in centres:
        assert result.mask[y - 1 : y + 2, x - 1 : x + 2].any(), (x, y)
        assert result.tile_counts[y // TILE, x // TILE] > 0


def test_sunlit_targets_are_candidates_of_either_polarity_only(rng):
    frame, centres = sky_frame(rng, target=+50)
    both = preprocess.candidates(frame, 1.0, 120.0, polarity="both")
    np.testing.assert_array_equal(both.mask, reference_candidates(frame, 1.0, 120.0, "both"))
    dark = preprocess.candidates(frame, 1.0, 120.0)
    for x, y in centres:
        assert both.mask[y - 1 : y + 2, x - 1 : x + 2].any(), (x, y)
        assert not dark.mask[y - 1 : y + 2, x - 1 : x + 2].any(), (x, y)


def test_an_unknown_polarity_is_refused():
    with pytest.raises(ValueError, match="polarity: expected one of dark, both, got 'bright'"):
        preprocess.candidates(np.zeros((8, 8), np.uint8), 1.0, 1.0, polarity="bright")


def test_padding_never_yields_a_candidate():
    frame = np.full((40, 50), 200, np.uint8)
    frame[-1, -1] = 0  # a dark pixel in the last row and column: the padding replicates it
    result = preprocess.candidates(frame, 0.0, 10.0)
    assert result.mask.shape == (40, 50) and result.mask[-1, -1]
    assert result.tile_counts.sum() == result.mask.sum()


def test_frame_input_rule():
    gray = np.arange(12 * 20, dtype=np.uint8).reshape(12, 20)
    bgr = cv2.cvtColor(gray, cv2.COLOR_GRAY2BGR)
    np.testing.assert_array_equal(check_frame(bgr), gray)
    deep = np.array([[0, 128, 129, 385, 65535]], np.uint16)
    np.testing.assert_array_equal(check_frame(deep), [[0, 0, 1, 1, 255]])


@pytest.mark.parametrize(
    "frame,match",
    [
        (np.zeros((4, 4), np.float32), r"frame: expected uint8 \(or uint16, or BGR uint8\)"),
        (np.zeros((4, 4, 4), np.uint8), r"frame: expected a gray \(H, W\) or BGR"),
        (np.zeros((0, 5), np.uint8), r"frame: empty frame"),
        ([[1, 2]], r"frame: expected a numpy array, got list"),
    ],
)
def test_bad_frames(frame, match):
    with pytest.raises(ValueError, match=match):
        preprocess.contrast(frame)


@pytest.mark.parametrize(
    "kernel,match",
    [
        (np.ones((5, 5), np.int16), r"kernel: expected a 7 x 7 integer array"),
        (np.ones((7, 7), np.float32), r"kernel: expected a 7 x 7 integer array"),
        (np.eye(7, dtype=np.int16), r"kernel: must sum to zero, sums to 7"),
        (np.pad([[129, -129]], ((3, 3), (2, 3))).astype(np.int16), r"sum to more than 128"),
    ],
)
def test_bad_contrast_kernels(kernel, match):
    with pytest.raises(ValueError, match=match):
        preprocess.contrast(np.zeros((8, 8), np.uint8), kernel)


def test_bad_adaptive_parameters():
    with pytest.raises(ValueError, match=r"block: expected one of \(3, 5, 7\)"):
        preprocess.adaptive_threshold(np.zeros((8, 8), np.uint8), 9)
    with pytest.raises(ValueError, match=r"constant: expected a finite number"):
        preprocess.adaptive_threshold(np.zeros((8, 8), np.uint8), 3, float("nan"))


def test_the_contrast_mask_comes_only_from_the_host(device):
    """contrast.cl has no mask of its own (one source: foveacl.machine.dimensions): built without
    the host's FCL_CONTRAST_K it stops at an #error that names it; with it, it builds."""
    import pyopencl as cl

    from foveacl.machine.dimensions import contrast_define, kernel_defines
    from foveacl.runtime.kernel_cache import kernel_root

    root = kernel_root()
    source = (root / "preproc" / "contrast.cl").read_text()
    options = ["-cl-std=CL1.2", *kernel_defines(), f"-I{root}"]
    with pytest.raises(cl.RuntimeError, match="FCL_CONTRAST_K is not defined"):
        cl.Program(device.context, source).build(options=options)
    with warnings.catch_warnings():  # a compiler's notes (PoCL 3.0: vector ABI) are no failure,
        warnings.simplefilter("ignore", cl.CompilerWarning)  # as in the kernel cache
        cl.Program(device.context, source).build(
            options=[*options, contrast_define(CENTRE_SURROUND)]
        )


# ---- the box-sum path of ring masks, the fused candidates sweep, the packed outputs ----------

ODD_SIZES = [(1, 17), (2, 3), (31, 33), (45, 70), (97, 211), (40, 4650)]


def ring_mask(values: tuple[int, int, int, int]) -> np.ndarray:
    """The 7 x 7 mask with value values[e] on the square ring at distance e from the centre."""
    return np.choose(preprocess.RING_DISTANCE, values).astype(np.int16)


RING_MASKS = {
    "centre-surround": CENTRE_SURROUND,
    "wide": ring_mask((-64, 0, 4, 0)),  # a dark dot in a bright ring at distance 2
    "extreme": ring_mask((-120, 15, 0, 0)),  # box weight -135 x 255: partial sums past int16
    "four rings": ring_mask((8, 2, -3, 1)),  # every box weight non-zero
}
ALMOST_RING_MASKS = {
    "one tap off the ring": CENTRE_SURROUND + np.pad([[1, -1]], ((0, 6), (0, 5))).astype(np.int16),
    "centre off its ring": CENTRE_SURROUND + np.pad([[0, 0, 0], [0, 1, 0], [-1, 0, 0]],
                                                    ((2, 2), (2, 2))).astype(np.int16),
    "mirrored half": np.pad([[-1, 0, 1]], ((3, 3), (2, 2))).astype(np.int16),
}  # fmt: skip


def test_ring_masks_are_detected_from_their_coefficients():
    for name, kernel in RING_MASKS.items():
        checked = preprocess.check_contrast_kernel(kernel)
        assert preprocess.has_rings(checked), name
        assert "-DFCL_CONTRAST_RINGS=1" in preprocess.contrast_defines(checked), name
        assert "-DFCL_CONTRAST_RINGS=1" not in preprocess.contrast_defines(checked, general=True)
    for name, kernel in ALMOST_RING_MASKS.items():
        checked = preprocess.check_contrast_kernel(kernel)
        assert not preprocess.has_rings(checked), name
        assert preprocess.contrast_defines(checked) == preprocess.contrast_defines(checked, True)


def _extreme_frame(rng, size: tuple[int, int]) -> np.ndarray:
    """Random pixels, with 0 / 255 blocks that drive the contrast to its extremes."""
    frame = rng.integers(0, 256, size, dtype=np.uint8)
    frame[: size[0] // 2, : size[1] // 3] = 255 * (rng.random((size[0] // 2, size[1] // 3)) < 0.5)
    return frame


@pytest.mark.parametrize("name", [*RING_MASKS, *ALMOST_RING_MASKS])
@pytest.mark.parametrize("size", ODD_SIZES)
def test_the_box_path_equals_the_general_path_and_opencv(name, size, rng):
    kernel = {**RING_MASKS, **ALMOST_RING_MASKS}[name]
    frame = _extreme_frame(rng, size)
    expected = reference_contrast(frame, kernel)
    np.testing.assert_array_equal(preprocess.contrast(frame, kernel), expected)
    np.testing.assert_array_equal(preprocess.contrast(frame, kernel, general=True), expected)


def reference_density(frame: np.ndarray, kernel: np.ndarray, a: float, g: float) -> np.ndarray:
    contrast = reference_contrast(frame, kernel)
    density = cv2.boxFilter(
        np.abs(contrast.astype(np.float64)), -1, (7, 7), normalize=False,
        borderType=cv2.BORDER_REPLICATE,
    )  # fmt: skip
    level = np.float32(a) * (density.astype(np.float32) / np.float32(49)) + np.float32(g)
    return contrast.astype(np.float32) > level


@pytest.mark.parametrize("general", [False, True])
@pytest.mark.parametrize("name", ["centre-surround", "extreme", "one tap off the ring"])
@pytest.mark.parametrize("size", ODD_SIZES)
def test_fused_candidates_equal_opencv_on_both_paths(general, name, size, rng):
    kernel = {**RING_MASKS, **ALMOST_RING_MASKS}[name]
    frame = _extreme_frame(rng, size)
    for a, g in [(1.0, 300.0), (0.5, 20.0)]:
        result = preprocess.candidates(frame, a, g, kernel, general=general)
        expected = reference_density(frame, kernel, a, g)
        np.testing.assert_array_equal(result.mask, expected)
        np.testing.assert_array_equal(result.tile_counts, tile_sums(expected))


@pytest.mark.parametrize(
    "a,g",
    [(-1.5, 30.0), (-0.0, 0.5), (0.0, -7.0), (2.0, 1e9), (1.0, -1e9), (float("nan"), 5.0),
     (1.0, float("nan")), (1.0, float("inf")), (np.float32(1e-30), 32767.5)],
)  # fmt: skip
def test_the_threshold_early_out_never_drops_a_candidate(a, g, rng):
    """Rows whose contrast is nowhere above floor(g) are skipped only where a >= 0 makes that
    exact; negative or NaN weights and extreme or NaN constants take the full comparison."""
    frame = _extreme_frame(rng, (70, 90))
    result = preprocess.candidates(frame, a, g)
    expected = reference_density(frame, CENTRE_SURROUND, a, g)
    np.testing.assert_array_equal(result.mask, expected)
    np.testing.assert_array_equal(result.tile_counts, tile_sums(expected))


def reference_moments(mask: np.ndarray) -> np.ndarray:
    """Per 32 x 32 tile, the sums of the candidates' column and row inside the tile."""
    rows, cols = -(-mask.shape[0] // TILE), -(-mask.shape[1] // TILE)
    padded = np.zeros((rows * TILE, cols * TILE), np.int64)
    padded[: mask.shape[0], : mask.shape[1]] = mask
    tiles = padded.reshape(rows, TILE, cols, TILE)
    inside = np.arange(TILE)
    columns = (tiles * inside[None, None, None, :]).sum(axis=(1, 3))
    return np.stack([columns, (tiles * inside[None, :, None, None]).sum(axis=(1, 3))], -1)


@pytest.mark.parametrize("size", [(37, 100), (130, 7), (200, 333)])
def test_tile_moments_and_fovea_centroids(size, rng):
    from foveacl.frontend.preprocessor import Preprocessor

    frame = rng.integers(0, 256, size, dtype=np.uint8)
    for found in (preprocess.candidates(frame, 0.3, 40.0),
                  preprocess.adaptive_threshold(frame, 5, 9.0, invert=True)):  # fmt: skip
        np.testing.assert_array_equal(found.tile_moments, reference_moments(found.mask))
    found = Preprocessor(size[1], size[0], g=40.0, a=0.3, adapt=False).run(frame)
    for (px, py), (x, y, w, h) in zip(found.positions, found.foveas, strict=True):
        region = found.mask[y : y + h, x : x + w]
        columns, rows = region.sum(axis=0), region.sum(axis=1)
        total = columns.sum()
        assert (px, py) == (x + columns @ np.arange(len(columns)) / total,
                            y + rows @ np.arange(len(rows)) / total)  # fmt: skip


def test_a_preprocessor_reuses_its_buffers_and_leaves_earlier_results_alone(rng):
    from foveacl.frontend.preprocessor import Preprocessor

    frames = [_extreme_frame(rng, (90, 150)) for _ in range(3)]
    preprocessor = Preprocessor(150, 90, g=200.0, adapt=False)
    buffers = (preprocessor.frame.buffer, preprocessor.sweep.found.buffer)
    found = [preprocessor.run(frame) for frame in frames]
    assert (preprocessor.frame.buffer, preprocessor.sweep.found.buffer) == buffers
    for frame, candidates in zip(frames, found, strict=True):
        expected = reference_density(frame, CENTRE_SURROUND, 1.0, 200.0)
        np.testing.assert_array_equal(candidates.mask, expected)
        np.testing.assert_array_equal(candidates.tile_counts, tile_sums(expected))


def test_the_box_path_is_clang_clean_under_every_hls_profile(tmp_path):
    from validation.test_kernel_sources import PROFILES, ROOT, clang

    for profile, options in PROFILES.items():
        done = clang(
            "-Xclang", "-finclude-default-header", "-fsyntax-only", "-Werror",
            "-Wno-unknown-attributes", "-Wno-unknown-pragmas", "-DFCL_CONTRAST_RINGS=1",
            *options, str(ROOT / "preproc" / "contrast.cl"),
        )  # fmt: skip
        assert done.returncode == 0, f"{profile}: {done.stderr}"


OCLGRIND_SCRIPT = """
import numpy as np
from validation.test_preprocess import (ALMOST_RING_MASKS, RING_MASKS, _extreme_frame,
    reference_contrast, reference_density)
from foveacl.frontend import preproc_kernels as preprocess
rng = np.random.default_rng(3)
wrong = []
for size in [(45, 70), (3, 17), (100, 70)]:  # the last with interior bands and strips
    frame = _extreme_frame(rng, size)
    for name in ["wide", "one tap off the ring"]:
        kernel = {**RING_MASKS, **ALMOST_RING_MASKS}[name]
        for general in (False, True):
            if not np.array_equal(preprocess.contrast(frame, kernel, general=general),
                                  reference_contrast(frame, kernel)):
                wrong.append(("contrast", size, name, general))
            found = preprocess.candidates(frame, -0.5, 10.0, kernel, general=general)
            if not np.array_equal(found.mask, reference_density(frame, kernel, -0.5, 10.0)):
                wrong.append(("candidates", size, name, general))
print("wrong:", wrong or "none")
"""


@pytest.mark.slow
def test_both_contrast_paths_are_clean_under_oclgrind(tmp_path):
    """The op set (validation/oclgrind_opset.py) runs the default mask's box path; this runs the
    general path, a wide ring mask and the contrast plane, on frames narrower than a strip too."""
    from validation.test_oclgrind import PROBLEMS, run_under_oclgrind

    done, log = run_under_oclgrind(tmp_path, sys.executable, "-c", OCLGRIND_SCRIPT)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "wrong: none" in done.stdout, done.stdout
    problems = [line for line in log.splitlines() if PROBLEMS.search(line)]
    assert not problems, "\n".join(problems[:20])


def test_frames_in_a_row_with_the_dma_on_its_own_queue(rng, device):
    """The next frame's upload waits for the DMA queue, which may still read the frame memory: each
    frame's foveas, read after the frames behind it have gone up, are still its own."""
    from foveacl.frontend.preprocessor import Preprocessor

    preprocessor = Preprocessor(
        150,
        90,
        g=0.0,
        a=0.0,
        adapt=False,
        device=device.with_queue(),
        dma_device=device.with_queue(),
    )
    frames = [rng.integers(0, 256, (90, 150), dtype=np.uint8) for _ in range(4)]
    found = [preprocessor.run(frame) for frame in frames]
    for frame, candidates in zip(frames, found, strict=True):
        padded = cv2.copyMakeBorder(frame, 0, 128, 0, 128, cv2.BORDER_REPLICATE).astype(np.float32)
        for fovea, (x, y, w, h) in zip(candidates.batch.to_numpy(), candidates.foveas, strict=True):
            np.testing.assert_array_equal(fovea, padded[y : y + h, x : x + w])
