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
import threading
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import pyopencl as cl
import pyopencl.tools

from foveacl.errors import InputValueError, NoOpenCLPlatformError
from foveacl.runtime.kernel_cache import KernelCache, device_defines
from foveacl.runtime.selection import (
    ALIASES,
    DeviceInfo,
    list_devices,
    select_device,
)

__all__ = [
    "ALIASES",
    "GPU_WORK_ITEMS",
    "DeviceContext",
    "DeviceInfo",
    "default_device",
    "device_seconds",
    "list_devices",
    "open_device",
    "pe_work_items",
    "select_device",
]

MAX_HELD = 4096
"""References held for in-flight commands before the host waits for the queue."""

GPU_WORK_ITEMS = 128
"""Work-items per fovea of the PE kernels on a GPU: one per row (gray strips x row bands)."""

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
    pool : pyopencl.tools.MemoryPool or None
        The queue's device memory pool (:meth:`allocate`); None where buffers are never reused
        (Oclgrind).
    work_items : int
        Work-items per fovea of the PE kernels launched here (:func:`pe_work_items`).
    number : int
        The context's number in this process (1, 2, ...), shared by its queues: two contexts on
        one device have one :attr:`name` but different numbers.
    """

    context: cl.Context
    device: cl.Device
    queue: cl.CommandQueue
    kernels: KernelCache = field(repr=False)
    retain_buffers: bool = False
    work_items: int = 1
    number: int = field(default_factory=lambda: next(_context_numbers))
    pool: cl.tools.MemoryPool | None = field(default=None, repr=False)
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
        """A one-word buffer for the flags argument of kernels built without status lines; it
        lives as long as this queue, so launches need not :meth:`hold` it."""
        buffer = cl.Buffer(self.context, cl.mem_flags.READ_WRITE, 4)
        buffer.home_queue = self.queue
        return buffer

    def allocate(self, nbytes: int) -> cl.MemoryObjectHolder:
        """Device memory of at least ``nbytes``, uninitialised, from this queue's pool; to be
        first used by a command of this queue.

        A pooled block goes back to its pool as soon as its last reference is dropped, commands
        of its own queue still pending or not: the queue is in order, so the block's next user
        there runs after them.  A command of another queue makes that queue :meth:`hold` the
        block until it is done, so no block is handed out while another queue still uses it.
        Without a pool (Oclgrind) every call allocates a fresh buffer.
        """
        if self.pool is None:
            return cl.Buffer(self.context, cl.mem_flags.READ_WRITE, nbytes)
        block = self.pool.allocate(nbytes)
        block.home_queue = self.queue
        return block

    def allocate_cleared(self, nbytes: int) -> cl.MemoryObjectHolder:
        """:meth:`allocate`, then cleared to zero on this queue (not waited for)."""
        buffer = self.allocate(nbytes)
        self.clear(buffer, nbytes)
        return buffer

    def clear(self, buffer: cl.MemoryObjectHolder, nbytes: int) -> None:
        """Zero the first ``nbytes`` of ``buffer`` on this queue (not waited for)."""
        if self.pool is None:
            # a copy rather than clEnqueueFillBuffer: Oclgrind 21.10's uninitialised-value
            # checker does not see fills, and would report every later read of the memory
            zeros = np.zeros(nbytes, np.uint8)
            cl.enqueue_copy(self.queue, buffer, zeros, is_blocking=False)
            self.hold(zeros)
        else:
            cl.enqueue_fill_buffer(self.queue, buffer, np.uint8(0), 0, nbytes)
        self.hold(buffer)

    def with_queue(self) -> DeviceContext:
        """Another in-order queue on the same context, sharing the built kernels: a fovea unit of
        its own (the paper's units run in separate clock domains)."""
        queue = cl.CommandQueue(
            self.context, properties=cl.command_queue_properties.PROFILING_ENABLE
        )
        pool = None if self.pool is None else _pool(queue)
        unit = DeviceContext(
            self.context, self.device, queue, self.kernels, retain_buffers=self.retain_buffers,
            work_items=self.work_items, number=self.number, pool=pool,
        )  # fmt: skip
        if self.retain_buffers:  # buffers outlive the unit too: Oclgrind's shadow memory
            unit._in_flight, unit._held_lock = self._in_flight, self._held_lock
        return unit

    def with_work_items(self, work_items: int) -> DeviceContext:
        """The same device, queue and kernels, its PE kernels launched with ``work_items``
        work-items per fovea (1, or a power of two up to 128; a test of both shapes)."""
        if work_items not in (1, 2, 4, 8, 16, 32, 64, 128):
            raise InputValueError(f"work_items: 1 or a power of two to 128, got {work_items}")
        unit = DeviceContext(
            self.context,
            self.device,
            self.queue,
            self.kernels,
            self.retain_buffers,
            work_items,
            pool=self.pool,
        )
        unit._in_flight = self._in_flight
        return unit

    def finish(self) -> None:
        """Wait until every command enqueued on this device has completed."""
        with self.blocking_transfer():
            self.queue.finish()

    def hold(self, *objects: object) -> None:
        """Keep the buffers of an enqueued command alive until the queue is known to be done.

        OpenCL lets a host release a buffer that queued commands still use, but not every
        implementation defers the free (Oclgrind 21.10 does not); holding a reference here makes
        the host safe on all of them.  Blocks of this queue's own pool are not held
        (:meth:`allocate`): the in-order queue orders their reuse.
        """
        queue = self.queue
        objects = [
            o
            for o in objects
            if not isinstance(o, (float, int)) and getattr(o, "home_queue", None) is not queue
        ]
        if not objects:
            return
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
    return DeviceContext(
        context,
        device,
        queue,
        kernels,
        retain_buffers=simulator,
        work_items=pe_work_items(device),
        pool=None if simulator else _pool(queue),
    )


def _pool(queue: cl.CommandQueue) -> cl.tools.MemoryPool:
    """A device memory pool of ``queue``'s own (:meth:`DeviceContext.allocate`)."""
    return cl.tools.MemoryPool(cl.tools.ImmediateAllocator(queue))


def pe_work_items(device: cl.Device) -> int:
    """Work-items per fovea of the PE kernels on ``device``: :data:`GPU_WORK_ITEMS` on a GPU that
    allows work-groups of that size, else 1 (CPUs, FPGAs and their emulators)."""
    is_gpu = device.type & cl.device_type.GPU
    return GPU_WORK_ITEMS if is_gpu and device.max_work_group_size >= GPU_WORK_ITEMS else 1


def default_device() -> DeviceContext:
    """The device every op uses when none is given: opened on first use, then reused."""
    return open_device(None)


def device_seconds(launches: list[tuple[str, cl.Event]]) -> float:
    """Total kernel execution time of completed launches, from their profiling events."""
    return sum(event.profile.end - event.profile.start for _name, event in launches) * 1e-9
