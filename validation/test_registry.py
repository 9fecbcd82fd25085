"""The op registry: every PE against its reference, a toy PE that runs in every mode from one row
and one kernel file, and the shared dimensions that no kernel writes itself."""

from __future__ import annotations

import re

import numpy as np
import pytest

from foveacl.errors import InputValueError
from foveacl.isa import OPCODES, assemble
from foveacl.machine.dimensions import RING_COS, kernel_defines
from foveacl.ops.reference import fovea_dilate
from foveacl.ops.registry import REGISTRY, ProcessingElement, Registry
from foveacl.profiling.catalogue import OPS, DeviceSamples, matches
from foveacl.profiling.samples import sample_foveas
from foveacl.runtime.kernel_cache import kernel_root
from foveacl.scheduler import MODES, SoftCore

pytestmark = pytest.mark.usefixtures("on_device")  # each device of FOVEACL_TEST_DEVICES


@pytest.fixture(scope="module")
def samples():
    return sample_foveas(6, seed=11)


@pytest.mark.parametrize("spec", OPS, ids=[spec.name for spec in OPS])
def test_every_pe_matches_its_reference(spec, samples, device):
    result = spec.run(DeviceSamples.upload(samples, device)).to_numpy()
    ok, error = matches(result, spec.reference(samples), spec.exact)
    assert ok, f"{spec.name}: largest difference {error}"


def test_the_isa_and_the_catalogue_come_from_the_registry():
    assert OPCODES is REGISTRY
    covered = {spec.name.split("(")[0] for spec in OPS}
    for element in REGISTRY.kernels():
        assert element.api_name.split("(")[0] in covered, element.mnemonic
        assert element.reference is not None, element.mnemonic


TOY_KERNEL = """/*
 * A toy binary PE for the registry test, "and not": out = a & ~b.
 * Pointwise: no border.  Work-group: (1, 1, 1), one fovea.
 */
#include "binary/pointwise.h"

#define PE_binary_and_not(TAPS, A, B, DST, IMM, WITH_STATUS, STATUS) \\
    BIN_POINTWISE_SWEEP(A, B, DST, x & ~y, WITH_STATUS, STATUS)

FCL_PE_KERNEL(binary_and_not, B, B, B)
"""

TOY_PROGRAM = """
gray.threshold g0 -> b0 = 120
gray.threshold g0 -> b1 = 170
binary.and_not b0, b1 -> b2
repeat
binary.dilate b2 -> b3
binary.and_not b3, b1 -> b2 until !change
"""


@pytest.fixture
def toy_registry(tmp_path) -> Registry:
    kernel = tmp_path / "and_not.cl"
    kernel.write_text(TOY_KERNEL)
    toy = ProcessingElement(
        "binary", "and_not", 10, "bb", "b", str(kernel), reference=lambda a, b: a & ~b
    )
    return REGISTRY.with_elements(toy)


def test_a_toy_pe_runs_in_every_mode_from_one_row_and_one_kernel_file(toy_registry, device):
    with pytest.raises(InputValueError, match=r"unknown opcode 'binary\.and_not'"):
        assemble(TOY_PROGRAM)  # the default registry does not have it
    program = assemble(TOY_PROGRAM, registry=toy_registry)
    x = sample_foveas(5, seed=3).gray
    low, high = x > 120, x > 170
    grown = low & ~high
    while True:  # the loop's fixed point: grow inside "low and not high"
        step = np.stack([fovea_dilate(f) for f in grown]) & ~high
        if np.array_equal(step, grown):
            break
        grown = step
    results = {}
    for mode in MODES:
        core = SoftCore(x, device=device, registry=toy_registry)
        report = core.run(program, mode)
        results[mode] = (core.slot("b2").to_numpy(), report.flags["b2"])
        np.testing.assert_array_equal(results[mode][0], grown, err_msg=mode)
    for mode in ("batched", "fused"):
        for flag in ("white", "black", "change"):
            np.testing.assert_array_equal(
                getattr(results[mode][1], flag), getattr(results["step"][1], flag)
            )


def test_a_registry_refuses_a_taken_opcode_or_mnemonic():
    with pytest.raises(InputValueError, match="its mnemonic or opcode is taken"):
        REGISTRY.with_elements(ProcessingElement("binary", "twin", 6, "bb", "b", "x.cl"))
    with pytest.raises(InputValueError, match="its mnemonic or opcode is taken"):
        REGISTRY.with_elements(ProcessingElement("gray", "abs", 40, "g", "g", "x.cl"))
    with pytest.raises(InputValueError, match="does not fit 6 bits"):
        REGISTRY.with_elements(ProcessingElement("gray", "big", 64, "g", "g", "x.cl"))


SHARED_MACROS = {option[2:].split("=")[0] for option in kernel_defines()} | {"FCL_CONTRAST_K"}
"""The macros the host defines for every build (foveacl.machine.dimensions)."""
OLD_NAMES = {"TILE", "CONTRAST_K", "FUSED_GRAY_SLOTS", "FUSED_BINARY_SLOTS", "BAND_ROWS"}
"""Names that once held a copy of a shared dimension: they may only alias the host's macro."""


def _code(path) -> str:
    return re.sub(r"/\*.*?\*/", "", path.read_text(), flags=re.DOTALL)


@pytest.mark.parametrize(
    "path", sorted(p.relative_to(kernel_root()).as_posix() for p in kernel_root().glob("*/*.*"))
)
def test_no_kernel_writes_a_shared_dimension_itself(path):
    if not path.endswith((".cl", ".h")):
        return
    code = _code(kernel_root() / path)
    for name, value in re.findall(r"#define\s+(\w+)[ \t]+([^\n]*)", code):
        assert name not in SHARED_MACROS, f"{path}: defines {name}, which the host passes"
        if name in OLD_NAMES:
            assert re.search(r"\bFCL_\w+", value), f"{path}: {name} is {value}, not the host's"
    assert "0.98078" not in code and "0.70710" not in code, f"{path}: a copy of the ring cosines"
    assert not re.search(r"3,\s*3,\s*3,\s*3,\s*3,\s*3", code), (
        f"{path}: a copy of the contrast mask"
    )
    assert not re.search(r"-2(\.0f)?,\s*0(\.0f)?,\s*2", code), f"{path}: a copy of an edge mask"
    assert str(float(RING_COS[1]))[:7] not in code


def test_kernels_built_without_the_hosts_dimensions_say_so(device):
    import pyopencl as cl

    root = kernel_root()
    source = (root / "binary" / "erode.cl").read_text()
    with pytest.raises(cl.RuntimeError, match="FOVEA_SIZE is not defined"):
        cl.Program(device.context, source).build(options=[f"-I{root}"])
