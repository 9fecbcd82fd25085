"""OpenCL CPU runtimes on a host CPU newer than their compilers.

A CPU runtime compiles kernels for the host CPU it recognises.  On a CPU its compiler predates
(seen on AMD Zen 5 with the runtimes foveacl installs from PyPI):

- PoCL 3.0 (``pocl-binary-distribution``, LLVM 14) names the CPU ``generic``, which its own
  compiler then refuses: every build fails with ``unknown target CPU 'generic'``.  Debian's PoCL
  3.1 (``apt-get install pocl-opencl-icd``) picks the nearest kernel library's target instead, so
  :func:`builds_kernels` lets device selection pass over a PoCL that cannot build and take the
  next one.
- Intel's OpenCL CPU runtime and FPGA Emulation Platform (2025.0.5) print ``SYCL CPU RT
  Warning: Unknown host CPU.`` on stderr when they load (:data:`RUNTIME_NOTICE`).  The FPGA
  emulator builds and runs.  The CPU runtime, left to pick its own target on an AMD EPYC with
  AVX-512, emits an instruction its code generator cannot select (``Cannot select:
  X86ISD::VRNDSCALE`` for the cloud-edge probe's ``floor``) and aborts the process with an
  internal compiler error; told the target by ``CL_CONFIG_CPU_TARGET_ARCH`` (``skx``) it
  builds.  :func:`intel_cpu_target` names it from the CPU's flags (AVX-512), and
  :func:`foveacl.runtime.icd.register_runtimes` sets it for such a CPU of another vendor unless
  the variable is set already.
"""

from __future__ import annotations

import threading
import warnings

import pyopencl as cl

PROBE_SOURCE = "__kernel void probe(__global int *flag) { flag[0] = 1; }"
"""The smallest kernel: a device that cannot build it can build none of foveacl's."""

RUNTIME_NOTICE = "SYCL CPU RT Warning: "
"""How Intel's runtimes begin the lines they print on stderr while loading, when the CPU is new to
them: not foveacl's output (the tests of exact stderr leave these lines out)."""

INTEL_CPU_TARGET = "CL_CONFIG_CPU_TARGET_ARCH"
"""The variable from which Intel's OpenCL CPU runtime takes its target instead of the CPU's
name."""

AVX512_TARGET = ("skx", frozenset({"avx512f", "avx512cd", "avx512bw", "avx512dq", "avx512vl"}))
"""Intel's name for the Skylake-X target, and the CPU flags of its AVX-512.  Only AVX-512 CPUs
are named: on AMD CPUs with AVX2 alone the runtime picks a target that builds (``.ci/run`` passed
on Zen 3), and a target named there would only differ from what it picked."""


def intel_cpu_target(cpuinfo: str) -> str | None:
    """The target for Intel's CPU runtime on the CPU ``cpuinfo`` (the text of ``/proc/cpuinfo``)
    describes: :data:`AVX512_TARGET` where its first processor has those flags and its vendor is
    not Intel (Intel's runtime knows Intel's CPUs by name); None otherwise, or where the text
    names no flags."""
    fields = {}
    for line in cpuinfo.splitlines():
        if not line.strip():
            break  # the first processor's block ends
        name, _, value = line.partition(":")
        fields.setdefault(name.strip(), value.strip())
    if fields.get("vendor_id", "GenuineIntel") == "GenuineIntel" or "flags" not in fields:
        return None
    target, needs = AVX512_TARGET
    return target if needs <= set(fields["flags"].split()) else None


_probed: dict[int, str] = {}
_probing = threading.Lock()


def builds_kernels(device: cl.Device) -> str:
    """Whether ``device`` builds a kernel at all: ``""`` when it does, else its build log.

    Probed once per device and process (a few ms with PoCL's kernel cache warm).
    """
    with _probing:
        if device.int_ptr not in _probed:
            _probed[device.int_ptr] = _probe(device)
        return _probed[device.int_ptr]


def _probe(device: cl.Device) -> str:
    try:
        context = cl.Context([device])
        program = cl.Program(context, PROBE_SOURCE)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", cl.CompilerWarning)
            program.build()
    except cl.Error as error:
        log = str(error)
        errors = [line.strip() for line in log.splitlines() if "error:" in line]
        return "; ".join(dict.fromkeys(errors)) or " ".join(log.split())
    return ""
