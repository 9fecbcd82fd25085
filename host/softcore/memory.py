"""The fovea memory: per fovea context, the gray slots ``g0``.. and the binary slots ``b0``.., as
the FPGA's block RAMs (paper section 6: 4 gray and 16 binary)."""

from __future__ import annotations

from foveacl.errors import InputValueError
from foveacl.machine.cycle_model import FpgaModel
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.device import DeviceContext

Slot = GrayBatch | BinaryBatch


class FoveaMemory:
    """The slots of ``count`` fovea contexts on one device; ``g0`` holds the foveas.

    Parameters
    ----------
    foveas : GrayBatch
        The foveas the DMA loaded; they become slot ``g0``.  Every other slot starts zero.
    device : DeviceContext
        Where the other slots are allocated and cleared (its queue); the caller waits for it
        before any unit uses them.
    model : FpgaModel
        How many slots of each kind.
    max_foveas : int, optional
        Fovea contexts the memory holds at once; default: as many as fit in a quarter of the
        device's global memory.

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
    ) -> None:
        self.device = device
        self.count = foveas.count
        context_bytes = (
            model.gray_slots * GrayBatch.fovea_bytes + model.binary_slots * BinaryBatch.fovea_bytes
        )
        limit = max_foveas or device.device.global_mem_size // 4 // context_bytes
        if self.count > limit:
            raise InputValueError(
                f"foveas: {self.count} fovea contexts of {context_bytes // 1024} KiB do not fit "
                f"the fovea memory, which holds {limit}; run the batch in parts"
            )
        self.gray = [foveas] + [
            GrayBatch.zeros(self.count, device) for _ in range(model.gray_slots - 1)
        ]
        self.binary = [BinaryBatch.zeros(self.count, device) for _ in range(model.binary_slots)]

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
