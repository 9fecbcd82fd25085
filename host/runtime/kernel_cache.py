"""Finding, building and caching the OpenCL kernel sources.

The sources live in ``kernels/`` of a checkout and are installed as the package ``foveacl.kernels``
(``setup.cfg`` maps the folder), so a normal ``pip install`` ships them inside ``foveacl``.  Each
(file, options) pair is built once per context; pyopencl's on-disk binary cache keeps builds across
processes.  Kernels are handed out as reusable ``cl.Kernel`` objects, one set per thread: setting
a kernel's arguments and enqueueing it are two calls, and ``clSetKernelArg`` is the one OpenCL call
that is not thread-safe, so two threads sharing a ``cl.Kernel`` could launch each other's
arguments.  A thread's kernels keep the scalars last set on them (:class:`Launchable`).  Builds
are serialised by a lock; the built programs are shared.
"""

from __future__ import annotations

import os
import threading
import warnings
from importlib import resources
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pyopencl as cl

from foveacl.errors import KernelBuildError
from foveacl.machine.dimensions import kernel_defines
from foveacl.runtime.host_cpu import INTEL_CPU_TARGET

BASE_OPTIONS = (
    "-cl-std=CL1.2",
    "-cl-fp32-correctly-rounded-divide-sqrt",
    *kernel_defines(),
)
"""OpenCL 1.2, IEEE division on every device (results do not depend on the vendor), and the
dimensions the kernels share with the host (:func:`foveacl.machine.dimensions.kernel_defines`)."""


INTEL_PROFILE = "-DFOVEACL_PROFILE_INTEL"
"""The Intel FPGA profile of ``kernels/common/foveacl.h`` (its loop pragmas and attributes)."""


def kernel_root() -> Path:
    """The folder holding ``common/``, ``gray/``, ``binary/`` and the other units' sources.

    Returns
    -------
    pathlib.Path
        The package ``foveacl.kernels``: ``kernels/`` of a checkout (an editable install maps it
        there) or the copy inside an installed wheel; one lookup either way.
    """
    root = Path(str(resources.files("foveacl.kernels")))
    if not (root / "common" / "foveacl.h").is_file():
        raise FileNotFoundError(
            f"foveacl's kernel sources are missing: {root} holds no common/foveacl.h; "
            "reinstall foveacl"
        )
    return root


def device_defines(device: cl.Device) -> tuple[str, ...]:
    """Build options a particular OpenCL implementation needs.

    Oclgrind (the validation simulator) gets ``-DFOVEACL_LIBRARY_SHUFFLE`` (lane moves through the
    shuffle2() builtin, which its uninitialised-value checker handles) and ``-cl-opt-disable``
    (its interpreter lacks LLVM intrinsics such as llvm.abs and llvm.fshl that optimisation
    creates).  An Intel FPGA platform (the FPGA Emulation Platform of ``foveacl[intel]``, or a
    board) gets ``-DFOVEACL_PROFILE_INTEL``: its front end knows the Intel FPGA loop pragmas and
    attributes, rejects one on the wrong statement and warns of an unknown one.  Intel's CPU
    runtime, where ``CL_CONFIG_CPU_TARGET_ARCH`` names its target
    (:mod:`foveacl.runtime.host_cpu`), gets ``-DFOVEACL_INTEL_CPU_TARGET=<target>``: no kernel
    reads it, but it puts the target into pyopencl's binary cache key.  A binary built for
    another target is ``INVALID_BINARY`` to the runtime, and pyopencl's cache then fails every
    build (a ``KeyError`` on ``PYOPENCL_CACHE_FAILURE_FATAL``) instead of building anew.
    """
    platform = device.platform.name.lower()
    if "oclgrind" in platform:
        return ("-DFOVEACL_LIBRARY_SHUFFLE=1", "-cl-opt-disable")
    if "intel" in platform and "fpga" in platform:
        return (INTEL_PROFILE,)
    if "intel" in platform and os.environ.get(INTEL_CPU_TARGET):
        return (f"-DFOVEACL_INTEL_CPU_TARGET={os.environ[INTEL_CPU_TARGET]}",)
    return ()


class Launchable(NamedTuple):
    """One thread's ``cl.Kernel``, the work-items of its work-group, and the scalar arguments
    last set on it by position (their bits: :func:`scalar_key`)."""

    kernel: cl.Kernel
    width: int
    scalars: dict[int, object]


def scalar_arg(value: float | int) -> np.generic:
    """A Python scalar as a kernel gets it: float32 or int32."""
    return np.float32(value) if type(value) is float else np.int32(value)


def scalar_key(value: float | int) -> object:
    """What tells two scalar arguments apart: their bits (``-0.0`` is not ``0.0``)."""
    return value.hex() if type(value) is float else value


class KernelCache:
    """Programs and kernels of one context, built on first use; safe to share between threads.

    Parameters
    ----------
    context : pyopencl.Context
    device_defines : tuple of str
        Build options every program of this device gets (see :func:`device_defines`).
    """

    def __init__(self, context: cl.Context, device_defines: tuple[str, ...] = ()) -> None:
        self._context = context
        self._device_defines = device_defines
        self._programs: dict[tuple[str, tuple[str, ...], str], cl.Program] = {}
        self._widths: dict[int, tuple[cl.Kernel, int]] = {}
        self._build_lock = threading.Lock()
        self._per_thread = threading.local()  # .kernels: this thread's cl.Kernel objects

    def program(
        self, kernel_file: str, defines: tuple[str, ...] = (), prelude: str = ""
    ) -> cl.Program:
        """Build (once) the program of ``kernel_file``, e.g. ``"gray/edge.cl"``.

        Parameters
        ----------
        kernel_file : str
            Path relative to :func:`kernel_root`.
        defines : tuple of str
            Extra build options such as ``("-DFOVEACL_FLAGS=1",)``.
        prelude : str
            Generated source to put before the file's text (it should end with a ``#line``).

        Raises
        ------
        KernelBuildError
            The device compiler rejected the source; the error carries its log.
        """
        key = (kernel_file, defines, prelude)
        with self._build_lock:
            if key not in self._programs:
                self._programs[key] = self._build(kernel_file, defines, prelude)
            return self._programs[key]

    def _build(self, kernel_file: str, defines: tuple[str, ...], prelude: str) -> cl.Program:
        root = kernel_root()
        source = prelude + (root / kernel_file).read_text()
        options = [*BASE_OPTIONS, *self._device_defines, *defines, f"-I{root}"]
        program = cl.Program(self._context, source)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", cl.CompilerWarning)
                program.build(options=options)
        except cl.RuntimeError as error:
            raise KernelBuildError(kernel_file, options, str(error)) from None
        return program

    def kernel(
        self, kernel_file: str, name: str, defines: tuple[str, ...] = (), prelude: str = ""
    ) -> cl.Kernel:
        """The calling thread's reusable ``cl.Kernel`` ``name`` of ``kernel_file`` built with
        ``defines``: no other thread sets its arguments between ``set_args`` and the enqueue."""
        return self.launchable(kernel_file, name, defines, prelude).kernel

    def launchable(
        self, kernel_file: str, name: str, defines: tuple[str, ...] = (), prelude: str = ""
    ) -> Launchable:
        """:meth:`kernel` with its work-group width and the scalars this thread last set."""
        kernels = self._per_thread.__dict__.setdefault("kernels", {})
        key = (kernel_file, defines, prelude, name)
        entry = kernels.get(key)
        if entry is None:
            kernel = cl.Kernel(self.program(kernel_file, defines, prelude), name)
            entry = kernels[key] = Launchable(kernel, self.work_group_width(kernel), {})
        return entry

    def work_group_width(self, kernel: cl.Kernel) -> int:
        """The work-items per work-group ``kernel`` requires (its ``reqd_work_group_size``)."""
        cached = self._widths.get(id(kernel))
        if cached is None or cached[0] is not kernel:
            size = kernel.get_work_group_info(
                cl.kernel_work_group_info.COMPILE_WORK_GROUP_SIZE, self._context.devices[0]
            )
            # the kernel is kept with its width: its id is not reused while it is cached (a
            # thread's kernels go when the thread ends)
            cached = self._widths[id(kernel)] = (kernel, int(size[0]) or 1)
        return cached[1]
