"""The Airborne Object Tracking challenge's results file: read and written as its code does.

A results file is a JSON list (``.json``, or gzip-compressed ``.json.gz``) of
``{"img_name": NAME, "detections": [{"n", "x", "y", "w", "h", "s", "track_id" | "object_id"}]}``:
the image by its name in the ground truth, and per detection its class name ``n``, its box, its
score ``s`` and optionally the id of its track (or of its object).  ``x, y`` is the box's
**centre**: the challenge's metric code takes ``det_left = x - w / 2`` and ``det_top = y - h / 2``
(starter kit, ``core/metrics/airborne_metrics/match_groundtruth_results.py``,
``augment_with_detection_top_bottom_left_right``; ``core/metrics/README.md`` says so too).  An
image may have several entries (the kit's ``evaluator/airborne_detection.py`` writes one per
detection).

Ids are taken as the code takes them (``match_groundtruth_results.py``, ``run``): ``track_id``
when the file has it, else ``object_id``, else every detection is its own track.  Here a file
must give the id it uses to every detection (the code would leave the others without one).
Ids that are not all integers (strings, say) are numbered 1, 2, ... in the order they appear.
"""

from __future__ import annotations

import gzip
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from foveacl.errors import InputValueError

ID_FIELDS = ("track_id", "object_id")
"""The id fields a detection may carry, in the order the challenge's code prefers them."""
CLASS_NAME = "airborne"
"""The class name ``n`` that :func:`results_json` writes."""


@dataclass(frozen=True)
class Detections:
    """The detections of a results file, one per row.

    Attributes
    ----------
    images : tuple of str
        Each detection's ``img_name``.
    boxes : numpy.ndarray
        ``(N, 4)`` float64 ``left, top, w, h`` (the file's centres moved to the corner).
    scores : numpy.ndarray
        ``(N,)`` the detections' ``s``.
    tracks : numpy.ndarray
        ``(N,)`` int64 track ids (see the module docstring).
    id_field : str
        ``"track_id"``, ``"object_id"``, or ``""`` when the detections carry no id.
    """

    images: tuple[str, ...]
    boxes: np.ndarray
    scores: np.ndarray
    tracks: np.ndarray
    id_field: str


def read_results(path: str | Path) -> Detections:
    """Read an AOT results file.

    Raises
    ------
    ValueError
        The file is not JSON (with its line), not a list of ``{img_name, detections}``, or a
        detection lacks a number among ``x, y, w, h, s``, has no positive ``w, h``, a negative
        ``s``, or lacks the id that other detections have; the message names the file and the
        entry.
    """
    path = Path(path)
    entries = _load(path)
    if not isinstance(entries, list):
        raise InputValueError(f"{path}: expected a JSON list of {{img_name, detections}}")
    flat = [
        (entry["img_name"], f"{path}: [{i}].detections[{j}]", detection)
        for i, entry in enumerate(entries)
        for j, detection in enumerate(_detections(f"{path}: [{i}]", entry))
    ]
    id_field = next((f for f in ID_FIELDS if any(f in d for _n, _w, d in flat)), "")
    rows = [_detection(where, detection, id_field) for _name, where, detection in flat]
    boxes = np.array([row[:4] for row in rows], dtype=np.float64).reshape(-1, 4)
    boxes[:, :2] -= boxes[:, 2:] / 2
    ids = [row[5] for row in rows] if id_field else list(range(1, len(rows) + 1))
    return Detections(
        tuple(name for name, _where, _d in flat), boxes,
        np.array([row[4] for row in rows], dtype=np.float64), _track_numbers(ids), id_field,
    )  # fmt: skip


def _load(path: Path) -> object:
    opener = gzip.open if path.name.endswith(".gz") else open
    try:
        with opener(path, "rt", encoding="utf-8") as handle:
            return json.load(handle)
    except json.JSONDecodeError as error:
        raise InputValueError(f"{path}:{error.lineno}: not valid JSON: {error.msg}") from None
    except (OSError, UnicodeDecodeError, EOFError) as error:
        raise InputValueError(f"{path}: cannot read it: {error}") from None


def _detections(where: str, entry: object) -> list:
    if (
        not isinstance(entry, dict)
        or not isinstance(entry.get("img_name"), str)
        or not isinstance(entry.get("detections"), list)
    ):
        raise InputValueError(f"{where}: expected {{img_name: str, detections: [...]}}")
    return entry["detections"]


def _detection(where: str, detection: object, id_field: str) -> tuple:
    """(x, y, w, h, s, id) of one detection, checked."""
    if not isinstance(detection, dict):
        raise InputValueError(f"{where}: expected an object {{n, x, y, w, h, s}}")
    values = [detection.get(key) for key in "xywhs"]
    if not all(_is_number(v) and math.isfinite(v) for v in values):
        raise InputValueError(f"{where}: expected numbers x, y, w, h, s, got {detection}")
    if values[2] <= 0 or values[3] <= 0:
        raise InputValueError(f"{where}: the box's w and h must be positive, got {detection}")
    if values[4] < 0:
        raise InputValueError(f"{where}: the score s must be at least 0, got {detection}")
    if id_field and detection.get(id_field) is None:
        raise InputValueError(
            f"{where}: no {id_field}, which other detections of the file have: give every "
            f"detection one, or none"
        )
    return (*values, detection.get(id_field))


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _track_numbers(ids: list) -> np.ndarray:
    """Integer track ids: the ids themselves when all are integers, else 1, 2, ... by first
    appearance."""
    if all(_is_number(v) and float(v).is_integer() and abs(v) < 2**53 for v in ids):
        return np.array([int(v) for v in ids], dtype=np.int64)
    numbers: dict[object, int] = {}
    return np.array(
        [numbers.setdefault(json.dumps(v), len(numbers) + 1) for v in ids], dtype=np.int64
    )


def results_json(rows: np.ndarray, image_names: Sequence[str]) -> bytes:
    """An AOT results file of MOTChallenge ``rows`` (``frame, id, left, top, w, h, conf, ...``).

    ``image_names[k]`` is frame ``k + 1``'s ``img_name``; ``x, y`` are written as the box's
    centre, ``s`` is the row's confidence and ``track_id`` its id.  One entry per image with a
    detection, in frame order.
    """
    entries: dict[int, list[dict]] = {}
    for frame, track, left, top, w, h, conf, *_unused in np.asarray(rows, dtype=np.float64):
        entries.setdefault(int(frame), []).append(
            {"n": CLASS_NAME, "x": left + w / 2, "y": top + h / 2, "w": w, "h": h, "s": conf,
             "track_id": int(track)}
        )  # fmt: skip
    lines = [
        json.dumps({"img_name": image_names[frame - 1], "detections": detections})
        for frame, detections in sorted(entries.items())
    ]
    return ("[\n" + ",\n".join(lines) + "\n]\n").encode() if lines else b"[]\n"
