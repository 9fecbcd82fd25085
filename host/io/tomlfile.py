"""Reading the TOML files of parameters and sweeps, with errors that name the file."""

from __future__ import annotations

import sys
from pathlib import Path

from foveacl.errors import InputValueError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


def read_toml(path: str | Path) -> tuple[dict, list[str]]:
    """The document of a TOML file, and its lines (for messages that name a key's line).

    Raises
    ------
    ValueError
        The file cannot be read, or is not valid TOML.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise InputValueError(f"{path}: cannot read: {error.strerror}") from None
    except UnicodeDecodeError as error:
        raise InputValueError(f"{path}: not valid TOML: not UTF-8 text ({error})") from None
    try:
        return tomllib.loads(text), text.splitlines()
    except tomllib.TOMLDecodeError as error:
        raise InputValueError(f"{path}: not valid TOML: {error}") from None
