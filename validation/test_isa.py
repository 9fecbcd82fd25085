"""Instruction words and program text."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from foveacl.isa import (
    MAX_LOOP_ITERATIONS,
    OPCODES,
    Instruction,
    assemble,
    builtin_programs,
    decode,
    disassemble,
    encode,
    load_program,
    loops,
)

PROGRAM = """
gray.local_average g0 -> g1      # smooth
gray.threshold g1 -> b0 = 100.5
control.skip_black b0
repeat
binary.dilate b1 -> b2
binary.and b2, b0 -> b1 until !change
binary.reconstruct b2, b3 -> b4 until !change
"""


def test_text_round_trip():
    program = assemble(PROGRAM)
    assert [i.opcode for i in program][:3] == ["gray.local_average", "gray.threshold",
                                               "control.skip_black"]  # fmt: skip
    assert program[1].immediate == 100.5 and program[1].target_slot() == "b0"
    again = assemble(disassemble(program))
    assert [(i.opcode, i.sources, i.target, i.immediate, i.repeat, i.until_no_change)
            for i in again] == [(i.opcode, i.sources, i.target, i.immediate, i.repeat,
                                 i.until_no_change) for i in program]  # fmt: skip


def test_loops_are_found():
    program = assemble(PROGRAM)
    assert loops(program) == {4: 3, 5: 5}  # a block, and a one-instruction loop
    assert MAX_LOOP_ITERATIONS == 128 * 128


instructions = st.builds(
    lambda op, a, b, t, imm, rep, until: Instruction(
        op.mnemonic, (a, b)[: len(op.sources)], t, imm, rep, until
    ),
    st.sampled_from(list(OPCODES.values())),
    st.integers(0, 31),
    st.integers(0, 31),
    st.integers(0, 31),
    st.floats(width=32, allow_nan=False),
    st.booleans(),
    st.booleans(),
)


@given(instructions)
def test_words_round_trip(instruction):
    word = instruction.encode()
    assert 0 <= word < 1 << 64
    assert decode([word]) == [instruction]


def test_word_layout():
    word = Instruction("binary.and", (2, 3), 4, 0.0, until_no_change=True).encode()
    assert word >> 60 == 1 and word >> 54 & 0x3F == OPCODES["binary.and"].code
    assert word >> 49 & 0x1F == 2 and word >> 44 & 0x1F == 3 and word >> 39 & 0x1F == 4
    assert word >> 37 & 1 == 1 and word & 0xFFFFFFFF == 0
    assert encode(assemble("gray.threshold g0 -> b1 = 1.0")) == [3 << 54 | 1 << 39 | 0x3F800000]


@pytest.mark.parametrize(
    "text,match",
    [
        ("gray.blur g0 -> g1", r"line 1: unknown opcode 'gray.blur'"),
        ("\n\ngray.add g0 -> g1", r"line 3: gray.add takes 2 source slot\(s\), got 1"),
        ("binary.erode g0 -> b1", r"source g0 of binary.erode must be a b-slot"),
        ("gray.abs g0 -> b1", r"target b1 of gray.abs must be a g-slot"),
        ("gray.abs g0", r"needs a target slot"),
        ("gray.threshold g0 -> b1", r"needs '= level'"),
        ("gray.threshold g0 -> b1 = high", r"immediate 'high' is not a number"),
        ("gray.abs g0 -> g1 = 3", r"takes no immediate"),
        ("control.skip_black b0 -> b1", r"has no target"),
        ("repeat\nbinary.erode b0 -> b1", r"line 2 .*: the loop opened here has no"),
        ("repeat", r"'repeat' is not followed by an instruction"),
        ("gray.abs g0 -> g1 ??", r"line 1: cannot parse"),
    ],
)
def test_bad_program_text(text, match):
    with pytest.raises(ValueError, match=match):
        assemble(text)


def test_bad_words():
    with pytest.raises(ValueError, match=r"unknown unit 3"):
        decode([3 << 60])
    with pytest.raises(ValueError, match=r"reserved bits"):
        decode([1 << 33])
    with pytest.raises(ValueError, match=r"target slot 40 does not fit 5 bits"):
        Instruction("gray.abs", (0,), 40).encode()
    with pytest.raises(ValueError, match=r"closes no open loop"):
        loops([Instruction("binary.not", (0,), 1, until_no_change=True)])


def test_builtin_paper_program_has_the_papers_op_mix():
    assert "paper" in builtin_programs()
    program = load_program("paper")
    assert sum(i.op.unit == "gray" for i in program) == 4
    assert sum(i.op.unit == "binary" for i in program) == 50


def test_load_program_errors(tmp_path):
    with pytest.raises(ValueError, match=r"neither a program file nor a built-in program"):
        load_program("no-such-program")
    bad = tmp_path / "bad.fovea"
    bad.write_text("gray.abs g0 -> g1\ngray.nope g1 -> g2\n")
    with pytest.raises(ValueError, match=r"bad.fovea: line 2: unknown opcode"):
        load_program(str(bad))
