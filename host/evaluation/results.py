"""Tracker results: MOTChallenge files (one ``SEQUENCE.txt`` per sequence in a folder), or the
Airborne Object Tracking challenge's results file, all turned into MOTChallenge rows.

A MOTChallenge line is ``frame,id,x,y,w,h[,conf[,...]]``: frame numbers from 1, the track id, the
box's top-left corner and size in pixels and a confidence (1 when absent); further fields are
ignored but the eighth: where it is positive, the track's estimate of the time to collision in
seconds (the 2D benchmark leaves that column, the 3D ``x``, at -1, and so do results without an
estimate).  This is what ``detect_sequence`` returns and what the MOTChallenge benchmark takes.  An
empty file is a result without a single report.

An AOT results file (:mod:`foveacl.io.aotjson`) holds every flight's detections by image name;
each goes to the flight and frame of its image, its score becomes the confidence.  Detections on
images that the ground truth does not list are dropped, as the challenge's code drops them
(``match_groundtruth_results.py``, ``run``: ``dropna(subset=['flight_id'])``), and a warning
counts them.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from foveacl.errors import InputValueError
from foveacl.evaluation.motfile import read_mot_rows
from foveacl.evaluation.truth import GroundTruth
from foveacl.io.aotjson import read_results

COLUMNS = 10
"""Rows are returned as ``frame, id, x, y, w, h, conf, ttc, -1, -1`` (``ttc`` -1: none)."""
TTC_COLUMN = 7
"""The column of a row's time-to-collision estimate (seconds; -1 or any value <= 0: none)."""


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
        ``(N, 10)`` float64 rows ``frame, id, x, y, w, h, conf, ttc, -1, -1`` (``ttc``: see
        :data:`TTC_COLUMN`).

    Raises
    ------
    ValueError
        A line that is not at least six numbers, a frame number outside 1 to ``frames``, a
        non-integer frame or id, a box without positive size, or one track id twice in a frame;
        the message names the file and the line.
    """
    rows = [
        [
            *values[:6],
            values[6] if len(values) > 6 else 1.0,
            values[7] if len(values) > 7 and values[7] > 0 else -1.0,
            -1.0,
            -1.0,
        ]
        for values in read_mot_rows(Path(path), frames, 8, "track")
    ]
    return np.array(rows, dtype=np.float64).reshape(-1, COLUMNS)


def load_aot_results(path: str | Path, truth: Sequence[GroundTruth]) -> dict[str, np.ndarray]:
    """Read an AOT results file: per sequence of ``truth`` its ``(N, 10)`` rows (see
    :func:`load_results`), its images' detections with their scores as the confidence.

    Raises
    ------
    ValueError
        A malformed file or detection (see :func:`foveacl.io.aotjson.read_results`), or one track
        id twice in an image.
    """
    detections = read_results(path)
    where = {name: (gt.name, k) for gt in truth for k, name in enumerate(gt.image_names, 1)}
    rows: dict[str, list[list[float]]] = {gt.name: [] for gt in truth}
    seen, dropped = set(), 0
    for image, box, score, track in zip(
        detections.images, detections.boxes, detections.scores, detections.tracks, strict=True
    ):
        if image not in where:
            dropped += 1
            continue
        if (image, track) in seen:
            raise InputValueError(
                f"{path}: {image}: {detections.id_field} {track} twice in one image"
            )
        seen.add((image, track))
        name, frame = where[image]
        rows[name].append([frame, track, *box, score, -1.0, -1.0, -1.0])
    if dropped:
        warnings.warn(
            f"{path}: {dropped} of {len(detections.images)} detections are on images that the "
            f"ground truth does not list; they are left out, as the challenge's code does",
            stacklevel=2,
        )
    return {name: np.array(r, dtype=np.float64).reshape(-1, COLUMNS) for name, r in rows.items()}
