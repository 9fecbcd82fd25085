"""The ops table of ``foveacl ops`` and ``make demo``: every op checked and timed on sample foveas.

For each op of :data:`foveacl.profiling.catalogue.OPS`: does it match its OpenCV reference, how
long does one fovea-op take on the device (device-resident batch, queued launches), how long does
one OpenCV call on one fovea take on this machine, and what does the paper's FPGA take (cycle
model).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass

from foveacl.machine.cycle_model import FpgaModel
from foveacl.profiling.catalogue import OPS, DeviceSamples, OpSpec, matches
from foveacl.profiling.samples import sample_foveas
from foveacl.profiling.timing import call_seconds, queued_seconds
from foveacl.runtime.device import DeviceContext, default_device


@dataclass(frozen=True)
class OpRow:
    """One measured row of the ops table (times in nanoseconds)."""

    op: str
    unit: str
    matches_reference: bool
    max_abs_error: float
    ns_per_fovea_op: float
    reference_ns_per_call: float
    fpga_ns_per_op: float

    @property
    def speedup_vs_fpga(self) -> float:
        return self.fpga_ns_per_op / self.ns_per_fovea_op


def measure_ops(
    device: DeviceContext | None = None,
    count: int = 256,
    seed: int = 0,
    model: FpgaModel | None = None,
    ops: list[OpSpec] | None = None,
    min_seconds: float = 0.05,
) -> list[OpRow]:
    """Check and time every op on ``count`` sample foveas.

    Parameters
    ----------
    device : DeviceContext, optional
        Default: :func:`foveacl.default_device`.
    count : int
        Batch size (foveas per launch).
    seed : int
        Seed of :func:`foveacl.profiling.samples.sample_foveas`.
    model : FpgaModel, optional
        The FPGA to compare with; default: the paper's.
    ops : list of OpSpec, optional
        Default: every op of the catalogue.
    min_seconds : float
        Shortest timed run; longer gives steadier numbers.
    """
    device = device or default_device()
    model = model or FpgaModel()
    specs = ops or OPS
    samples = sample_foveas(count, seed)
    # the references first, while the OpenCL runtime's worker threads are still idle
    references = {spec.name: spec.reference(samples) for spec in specs}
    reference_seconds = {
        spec.name: call_seconds(spec.reference_call(samples), min_seconds) for spec in specs
    }
    on_device = DeviceSamples.upload(samples, device)
    rows = []
    for spec in specs:
        ok, error = matches(spec.run(on_device).to_numpy(), references[spec.name], spec.exact)
        seconds = queued_seconds(lambda spec=spec: spec.run(on_device), device, min_seconds)
        rows.append(
            OpRow(
                op=spec.name,
                unit=spec.unit,
                matches_reference=ok,
                max_abs_error=error,
                ns_per_fovea_op=seconds / count * 1e9,
                reference_ns_per_call=reference_seconds[spec.name] * 1e9,
                fpga_ns_per_op=spec.fpga_seconds(model, samples) * 1e9,
            )
        )
    return rows


def format_table(rows: list[OpRow], device_name: str, count: int) -> str:
    """The rows as an aligned text table with a heading naming the device and batch size."""
    header = (
        f"{'op':<29}{'matches OpenCV':>15}{'max |err|':>11}{'ns/fovea-op':>13}"
        f"{'OpenCV ns/call':>16}{'FPGA ns/op':>12}{'vs FPGA':>9}"
    )
    lines = [
        f"foveacl ops on {device_name}, batch of {count} sample foveas "
        "(device-resident, queued launches)",
        header,
        "-" * len(header),
    ]
    for row in rows:
        lines.append(
            f"{row.op:<29}{'yes' if row.matches_reference else 'NO':>15}"
            f"{row.max_abs_error:>11.2g}{row.ns_per_fovea_op:>13,.0f}"
            f"{row.reference_ns_per_call:>16,.0f}{row.fpga_ns_per_op:>12,.0f}"
            f"{row.speedup_vs_fpga:>8.1f}x"
        )
    lines.append(
        "max |err|: largest absolute difference (binary: differing pixels); "
        "vs FPGA: FPGA time / ours"
    )
    return "\n".join(lines)


def rows_as_json(rows: list[OpRow], device_name: str, count: int) -> str:
    """The rows as a JSON document."""
    return json.dumps(
        {"device": device_name, "batch": count, "ops": [asdict(row) for row in rows]}, indent=2
    )
