"""The OpenCL device layer: choosing, opening and describing devices.

A :class:`DeviceContext` bundles the context, the device, one in-order command queue and the kernel
cache of that device.  :func:`open_device` follows pyopencl's ``PYOPENCL_CTX`` convention; with no
spec and no environment variable it opens PoCL's CPU device, the embedded default.  The names of
:data:`ALIASES` (``pocl``, ``intel``, ``fpga``, ``oclgrind``) pick an implementation by its
platform; the optional runtimes of ``foveacl[intel]`` are registered with the ICD loader before
the first platform query (:mod:`foveacl.runtime.icd`).

Work-item shape.  Every processing-element kernel is built for the shape of its device class
(:func:`pe_work_items`): one work-item per fovea on CPUs and FPGAs (a single work-item kernel,
what HLS compilers pipeline), :data:`GPU_WORK_ITEMS` work-items per fovea on GPUs (an NDRange
work-group per fovea; ``kernels/common/foveacl.h``); both give the same bits.
"""

from __future__ import annotations

import contextlib
import functools
import os
from collections.abc import Iterator
from dataclasses import dataclass, field

import pyopencl as cl

from foveacl.errors import InputValueError, NoOpenCLPlatformError
from foveacl.runtime.icd import register_runtimes
from foveacl.runtime.kernel_cache import KernelCache, device_defines

INSTALL_HINT = (
    "install the embedded CPU device with `pip install pocl-binary-distribution` (it comes with "
    "pyopencl's wheels), or a vendor OpenCL driver, then check with `foveacl devices`"
)


MAX_HELD = 4096
"""References held for in-flight commands before the host waits for the queue."""

GPU_WORK_ITEMS = 128
"""Work-items per fovea of the PE kernels on a GPU: one per row (gray strips x row bands)."""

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


@dataclass
class DeviceContext:
    """One opened OpenCL device: context, in-order queue and built kernels.

    Attributes
    ----------
    context : pyopencl.Context
    device : pyopencl.Device
    queue : pyopencl.CommandQueue
        In-order queue with profiling enabled; every op of this device is enqueued here.
    kernels : KernelCache
        Programs built for this device, and their ``cl.Kernel`` objects.
    retain_buffers : bool
        Never release a buffer that a command used.  Set for Oclgrind, whose shadow memory
        keeps stale "uninitialised" state in reused allocations and then reports false errors.
    work_items : int
        Work-items per fovea of the PE kernels launched here (:func:`pe_work_items`).
    """

    context: cl.Context
    device: cl.Device
    queue: cl.CommandQueue
    kernels: KernelCache = field(repr=False)
    retain_buffers: bool = False
    work_items: int = 1
    _in_flight: list = field(default_factory=list, repr=False)
    _launch_log: list | None = field(default=None, repr=False)

    @property
    def name(self) -> str:
        """``"platform / device"``, as ``foveacl devices`` prints it."""
        return f"{self.device.platform.name.strip()} / {self.device.name.strip()}"

    @functools.cached_property
    def unused_flags_buffer(self) -> cl.Buffer:
        """A one-word buffer for the flags argument of kernels built without status lines."""
        return cl.Buffer(self.context, cl.mem_flags.READ_WRITE, 4)

    def with_queue(self) -> DeviceContext:
        """Another in-order queue on the same context, sharing the built kernels: a fovea unit of
        its own (the paper's units run in separate clock domains)."""
        queue = cl.CommandQueue(
            self.context, properties=cl.command_queue_properties.PROFILING_ENABLE
        )
        unit = DeviceContext(
            self.context, self.device, queue, self.kernels, self.retain_buffers, self.work_items
        )
        if self.retain_buffers:  # buffers outlive the unit too: Oclgrind's shadow memory
            unit._in_flight = self._in_flight
        return unit

    def with_work_items(self, work_items: int) -> DeviceContext:
        """The same device, queue and kernels, its PE kernels launched with ``work_items``
        work-items per fovea (1, or a power of two up to 128; a test of both shapes)."""
        if work_items not in (1, 2, 4, 8, 16, 32, 64, 128):
            raise InputValueError(f"work_items: 1 or a power of two to 128, got {work_items}")
        unit = DeviceContext(
            self.context, self.device, self.queue, self.kernels, self.retain_buffers, work_items
        )
        unit._in_flight = self._in_flight
        return unit

    def finish(self) -> None:
        """Wait until every command enqueued on this device has completed."""
        self.queue.finish()
        self.commands_completed()

    def hold(self, *objects: object) -> None:
        """Keep the buffers of an enqueued command alive until the queue is known to be done.

        OpenCL lets a host release a buffer that queued commands still use, but not every
        implementation defers the free (Oclgrind 21.10 does not); holding a reference here makes
        the host safe on all of them.
        """
        self._in_flight.extend(objects)
        if len(self._in_flight) > MAX_HELD and not self.retain_buffers:
            self.finish()

    @contextlib.contextmanager
    def record_launches(self) -> Iterator[list[tuple[str, cl.Event]]]:
        """Collect (kernel name, completion event) of every launch made inside the block.

        The events carry OpenCL profiling times (the queue is created with profiling on), so
        :func:`device_seconds` can tell kernel time from host overhead.
        """
        previous, self._launch_log = self._launch_log, []
        try:
            yield self._launch_log
        finally:
            self._launch_log = previous

    def log_launch(self, name: str, event: cl.Event) -> None:
        """Called by :func:`foveacl.runtime.launch.launch` for every enqueued kernel."""
        if self._launch_log is not None:
            self._launch_log.append((name, event))

    def commands_completed(self) -> None:
        """Tell the context that a blocking transfer has just waited for every earlier command."""
        if not self.retain_buffers:
            self._in_flight.clear()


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
    for platform in platforms:
        devices = _devices(platform)
        if _alias_of(platform) == alias and devices:
            cpus = [d for d in devices if d.type & cl.device_type.CPU]
            return cpus[0] if alias == "pocl" and cpus else devices[0]
    there = ", ".join(p.name.strip() for p in platforms)
    raise NoOpenCLPlatformError(
        f"no OpenCL platform is {alias!r} (platforms: {there}); {ALIAS_HINT[alias]}"
    )


def _default_device(platforms: list[cl.Platform]) -> cl.Device:
    """PoCL's CPU device, else the first device of any platform."""
    for platform in platforms:
        if "portable computing language" in platform.name.lower():
            cpus = [d for d in _devices(platform) if d.type & cl.device_type.CPU]
            if cpus:
                return cpus[0]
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


_opened: dict[int, DeviceContext] = {}


def open_device(spec: str | None = None) -> DeviceContext:
    """Open (or return the already opened) context of the device named by ``spec``.

    Parameters
    ----------
    spec : str, optional
        See :func:`select_device`.  ``None`` honours ``PYOPENCL_CTX`` and defaults to PoCL's CPU.

    Returns
    -------
    DeviceContext
        Reused for every later call that names the same device, so kernels build once per device.
    """
    device = select_device(spec)
    key = device.int_ptr
    if key not in _opened:
        if not device.endian_little:
            raise NoOpenCLPlatformError(
                f"device {device.name!r} is big-endian; foveacl's packed binary rows assume a "
                "little-endian device"
            )
        context = cl.Context([device])
        queue = cl.CommandQueue(context, properties=cl.command_queue_properties.PROFILING_ENABLE)
        kernels = KernelCache(context, device_defines(device))
        simulator = "oclgrind" in device.platform.name.lower()
        _opened[key] = DeviceContext(
            context, device, queue, kernels, simulator, pe_work_items(device)
        )
    return _opened[key]


def pe_work_items(device: cl.Device) -> int:
    """Work-items per fovea of the PE kernels on ``device``: :data:`GPU_WORK_ITEMS` on a GPU that
    allows work-groups of that size, else 1 (CPUs, FPGAs and their emulators)."""
    is_gpu = device.type & cl.device_type.GPU
    return GPU_WORK_ITEMS if is_gpu and device.max_work_group_size >= GPU_WORK_ITEMS else 1


def default_device() -> DeviceContext:
    """The device every op uses when none is given: opened on first use, then reused."""
    return open_device(None)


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


def device_seconds(launches: list[tuple[str, cl.Event]]) -> float:
    """Total kernel execution time of completed launches, from their profiling events."""
    return sum(event.profile.end - event.profile.start for _name, event in launches) * 1e-9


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
