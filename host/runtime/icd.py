"""Optional OpenCL runtimes from PyPI, registered with the ICD loader by foveacl itself.

``pip install foveacl[intel]`` brings Intel's OpenCL CPU runtime (``libintelocl.so``) and its FPGA
Emulation Platform (``libintelocl_emu.so``) into the environment's ``lib/`` folder (both have
RUNPATH ``$ORIGIN``, so they find their own libraries).  The ``.icd`` files those wheels ship name
a path of their build machine, so the ICD loader would not find them; :func:`register_runtimes`
writes ``.icd`` files of its own, one line each (the library's absolute path), into a cache folder
and points ``OCL_ICD_VENDORS`` at that folder, before the first platform query of the process
(:mod:`foveacl.runtime.device` calls it).

Appended, never replaced.  The loader reads one vendors folder (or one library) from
``OCL_ICD_VENDORS``, else ``/etc/OpenCL/vendors``; the cache folder therefore also holds every ICD
the loader would have read without it, so no platform seen before disappears.  pyopencl's
embedded PoCL is found as before (the loader reads it from pyopencl's own folder, after the
vendors folder).  Child processes inherit the variable; registering again there finds the same
libraries and writes the same folder.  ``FOVEACL_OPTIONAL_RUNTIMES=0`` leaves the loader alone.

With Intel's CPU runtime, on an AVX-512 CPU of another vendor, registering also names that
runtime's target (``CL_CONFIG_CPU_TARGET_ARCH=skx``) unless it is set already: left to itself on
such a CPU it does not know, the runtime's compiler aborts the process
(:mod:`foveacl.runtime.host_cpu`).
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
from pathlib import Path

from foveacl.runtime.host_cpu import INTEL_CPU_TARGET, intel_cpu_target

RUNTIMES = {
    "intel-cpu": "libintelocl.so",
    "intel-fpga-emulator": "libintelocl_emu.so",
}
"""The optional runtimes: ICD name and the library their wheels install into ``<prefix>/lib``."""

SYSTEM_VENDORS = Path("/etc/OpenCL/vendors")
"""Where the ICD loader looks when ``OCL_ICD_VENDORS`` is unset."""

CPUINFO = Path("/proc/cpuinfo")
"""Where Linux describes the host CPU (its vendor and flags)."""

OFF = "FOVEACL_OPTIONAL_RUNTIMES"
"""Set to ``0`` to register nothing."""

_registered: list[Path] = []


def runtime_libraries(prefix: str | Path | None = None) -> dict[str, Path]:
    """The optional runtimes installed in ``prefix`` (default: this environment), by ICD name."""
    lib = Path(prefix or sys.prefix) / "lib"
    return {name: lib / so for name, so in RUNTIMES.items() if (lib / so).is_file()}


def _previous_icds(vendors: str | None) -> dict[str, str]:
    """The ICDs the loader reads without foveacl: ``.icd`` file name -> its library line."""
    if vendors and Path(vendors).is_file() and not vendors.endswith(".icd"):
        return {f"{Path(vendors).name}.icd": vendors}  # OCL_ICD_VENDORS named a library
    folder = Path(vendors) if vendors else SYSTEM_VENDORS
    files = (
        [folder] if folder.is_file() else sorted(folder.glob("*.icd")) if folder.is_dir() else []
    )
    found = {}
    for icd in files:
        line = icd.read_text(errors="replace").strip()
        if line:
            found[icd.name] = line
    return found


def cache_root() -> Path:
    """foveacl's cache folder: ``$XDG_CACHE_HOME/foveacl``, else ``~/.cache/foveacl``."""
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "foveacl"


def vendors_folder(libraries: dict[str, Path], previous: str | None) -> Path:
    """The vendors folder of ``previous`` (what ``OCL_ICD_VENDORS`` named) and ``libraries``.

    Written once under :func:`cache_root`, named by its content, each ``.icd`` file whole (a
    temporary file renamed), so concurrent processes share it safely.
    """
    icds = _previous_icds(previous)
    named = set(icds.values())
    icds.update({f"foveacl-{n}.icd": str(p) for n, p in libraries.items() if str(p) not in named})
    text = "".join(f"{name}\n{line}\n" for name, line in sorted(icds.items()))
    folder = cache_root() / "icd" / hashlib.sha256(text.encode()).hexdigest()[:16]
    folder.mkdir(parents=True, exist_ok=True)
    for name, line in icds.items():
        if not (folder / name).is_file():
            with tempfile.NamedTemporaryFile("w", dir=folder, delete=False) as part:
                part.write(line + "\n")
            os.replace(part.name, folder / name)
    return folder


def register_runtimes() -> Path | None:
    """Make the optional runtimes of this environment visible to the ICD loader, once (and name
    the target of Intel's CPU runtime on an AVX-512 CPU of another vendor).

    Returns
    -------
    pathlib.Path or None
        The vendors folder ``OCL_ICD_VENDORS`` now names; None when no optional runtime is
        installed (or ``FOVEACL_OPTIONAL_RUNTIMES=0``), and the loader is left as it was.
    """
    if _registered:
        return _registered[0]
    libraries = runtime_libraries()
    if os.environ.get(OFF) == "0" or not libraries:
        return None
    folder = vendors_folder(libraries, os.environ.get("OCL_ICD_VENDORS"))
    os.environ["OCL_ICD_VENDORS"] = str(folder)
    if "intel-cpu" in libraries and INTEL_CPU_TARGET not in os.environ and CPUINFO.is_file():
        target = intel_cpu_target(CPUINFO.read_text(errors="replace"))
        if target:
            os.environ[INTEL_CPU_TARGET] = target
    _registered.append(folder)
    return folder
