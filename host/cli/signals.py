"""SIGINT and SIGTERM on the command line: stop cleanly, say so in one line, exit 128 + N.

Every sub-command runs inside :func:`signals_raise`: either signal raises
:class:`~foveacl.errors.Interrupted` where the command is, its staged outputs are removed
(:class:`foveacl.io.outputs.Outputs`), so the earlier files stay as they were, and the command
line ends with one line and status 130 (SIGINT) or 143 (SIGTERM).  ``foveacl detect`` asks its
frame loop to stop instead (:class:`StopRequest`): it finishes the current frame and writes what
the frames done give.  Handlers are installed from the main thread only (Python runs signal
handlers there); elsewhere the block runs with the handlers it finds.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator
from types import FrameType, TracebackType

from foveacl.errors import Interrupted

SIGNALS = (signal.SIGINT, signal.SIGTERM)
EXIT_SIGNAL_BASE = 128
"""A command stopped by signal N exits with status 128 + N."""

Handler = Callable[[int, FrameType | None], None]


@contextlib.contextmanager
def _handlers(handler: Handler) -> Iterator[None]:
    """``handler`` for :data:`SIGNALS` inside the block, the earlier handlers after it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    earlier = {number: signal.signal(number, handler) for number in SIGNALS}
    try:
        yield
    finally:
        for number, previous in earlier.items():
            signal.signal(number, previous)


def _raise(signum: int, _frame: FrameType | None) -> None:
    raise Interrupted(signum)


@contextlib.contextmanager
def signals_raise() -> Iterator[None]:
    """Inside the block, SIGINT and SIGTERM raise :class:`~foveacl.errors.Interrupted`."""
    with _handlers(_raise):
        yield


class StopRequest:
    """A context manager: the first SIGINT or SIGTERM inside it asks the work to stop.

    The first signal sets :attr:`event` (the work looks at it when it can stop cleanly) and is
    kept in :attr:`signum`; a second one raises :class:`~foveacl.errors.Interrupted` at once, as
    outside the block.
    """

    def __init__(self) -> None:
        self.event = threading.Event()
        self.signum: int | None = None
        self._installed: contextlib.AbstractContextManager | None = None

    def _handle(self, signum: int, _frame: FrameType | None) -> None:
        if self.signum is not None:
            raise Interrupted(signum)
        self.signum = signum
        self.event.set()

    def __enter__(self) -> StopRequest:
        self._installed = _handlers(self._handle)
        self._installed.__enter__()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self._installed.__exit__(kind, error, traceback)

    @property
    def name(self) -> str:
        """The signal's name, e.g. ``SIGTERM`` (empty when none came)."""
        return signal.Signals(self.signum).name if self.signum is not None else ""
