"""Grayscale processor ops against their OpenCV references."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from foveacl import GrayBatch, gray
from foveacl.ops import reference
from foveacl.profiling.catalogue import FLOAT_TOLERANCE
from validation.patterns import structured_gray

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

FILTERS = {
    "local_average": (gray.local_average, reference.local_average),
    "diffusion": (gray.diffusion, reference.diffusion),
    **{
        f"edge{o}": (
            lambda x, o=o, **kw: gray.edge(x, o, **kw),
            lambda x, o=o: reference.edge(x, o),
        )
        for o in gray.EDGE_ORIENTATIONS
    },
}


def assert_close(result: np.ndarray, expected: np.ndarray) -> None:
    """Within FLOAT_TOLERANCE of the data's magnitude (the bound this suite promises)."""
    scale = max(1.0, float(np.max(np.abs(expected))))
    np.testing.assert_allclose(result, expected, rtol=0, atol=FLOAT_TOLERANCE * scale)


@pytest.mark.parametrize("name", FILTERS)
def test_filters_match_opencv_on_random_floats(name, rng):
    ours, ref = FILTERS[name]
    x = rng.uniform(-300, 300, (5, 128, 128)).astype(np.float32)
    assert_close(ours(x), ref(x))


@pytest.mark.parametrize("name", FILTERS)
def test_filters_are_bit_exact_on_uint8_foveas(name, rng):
    ours, ref = FILTERS[name]
    x = rng.integers(0, 256, (4, 128, 128), dtype=np.uint8)
    np.testing.assert_array_equal(ours(x), ref(x.astype(np.float32)))


@pytest.mark.parametrize("name", FILTERS)
def test_filters_on_structured_foveas(name):
    ours, ref = FILTERS[name]
    x = structured_gray()
    np.testing.assert_array_equal(ours(x), ref(x))


@pytest.mark.parametrize("steps,rate", [(1, 0.25), (2, 0.1), (5, 0.25)])
def test_diffusion_steps(steps, rate, rng):
    x = rng.uniform(0, 255, (3, 128, 128)).astype(np.float32)
    assert_close(gray.diffusion(x, steps, rate), reference.diffusion(x, steps, rate))


def test_local_average_keeps_a_constant_fovea_constant():
    x = np.full((128, 128), 42.5, np.float32)
    np.testing.assert_array_equal(gray.local_average(x), x)


@settings(max_examples=25, deadline=None)
@given(
    arrays(
        np.float32,
        st.tuples(st.integers(1, 3), st.just(128), st.just(128)),
        elements=st.floats(-1e4, 1e4, width=32),
        fill=st.floats(-1e4, 1e4, width=32),
    ),
    st.sampled_from(sorted(FILTERS)),
)
def test_filters_on_hypothesis_foveas(x, name):
    ours, ref = FILTERS[name]
    assert_close(ours(x), ref(x))


def test_threshold_scalar_and_per_pixel(rng):
    x = rng.uniform(0, 255, (4, 128, 128)).astype(np.float32)
    level = rng.uniform(0, 255, x.shape).astype(np.float32)
    np.testing.assert_array_equal(gray.threshold(x, 128.0), x > 128.0)
    np.testing.assert_array_equal(gray.threshold(x, level), x > level)
    # pixels equal to the level are not above it
    np.testing.assert_array_equal(gray.threshold(np.full((128, 128), 5.0, np.float32), 5.0), False)


def test_threshold_flags():
    x = np.stack([np.full((128, 128), v, np.float32) for v in (0.0, 255.0)])
    x[0, 77, 3] = 200.0
    result, flags = gray.threshold(x, 100.0, flags=True)
    assert result[0].sum() == 1 and result[1].all()
    np.testing.assert_array_equal(flags.white, [False, True])
    np.testing.assert_array_equal(flags.black, [False, False])
    np.testing.assert_array_equal(flags.change, [True, True])


@settings(max_examples=20, deadline=None)
@given(
    arrays(np.float32, (2, 128, 128), elements=st.floats(-1e3, 1e3, width=32), fill=st.just(0.0)),
    st.floats(-1e3, 1e3, width=32),
)
def test_threshold_on_hypothesis_foveas(x, level):
    np.testing.assert_array_equal(gray.threshold(x, level), x > np.float32(level))


@pytest.mark.parametrize(
    "ours,ref",
    [(gray.add, np.add), (gray.sub, np.subtract), (gray.mul, np.multiply)],
    ids=["add", "sub", "mul"],
)
def test_arithmetic_is_bit_exact(ours, ref, rng):
    a = rng.normal(0, 100, (3, 128, 128)).astype(np.float32)
    b = rng.normal(0, 100, (3, 128, 128)).astype(np.float32)
    np.testing.assert_array_equal(ours(a, b), ref(a, b))
    np.testing.assert_array_equal(ours(a, 1.5), ref(a, np.float32(1.5)))


def test_abs_is_bit_exact(rng):
    x = rng.normal(0, 100, (3, 128, 128)).astype(np.float32)
    np.testing.assert_array_equal(gray.abs(x), np.abs(x))


def test_uint8_input_is_converted_exactly(rng):
    x = rng.integers(0, 256, (2, 128, 128), dtype=np.uint8)
    np.testing.assert_array_equal(gray.add(x, 0.0), x.astype(np.float32))


def test_single_fovea_in_single_fovea_out(rng):
    x = rng.uniform(0, 1, (128, 128)).astype(np.float32)
    result = gray.local_average(x)
    assert result.shape == (128, 128) and result.dtype == np.float32


def test_batches_chain_on_the_device(rng):
    x = rng.uniform(0, 255, (6, 128, 128)).astype(np.float32)
    batch = GrayBatch.from_numpy(x)
    smooth = gray.local_average(batch)
    edges = gray.abs(gray.edge(smooth, 90))
    mask = gray.threshold(edges, 20.0)
    assert isinstance(smooth, GrayBatch) and isinstance(edges, GrayBatch)
    expected = np.abs(reference.edge(reference.local_average(x), 90)) > 20.0
    np.testing.assert_array_equal(mask.to_numpy(), expected)


def test_out_batch_is_written_and_returned(rng):
    x = rng.uniform(0, 255, (2, 128, 128)).astype(np.float32)
    out = GrayBatch.empty(2)
    assert gray.local_average(x, out=out) is out
    assert_close(out.to_numpy(), reference.local_average(x))
