"""Finding OpenCL devices: by ``PYOPENCL_CTX``-style specs and implementation names, and listing
them as ``foveacl devices`` prints them.

A spec is ``"P:D"`` (platform and device, each an index or a name substring), ``"P"`` (a
platform's first device), a substring of a device name, or one of the names of :data:`ALIASES`
(``pocl``, ``intel``, ``fpga``, ``oclgrind``), which pick an implementation by its platform.  The
optional runtimes of ``foveacl[intel]`` are registered with the ICD loader before the first
platform query (:mod:`foveacl.runtime.icd`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import pyopencl as cl

from foveacl.errors import NoOpenCLPlatformError
from foveacl.runtime.host_cpu import builds_kernels
from foveacl.runtime.icd import register_runtimes

INSTALL_HINT = (
    "install the embedded CPU device with `pip install pocl-binary-distribution` (it comes with "
    "pyopencl's wheels), or a vendor OpenCL driver, then check with `foveacl devices`"
)


ALIASES = {
    "pocl": ("portable computing language", False),
    "intel": ("intel(r) opencl", True),
    "fpga": ("fpga", False),
    "oclgrind": ("oclgrind", False),
}
"""Device names that pick an OpenCL implementation by its platform name (lower case), and whether
that name must match whole: ``intel`` is Intel's CPU runtime, not its FPGA emulator or GPU
platforms; ``fpga`` any FPGA platform (Intel's FPGA Emulation Platform from ``foveacl[intel]``)."""

ALIAS_HINT = {
    "intel": "pip install 'foveacl[intel]' brings Intel's OpenCL CPU runtime",
    "fpga": "pip install 'foveacl[intel]' brings Intel's FPGA Emulation Platform",
    "oclgrind": "apt-get install oclgrind, then run under `oclgrind python ...`",
    "pocl": "pip install pocl-binary-distribution",
}

POCL_CPU_HINT = (
    "PoCL 3.0 (pocl-binary-distribution, LLVM 14) cannot name a CPU newer than its LLVM; "
    "Debian's PoCL 3.1 can (`apt-get install pocl-opencl-icd`; foveacl then takes it), or name "
    "another device with PYOPENCL_CTX (`foveacl devices` lists them)"
)


def _platforms() -> list[cl.Platform]:
    register_runtimes()  # before the ICD loader first reads its vendors
    try:
        platforms = cl.get_platforms()
    except cl.Error as error:  # the ICD loader reports "no platform" as an error
        raise NoOpenCLPlatformError(f"no OpenCL platform found ({error}); {INSTALL_HINT}") from None
    if not platforms:
        raise NoOpenCLPlatformError(f"no OpenCL platform found; {INSTALL_HINT}")
    return platforms


def _devices(platform: cl.Platform) -> list[cl.Device]:
    try:
        return platform.get_devices()
    except cl.Error:  # a platform without devices reports DEVICE_NOT_FOUND
        return []


def _pick(items: list, answer: str, what: str, describe) -> object:
    """Pick from ``items`` by index or case-insensitive name substring (pyopencl's convention)."""
    if answer.isdigit():
        index = int(answer)
        if index < len(items):
            return items[index]
    else:
        for item in items:
            if answer.lower() in describe(item).lower():
                return item
    choices = ", ".join(f"{i}: {describe(item).strip()}" for i, item in enumerate(items))
    raise NoOpenCLPlatformError(f"no OpenCL {what} matches {answer!r}; available: {choices}")


def select_device(spec: str | None = None) -> cl.Device:
    """Find the device named by ``spec``.

    Parameters
    ----------
    spec : str, optional
        A name of :data:`ALIASES` (``"pocl"``, ``"intel"``, ``"fpga"``, ``"oclgrind"``),
        ``"P:D"`` (platform and device index or name substring, as ``PYOPENCL_CTX``), ``"P"``
        (platform index or substring: its first device), or a substring of a device name.
        ``None`` reads ``PYOPENCL_CTX``; when that is unset too, PoCL's CPU device (or, without
        PoCL, the first device found).

    Returns
    -------
    pyopencl.Device

    Raises
    ------
    NoOpenCLPlatformError
        No platform is installed, or none matches ``spec`` (the message lists what there is).
    """
    if spec is None:
        spec = os.environ.get("PYOPENCL_CTX") or None
    platforms = _platforms()
    if spec is None:
        return _default_device(platforms)
    if spec.lower() in ALIASES:
        return _device_by_alias(platforms, spec.lower())
    return _device_by_spec(platforms, spec)


def _alias_of(platform: cl.Platform) -> str:
    """The :data:`ALIASES` name of a platform, ``""`` for none."""
    name = platform.name.strip().lower()
    for alias, (wanted, whole) in ALIASES.items():
        if name == wanted or (not whole and wanted in name):
            return alias
    return ""


def _device_by_alias(platforms: list[cl.Platform], alias: str) -> cl.Device:
    """The first device of the first platform that ``alias`` names (PoCL: its CPU device)."""
    if alias == "pocl":
        return _pocl_cpu(platforms)
    for platform in platforms:
        devices = _devices(platform)
        if _alias_of(platform) == alias and devices:
            return devices[0]
    there = ", ".join(p.name.strip() for p in platforms)
    raise NoOpenCLPlatformError(
        f"no OpenCL platform is {alias!r} (platforms: {there}); {ALIAS_HINT[alias]}"
    )


def _pocl_cpus(platforms: list[cl.Platform]) -> list[cl.Device]:
    """The CPU devices of every PoCL platform, in the ICD loader's order."""
    return [
        device
        for platform in platforms
        if _alias_of(platform) == "pocl"
        for device in _devices(platform)
        if device.type & cl.device_type.CPU
    ]


def _pocl_cpu(platforms: list[cl.Platform]) -> cl.Device:
    """The first PoCL CPU device that builds kernels (:func:`.host_cpu.builds_kernels`)."""
    candidates = _pocl_cpus(platforms)
    failures = []
    for device in candidates:
        log = builds_kernels(device)
        if not log:
            return device
        failures.append(f"{device.platform.version.strip()}: {log[:200]}")
    if not candidates:
        there = ", ".join(p.name.strip() for p in platforms)
        raise NoOpenCLPlatformError(
            f"no OpenCL platform is 'pocl' (platforms: {there}); {ALIAS_HINT['pocl']}"
        )
    raise NoOpenCLPlatformError(
        f"no PoCL CPU device builds kernels on this CPU ({'; '.join(failures)}); {POCL_CPU_HINT}"
    )


def _default_device(platforms: list[cl.Platform]) -> cl.Device:
    """PoCL's CPU device (the first that builds kernels), else the first device of any platform."""
    if _pocl_cpus(platforms):
        return _pocl_cpu(platforms)
    for platform in platforms:
        if _devices(platform):
            return _devices(platform)[0]
    raise NoOpenCLPlatformError(f"OpenCL platforms exist but none has a device; {INSTALL_HINT}")


def _device_by_spec(platforms: list[cl.Platform], spec: str) -> cl.Device:
    """The device of a ``PYOPENCL_CTX``-style spec (see :func:`select_device`)."""
    platform_answer, _, device_answer = spec.partition(":")
    if not device_answer and not platform_answer.isdigit():
        wanted = platform_answer.lower()
        if not any(wanted in p.name.lower() for p in platforms):
            every_device = [d for p in platforms for d in _devices(p)]
            return _pick(every_device, platform_answer, "platform or device", lambda d: d.name)
    platform = _pick(platforms, platform_answer, "platform", lambda p: p.name)
    devices = _devices(platform)
    if not devices:
        raise NoOpenCLPlatformError(f"OpenCL platform {platform.name!r} has no device")
    return _pick(devices, device_answer or "0", "device", lambda d: d.name)


@dataclass(frozen=True)
class DeviceInfo:
    """What ``foveacl devices`` prints about one device."""

    spec: str
    alias: str
    platform: str
    name: str
    kind: str
    opencl_version: str
    compute_units: int
    local_memory_bytes: int
    global_memory_bytes: int
    max_work_group_size: int


def _kind(device_type: int) -> str:
    for flag, name in (
        (cl.device_type.GPU, "GPU"),
        (cl.device_type.ACCELERATOR, "accelerator"),
        (cl.device_type.CPU, "CPU"),
    ):
        if device_type & flag:
            return name
    return "other"


def list_devices() -> list[DeviceInfo]:
    """Describe every OpenCL device of every platform.

    Returns
    -------
    list of DeviceInfo
        ``spec`` is the ``"P:D"`` string that opens that device.
    """
    found = []
    for p_index, platform in enumerate(_platforms()):
        for d_index, device in enumerate(_devices(platform)):
            found.append(
                DeviceInfo(
                    spec=f"{p_index}:{d_index}",
                    alias=_alias_of(platform),
                    platform=platform.name.strip(),
                    name=device.name.strip(),
                    kind=_kind(device.type),
                    opencl_version=" ".join(device.version.split()[:2]),
                    compute_units=device.max_compute_units,
                    local_memory_bytes=device.local_mem_size,
                    global_memory_bytes=device.global_mem_size,
                    max_work_group_size=device.max_work_group_size,
                )
            )
    return found
