"""One validation for every mode: a program is checked once, against the op registry, so step,
batched and fused accept and reject exactly the same programs (issue 13)."""

from __future__ import annotations

import numpy as np
import pytest

from foveacl import InputTypeError, InputValueError
from foveacl.isa import Instruction, assemble, decode
from foveacl.scheduler import MODES, SoftCore

FOVEAS = np.full((2, 128, 128), 50.0, np.float32)

BAD_FORMS = [
    ("gray.edge g0 -> g1 = 30", r"orientation: expected one of \(0, 45, 90, 135\)"),
    ("gray.edge g0 -> g1 = 200", r"orientation: expected one of \(0, 45, 90, 135\)"),
    ("gray.threshold g0 -> b0 = nan", r"level: expected a finite number"),
    ("gray.threshold g0 -> b0 = inf", r"level: expected a finite number"),
    ("gray.threshold g0 -> b0 = -inf", r"level: expected a finite number"),
    ("gray.threshold g0 -> b0 = 1e40", r"level: 1e\+40 does not fit an IEEE single"),
    ("gray.diffusion g0 -> g1 = 10", r"rate: 10 is outside 0\.\.0\.25"),
    ("gray.add_imm g0 -> g1 = nan", r"value: expected a finite number"),
]


def as_built_in_code(text: str) -> Instruction:
    """The instruction of a line, its immediate written in without the assembler's check."""
    good = text.rsplit("=", 1)[0] + "= 0"
    return Instruction(**{**assemble(good)[0].__dict__, "immediate": float(text.rsplit("=")[1])})


@pytest.mark.parametrize("text, message", BAD_FORMS)
def test_the_assembler_rejects_each_bad_form(text, message):
    with pytest.raises(InputValueError, match=rf"line 1: .*{message}"):
        assemble(text)


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("text, message", BAD_FORMS)
def test_every_mode_rejects_each_bad_form_built_in_code(mode, text, message):
    core = SoftCore(FOVEAS)
    program = [as_built_in_code(text), *assemble("gray.threshold g0 -> b5 = 1")]
    with pytest.raises(InputValueError, match=message):
        core.run(program, mode)
    np.testing.assert_array_equal(core.slot("b5").to_numpy(), False)  # nothing ran


@pytest.mark.parametrize("mode", MODES)
def test_every_mode_runs_the_good_forms_alike(mode):
    program = assemble("gray.edge g0 -> g1 = 135\ngray.threshold g1 -> b0 = 3.4e38\n")
    core = SoftCore(FOVEAS)
    report = core.run(program, mode)
    assert report.flags["b0"].black.all()


@pytest.mark.parametrize("bound", [0, -1])
def test_a_loop_bound_below_one_is_refused(bound):
    with pytest.raises(InputValueError, match=rf"max_loop_iterations: expected an integer >= 1.*"
                                              rf"got {bound}"):  # fmt: skip
        SoftCore(FOVEAS, max_loop_iterations=bound)


@pytest.mark.parametrize("bound", [2.5, "10", True])
def test_a_loop_bound_that_is_not_an_integer_is_a_type_error(bound):
    with pytest.raises(InputTypeError, match=r"max_loop_iterations"):
        SoftCore(FOVEAS, max_loop_iterations=bound)


def test_a_loop_bound_past_the_interpreters_counter_is_refused():
    with pytest.raises(InputValueError, match=r"<= 2147483647"):
        SoftCore(FOVEAS, max_loop_iterations=2**31)


@pytest.mark.parametrize("word", [2**64, 2**70, -1])
def test_a_word_outside_64_bits_does_not_decode(word):
    with pytest.raises(InputValueError, match=r"an instruction word is an integer of 64 bits"):
        decode([word])


@pytest.mark.parametrize("word", [1.0, "0", None, True])
def test_a_word_that_is_not_an_integer_is_a_type_error(word):
    with pytest.raises(InputTypeError, match=r"an instruction word is an integer"):
        decode([word])


def test_words_from_a_numpy_array_decode():
    words = np.array([instruction.encode() for instruction in assemble("binary.not b0 -> b1")])
    (decoded,) = decode(words)
    assert str(decoded) == "binary.not b0 -> b1" and decoded.encode() == words[0]


def test_an_immediate_beyond_float32_does_not_encode_with_an_overflow():
    with pytest.raises(InputValueError, match=r"does not fit an IEEE single"):
        as_built_in_code("gray.threshold g0 -> b0 = 1e40").encode()
