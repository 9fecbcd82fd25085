"""Kernel sources: HLS portability profiles under clang, and the suite's coding rules."""

from __future__ import annotations

import re
import subprocess

import pyopencl as cl
import pytest

from host.kernel_cache import kernel_root
from validation.conftest import require_tool

ROOT = kernel_root()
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


def test_every_unit_has_kernels():
    assert {k.split("/")[0] for k in KERNELS} >= {"gray", "binary"}
    assert (ROOT / "common" / "foveacl.h").is_file()


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("kernel", KERNELS)
def test_kernel_compiles_under_profile(kernel, profile):
    clang = require_tool("clang")
    done = subprocess.run(
        [
            clang,
            "-x",
            "cl",
            "-cl-std=CL1.2",
            "-Xclang",
            "-finclude-default-header",
            "-fsyntax-only",
            "-Werror",
            "-Wno-unknown-attributes",
            "-Wno-unknown-pragmas",
            f"-I{ROOT}",
            *PROFILES[profile],
            str(ROOT / kernel),
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr


def test_vitis_profile_expands_to_vitis_attributes():
    clang = require_tool("clang")
    done = subprocess.run(
        [
            clang,
            "-x",
            "cl",
            "-cl-std=CL1.2",
            "-E",
            "-DFOVEACL_PROFILE_VITIS",
            f"-I{ROOT}",
            str(ROOT / "binary" / "erode.cl"),
        ],
        capture_output=True,
        text=True,
    )
    assert "xcl_pipeline_loop" in done.stdout and "xcl_array_partition" not in done.stderr
    plain = subprocess.run(
        [clang, "-x", "cl", "-cl-std=CL1.2", "-E", f"-I{ROOT}", str(ROOT / "binary" / "erode.cl")],
        capture_output=True,
        text=True,
    )
    assert "xcl_" not in plain.stdout


@pytest.mark.parametrize("kernel", KERNELS)
def test_kernel_file_states_work_group_size_and_border(kernel):
    text = (ROOT / kernel).read_text()
    header = text.split("*/", 1)[0]
    assert "Work-group: (1, 1, 1)" in header, f"{kernel}: header must state its work-group size"
    assert re.search(r"Border|border", header), f"{kernel}: header must state its border rule"
    assert re.search(r'#include "(common/foveacl\.h|gray/window3x3\.h|binary/window3x3\.h)"', text)


@pytest.mark.parametrize("kernel", KERNELS)
def test_every_kernel_requires_one_work_item_per_work_group(kernel, device):
    """Asked of the built program: each kernel's compile-time work-group size is (1, 1, 1)."""
    program = device.kernels.program(kernel)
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
