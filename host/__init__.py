"""foveacl: the see-and-avoid fovea processors of Zarandy et al. as an OpenCL kernel suite.

>>> from foveacl import open_device, gray, binary
>>> dev = open_device()                      # PoCL's CPU device unless PYOPENCL_CTX says otherwise
>>> smooth = gray.local_average(foveas)      # (N, 128, 128) float32 or uint8 in, float32 out
>>> mask = gray.threshold(smooth, 40.0)      # packed binary foveas, bool out
>>> mask, flags = binary.erode(mask, flags=True)
"""

from foveacl.errors import FoveaclError, KernelBuildError, NoOpenCLPlatformError
from foveacl.ops import binary, gray
from foveacl.runtime.batch import BinaryBatch, GrayBatch
from foveacl.runtime.device import DeviceContext, default_device, list_devices, open_device
from foveacl.runtime.status import Flags

__all__ = [
    "BinaryBatch",
    "DeviceContext",
    "Flags",
    "FoveaclError",
    "GrayBatch",
    "KernelBuildError",
    "NoOpenCLPlatformError",
    "binary",
    "default_device",
    "gray",
    "list_devices",
    "open_device",
]

__version__ = "0.1.0"
