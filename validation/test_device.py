"""The device layer: choosing devices, reuse, listing, and the errors for missing platforms."""

from __future__ import annotations

import os
import subprocess
import sys

import pyopencl as cl
import pytest

import foveacl.runtime.device
import foveacl.runtime.icd
import foveacl.runtime.selection
from foveacl import (
    KernelBuildError,
    NoOpenCLPlatformError,
    default_device,
    list_devices,
    open_device,
)
from foveacl.runtime.host_cpu import INTEL_CPU_TARGET, builds_kernels, intel_cpu_target
from foveacl.runtime.icd import register_runtimes, runtime_libraries, vendors_folder
from foveacl.runtime.kernel_cache import INTEL_PROFILE, device_defines


def test_default_device_is_pocl_cpu_and_is_reused(monkeypatch):
    monkeypatch.delenv("PYOPENCL_CTX", raising=False)
    first = default_device()
    assert "portable computing language" in first.device.platform.name.lower()
    assert first.device.type & cl.device_type.CPU
    assert default_device() is first and open_device() is first


def test_specs_by_index_and_by_name(monkeypatch):
    monkeypatch.delenv("PYOPENCL_CTX", raising=False)
    pocl = default_device()
    assert open_device("0:0").device == cl.get_platforms()[0].get_devices()[0]
    assert open_device("portable").device.platform == pocl.device.platform
    index = cl.get_platforms().index(pocl.device.platform)  # 0 unless other runtimes load first
    assert open_device(pocl.device.name.split()[0]).device == open_device(f"{index}:0").device
    assert open_device("pocl") is pocl


def test_environment_variable_is_honoured(monkeypatch):
    monkeypatch.setenv("PYOPENCL_CTX", "no-such-device-anywhere")
    with pytest.raises(NoOpenCLPlatformError, match=r"no-such-device-anywhere.*available: 0:"):
        open_device()


def test_unknown_spec_lists_what_there_is():
    with pytest.raises(NoOpenCLPlatformError, match=r"no OpenCL platform matches '7'"):
        open_device("7:0")


def test_no_platform_says_how_to_install_pocl(monkeypatch):
    def no_platform():
        raise cl.LogicError("clGetPlatformIDs failed: PLATFORM_NOT_FOUND_KHR")

    monkeypatch.setattr(foveacl.runtime.device.cl, "get_platforms", no_platform)
    with pytest.raises(NoOpenCLPlatformError, match=r"pip install pocl-binary-distribution"):
        open_device("0:0")
    monkeypatch.setattr(foveacl.runtime.device.cl, "get_platforms", lambda: [])
    with pytest.raises(NoOpenCLPlatformError, match=r"no OpenCL platform found"):
        list_devices()


def test_no_platform_from_the_command_line():
    """A real process whose OpenCL loader finds nothing: a message and exit 2, not a traceback."""
    script = (
        "import sys, pyopencl\n"
        "def none(): raise pyopencl.LogicError('clGetPlatformIDs failed: PLATFORM_NOT_FOUND_KHR')\n"
        "pyopencl.get_platforms = none\n"
        "from foveacl.cli import main\n"
        "sys.exit(main(['devices']))\n"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    assert "no OpenCL platform found" in done.stderr and "pocl-binary-distribution" in done.stderr
    assert "Traceback" not in done.stderr


def test_list_devices_describes_the_default():
    infos = list_devices()
    pocl = [d for d in infos if "Portable" in d.platform]
    assert pocl and pocl[0].local_memory_bytes > 0 and pocl[0].compute_units >= 1
    assert pocl[0].opencl_version.startswith("OpenCL")


def test_programs_are_built_once_per_device(device):
    first = device.kernels.program("binary/erode.cl")
    assert device.kernels.program("binary/erode.cl") is first
    assert device.kernels.kernel("binary/erode.cl", "binary_erode") is device.kernels.kernel(
        "binary/erode.cl", "binary_erode"
    )


def test_build_failure_carries_file_name_and_log(device, tmp_path, monkeypatch):
    (tmp_path / "common").mkdir()
    (tmp_path / "common" / "foveacl.h").write_text("")
    (tmp_path / "broken.cl").write_text("__kernel void k(__global int *a) { a[0] = b; }\n")
    monkeypatch.setattr("foveacl.runtime.kernel_cache.kernel_root", lambda: tmp_path)
    cache = type(device.kernels)(device.context)
    with pytest.raises(KernelBuildError) as raised:
        cache.program("broken.cl")
    assert raised.value.kernel_file == "broken.cl"
    assert "broken.cl" in str(raised.value) and "b" in raised.value.log
    assert "undeclared" in raised.value.log.lower() or "error" in raised.value.log.lower()


def test_optional_runtimes_join_the_icds_the_loader_had(tmp_path, monkeypatch):
    """A folder of .icd files: what OCL_ICD_VENDORS named before, and foveacl[intel]'s libraries."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    (tmp_path / "lib").mkdir()
    for name in ("libintelocl.so", "libintelocl_emu.so"):
        (tmp_path / "lib" / name).write_bytes(b"")
    libraries = runtime_libraries(tmp_path)
    assert set(libraries) == {"intel-cpu", "intel-fpga-emulator"}
    theirs = tmp_path / "vendors"
    theirs.mkdir()
    (theirs / "nvidia.icd").write_text("libnvidia-opencl.so.1\n")
    folder = vendors_folder(libraries, str(theirs))
    icds = {p.name: p.read_text().strip() for p in folder.glob("*.icd")}
    assert icds == {
        "nvidia.icd": "libnvidia-opencl.so.1",
        "foveacl-intel-cpu.icd": str(tmp_path / "lib" / "libintelocl.so"),
        "foveacl-intel-fpga-emulator.icd": str(tmp_path / "lib" / "libintelocl_emu.so"),
    }
    assert vendors_folder(libraries, str(folder)) == folder  # a child process: the same folder
    assert folder.parent.parent == tmp_path / "cache" / "foveacl"


def _cpuinfo(vendor: str, flags: str) -> str:
    """/proc/cpuinfo's text for two processors, the first of ``vendor`` with ``flags``."""
    first = f"processor\t: 0\nvendor_id\t: {vendor}\nflags\t\t: {flags}\n"
    return first + "\nprocessor\t: 1\nvendor_id\t: GenuineIntel\nflags\t\t: avx512f\n"


@pytest.mark.parametrize(
    "vendor, flags, target",
    [
        ("AuthenticAMD", "fpu avx avx2 fma avx512f avx512dq avx512cd avx512bw avx512vl", "skx"),
        ("AuthenticAMD", "fpu avx avx2 fma avx512f", None),  # AVX-512 without VL
        ("AuthenticAMD", "fpu avx avx2 fma", None),  # the runtime's own choice builds there
        ("GenuineIntel", "fpu avx avx2 fma avx512f avx512dq avx512cd avx512bw avx512vl", None),
    ],
)
def test_intels_cpu_runtime_is_told_its_target_on_another_vendors_cpu(vendor, flags, target):
    assert intel_cpu_target(_cpuinfo(vendor, flags)) == target


def test_a_cpuinfo_without_flags_names_no_target():
    assert intel_cpu_target("") is None
    assert intel_cpu_target("processor\t: 0\nvendor_id\t: AuthenticAMD\n") is None


@pytest.mark.parametrize("set_before", [None, "corei7-avx"])
def test_registering_intels_runtime_sets_its_target_unless_set(set_before, tmp_path, monkeypatch):
    """On an AMD CPU with AVX-512 registering sets the target (``skx``); a value set before
    stays."""
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text(
        _cpuinfo("AuthenticAMD", "avx2 fma avx512f avx512dq avx512cd avx512bw avx512vl")
    )
    library = tmp_path / "libintelocl.so"
    library.write_bytes(b"")
    environment = {"XDG_CACHE_HOME": str(tmp_path / "cache")}
    if set_before:
        environment[INTEL_CPU_TARGET] = set_before
    monkeypatch.setattr(os, "environ", environment)
    monkeypatch.setattr(foveacl.runtime.icd, "CPUINFO", cpuinfo)
    monkeypatch.setattr(foveacl.runtime.icd, "_registered", [])
    monkeypatch.setattr(foveacl.runtime.icd, "runtime_libraries", lambda: {"intel-cpu": library})
    assert register_runtimes() is not None
    assert environment[INTEL_CPU_TARGET] == (set_before or "skx")


def test_intels_cpu_runtime_builds_into_a_cache_entry_of_its_target(monkeypatch):
    """The target is part of the build options, so pyopencl's binary cache keeps binaries of
    two targets apart (one built for another is INVALID_BINARY to the runtime)."""
    if "intel-cpu" not in runtime_libraries():
        pytest.skip("foveacl[intel] is not installed: no Intel CPU runtime to build for")
    device = open_device("intel").device
    monkeypatch.setenv(INTEL_CPU_TARGET, "skx")
    assert device_defines(device) == ("-DFOVEACL_INTEL_CPU_TARGET=skx",)
    monkeypatch.delenv(INTEL_CPU_TARGET)
    assert device_defines(device) == ()
    assert INTEL_PROFILE in device_defines(open_device("fpga").device)


def test_optional_runtimes_are_listed_by_name():
    if not runtime_libraries():
        pytest.skip("foveacl[intel] is not installed: no optional runtime to list")
    aliases = {info.alias for info in list_devices()}
    assert {"pocl", "intel", "fpga"} <= aliases
    assert open_device("intel").device.platform.name.strip() == "Intel(R) OpenCL"
    assert open_device("fpga").device.type & cl.device_type.ACCELERATOR


def test_an_alias_without_its_runtime_says_how_to_install_it(monkeypatch):
    monkeypatch.setattr(foveacl.runtime.selection, "_platforms", lambda: cl.get_platforms()[:0])
    with pytest.raises(NoOpenCLPlatformError, match=r"no OpenCL platform is 'oclgrind'.*apt-get"):
        open_device("oclgrind")


class _FakeDevice:
    """A PoCL CPU device as selection sees it: its platform's version and whether it builds."""

    def __init__(self, version: str, log: str):
        self.platform = type("Platform", (), {"version": version})()
        self.log = log


def _fake_pocls(monkeypatch, *devices: _FakeDevice) -> None:
    monkeypatch.setattr(foveacl.runtime.selection, "_pocl_cpus", lambda platforms: list(devices))
    monkeypatch.setattr(foveacl.runtime.selection, "builds_kernels", lambda device: device.log)


def test_a_pocl_that_cannot_build_on_this_cpu_gives_way_to_the_next(monkeypatch):
    """PoCL 3.0's LLVM 14 names a Zen 5 CPU 'generic' and builds nothing; Debian's PoCL 3.1 does."""
    old = _FakeDevice("PoCL 3.0-rc2 LLVM 14.0.6", "error: unknown target CPU 'generic'")
    new = _FakeDevice("PoCL 3.1+debian LLVM 15.0.6", "")
    _fake_pocls(monkeypatch, old, new)
    assert foveacl.runtime.selection.select_device("pocl") is new
    monkeypatch.delenv("PYOPENCL_CTX", raising=False)
    assert foveacl.runtime.selection.select_device(None) is new


def test_no_pocl_that_builds_says_why_and_what_to_install(monkeypatch):
    old = _FakeDevice("PoCL 3.0-rc2 LLVM 14.0.6", "error: unknown target CPU 'generic'")
    _fake_pocls(monkeypatch, old)
    with pytest.raises(
        NoOpenCLPlatformError,
        match=r"no PoCL CPU device builds.*PoCL 3.0-rc2.*unknown target CPU 'generic'.*"
        r"apt-get install pocl-opencl-icd",
    ):
        foveacl.runtime.selection.select_device("pocl")


def test_the_probe_build_passes_on_the_default_device():
    assert builds_kernels(default_device().device) == ""
