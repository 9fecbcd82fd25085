"""The op registry: every processing element of the fovea processors, one row each.

A row names the PE as the soft core's instruction set does (unit, opcode, slot kinds of its
sources and target, what its immediate means and how that is checked), the kernel file that
implements it (its kernel function is the mnemonic with ``_`` for ``.``, its body the macro
``PE_<kernel>``, see ``kernels/common/foveacl.h``), its OpenCV / NumPy reference on one fovea and
how the FPGA model costs it.  Everything else derives from the rows:

- the instruction set (:mod:`foveacl.isa`: mnemonics, opcodes, assembly checks);
- the launches of the step and batched modes (:func:`foveacl.ops.execute.execute`);
- the fused interpreter's dispatch (:mod:`foveacl.softcore.fused` generates it);
- the Python op API's wrappers (:mod:`foveacl.ops.gray`, :mod:`foveacl.ops.binary`);
- the op table and the validation references (:mod:`foveacl.profiling.catalogue`).

Adding a PE is one row here and one kernel file.  :meth:`Registry.with_elements` makes a registry
with more rows (a toy op in a test, a PE of your own) without touching the default one.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass

import numpy as np

from foveacl.errors import InputTypeError, InputValueError
from foveacl.machine.dimensions import EDGE_ORIENTATIONS, FOVEA
from foveacl.ops import reference
from foveacl.runtime.checks import finite_scalar

UNITS = ("gray", "binary", "control")
"""The units an instruction word can name, by their 4-bit unit field."""

FLOAT32_MAX = float(np.finfo(np.float32).max)

STABLE_DIFFUSION_RATE = 0.25
"""The largest rate at which the explicit diffusion step ``x + rate * L(x)`` (L the 4-neighbour
Laplacian) is stable: above it, and below 0, every step amplifies the highest frequencies."""


def float32_value(name: str, value: object) -> float:
    """Check an immediate that is any finite float32: it must be a real number within float32."""
    as_float = finite_scalar(name, value)
    if abs(as_float) > FLOAT32_MAX:
        raise InputValueError(
            f"{name}: {as_float:g} does not fit an IEEE single (|value| <= {FLOAT32_MAX:.4g})"
        )
    return float(np.float32(as_float))


def stable_rate(name: str, value: object) -> float:
    """Check a diffusion rate: a float32 in 0 .. :data:`STABLE_DIFFUSION_RATE`."""
    rate = float32_value(name, value)
    if not 0 <= rate <= STABLE_DIFFUSION_RATE:
        raise InputValueError(
            f"{name}: {rate:g} is outside 0..{STABLE_DIFFUSION_RATE}, where explicit diffusion "
            "with the 4-neighbour Laplacian is stable (the op API's "
            "gray.diffusion(..., unstable=True) runs it anyway)"
        )
    return rate


def orientation_value(name: str, value: object) -> float:
    """Check an edge orientation: one of :data:`~foveacl.machine.dimensions.EDGE_ORIENTATIONS`."""
    as_float = finite_scalar(name, value)
    if as_float not in EDGE_ORIENTATIONS:
        raise InputValueError(
            f"{name}: expected one of {EDGE_ORIENTATIONS} (degrees), got {value!r}"
        )
    return as_float


@dataclass(frozen=True)
class Immediate:
    """What a PE's 32-bit immediate means.

    Attributes
    ----------
    name : str
        Its meaning, as the assembler's messages name it (``= level``).
    check : callable
        ``check(name, value)`` returns the value as the kernel gets it (a float) or raises
        :class:`~foveacl.errors.InputValueError` / :class:`~foveacl.errors.InputTypeError`.
    """

    name: str
    check: Callable[[str, object], float] = float32_value


@dataclass(frozen=True)
class ProcessingElement:
    """One processing element: one opcode of one unit.

    Attributes
    ----------
    unit : str
        One of :data:`UNITS`.
    name : str
        Its name within the unit; the mnemonic is ``unit.name``.
    code : int
        Its 6-bit opcode.
    sources : str
        The slot kind of each source, ``"g"`` or ``"b"`` (e.g. ``"gg"``).
    target : str
        The slot kind of the target, ``""`` for a control instruction.
    kernel_file : str
        The kernel file, relative to the kernel root (or an absolute path); ``""`` for a control
        instruction, which the soft core executes itself.
    immediate : Immediate or None
        What its immediate means; None when it takes none.
    reference : callable or None
        The result on one fovea: ``reference(*sources)`` or ``reference(*sources, immediate)``,
        2-D arrays (float32 gray, bool binary).
    exact : bool
        The kernel equals the reference bit for bit on any input; otherwise on integer-valued
        input, and within :data:`foveacl.profiling.catalogue.FLOAT_TOLERANCE` on random floats.
    iterative : bool
        The PE iterates to a fixed point on the device (reconstruction): the FPGA spends as many
        binary ops as it takes passes.
    scratch : str
        The kernel file's macro that declares the ``__local`` memories its body uses (the fused
        interpreter declares them too), ``""`` for none.
    scratch_bytes : int
        The bytes of local memory those declarations take (the fused build's budget counts them).
    api : str
        How the op API calls it, where not ``mnemonic`` (``binary.erode(cross)`` for
        ``binary.erode_cross``): the name of its row in the op table.
    """

    unit: str
    name: str
    code: int
    sources: str
    target: str
    kernel_file: str = ""
    immediate: Immediate | None = None
    reference: Callable[..., np.ndarray] | None = None
    exact: bool = True
    iterative: bool = False
    scratch: str = ""
    scratch_bytes: int = 0
    api: str = ""

    @functools.cached_property
    def mnemonic(self) -> str:
        """``unit.name``, as programs write it."""
        return f"{self.unit}.{self.name}"

    @property
    def api_name(self) -> str:
        """How the op API calls the PE (its op-table name)."""
        return self.api or self.mnemonic

    @functools.cached_property
    def kernel(self) -> str:
        """The kernel function: the mnemonic with ``_`` for ``.``."""
        return self.mnemonic.replace(".", "_")

    @property
    def unit_index(self) -> int:
        """The unit field of the instruction word."""
        return UNITS.index(self.unit)

    @property
    def drives_status(self) -> bool:
        """A binary target: the PE computes the white, black and change flags."""
        return self.target == "b"

    def check_immediate(self, value: object, name: str | None = None) -> float:
        """The immediate as the kernel gets it, checked; 0.0 for a PE that takes none.

        Raises
        ------
        InputValueError, InputTypeError
            A value this PE does not accept; the message names ``name`` (default: the
            immediate's meaning).
        """
        if self.immediate is None:
            return 0.0
        return self.immediate.check(name or self.immediate.name, value)


class Registry(Mapping[str, ProcessingElement]):
    """Processing elements by mnemonic, checked for unique mnemonics and opcodes.

    Parameters
    ----------
    elements : iterable of ProcessingElement

    Raises
    ------
    InputValueError
        Two rows with one mnemonic or one (unit, opcode), an unknown unit, an opcode that does
        not fit 6 bits, or slot kinds other than ``g`` and ``b``.
    """

    def __init__(self, elements: Iterable[ProcessingElement]) -> None:
        self._rows: dict[str, ProcessingElement] = {}
        self._by_code: dict[tuple[int, int], ProcessingElement] = {}
        for element in elements:
            self._add(element)

    def _add(self, element: ProcessingElement) -> None:
        if not isinstance(element, ProcessingElement):
            raise InputTypeError(f"registry: expected ProcessingElement rows, got {element!r}")
        where = f"registry row {element.mnemonic}"
        if element.unit not in UNITS:
            raise InputValueError(f"{where}: unit must be one of {', '.join(UNITS)}")
        if not 0 <= element.code < 64:
            raise InputValueError(f"{where}: opcode {element.code} does not fit 6 bits")
        if not element.sources or set(element.sources + element.target) - {"g", "b"}:
            raise InputValueError(f"{where}: slot kinds are 'g' and 'b', one or two sources")
        key = (element.unit_index, element.code)
        if element.mnemonic in self._rows or key in self._by_code:
            raise InputValueError(f"{where}: its mnemonic or opcode is taken")
        self._rows[element.mnemonic] = element
        self._by_code[key] = element

    def __getitem__(self, mnemonic: str) -> ProcessingElement:
        return self._rows[mnemonic]

    def __iter__(self) -> Iterator[str]:
        return iter(self._rows)

    def __len__(self) -> int:
        return len(self._rows)

    def __eq__(self, other: object) -> bool:  # a registry is itself: instructions refer to it
        return self is other

    def __hash__(self) -> int:
        return id(self)

    def by_code(self, unit: int, code: int) -> ProcessingElement | None:
        """The row of an instruction word's unit and opcode fields, or None."""
        return self._by_code.get((unit, code))

    def kernels(self) -> list[ProcessingElement]:
        """The rows a fovea processor executes (every row but the control instructions)."""
        return [element for element in self.values() if element.kernel_file]

    def with_elements(self, *elements: ProcessingElement) -> Registry:
        """A new registry: these rows and ``elements``."""
        return Registry([*self.values(), *elements])


def _gray(
    name: str, code: int, sources: str, target: str, kernel_file: str, **row
) -> ProcessingElement:
    return ProcessingElement("gray", name, code, sources, target, f"gray/{kernel_file}", **row)


def _binary(name: str, code: int, sources: str, kernel_file: str, **row) -> ProcessingElement:
    return ProcessingElement("binary", name, code, sources, "b", f"binary/{kernel_file}", **row)


REGISTRY = Registry(
    [
        _gray("local_average", 0, "g", "g", "local_average.cl",
              reference=reference.fovea_local_average, exact=False),
        _gray("diffusion", 1, "g", "g", "diffusion.cl", immediate=Immediate("rate", stable_rate),
              reference=reference.fovea_diffusion, exact=False),
        _gray("edge", 2, "g", "g", "edge.cl", immediate=Immediate("orientation", orientation_value),
              reference=reference.fovea_edge, exact=False),
        _gray("threshold", 3, "g", "b", "threshold.cl", immediate=Immediate("level"),
              reference=reference.fovea_threshold),
        _gray("threshold_map", 4, "gg", "b", "threshold.cl", reference=reference.fovea_threshold,
              api="gray.threshold(map)"),
        _gray("add", 5, "gg", "g", "arithmetic.cl", reference=reference.fovea_add),
        _gray("sub", 6, "gg", "g", "arithmetic.cl", reference=reference.fovea_sub),
        _gray("mul", 7, "gg", "g", "arithmetic.cl", reference=reference.fovea_mul),
        _gray("abs", 8, "g", "g", "arithmetic.cl", reference=reference.fovea_abs),
        _gray("add_imm", 9, "g", "g", "arithmetic.cl", immediate=Immediate("value"),
              reference=reference.fovea_add_imm, api="gray.add(scalar)"),
        _gray("mul_imm", 10, "g", "g", "arithmetic.cl", immediate=Immediate("value"),
              reference=reference.fovea_mul_imm, api="gray.mul(scalar)"),
        _gray("sub_imm", 11, "g", "g", "arithmetic.cl", immediate=Immediate("value"),
              reference=reference.fovea_sub_imm, api="gray.sub(scalar)"),
        _binary("erode", 0, "b", "erode.cl", reference=reference.fovea_erode),
        _binary("erode_cross", 1, "b", "erode.cl", reference=reference.fovea_erode_cross,
                api="binary.erode(cross)"),
        _binary("dilate", 2, "b", "dilate.cl", reference=reference.fovea_dilate),
        _binary("dilate_cross", 3, "b", "dilate.cl", reference=reference.fovea_dilate_cross,
                api="binary.dilate(cross)"),
        _binary("remove_single_pixels", 4, "b", "remove_single_pixels.cl",
                reference=reference.fovea_remove_single_pixels),
        _binary("reconstruct", 5, "bb", "reconstruct.cl", reference=reference.fovea_reconstruct,
                iterative=True, scratch="BIN_RECONSTRUCT_SCRATCH",
                scratch_bytes=2 * FOVEA * FOVEA // 8),
        _binary("and", 6, "bb", "logic.cl", reference=reference.fovea_and, api="binary.logic_and"),
        _binary("or", 7, "bb", "logic.cl", reference=reference.fovea_or, api="binary.logic_or"),
        _binary("xor", 8, "bb", "logic.cl", reference=reference.fovea_xor, api="binary.logic_xor"),
        _binary("not", 9, "b", "logic.cl", reference=reference.fovea_not, api="binary.logic_not"),
        ProcessingElement("control", "skip_black", 0, "b", ""),
    ]
)  # fmt: skip
"""The processing elements of the paper's FPGA (sections 5.3 and 5.4), and the soft core's one
control instruction."""
