"""The fovea memory: per fovea context, the gray slots ``g0``.. and the binary slots ``b0``.., as
the FPGA's block RAMs (paper section 6: 4 gray and 16 binary).

The memory is allocated once for a capacity of fovea contexts and kept from one batch of foveas
to the next (:meth:`FoveaMemory.load`), as the BRAMs are: a frame's foveas are loaded into ``g0``
and the slots are views of the first ``count`` contexts.  What a run may read of an earlier run's
slots is cleared before it (:meth:`FoveaMemory.prepare`), so every run sees the slots of a fresh
memory: zero, but for ``g0``.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence

from foveacl.errors import InputValueError
from foveacl.isa import Instruction
from foveacl.machine.cycle_model import FpgaModel
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.device import DeviceContext

Slot = GrayBatch | BinaryBatch


class FoveaMemory:
    """The slots of up to ``capacity`` fovea contexts on one device; ``g0`` holds the foveas.

    Parameters
    ----------
    foveas : GrayBatch
        The foveas the DMA loaded; they become slot ``g0``.  Every other slot starts zero.
    device : DeviceContext
        Where the other slots are allocated and cleared (its queue); the caller waits for it
        before any other unit uses them.
    model : FpgaModel
        How many slots of each kind.
    max_foveas : int, optional
        Fovea contexts the memory holds at once; default: as many as fit in a quarter of the
        device's global memory.
    capacity : int, optional
        Fovea contexts to allocate the slots for, at least ``foveas.count`` (later loads of up to
        as many reuse them); default: ``foveas.count``.

    Raises
    ------
    InputValueError
        More foveas than the memory holds.
    """

    def __init__(
        self,
        foveas: GrayBatch,
        device: DeviceContext,
        model: FpgaModel,
        max_foveas: int | None = None,
        capacity: int | None = None,
    ) -> None:
        self.device = device
        self.model = model
        context_bytes = (
            model.gray_slots * GrayBatch.fovea_bytes + model.binary_slots * BinaryBatch.fovea_bytes
        )
        self.limit = max_foveas or device.device.global_mem_size // 4 // context_bytes
        self._context_bytes = context_bytes
        self._check(foveas.count)
        self.capacity = 0
        self._blocks: list = []
        self._dirty: dict[str, int] = {}
        """Slots runs wrote since they were last cleared, and how many contexts."""
        self._usage: dict[Hashable, tuple[set[str], set[str]]] = {}
        """Per program: the gray slots it overwrites whole, the slots it writes."""
        self.load(foveas, capacity)

    def _check(self, count: int) -> None:
        if count > self.limit:
            raise InputValueError(
                f"foveas: {count} fovea contexts of {self._context_bytes // 1024} KiB do not fit "
                f"the fovea memory, which holds {self.limit}; run the batch in parts"
            )

    def load(self, foveas: GrayBatch, capacity: int | None = None) -> None:
        """Make ``foveas`` slot ``g0`` and the other slots views of their first contexts.

        Slots are allocated (cleared) again only when ``foveas`` holds more contexts than the
        memory has room for; ``capacity`` then sets the new room (default: ``foveas.count``).

        Raises
        ------
        InputValueError
            More foveas than the memory holds.
        """
        count = foveas.count
        self._check(count)
        if count > self.capacity:
            self._allocate(max(count, min(capacity or count, self.limit)))
        self.count = count
        self._loaded = True
        gray_blocks, binary_blocks = self._blocks
        self.gray = [foveas] + [GrayBatch(self.device, b, count) for b in gray_blocks]
        self.binary = [BinaryBatch(self.device, b, count) for b in binary_blocks]

    def _allocate(self, capacity: int) -> None:
        """Cleared slots for ``capacity`` contexts (the old ones go back to the pool)."""
        model, device = self.model, self.device
        self._blocks = [
            [GrayBatch.zeros(capacity, device).buffer for _ in range(model.gray_slots - 1)],
            [BinaryBatch.zeros(capacity, device).buffer for _ in range(model.binary_slots)],
        ]
        self.capacity = capacity
        self._dirty = {}

    def prepare(self, key: Hashable, program: Sequence[Instruction]) -> None:
        """Before a run of ``program`` (``key`` names it, for what is worked out once a
        program): after a :meth:`load`, clear on the memory's queue what the run could see of
        the runs before, then note the slots it writes.

        What is cleared: every slot an earlier run wrote (``g0`` aside), but for a gray slot that
        ``program`` overwrites whole (its first use the target of an instruction before any
        control instruction, so every fovea's context is written before it is read); binary
        slots are cleared once written, whatever the program, as their change flags compare with
        the content.  Runs without a load in between see the slots as the last run left them.
        """
        overwritten, targets = self._usage.get(key) or self._usage.setdefault(
            key, (_overwritten(program), {i.target_slot() for i in program} - {None, "", "g0"})
        )
        if self._loaded:
            for name in sorted(set(self._dirty) - overwritten):
                slot = self.slot(name)
                self.device.clear(slot.buffer, self._dirty.pop(name) * slot.fovea_bytes)
            self._loaded = False
        for name in targets:
            self._dirty[name] = max(self._dirty.get(name, 0), self.count)

    def slot(self, name: str) -> Slot:
        """The batch behind a slot name such as ``"g0"`` or ``"b15"``.

        Raises
        ------
        InputValueError
            No such slot; the message lists the slots there are.
        """
        slots = {"g": self.gray, "b": self.binary}.get(name[:1])
        index = name[1:]
        if slots is None or not index.isdigit() or int(index) >= len(slots):
            raise InputValueError(
                f"slot {name!r} does not exist: gray slots are g0..g{len(self.gray) - 1}, "
                f"binary slots b0..b{len(self.binary) - 1}"
            )
        return slots[int(index)]


def _overwritten(program: Sequence[Instruction]) -> set[str]:
    """The gray slots ``program`` writes for every fovea before it reads them."""
    seen: set[str] = set()
    whole: set[str] = set()
    for instruction in program:
        if instruction.op.unit == "control":  # from here on, some foveas may be skipped
            break
        seen.update(instruction.source_slots())
        target = instruction.target_slot()
        if target and target.startswith("g") and target not in seen:
            whole.add(target)
        seen.add(target)
    return whole
