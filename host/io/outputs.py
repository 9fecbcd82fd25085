"""A command's output files as one transaction: checked before the work, committed together.

A command opens :class:`Outputs` with its inputs and names every output before it reads a frame.
Each output is checked then (its folder exists and takes files, it is no folder where a file is
wanted and no file where a folder is, it is none of the inputs and no other output) and staged:
a temporary file, or folder, beside its target, named ``.NAME.XXXXXXXX.partial`` (a file keeps
its suffix, so that a video writer picks the container from it).  The work writes into the staged
paths.  :meth:`Outputs.commit` renames them onto their targets when the work is done or was
stopped cleanly; :meth:`Outputs.abort`, and any exception that leaves the ``with`` block, removes
them, so the earlier files stay as they were.  A process killed outright leaves ``.partial``
files beside the targets, never a half-written file at one.  SIGINT and SIGTERM that come during a
commit or an abort take effect when it is done, so neither is cut in half.

Folders come in two kinds: a folder of files that a run adds to (an overlay's PNGs: each is moved
in by a rename of its own), and a folder a run writes whole (a report: the staged folder takes the
target's place, and the earlier folder goes).  A folder written whole replaces only an earlier one
of its kind (holding its ``marker`` file), or an empty one, never a folder of other files.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Iterable, Iterator
from pathlib import Path
from types import TracebackType

from foveacl.errors import InputValueError

PARTIAL = ".partial"
"""The suffix of staged files and folders."""


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """SIGINT and SIGTERM that come inside the block go to their handlers after it.

    Python runs signal handlers in the main thread only, so elsewhere the block runs as it is.
    """
    numbers = (signal.SIGINT, signal.SIGTERM)
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    earlier = {number: signal.getsignal(number) for number in numbers}
    if any(handler is None for handler in earlier.values()):  # not set from Python: keep it
        yield
        return
    caught: list[int] = []
    for number in numbers:
        signal.signal(number, lambda signum, _frame: caught.append(signum))
    try:
        yield
    finally:
        for number, handler in earlier.items():
            signal.signal(number, handler)
        for signum in caught:
            signal.raise_signal(signum)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _absolute(path: Path) -> Path:
    """``path`` from the root, ``.`` and ``..`` taken out (symbolic links kept)."""
    return Path(os.path.abspath(path))


def _same(first: Path, second: Path) -> bool:
    """One path: equal once resolved, or one file under two names (a hard link)."""
    if first.resolve() == second.resolve():
        return True
    try:
        return os.path.samefile(first, second)
    except OSError:
        return False


class StagedFile:
    """An output file written to a temporary file beside it until committed.

    Attributes
    ----------
    target : Path
        Where the file goes.
    temporary : Path
        Where the work writes it (empty until then).
    """

    def __init__(self, option: str, target: Path) -> None:
        self.target = _absolute(target)
        folder = self.target.parent
        try:
            descriptor, name = tempfile.mkstemp(
                dir=folder, prefix=f".{self.target.name}.", suffix=PARTIAL + target.suffix
            )
        except OSError as error:
            raise InputValueError(
                f"{option} {target}: cannot write into {folder}: {error.strerror}"
            ) from None
        os.close(descriptor)
        self.temporary = Path(name)
        os.chmod(self.temporary, 0o666 & ~_umask())  # as an ordinary new file, not mkstemp's 0600

    def write(self, data: bytes) -> None:
        """The file's whole content."""
        self.temporary.write_bytes(data)

    def commit(self) -> None:
        os.replace(self.temporary, self.target)

    def abort(self) -> None:
        self.temporary.unlink(missing_ok=True)


class StagedFolder:
    """An output folder built in a temporary folder beside it until committed.

    Attributes
    ----------
    target : Path
    temporary : Path
        Where the work writes the folder's files.
    whole : bool
        Commit replaces the target folder (else moves each file into it).
    """

    def __init__(self, option: str, target: Path, whole: bool) -> None:
        self.target = _absolute(target)
        self.whole = whole
        folder = self.target.parent
        try:
            self.temporary = Path(
                tempfile.mkdtemp(dir=folder, prefix=f".{self.target.name}.", suffix=PARTIAL)
            )
        except OSError as error:
            raise InputValueError(
                f"{option} {target}: cannot write into {folder}: {error.strerror}"
            ) from None
        os.chmod(self.temporary, 0o777 & ~_umask())

    def commit(self) -> None:
        if not self.target.exists():
            os.replace(self.temporary, self.target)
        elif self.whole:
            earlier = Path(
                tempfile.mkdtemp(dir=self.temporary.parent, prefix=f".{self.target.name}.")
            )
            os.replace(self.target, earlier / self.target.name)
            os.replace(self.temporary, self.target)
            shutil.rmtree(earlier)
        else:
            for staged in sorted(self.temporary.rglob("*")):
                if staged.is_file():
                    moved = self.target / staged.relative_to(self.temporary)
                    moved.parent.mkdir(parents=True, exist_ok=True)
                    os.replace(staged, moved)
            shutil.rmtree(self.temporary)

    def abort(self) -> None:
        shutil.rmtree(self.temporary, ignore_errors=True)


class Outputs:
    """The outputs of one command run, checked and staged up front, committed together.

    Parameters
    ----------
    inputs : iterable of path
        What the run reads (files and folders): no output may be one of them, and a folder
        written whole may not hold one.

    Raises
    ------
    InputValueError
        From :meth:`file` and :meth:`folder`: an output that cannot be written, naming its option.
    """

    def __init__(self, inputs: Iterable[str | Path] = ()) -> None:
        self.inputs = [Path(path) for path in inputs if path is not None]
        self.staged: list[StagedFile | StagedFolder] = []

    def file(self, option: str, path: str | Path | None) -> StagedFile | None:
        """Stage the output file ``path`` of ``option`` (None: the option was not given)."""
        if path is None:
            return None
        target = self._check(option, Path(path))
        if target.is_dir():
            raise InputValueError(f"{option} {target}: is a folder; name a file")
        return self._stage(StagedFile(option, target))

    def folder(
        self, option: str, path: str | Path | None, *, marker: str | None = None
    ) -> StagedFolder | None:
        """Stage the output folder ``path`` of ``option``.

        Parameters
        ----------
        marker : str, optional
            Write the folder whole: it replaces an earlier folder that holds a file of this name
            (an earlier run's), or an empty one.  Without it, the files are added to the folder.
        """
        if path is None:
            return None
        target = self.check_folder(option, path, marker=marker)
        return self._stage(StagedFolder(option, target, whole=marker is not None))

    def check_folder(self, option: str, path: str | Path, *, marker: str | None = None) -> Path:
        """The checks of :meth:`folder`, staging nothing: for many outputs checked before any is
        staged.  Returns the target."""
        target = self._check(option, Path(path))
        if target.exists() and not target.is_dir():
            raise InputValueError(f"{option} {target}: is a file; name a folder")
        if marker is not None:
            self._check_replaceable(option, target, marker)
        return target

    def _check(self, option: str, target: Path) -> Path:
        folder = _absolute(target).parent
        if not folder.is_dir():
            raise InputValueError(f"{option} {target}: its folder {folder} does not exist")
        for given in self.inputs:
            if _same(target, given):
                raise InputValueError(f"{option} {target}: is an input of this run")
        for staged in self.staged:
            if _same(target, staged.target):
                raise InputValueError(f"{option} {target}: is another output of this run")
        return target

    def _check_replaceable(self, option: str, target: Path, marker: str) -> None:
        for given in self.inputs:
            if target.resolve() in given.resolve().parents:
                raise InputValueError(f"{option} {target}: holds {given}, an input of this run")
        if target.is_dir() and any(target.iterdir()) and not (target / marker).is_file():
            raise InputValueError(
                f"{option} {target}: a folder of other files (no {marker}); the run replaces the "
                "whole folder, so name a new one, an empty one or an earlier run's"
            )

    def _stage(self, staged: StagedFile | StagedFolder) -> StagedFile | StagedFolder:
        self.staged.append(staged)
        return staged

    def commit(self) -> None:
        """Move every staged output onto its target."""
        staged, self.staged = self.staged, []
        with _signals_deferred():
            for output in staged:
                output.commit()

    def abort(self) -> None:
        """Remove every staged output; the targets stay as they were."""
        staged, self.staged = self.staged, []
        with _signals_deferred():
            for output in staged:
                output.abort()

    def __enter__(self) -> Outputs:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.abort()  # whatever was not committed
