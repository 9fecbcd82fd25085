"""Exceptions raised by foveacl, each naming what went wrong and how to fix it."""

from __future__ import annotations


class FoveaclError(RuntimeError):
    """Base class of foveacl's own run-time errors (bad input raises ``ValueError``)."""


class NoOpenCLPlatformError(FoveaclError):
    """No OpenCL platform, or no device matching the requested spec, is available."""


class KernelBuildError(FoveaclError):
    """An OpenCL kernel source failed to build; carries the file name and the compiler's log.

    Parameters
    ----------
    kernel_file : str
        The ``.cl`` file, relative to the kernel root.
    options : list of str
        The build options that were used.
    log : str
        The device compiler's build log.
    """

    def __init__(self, kernel_file: str, options: list[str], log: str) -> None:
        self.kernel_file = kernel_file
        self.options = list(options)
        self.log = log
        super().__init__(
            f"building kernel file {kernel_file!r} with options {' '.join(options)!r} failed; "
            f"compiler log:\n{log.strip() or '(the compiler printed no log)'}"
        )
