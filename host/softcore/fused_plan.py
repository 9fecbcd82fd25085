"""The fused interpreter of one program: its slots, where each lives, and its generated dispatch.

A fused build holds only what its program uses (compact, as an FPGA bitstream synthesised for one
program would): the slots the program names, the ``__local`` scratch memories of the PEs it runs,
and one ``switch`` case per distinct instruction (unit, opcode, sources, target), each expanding
the PE's body macro with its operands fixed at build time.  Each slot lives in ``__local`` memory
(the BRAM) when it fits the device's local memory, else it stays in global memory and the PE
reads and writes it there; the placement changes where the bits are kept, never which bits
(``validation/test_fused_memory.py``).

Placement: the scratch memories and the interpreter's own words first, then the slots, binary
before gray (2 KiB against 64 KiB) and the most used first, each in local memory while the
device's local memory (less :data:`LOCAL_RESERVE`) has room.  The OpenCL 1.2 minimum of 32 KiB
holds the detector's 13 binary slots and the reconstruction rows; its gray slots stay global.
"""

from __future__ import annotations

import functools
from collections import Counter
from dataclasses import dataclass

import numpy as np

from foveacl.errors import InputValueError
from foveacl.isa import Instruction, encode
from foveacl.machine.dimensions import BINARY_SLOTS, FOVEA
from foveacl.ops.registry import ProcessingElement

SLOT_BYTES = {"g": FOVEA * FOVEA * 4, "b": FOVEA * FOVEA // 8}
"""One fovea of a gray slot (float32) and of a binary slot (packed bits)."""
INTERPRETER_BYTES = 4 * BINARY_SLOTS + 2 * 4 * 8
"""The interpreter's local words: a status word per binary slot, two loop stacks of 8."""
LOCAL_RESERVE = 1024
"""Local memory per work-group left to the OpenCL implementation."""

_TYPE = {"g": "gray_vec_t", "b": "bin_beat_t"}
_LENGTH = {"g": "GRAY_VECS_PER_FOVEA", "b": "BIN_BEATS_PER_FOVEA"}
_BASE = {"g": "gray_base", "b": "binary_base"}


@dataclass(frozen=True)
class FusedPlan:
    """Where a program's slots live in its fused build, and the source that says so.

    Attributes
    ----------
    slots : tuple of str
        The slots the program names, in kernel-argument order (gray, then binary, by index).
    local : frozenset of str
        The slots kept in ``__local`` memory; the others stay in global memory.
    live_in : frozenset of str
        Slots loaded before the program runs: read before written, and every binary target
        (its change flag compares with its previous content).
    written : frozenset of str
        Slots the program writes.
    local_bytes : int
        Local memory per work-group: local slots, scratch and the interpreter's words.
    instructions : tuple of Instruction
        The program the build dispatches (its distinct instructions become the switch's cases).
    scratch : tuple of str
        The scratch macros of the PEs it runs (``ProcessingElement.scratch``).
    """

    slots: tuple[str, ...]
    local: frozenset[str]
    live_in: frozenset[str]
    written: frozenset[str]
    local_bytes: int
    instructions: tuple[Instruction, ...]
    scratch: tuple[str, ...]

    def describe(self) -> str:
        """E.g. ``"30.1 KiB local: b0 b1 b2; global: g0 g1"``."""
        local = " ".join(s for s in self.slots if s in self.local) or "none"
        far = " ".join(s for s in self.slots if s not in self.local) or "none"
        return f"{self.local_bytes / 1024:.1f} KiB local: {local}; global: {far}"

    def operand(self, slot: str) -> str:
        """The expression a PE body gets for ``slot``: its local array or its global fovea."""
        return f"fused_{slot}" if slot in self.local else self.operand_global(slot)

    def prelude(self) -> str:
        """The generated source put before ``kernels/softcore/fused.cl`` (made once a plan)."""
        return self._source

    @functools.cached_property
    def words(self) -> np.ndarray:
        """The program's instruction words, uint64, as the interpreter reads them."""
        return np.array(encode(list(self.instructions)), np.uint64)

    @functools.cached_property
    def unit_steps(self) -> tuple[tuple[int, str], ...]:
        """``(index, unit)`` of each instruction a unit runs (control is the soft core's own)."""
        return tuple(
            (index, i.op.unit)
            for index, i in enumerate(self.instructions)
            if i.op.unit != "control"
        )

    @functools.cached_property
    def binary_targets(self) -> tuple[str, ...]:
        """The binary slots the program writes, in the order of their first write."""
        targets = (self.instructions[index].target_slot() for index, _ in self.unit_steps)
        return tuple(dict.fromkeys(slot for slot in targets if slot.startswith("b")))

    @functools.cached_property
    def _source(self) -> str:
        files = sorted({i.op.kernel_file for i in self.instructions if i.op.kernel_file})
        locals_ = [s for s in self.slots if s in self.local]
        cases = {_key(i): self._case(i) for i in self.instructions}
        continued = " \\\n    "
        defines = {
            "FUSED_SCRATCH": " ".join(self.scratch),
            "FUSED_DISPATCH": continued.join(cases.values()),
            "FUSED_SLOT_ARGS": ("," + continued).join(
                f"__global {_TYPE[s[0]]} *restrict {s}" for s in self.slots
            ),
            "FUSED_LOCAL_SLOTS": continued.join(
                f"__local {_TYPE[s[0]]} fused_{s}[{_LENGTH[s[0]]}];" for s in locals_
            ),
            "FUSED_LOAD": continued.join(
                f"FUSED_COPY(fused_{s}, {self.operand_global(s)}, {_LENGTH[s[0]]})"
                for s in locals_
                if s in self.live_in
            ),
            "FUSED_STORE": continued.join(
                f"if (dirty >> {k} & 1u) "
                f"FUSED_COPY({self.operand_global(s)}, fused_{s}, {_LENGTH[s[0]]})"
                for k, s in enumerate(locals_)
                if s in self.written
            ),
        }
        lines = [
            f"/* generated by foveacl.softcore.fused_plan: {self.describe()} */",
            *(f'#include "{name}"' for name in files),
            *(
                f"#define {name}{continued if value else ''}{value}"
                for name, value in defines.items()
            ),
            '#line 1 "softcore/fused.cl"',
        ]
        return "\n".join(lines) + "\n"

    def operand_global(self, slot: str) -> str:
        """The slot's fovea in global memory (its kernel argument)."""
        return f"({slot} + {_BASE[slot[0]]})"

    def _case(self, instruction: Instruction) -> str:
        element = instruction.op
        label = f"case {_key(instruction)}u:"
        if element.unit == "control":
            return f"{label} PE_{element.kernel}({instruction.sources[0]}); break;"
        sources = instruction.source_slots()
        first = self.operand(sources[0])
        second = self.operand(sources[1]) if len(sources) > 1 else first
        target = instruction.target_slot()
        taps = "gray_taps_local" if sources[0] in self.local else "gray_taps"
        done = " writes_status = 1;" if element.drives_status else ""
        if target in self.local:
            locals_ = [s for s in self.slots if s in self.local]
            done += f" dirty |= {1 << locals_.index(target)}u;"
        return (
            f"{label} PE_{element.kernel}({taps}, {first}, {second}, {self.operand(target)}, "
            f"imm, 1, &status);{done} break;"
        )


def _key(instruction: Instruction) -> int:
    """The instruction word's bits 63..39 (unit, opcode, source A, source B, target): what the
    interpreter switches on."""
    return instruction.encode() >> 39


def _usage(program: list[Instruction]) -> tuple[Counter, set[str], set[str]]:
    """Per slot how often the program names it; the slots loaded first; the slots written."""
    uses: Counter = Counter()
    live_in: set[str] = set()
    written: set[str] = set()
    for instruction in program:
        for name in instruction.source_slots():
            uses[name] += 1
            if name not in written:
                live_in.add(name)
        target = instruction.target_slot()
        if target:
            uses[target] += 1
            written.add(target)
            if target.startswith("b"):
                live_in.add(target)
    return uses, live_in, written


def plan_fused(program: list[Instruction], local_memory: int) -> FusedPlan:
    """The fused build of a checked ``program`` for ``local_memory`` bytes per work-group.

    Raises
    ------
    InputValueError
        Even with every slot in global memory the program's scratch memories do not fit.
    """
    uses, live_in, written = _usage(program)
    elements: dict[str, ProcessingElement] = {i.opcode: i.op for i in program}
    scratch = tuple(sorted({e.scratch for e in elements.values() if e.scratch}))
    fixed = INTERPRETER_BYTES + sum(e.scratch_bytes for e in elements.values() if e.scratch)
    budget = local_memory - LOCAL_RESERVE
    if fixed > budget:
        raise InputValueError(
            f"mode fused: the program's PEs need {fixed} bytes of local memory, the device "
            f"allows {max(budget, 0)}; use batched"
        )
    used = fixed
    local = set()
    for slot in sorted(uses, key=lambda s: (SLOT_BYTES[s[0]], -uses[s], s[0], int(s[1:]))):
        if used + SLOT_BYTES[slot[0]] <= budget:
            local.add(slot)
            used += SLOT_BYTES[slot[0]]
    slots = tuple(sorted(uses, key=lambda s: (s[0] != "g", int(s[1:]))))
    return FusedPlan(
        slots, frozenset(local), frozenset(live_in), frozenset(written), used, tuple(program),
        scratch,
    )  # fmt: skip
