"""Every exception foveacl raises on purpose, each naming what went wrong and how to fix it.

::

    FoveaclError
     +-- InputTypeError        an argument of the wrong type (also a TypeError)
     +-- InputValueError       an argument, file or parameter with a wrong value (also a ValueError)
     +-- DeviceError           the OpenCL side failed (also a RuntimeError)
     |    +-- NoOpenCLPlatformError
     |    +-- KernelBuildError
     |    +-- InterruptTimeoutError
     +-- NonTerminatingProgramError   a fovea program's loop did not settle (also a RuntimeError)

    Interrupted             SIGINT or SIGTERM stopped a command (a KeyboardInterrupt, no error)

``InputTypeError`` is also a ``ValueError``: foveacl 0.1 reported wrong types as ``ValueError``,
and code that catches that keeps working.  Anything else that escapes foveacl (a plain
``ValueError`` from inside NumPy, say) is a bug in foveacl, not bad input.

The command line maps them to exit statuses (see :mod:`foveacl.cli`): a ``FoveaclError`` ends a
command with status 2 and one line on standard error, never a traceback.
"""

from __future__ import annotations

import signal


class FoveaclError(Exception):
    """Base class of every error foveacl raises on purpose."""


class InputTypeError(FoveaclError, TypeError, ValueError):
    """An argument of the wrong type: the message names the argument and the type expected."""


class InputValueError(FoveaclError, ValueError):
    """An argument, a file or a parameter with a wrong value: the message names it."""


class DeviceError(FoveaclError, RuntimeError):
    """The OpenCL side failed: no device, a kernel that does not build, a device that stopped."""


class NoOpenCLPlatformError(DeviceError):
    """No OpenCL platform, or no device matching the requested spec, is available."""


class InterruptTimeoutError(DeviceError):
    """A unit raised no completion interrupt in time: the device stopped responding."""


class NonTerminatingProgramError(FoveaclError, RuntimeError):
    """A loop of a fovea program still changed its target after its pass limit, for some foveas."""


class KernelBuildError(DeviceError):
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


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM stopped a command: not an error, and so no :class:`FoveaclError`.

    A ``KeyboardInterrupt``, so that whatever handles Ctrl-C handles SIGTERM too.

    Parameters
    ----------
    signum : int
        The signal's number; the command line exits with status 128 + ``signum``.
    """

    def __init__(self, signum: int) -> None:
        self.signum = signum
        super().__init__(f"stopped by {signal.Signals(signum).name}")


def error_kind(error: BaseException) -> str:
    """The name to show for ``error``: Python's own kind for foveacl's errors (``ValueError``,
    ``TypeError``, ``RuntimeError``), the class name for any other exception."""
    if isinstance(error, FoveaclError):
        for base in type(error).__mro__:
            if base.__module__ == "builtins" and base not in (Exception, BaseException, object):
                return base.__name__
    return type(error).__name__
