"""The MOTChallenge text format that ground truth and result files share."""

from __future__ import annotations

import math
from pathlib import Path

from foveacl.errors import InputValueError


def read_mot_rows(
    path: Path, frames: int, columns: int, what: str, optional: str = "[,conf]"
) -> list[list[float]]:
    """The rows of a MOTChallenge file: ``frame, id, x, y, w, h`` and up to ``columns`` numbers.

    Parameters
    ----------
    path : Path
    frames : int
        Frames of the sequence; every frame number must lie in 1 to ``frames``.
    columns : int
        Numbers read from each line (at least the six of the box).
    what : str
        What an id names, for the messages: ``"object"`` or ``"track"``.
    optional : str
        How the messages name the columns after the box.

    Raises
    ------
    ValueError
        A file that cannot be read as text, a line that is not at least six numbers, a
        non-integer frame or id, a frame outside the sequence, a box without positive size, or
        one id twice in a frame; the message names the file and the line.
    """
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as error:
        raise InputValueError(f"{path}: cannot read it as text: {error}") from None
    rows, seen = [], set()
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            values = [float(field) for field in line.split(",")[:columns]]
        except ValueError:
            values = []
        if len(values) < 6 or not all(math.isfinite(v) for v in values):
            expected = "frame,id,x,y,w,h" + (optional if columns > 6 else "")
            raise InputValueError(f"{path}:{number}: expected {expected} numbers, got {line!r}")
        frame, identity = values[0], values[1]
        if frame != int(frame) or identity != int(identity):
            raise InputValueError(f"{path}:{number}: frame and id must be integers, got {line!r}")
        if not 1 <= frame <= frames:
            raise InputValueError(
                f"{path}:{number}: frame {int(frame)} is outside the sequence's frames "
                f"1 to {frames}"
            )
        if values[4] <= 0 or values[5] <= 0:
            raise InputValueError(f"{path}:{number}: the box's w and h must be positive")
        if (frame, identity) in seen:
            raise InputValueError(
                f"{path}:{number}: {what} {int(identity)} twice in frame {int(frame)}"
            )
        seen.add((frame, identity))
        rows.append(values)
    return rows
