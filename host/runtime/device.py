"""The OpenCL device layer: choosing, opening and describing devices.

A :class:`DeviceContext` bundles the context, the device, one in-order command queue and the kernel
cache of that device.  :func:`open_device` follows pyopencl's ``PYOPENCL_CTX`` convention; with no
spec and no environment variable it opens PoCL's CPU device, the embedded default.

Threads: a :class:`DeviceContext` may be shared by any number of threads.  OpenCL queues are
thread-safe, every thread launches its own ``cl.Kernel`` objects
(:class:`~foveacl.runtime.kernel_cache.KernelCache`), the references held for in-flight commands
are guarded by a lock, and :meth:`DeviceContext.record_launches` records the calling thread's
launches only.
"""

from __future__ import annotations

import contextlib
import functools
import itertools
import os
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field

import pyopencl as cl

from foveacl.errors import NoOpenCLPlatformError
from foveacl.runtime.kernel_cache import KernelCache, device_defines

INSTALL_HINT = (
    "install the embedded CPU device with `pip install pocl-binary-distribution` (it comes with "
    "pyopencl's wheels), or a vendor OpenCL driver, then check with `foveacl devices`"
)


MAX_HELD = 4096
"""References held for in-flight commands before the host waits for the queue."""

_context_numbers = itertools.count(1)
"""Numbers of the contexts opened in this process, as messages name them."""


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
    number : int
        The context's number in this process (1, 2, ...), shared by its queues: two contexts on
        one device have one :attr:`name` but different numbers.
    """

    context: cl.Context
    device: cl.Device
    queue: cl.CommandQueue
    kernels: KernelCache = field(repr=False)
    retain_buffers: bool = False
    number: int = field(default_factory=lambda: next(_context_numbers))
    _in_flight: list = field(default_factory=list, repr=False)
    _held_lock: threading.Lock = field(default_factory=threading.Lock, repr=False)
    _thread: threading.local = field(default_factory=threading.local, repr=False)

    @property
    def name(self) -> str:
        """``"platform / device"``, as ``foveacl devices`` prints it."""
        return f"{self.device.platform.name.strip()} / {self.device.name.strip()}"

    @property
    def label(self) -> str:
        """The name and the context's number, as messages name a context:
        ``'Portable Computing Language / cpu-...' (context 2)``."""
        return f"{self.name!r} (context {self.number})"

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
            self.context, self.device, queue, self.kernels, retain_buffers=self.retain_buffers,
            number=self.number,
        )  # fmt: skip
        if self.retain_buffers:  # buffers outlive the unit too: Oclgrind's shadow memory
            unit._in_flight, unit._held_lock = self._in_flight, self._held_lock
        return unit

    def finish(self) -> None:
        """Wait until every command enqueued on this device has completed."""
        with self.blocking_transfer():
            self.queue.finish()

    def hold(self, *objects: object) -> None:
        """Keep the buffers of an enqueued command alive until the queue is known to be done.

        OpenCL lets a host release a buffer that queued commands still use, but not every
        implementation defers the free (Oclgrind 21.10 does not); holding a reference here makes
        the host safe on all of them.
        """
        with self._held_lock:
            self._in_flight.extend(objects)
            too_many = len(self._in_flight) > MAX_HELD
        if too_many and not self.retain_buffers:
            self.finish()

    @contextlib.contextmanager
    def blocking_transfer(self) -> Iterator[None]:
        """Around a command that waits for this queue (a blocking copy, ``finish``): the
        references held for the commands enqueued before it are dropped once it returns.

        Commands other threads enqueue meanwhile keep theirs: only what was held when the block
        began is let go.
        """
        if self.retain_buffers:
            yield
            return
        with self._held_lock:
            earlier, self._in_flight = self._in_flight, []
        try:
            yield
        except BaseException:
            with self._held_lock:  # not known to be done: hold them again
                self._in_flight[:0] = earlier
            raise

    @contextlib.contextmanager
    def record_launches(self) -> Iterator[list[tuple[str, cl.Event]]]:
        """Collect (kernel name, completion event) of every launch the calling thread makes
        inside the block.

        The events carry OpenCL profiling times (the queue is created with profiling on), so
        :func:`device_seconds` can tell kernel time from host overhead.
        """
        previous = getattr(self._thread, "launch_log", None)
        self._thread.launch_log = []
        try:
            yield self._thread.launch_log
        finally:
            self._thread.launch_log = previous

    def log_launch(self, name: str, event: cl.Event) -> None:
        """Called by :func:`foveacl.runtime.launch.launch` for every enqueued kernel."""
        log = getattr(self._thread, "launch_log", None)
        if log is not None:
            log.append((name, event))


def _platforms() -> list[cl.Platform]:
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
    return _default_device(platforms) if spec is None else _device_by_spec(platforms, spec)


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
_opening = threading.Lock()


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
    with _opening:  # two threads opening one device at once get one context
        if device.int_ptr not in _opened:
            _opened[device.int_ptr] = _open(device)
        return _opened[device.int_ptr]


def _open(device: cl.Device) -> DeviceContext:
    """A new context, queue and kernel cache on ``device``."""
    if not device.endian_little:
        raise NoOpenCLPlatformError(
            f"device {device.name!r} is big-endian; foveacl's packed binary rows assume a "
            "little-endian device"
        )
    context = cl.Context([device])
    queue = cl.CommandQueue(context, properties=cl.command_queue_properties.PROFILING_ENABLE)
    kernels = KernelCache(context, device_defines(device))
    simulator = "oclgrind" in device.platform.name.lower()
    return DeviceContext(context, device, queue, kernels, retain_buffers=simulator)


def default_device() -> DeviceContext:
    """The device every op uses when none is given: opened on first use, then reused."""
    return open_device(None)


@dataclass(frozen=True)
class DeviceInfo:
    """What ``foveacl devices`` prints about one device."""

    spec: str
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
