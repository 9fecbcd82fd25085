"""Binary processor ops against OpenCV (scikit-image for reconstruction), bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from foveacl import BinaryBatch, binary
from foveacl.ops import reference
from validation.patterns import structured_binary

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES

UNARY = {
    "erode": (binary.erode, reference.erode),
    "erode_cross": (
        lambda x, **kw: binary.erode(x, cross=True, **kw),
        lambda x: reference.erode(x, cross=True),
    ),
    "dilate": (binary.dilate, reference.dilate),
    "dilate_cross": (
        lambda x, **kw: binary.dilate(x, cross=True, **kw),
        lambda x: reference.dilate(x, cross=True),
    ),
    "remove_single_pixels": (binary.remove_single_pixels, reference.remove_single_pixels),
    "logic_not": (binary.logic_not, np.logical_not),
}

BINARY = {
    "logic_and": (binary.logic_and, np.logical_and),
    "logic_or": (binary.logic_or, np.logical_or),
    "logic_xor": (binary.logic_xor, np.logical_xor),
    "reconstruct": (binary.reconstruct, reference.reconstruct),
}

foveas = arrays(
    np.bool_,
    st.tuples(st.integers(1, 3), st.just(128), st.just(128)),
    elements=st.booleans(),
    fill=st.booleans(),
)


@pytest.mark.parametrize("name", UNARY)
@pytest.mark.parametrize("density", [0.05, 0.5, 0.95])
def test_unary_ops_on_random_foveas(name, density, rng):
    ours, ref = UNARY[name]
    x = rng.random((6, 128, 128)) < density
    np.testing.assert_array_equal(ours(x), ref(x))


@pytest.mark.parametrize("name", UNARY)
def test_unary_ops_on_structured_foveas(name):
    ours, ref = UNARY[name]
    x = structured_binary()
    np.testing.assert_array_equal(ours(x), ref(x))


@settings(max_examples=30, deadline=None)
@given(foveas, st.sampled_from(sorted(UNARY)))
def test_unary_ops_on_hypothesis_foveas(x, name):
    ours, ref = UNARY[name]
    np.testing.assert_array_equal(ours(x), ref(x))


@pytest.mark.parametrize("name", BINARY)
def test_two_input_ops_on_random_and_structured_foveas(name, rng):
    ours, ref = BINARY[name]
    a = structured_binary()
    b = rng.random(a.shape) < 0.6
    np.testing.assert_array_equal(ours(a, b), ref(a, b))
    np.testing.assert_array_equal(ours(b, a), ref(b, a))


@settings(max_examples=30, deadline=None)
@given(foveas, st.data(), st.sampled_from(sorted(BINARY)))
def test_two_input_ops_on_hypothesis_foveas(a, data, name):
    ours, ref = BINARY[name]
    b = data.draw(arrays(np.bool_, a.shape, elements=st.booleans(), fill=st.booleans()))
    np.testing.assert_array_equal(ours(a, b), ref(a, b))


def test_reconstruct_follows_a_long_serpentine():
    """A one-pixel path that snakes through the whole fovea: the worst case for propagation."""
    mask = np.zeros((128, 128), bool)
    mask[::2, :] = True
    mask[1::4, 127] = True
    mask[3::4, 0] = True
    marker = np.zeros_like(mask)
    marker[126, 64] = True
    np.testing.assert_array_equal(
        binary.reconstruct(marker, mask), reference.reconstruct(marker[None], mask[None])[0]
    )
    assert binary.reconstruct(marker, mask).sum() == mask.sum()


def test_reconstruct_keeps_only_touched_components():
    mask = np.zeros((128, 128), bool)
    mask[10:20, 10:20] = True  # touched
    mask[50:60, 50:60] = True  # not touched
    mask[20, 20] = True  # touches the first diagonally: 8-connected, kept
    marker = np.zeros_like(mask)
    marker[15, 15] = True
    result = binary.reconstruct(marker, mask)
    assert result[10:20, 10:20].all() and result[20, 20] and not result[50:60, 50:60].any()


def test_flags_white_black_change():
    x = np.stack([np.ones((128, 128), bool), np.zeros((128, 128), bool), structured_binary()[2]])
    result, flags = binary.logic_and(x, x, flags=True)
    np.testing.assert_array_equal(result, x)
    np.testing.assert_array_equal(flags.white, [True, False, False])
    np.testing.assert_array_equal(flags.black, [False, True, False])
    # a fresh target is black: only a result with white pixels changes it
    np.testing.assert_array_equal(flags.change, [True, False, True])


def test_change_flag_compares_with_the_target_slot(rng):
    x = BinaryBatch.from_numpy(rng.random((3, 128, 128)) < 0.5)
    target = BinaryBatch.zeros(3)
    _, first = binary.dilate(x, out=target, flags=True)
    assert first.change.all()
    grown = BinaryBatch.zeros(3)
    _, again = binary.dilate(x, out=grown, flags=True)
    assert again.change.all()  # a fresh (black) slot changes
    _, same = binary.logic_or(grown, grown, out=target, flags=True)
    assert not same.change.any()  # target already holds exactly dilate(x)


def test_iterating_dilation_until_the_change_flag_clears(rng):
    """The soft core's loop: dilate inside a mask until nothing changes equals reconstruction."""
    mask = rng.random((2, 128, 128)) < 0.55
    marker = np.zeros_like(mask)
    marker[:, 64, 64] = True
    mask[:, 64, 64] = True
    current = BinaryBatch.from_numpy(marker)
    limit = BinaryBatch.from_numpy(mask)
    grown, step = BinaryBatch.zeros(2), BinaryBatch.zeros(2)
    for _ in range(128 * 128):
        binary.dilate(current, out=grown)
        _, flags = binary.logic_and(grown, limit, out=step, flags=True)
        if not flags.change.any():
            break
        binary.logic_or(step, step, out=current)
        step, grown = grown, step
    np.testing.assert_array_equal(current.to_numpy(), reference.reconstruct(marker, mask))


def test_flags_of_a_single_fovea_are_scalars():
    _, flags = binary.erode(np.ones((128, 128), bool), flags=True)
    assert flags.white.shape == () and bool(flags.white)


def test_pack_layout_matches_numpy_packbits(rng):
    x = rng.random((3, 128, 128)) < 0.5
    words = binary.pack(x).to_words()
    expected = np.packbits(x, axis=-1, bitorder="little").view("<u4")
    np.testing.assert_array_equal(words, expected)


@settings(max_examples=20, deadline=None)
@given(foveas)
def test_pack_unpack_round_trip(x):
    np.testing.assert_array_equal(binary.unpack(binary.pack(x)), x)


def test_word_k_bit_b_is_column_32k_plus_b():
    for column in (0, 1, 31, 32, 33, 63, 64, 95, 96, 127):
        x = np.zeros((1, 128, 128), bool)
        x[0, 5, column] = True
        words = binary.pack(x).to_words()
        k, b = divmod(column, 32)
        assert words[0, 5, k] == 1 << b and np.count_nonzero(words) == 1


def test_from_words_round_trip(rng):
    words = rng.integers(0, 2**32, (2, 128, 4), dtype=np.uint32)
    np.testing.assert_array_equal(BinaryBatch.from_words(words).to_words(), words)


def test_integer_zero_one_input_is_accepted(rng):
    x = (rng.random((128, 128)) < 0.5).astype(np.uint8)
    np.testing.assert_array_equal(binary.dilate(x), reference.dilate(x[None].astype(bool))[0])
