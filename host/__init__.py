"""foveacl: the see-and-avoid fovea processors of Zarandy et al. as an OpenCL kernel suite.

>>> from foveacl import open_device, gray, binary
>>> dev = open_device()                      # PoCL's CPU device unless PYOPENCL_CTX says otherwise
>>> smooth = gray.local_average(foveas)      # (N, 128, 128) float32 or uint8 in, float32 out
>>> mask = gray.threshold(smooth, 40.0)      # packed binary foveas, bool out
>>> mask, flags = binary.erode(mask, flags=True)

The OpenCL names below are imported on first use, so that the layers without OpenCL (the
evaluation, the simulator, parameter checks) load none of it.
"""

from __future__ import annotations

import importlib

from foveacl.errors import (
    DeviceError,
    FoveaclError,
    InputTypeError,
    InputValueError,
    Interrupted,
    KernelBuildError,
    NonTerminatingProgramError,
    NoOpenCLPlatformError,
)

_LAZY = {
    "BinaryBatch": "foveacl.runtime.batch",
    "GrayBatch": "foveacl.runtime.batch",
    "DeviceContext": "foveacl.runtime.device",
    "default_device": "foveacl.runtime.device",
    "list_devices": "foveacl.runtime.device",
    "open_device": "foveacl.runtime.device",
    "Flags": "foveacl.runtime.status",
}
"""The OpenCL names of the package and the module each comes from."""
_LAZY_MODULES = {"binary": "foveacl.ops.binary", "gray": "foveacl.ops.gray"}
"""The op modules the package offers as attributes."""

__all__ = [
    "BinaryBatch",
    "DeviceContext",
    "DeviceError",
    "Flags",
    "FoveaclError",
    "GrayBatch",
    "InputTypeError",
    "InputValueError",
    "Interrupted",
    "KernelBuildError",
    "NoOpenCLPlatformError",
    "NonTerminatingProgramError",
    "binary",
    "default_device",
    "gray",
    "list_devices",
    "open_device",
]

__version__ = "0.1.0"


def __getattr__(name: str) -> object:
    """Import one of the OpenCL names on first use (PEP 562), then keep it as an attribute."""
    if name in _LAZY_MODULES:
        value = importlib.import_module(_LAZY_MODULES[name])
    elif name in _LAZY:
        value = getattr(importlib.import_module(_LAZY[name]), name)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The module's names, the ones not imported yet included."""
    return sorted({*globals(), *__all__})
