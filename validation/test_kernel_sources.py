"""Kernel sources: HLS portability profiles under clang, and the suite's coding rules."""

from __future__ import annotations

import re
import subprocess
import uuid
import warnings

import pyopencl as cl
import pytest

from foveacl.isa import load_program
from foveacl.machine.dimensions import CENTRE_SURROUND, contrast_define, kernel_defines
from foveacl.ops.registry import REGISTRY
from foveacl.runtime.kernel_cache import BASE_OPTIONS, INTEL_PROFILE, device_defines, kernel_root
from foveacl.softcore.fused_plan import plan_fused
from validation.conftest import require_tool, skip_unless

ROOT = kernel_root()
HOST_DEFINES = (*kernel_defines(), contrast_define(CENTRE_SURROUND))
"""What the host passes every build (the contrast mask only to contrast.cl, harmless elsewhere)."""
PRELUDES = {"softcore/fused.cl": plan_fused(load_program("paper"), 160 * 1024).prelude()}
"""Source the host generates before a kernel file: the fused interpreter's dispatch, here for the
paper program with local and global slots both."""
KERNELS = sorted(p.relative_to(ROOT).as_posix() for p in ROOT.glob("*/*.cl"))
PROFILES = {
    "default": [],
    "vitis": ["-DFOVEACL_PROFILE_VITIS"],
    "vitis-compiler": ["-D__xilinx__"],
    "intel": ["-DFOVEACL_PROFILE_INTEL"],
    "status-lines": ["-DFOVEACL_FLAGS=1"],
    "library-shuffle": ["-DFOVEACL_LIBRARY_SHUFFLE=1"],
}
FORBIDDEN = {
    "dynamic allocation": re.compile(r"\b(malloc|calloc|free)\s*\("),
    "images or samplers": re.compile(
        r"\b(image[123]d\w*_t|sampler_t|read_image\w*|write_image\w*)"
    ),
    "unbounded loop": re.compile(r"\bwhile\s*\(|\bdo\s*\{"),
}


def clang(*args: str) -> subprocess.CompletedProcess:
    """Run Debian's clang as an OpenCL C 1.2 front end on the kernel sources."""
    return subprocess.run(
        [require_tool("clang"), "-x", "cl", "-cl-std=CL1.2", f"-I{ROOT}", *HOST_DEFINES, *args],
        capture_output=True,
        text=True,
    )


def test_every_unit_has_kernels():
    assert {k.split("/")[0] for k in KERNELS} >= {"gray", "binary"}
    assert (ROOT / "common" / "foveacl.h").is_file()


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("kernel", KERNELS)
def test_kernel_compiles_under_profile(kernel, profile, tmp_path):
    prelude = tmp_path / "prelude.h"
    prelude.write_text(PRELUDES.get(kernel, ""))
    done = clang(
        "-include", str(prelude),
        "-Xclang", "-finclude-default-header", "-fsyntax-only", "-Werror",
        "-Wno-unknown-attributes", "-Wno-unknown-pragmas", *PROFILES[profile], str(ROOT / kernel),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr


def test_hls_profiles_expand_to_their_vendor_attributes():
    erode = str(ROOT / "binary" / "erode.cl")
    vitis = clang("-E", "-DFOVEACL_PROFILE_VITIS", erode)
    assert vitis.returncode == 0, vitis.stderr
    assert "xcl_pipeline_loop" in vitis.stdout
    intel = clang("-E", "-DFOVEACL_PROFILE_INTEL", erode)
    assert intel.returncode == 0 and "#pragma ii 1" in intel.stdout
    plain = clang("-E", erode)
    assert plain.returncode == 0 and "xcl_" not in plain.stdout and "#pragma ii" not in plain.stdout


PE_FILES = {element.kernel_file for element in REGISTRY.kernels()}
"""The processing elements' kernel files: built in either work-item shape (foveacl.h)."""


@pytest.mark.parametrize("kernel", KERNELS)
def test_kernel_file_states_work_group_size_and_border(kernel):
    text = (ROOT / kernel).read_text()
    header = text.split("*/", 1)[0]
    assert "Work-group: (1, 1, 1)" in header, f"{kernel}: header must state its work-group size"
    if kernel in PE_FILES:  # and the NDRange shape it builds in with -DFOVEACL_WORK_ITEMS=W
        assert "-DFOVEACL_WORK_ITEMS=W: Work-group: (W, 1, 1)" in header, kernel
    assert re.search(r"Border|border", header), f"{kernel}: header must state its border rule"
    # the common header, directly or through a window header or the PE files it builds on
    assert re.search(r'#include "(common/foveacl\.h|(gray|binary|preproc)/\w+\.(h|cl))"', text)


@pytest.mark.parametrize("kernel", KERNELS)
def test_every_kernel_requires_one_work_item_per_work_group(kernel, device):
    """Asked of the built program: each kernel's compile-time work-group size is (1, 1, 1)."""
    defines = HOST_DEFINES[-1:] if kernel.endswith("contrast.cl") else ()
    program = device.kernels.program(kernel, defines, PRELUDES.get(kernel, ""))
    names = program.get_info(cl.program_info.KERNEL_NAMES).split(";")
    assert names and all(names)
    for name in names:
        size = cl.Kernel(program, name).get_work_group_info(
            cl.kernel_work_group_info.COMPILE_WORK_GROUP_SIZE, device.device
        )
        assert tuple(size) == (1, 1, 1), f"{kernel}:{name} has reqd_work_group_size {size}"


@pytest.mark.parametrize("path", sorted(p.relative_to(ROOT).as_posix() for p in ROOT.glob("*/*")))
def test_no_forbidden_constructs(path):
    code = re.sub(r"/\*.*?\*/", "", (ROOT / path).read_text(), flags=re.DOTALL)
    for what, pattern in FORBIDDEN.items():
        assert not pattern.search(code), f"{path}: {what}"


def intel_fpga_build_log(device, source: str, options: tuple[str, ...] = ()) -> str:
    """Build ``source`` on ``device`` with the Intel FPGA profile; its build log.  The source is
    made unique: a build that pyopencl's binary cache returns has no front-end log to read."""
    program = cl.Program(device.context, f"/* build {uuid.uuid4()} */\n{source}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cl.CompilerWarning)
        program.build(options=[*BASE_OPTIONS, INTEL_PROFILE, *options, f"-I{ROOT}"])
    return program.get_build_info(device.device, cl.program_build_info.LOG)


def require_intel_fpga(device) -> None:
    skip_unless(
        INTEL_PROFILE in device_defines(device.device),
        f"{device.name} is no Intel FPGA platform; FOVEACL_TEST_DEVICES=fpga checks the Intel "
        "profile on the FPGA emulator of foveacl[intel]",
    )


@pytest.mark.parametrize("variant", [(), ("-DFOVEACL_FLAGS=1", "-DFOVEACL_FOVEA_LIST=1")])
def test_the_intel_fpga_profile_builds_without_a_warning(device, variant):
    """What clang cannot check: Intel's FPGA front end knows its loop pragmas and attributes, warns
    of an unknown one and rejects one on the wrong statement; every kernel builds clean."""
    require_intel_fpga(device)
    for kernel in KERNELS:
        source = PRELUDES.get(kernel, "") + (ROOT / kernel).read_text()
        defines = HOST_DEFINES[-1:] if kernel.endswith("contrast.cl") else ()
        log = intel_fpga_build_log(device, source, (*defines, *variant))
        warned = [line for line in log.splitlines() if re.search(r"\b(warning|error)\b", line)]
        assert not warned, f"{kernel}: {warned}"


def test_the_intel_fpga_front_end_catches_misplaced_hls_directives(device):
    """Negative controls: the checks above do see a wrong attribute and a misplaced pragma."""
    require_intel_fpga(device)
    unknown = (
        "__kernel void k(__global int *a) { FCL_VITIS_LOOP for (int i = 0; i < 8; ++i) a[i] = i; }"
    )
    log = intel_fpga_build_log(
        device, "#define FCL_VITIS_LOOP __attribute__((xcl_pipeline_loop(1)))\n" + unknown
    )
    assert "warning: unknown attribute 'xcl_pipeline_loop' ignored" in log
    misplaced = (
        '#include "common/foveacl.h"\n__kernel void k(__global int *a) { FCL_PIPELINE a[0] = 1; }'
    )
    with pytest.raises(cl.RuntimeError, match="'ii' attribute only applies to"):
        intel_fpga_build_log(device, misplaced)
