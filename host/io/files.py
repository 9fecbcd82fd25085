"""Output files written whole or not at all."""

from __future__ import annotations

from pathlib import Path

from foveacl.io.outputs import StagedFile


def write_atomically(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file beside it and a rename.

    A reader never sees a half-written file, and an error leaves any earlier file as it was.

    Raises
    ------
    InputValueError
        The folder of ``path`` does not take files.
    """
    staged = StagedFile("path", Path(path))
    try:
        staged.write(data)
        staged.commit()
    except BaseException:
        staged.abort()
        raise
