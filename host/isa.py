"""The soft core's instruction set: 64-bit instruction words, and their text form.

An instruction names a unit and one processing element (opcode), up to two source slots, one
target slot and a 32-bit immediate, as the paper's MicroBlaze instruction words do (section 5.3),
plus two control bits for loops.

Word layout (bit 63 is the most significant)::

    63..60  unit       0 gray, 1 binary, 2 control
    59..54  opcode     the PE's opcode in its unit (the op registry, foveacl.ops.registry)
    53..49  source A   slot index (gray slots g0.., binary slots b.., by the PE's signature)
    48..44  source B   slot index, 0 when unused
    43..39  target     slot index
    38      repeat     this instruction opens a loop
    37      until      this instruction closes the loop: repeat while its change flag is set
    36..32  reserved   0
    31..0   immediate  IEEE-754 single (threshold level, diffusion rate, edge orientation in
                       degrees, arithmetic value)

Text form, one instruction a line (``#`` starts a comment)::

    gray.local_average g0 -> g1
    gray.threshold g2 -> b0 = 6.0
    repeat
    binary.dilate b1 -> b2
    binary.and b2, b0 -> b1 until !change
    control.skip_black b1

``repeat`` marks the next instruction as the start of a loop; ``until !change`` on a later
instruction closes it: each fovea runs the block again while that instruction changed its target,
at most :data:`MAX_LOOP_ITERATIONS` times.  ``control.skip_black bN`` drops, for the rest of the
program, every fovea whose slot bN is all black.

The opcodes are the rows of the op registry; assembling checks each immediate by its row (an
edge orientation must be 0, 45, 90 or 135 degrees, a level a finite single), so every mode of the
soft core runs exactly the programs that assemble.
"""

from __future__ import annotations

import contextlib
import re
import struct
from dataclasses import dataclass, field, replace
from numbers import Real
from pathlib import Path

import numpy as np

from foveacl.errors import InputTypeError, InputValueError
from foveacl.ops.registry import FLOAT32_MAX, REGISTRY, UNITS, ProcessingElement, Registry

PROGRAMS = Path(__file__).with_name("programs")
"""Built-in programs: ``host/programs/NAME.fovea``."""

MAX_LOOP_ITERATIONS = 128 * 128
"""Loop bound per fovea: a geodesic loop adds a pixel per changing pass, so a fovea's 16,384 pixels
bound every monotone loop; a program that reaches it is reported as not terminating."""

OPCODES: Registry = REGISTRY
"""Every opcode by mnemonic, e.g. ``OPCODES["binary.erode"]``: the default op registry."""


@dataclass(frozen=True)
class Instruction:
    """One decoded instruction.

    Attributes
    ----------
    opcode : str
        A key of :data:`OPCODES`.
    sources : tuple of int
        Source slot indices (their kinds come from the opcode).
    target : int
        Target slot index (0 for control instructions).
    immediate : float
        The immediate (float32 precision).
    repeat : bool
        Opens a loop.
    until_no_change : bool
        Closes the innermost open loop.
    line : int
        Source line in the program text, 0 when built in code; used in error messages.
    registry : Registry
        The op registry the mnemonic belongs to (not compared: the same instruction).
    """

    opcode: str
    sources: tuple[int, ...]
    target: int = 0
    immediate: float = 0.0
    repeat: bool = False
    until_no_change: bool = False
    line: int = 0
    registry: Registry = field(default=REGISTRY, compare=False, repr=False)

    @property
    def op(self) -> ProcessingElement:
        """The registry row of the opcode."""
        return self.registry[self.opcode]

    def source_slots(self) -> list[str]:
        """Source slot names, e.g. ``["b2", "b3"]`` (``?`` for a source the opcode lacks)."""
        kinds = self.op.sources if self.opcode in self.registry else ""
        return [
            f"{kinds[i] if i < len(kinds) else '?'}{index}" for i, index in enumerate(self.sources)
        ]

    def target_slot(self) -> str | None:
        """Target slot name, or None for control instructions."""
        if self.opcode not in self.registry:
            return f"?{self.target}"
        return f"{self.op.target}{self.target}" if self.op.target else None

    def encode(self) -> int:
        """The 64-bit instruction word."""
        op = self.op
        a = self.sources[0] if len(self.sources) > 0 else 0
        b = self.sources[1] if len(self.sources) > 1 else 0
        for name, value in (("source A", a), ("source B", b), ("target", self.target)):
            if not 0 <= value < 32:
                raise InputValueError(f"{self.where()}: {name} slot {value} does not fit 5 bits")
        return (
            UNITS.index(op.unit) << 60
            | op.code << 54
            | a << 49
            | b << 44
            | self.target << 39
            | int(self.repeat) << 38
            | int(self.until_no_change) << 37
            | self._immediate_bits()
        )

    def _immediate_bits(self) -> int:
        """The immediate's IEEE single as 32 bits."""
        try:
            return struct.unpack("<I", struct.pack("<f", self.immediate))[0]
        except (OverflowError, struct.error):  # too large for a single, or not a number
            kind = InputValueError if isinstance(self.immediate, Real) else InputTypeError
            text = f"{self.where()}: immediate {self.immediate!r} does not fit an IEEE single"
            raise kind(text) from None

    @classmethod
    def decode(cls, word: int, registry: Registry = REGISTRY) -> Instruction:
        """The instruction of a 64-bit word.

        Raises
        ------
        InputTypeError
            A word that is not an integer (a bool neither).
        InputValueError
            A word outside 0 .. 2**64 - 1, an unknown unit or opcode, or reserved bits set.
        """
        if isinstance(word, (bool, np.bool_)) or not isinstance(word, (int, np.integer)):
            raise InputTypeError(
                f"word {word!r}: an instruction word is an integer, got {type(word).__name__}"
            )
        word = int(word)
        if not 0 <= word < 1 << 64:
            raise InputValueError(f"word {word!r}: an instruction word is an integer of 64 bits")
        unit, code = word >> 60 & 0xF, word >> 54 & 0x3F
        op = registry.by_code(unit, code)
        if op is None:
            raise InputValueError(f"word {word:#018x}: unknown unit {unit} / opcode {code}")
        if word >> 32 & 0x1F:
            raise InputValueError(f"word {word:#018x}: reserved bits 36..32 are set")
        sources = (word >> 49 & 0x1F, word >> 44 & 0x1F)[: len(op.sources)]
        (immediate,) = struct.unpack("<f", struct.pack("<I", word & 0xFFFFFFFF))
        return cls(
            op.mnemonic,
            tuple(sources),
            word >> 39 & 0x1F,
            immediate,
            bool(word >> 38 & 1),
            bool(word >> 37 & 1),
            registry=registry,
        )

    def where(self) -> str:
        return f"line {self.line} ({self})" if self.line else f"instruction {self}"

    def __str__(self) -> str:
        text = self.opcode + " " + ", ".join(self.source_slots())
        if self.target_slot():
            text += f" -> {self.target_slot()}"
        if self.opcode in self.registry and self.op.immediate:
            text += f" = {_float32_text(self.immediate)}"
        if self.until_no_change:
            text += " until !change"
        return text


def _float32_text(value: float) -> str:
    """The shortest text that assembles back to the same single (a value none holds: repr)."""
    if not isinstance(value, (int, float, np.number)) or abs(value) > FLOAT32_MAX:
        return repr(value)
    return np.format_float_positional(np.float32(value), unique=True, trim="-")


_LINE = re.compile(
    r"(?P<opcode>\w+\.\w+)\s+(?P<sources>[gb]\d+(?:\s*,\s*[gb]\d+)*)"
    r"(?:\s*->\s*(?P<target>[gb]\d+))?(?:\s*=\s*(?P<immediate>\S+))?"
    r"(?P<until>\s+until\s+!change)?"
)


def assemble(text: str, registry: Registry = REGISTRY) -> list[Instruction]:
    """Parse program text into instructions.

    Raises
    ------
    InputValueError
        A malformed line, an unknown opcode, slots of the wrong kind or number, a missing,
        unexpected or out-of-range immediate, ``repeat`` without a closing ``until !change`` (or
        the reverse); the message names the line.
    """
    program: list[Instruction] = []
    pending_repeat = False
    open_loops: list[int] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if line == "repeat":
            if pending_repeat:
                raise InputValueError(f"line {number}: two repeats in a row open no instruction")
            pending_repeat = True
            continue
        instruction = _parse_line(number, line, registry)
        until = instruction.until_no_change
        opens = pending_repeat or (until and not open_loops)  # alone: a one-instruction loop
        program.append(replace(instruction, repeat=opens))
        if opens:
            open_loops.append(len(program) - 1)
        if until:
            open_loops.pop()
        pending_repeat = False
    if pending_repeat:
        raise InputValueError("end of program: 'repeat' is not followed by an instruction")
    loops(program)
    return program


def _parse_line(number: int, line: str, registry: Registry) -> Instruction:
    """One instruction line (``repeat`` aside), checked against its registry row."""
    match = _LINE.fullmatch(line)
    if not match:
        raise InputValueError(
            f"line {number}: cannot parse {line!r}; expected "
            "'unit.op SRC[, SRC] [-> TARGET] [= IMMEDIATE] [until !change]'"
        )
    op = registry.get(match["opcode"])
    if op is None:
        raise InputValueError(f"line {number}: unknown opcode {match['opcode']!r}")
    sources = _sources(number, op, [s.strip() for s in match["sources"].split(",")])
    target = _target(number, op, match["target"])
    return Instruction(
        op.mnemonic,
        sources,
        target,
        _immediate(number, op, match["immediate"]),
        until_no_change=match["until"] is not None,
        line=number,
        registry=registry,
    )


def _sources(number: int, op: ProcessingElement, slots: list[str]) -> tuple[int, ...]:
    if len(slots) != len(op.sources):
        raise InputValueError(
            f"line {number}: {op.mnemonic} takes {len(op.sources)} source slot(s), got {len(slots)}"
        )
    for slot, kind in zip(slots, op.sources, strict=True):
        if slot[0] != kind:
            raise InputValueError(
                f"line {number}: source {slot} of {op.mnemonic} must be a {kind}-slot"
            )
    return tuple(int(slot[1:]) for slot in slots)


def _target(number: int, op: ProcessingElement, target: str | None) -> int:
    if op.target and target is None:
        raise InputValueError(f"line {number}: {op.mnemonic} needs a target slot (-> {op.target}N)")
    if not op.target and target is not None:
        raise InputValueError(f"line {number}: {op.mnemonic} has no target")
    if target is not None and target[0] != op.target:
        raise InputValueError(
            f"line {number}: target {target} of {op.mnemonic} must be a {op.target}-slot"
        )
    return int(target[1:]) if target else 0


def _immediate(number: int, op: ProcessingElement, text: str | None) -> float:
    if op.immediate is None:
        if text is not None:
            raise InputValueError(f"line {number}: {op.mnemonic} takes no immediate")
        return 0.0
    if text is None:
        raise InputValueError(f"line {number}: {op.mnemonic} needs '= {op.immediate.name}'")
    try:
        value = float(text)
    except ValueError:
        raise InputValueError(f"line {number}: immediate {text!r} is not a number") from None
    try:
        return op.check_immediate(value)
    except InputValueError as error:
        raise InputValueError(f"line {number}: {op.mnemonic}: {error}") from None


def loops(program: list[Instruction]) -> dict[int, int]:
    """The loops of a program: the index of each closing instruction mapped to its opening one.

    Raises
    ------
    ValueError
        A loop that is opened and never closed, or closed and never opened.
    """
    ends: dict[int, int] = {}
    open_loops: list[int] = []
    for index, instruction in enumerate(program):
        if instruction.repeat:
            open_loops.append(index)
        if instruction.until_no_change:
            if not open_loops:
                raise InputValueError(f"{instruction.where()}: 'until !change' closes no open loop")
            ends[index] = open_loops.pop()
    if open_loops:
        raise InputValueError(
            f"{program[open_loops[-1]].where()}: the loop opened here has no 'until !change'"
        )
    return ends


def disassemble(program: list[Instruction]) -> str:
    """Program text that :func:`assemble` turns back into ``program``."""
    lines = []
    for instruction in program:
        if instruction.repeat and not instruction.until_no_change:
            lines.append("repeat")
        lines.append(str(instruction))
    return "\n".join(lines) + "\n"


def encode(program: list[Instruction]) -> list[int]:
    """The instruction words of a program."""
    return [instruction.encode() for instruction in program]


def decode(words: list[int], registry: Registry = REGISTRY) -> list[Instruction]:
    """The instructions of instruction words.

    Raises
    ------
    InputTypeError
        ``words`` is not a sequence of integers.
    InputValueError
        A word that does not decode (see :meth:`Instruction.decode`).
    """
    if isinstance(words, (str, bytes)) or not hasattr(words, "__iter__"):
        raise InputTypeError(f"words: expected a sequence of integers, got {type(words).__name__}")
    return [Instruction.decode(word, registry) for word in words]


def builtin_programs() -> list[str]:
    """Names of the built-in programs."""
    return sorted(p.stem for p in PROGRAMS.glob("*.fovea"))


def load_program(spec: str) -> list[Instruction]:
    """Assemble a program file, or a built-in program by name (e.g. ``"paper"``).

    Raises
    ------
    ValueError
        Neither a readable file nor a built-in name, or the text does not assemble.
    """
    path = _program_file(spec)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as error:
        raise InputValueError(f"program: cannot read {path} as text: {error}") from None
    try:
        return assemble(text)
    except ValueError as error:
        raise InputValueError(f"{path.name}: {error}") from None


def _program_file(spec: str) -> Path:
    """The file of a program argument: a path, else a built-in program's file."""
    if not isinstance(spec, str):
        raise InputTypeError(f"program: expected a file or a name, got {type(spec).__name__}")
    for path in (Path(spec), PROGRAMS / f"{spec}.fovea"):
        with contextlib.suppress(OSError, ValueError):  # a name too long, or with a NUL in it
            if path.is_file():
                return path
    raise InputValueError(
        f"program: {spec!r} is neither a program file nor a built-in program "
        f"({', '.join(builtin_programs())})"
    )
