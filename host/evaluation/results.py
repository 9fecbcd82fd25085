"""Tracker results in MOTChallenge form: one ``SEQUENCE.txt`` per sequence in a folder.

Each line is ``frame,id,x,y,w,h[,conf[,...]]``: frame numbers from 1, the track id, the box's
top-left corner and size in pixels and a confidence (1 when absent); further fields are ignored.
This is what ``detect_sequence`` returns and what the MOTChallenge benchmark takes.  An empty file
is a result without a single report.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from foveacl.errors import InputValueError
from foveacl.evaluation.groundtruth import GroundTruth
from foveacl.evaluation.motfile import read_mot_rows

COLUMNS = 10
"""Rows are returned as ``frame, id, x, y, w, h, conf, -1, -1, -1``."""


def result_file(folder: str | Path, sequence: GroundTruth) -> Path:
    """The result file of ``sequence`` in ``folder``; ValueError when it is missing."""
    path = Path(folder) / f"{sequence.name}.txt"
    if not path.is_file():
        raise InputValueError(f"{folder}: no result file {path.name} for sequence {sequence.name}")
    return path


def load_results(path: str | Path, frames: int) -> np.ndarray:
    """Read a MOTChallenge result file of a sequence of ``frames`` frames.

    Returns
    -------
    numpy.ndarray
        ``(N, 10)`` float64 rows ``frame, id, x, y, w, h, conf, -1, -1, -1``.

    Raises
    ------
    ValueError
        A line that is not at least six numbers, a frame number outside 1 to ``frames``, a
        non-integer frame or id, a box without positive size, or one track id twice in a frame;
        the message names the file and the line.
    """
    rows = [
        [*values[:6], values[6] if len(values) > 6 else 1.0, -1.0, -1.0, -1.0]
        for values in read_mot_rows(Path(path), frames, 7, "track")
    ]
    return np.array(rows, dtype=np.float64).reshape(-1, COLUMNS)
