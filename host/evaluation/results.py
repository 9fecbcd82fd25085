"""Tracker results in MOTChallenge form: one ``SEQUENCE.txt`` per sequence in a folder.

Each line is ``frame,id,x,y,w,h[,conf[,...]]``: frame numbers from 1, the track id, the box's
top-left corner and size in pixels and a confidence (1 when absent); further fields are ignored.
This is what ``detect_sequence`` returns and what the MOTChallenge benchmark takes.  An empty file
is a result without a single report.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from host.evaluation.groundtruth import GroundTruth

COLUMNS = 10
"""Rows are returned as ``frame, id, x, y, w, h, conf, -1, -1, -1``."""


def result_file(folder: str | Path, sequence: GroundTruth) -> Path:
    """The result file of ``sequence`` in ``folder``; ValueError when it is missing."""
    path = Path(folder) / f"{sequence.name}.txt"
    if not path.is_file():
        raise ValueError(f"{folder}: no result file {path.name} for sequence {sequence.name}")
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
    path = Path(path)
    rows, seen = [], set()
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip():
            continue
        fields = line.split(",")
        try:
            values = [float(field) for field in fields[:7]]
        except ValueError:
            values = []
        if len(values) < 6 or not all(math.isfinite(v) for v in values):
            raise ValueError(
                f"{path}:{number}: expected frame,id,x,y,w,h[,conf] numbers, got {line!r}"
            )
        frame, track = values[0], values[1]
        if frame != int(frame) or track != int(track):
            raise ValueError(f"{path}:{number}: frame and id must be integers, got {line!r}")
        if not 1 <= frame <= frames:
            raise ValueError(
                f"{path}:{number}: frame {int(frame)} is outside the sequence's frames "
                f"1 to {frames}"
            )
        if values[4] <= 0 or values[5] <= 0:
            raise ValueError(f"{path}:{number}: the box's w and h must be positive")
        if (frame, track) in seen:
            raise ValueError(f"{path}:{number}: track {int(track)} twice in frame {int(frame)}")
        seen.add((frame, track))
        conf = values[6] if len(values) > 6 else 1.0
        rows.append([*values[:6], conf, -1.0, -1.0, -1.0])
    return np.array(rows, dtype=np.float64).reshape(-1, COLUMNS)
