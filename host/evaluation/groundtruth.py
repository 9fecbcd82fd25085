"""Ground truth of the sequences to evaluate: our simulator's folders and the AOT dataset's JSON.

Two layouts are read, each into one :class:`GroundTruth` per sequence:

- **Our sequence folder** (what ``foveacl simulate`` writes): ``img/`` with one image per frame
  (taken in name order, frame 1 first), ``gt/gt.txt`` with MOTChallenge rows
  ``frame,id,x,y,w,h,...`` (frames from 1; only frames where an object is visible have a row) and
  ``meta.json`` with ``fps``, ``camera`` ``{width, height}`` and one ``frames`` entry per frame
  carrying ``range`` (m) and ``time_to_collision`` (s) of the intruder.  Every object of gt.txt is
  taken to be that intruder: its range and time to collision are the frame's.
- **The Airborne Object Tracking (AOT) dataset** of Amazon Prime Air's challenge: its
  ``groundtruth.json``, read by :mod:`~foveacl.evaluation.aotgroundtruth` (see there), in the given
  folder, in its ``ImageSets/``, or in several part folders below it (``part1/``, ``part2/``...,
  each with its ``ImageSets/groundtruth.json``, as the challenge's starter kit downloads them).

Everything that is wrong is a ``ValueError`` naming the file and the line (gt.txt, JSON syntax),
or the file and the entry (a JSON field).
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np

from foveacl.errors import InputValueError
from foveacl.evaluation.aotgroundtruth import AOT_FILE, load_aot
from foveacl.evaluation.motfile import read_mot_rows
from foveacl.evaluation.truth import GroundTruth, check_sizes, read_json
from foveacl.io.frames import IMAGE_SUFFIXES, image_files

__all__ = ["GroundTruth", "discover", "load_aot", "load_sequence"]


def discover(path: str | Path) -> list[GroundTruth]:
    """Every sequence under ``path``, sorted by name.

    ``path`` is one sequence folder (it holds ``meta.json``, ``gt/`` or ``img/``), a folder of
    such folders (hidden ones left out), an AOT folder (``groundtruth.json`` in it or in its
    ``ImageSets/``), or a folder of AOT part folders.

    Raises
    ------
    ValueError
        ``path`` is not a folder, holds no sequence, two sequences have one name, or a
        sequence's files are missing or malformed (the message names the file and line).
    """
    root = Path(path)
    if not root.is_dir():
        raise InputValueError(f"{root}: not a folder of sequences")
    if _aot_file(root) is not None:
        return load_aot(_aot_file(root))
    if _is_sequence(root):
        return [load_sequence(root)]
    truth = []
    # hidden folders left out: a render's staged .NAME.XXXXXXXX.partial among them
    for child in sorted(c for c in root.iterdir() if c.is_dir() and not c.name.startswith(".")):
        if _aot_file(child) is not None:
            truth += load_aot(_aot_file(child))
        elif _is_sequence(child):
            truth.append(load_sequence(child))
    if not truth:
        raise InputValueError(
            f"{root}: no sequences: expected a folder with gt/gt.txt, meta.json and img/, "
            f"sub-folders of such folders, or an AOT {AOT_FILE} (in it, in its ImageSets/, or "
            f"in part folders below it)"
        )
    return _unique(truth)


def _aot_file(folder: Path) -> Path | None:
    for candidate in (folder / AOT_FILE, folder / "ImageSets" / AOT_FILE):
        if candidate.is_file():
            return candidate
    return None


def _unique(truth: list[GroundTruth]) -> list[GroundTruth]:
    """The sequences sorted by name; ValueError when two have one name."""
    truth = sorted(truth, key=lambda gt: gt.name)
    for first, second in itertools.pairwise(truth):
        if first.name == second.name:
            raise InputValueError(
                f"sequence {first.name} is in both {first.source} and {second.source}"
            )
    return truth


def _is_sequence(folder: Path) -> bool:
    return any((folder / part).exists() for part in ("meta.json", "gt", "img"))


def load_sequence(folder: str | Path) -> GroundTruth:
    """Read one of our sequence folders (``img/``, ``gt/gt.txt``, ``meta.json``).

    Raises
    ------
    ValueError
        A missing file, a malformed line or entry (named by file and line), a frame number
        outside the sequence, frames that are not all of the camera's size, or as many images
        as meta.json has frames.
    """
    folder = Path(folder)
    meta_path, gt_path = folder / "meta.json", folder / "gt" / "gt.txt"
    for needed in (meta_path, gt_path):
        if not needed.is_file():
            raise InputValueError(f"{folder}: no ground truth file {needed}")
    meta = read_json(meta_path)
    try:
        fps = float(meta["fps"])
        width, height = int(meta["camera"]["width"]), int(meta["camera"]["height"])
        entries = meta["frames"]
        ranges = np.array([_number(entry["range"]) for entry in entries])
        ttcs = np.array([_number(entry["time_to_collision"]) for entry in entries])
    except (KeyError, TypeError, ValueError) as error:
        raise InputValueError(
            f"{meta_path}: expected fps, camera {{width, height}} and frames with range and "
            f"time_to_collision ({type(error).__name__}: {error})"
        ) from None
    if not entries or fps <= 0 or width < 1 or height < 1:
        raise InputValueError(f"{meta_path}: expected frames, a positive fps and a camera size")
    boxes, ignored = _read_gt_txt(gt_path, len(entries))
    files = _image_files(folder / "img")
    if len(files) != len(entries):
        raise InputValueError(
            f"{folder / 'img'}: holds {len(files)} images, {meta_path} describes "
            f"{len(entries)} frames"
        )
    check_sizes(files, width, height)
    ids = sorted({int(object_id) for object_id in boxes[:, 1]})
    boxes[:, 1] = [ids.index(int(object_id)) for object_id in boxes[:, 1]]
    index = boxes[:, 0].astype(int) - 1
    return GroundTruth(
        folder.name, gt_path, len(entries), fps, width, height, boxes,
        tuple(str(object_id) for object_id in ids), ranges[index], ttcs[index],
        folder / "img", tuple(files), np.arange(1, len(entries) + 1),
        np.full(len(boxes), np.nan), tuple(path.name for path in files), ignored,
        _conditions(meta),
    )  # fmt: skip


def _conditions(meta: dict) -> dict[str, str]:
    """The sky, visibility (km) and intruder kind that ``meta.json`` names, where it does."""
    conditions = {}
    if isinstance(meta.get("sky"), str):
        conditions["sky"] = meta["sky"]
    visibility = meta.get("visibility_m")
    if isinstance(visibility, int | float) and math.isfinite(visibility) and visibility > 0:
        conditions["visibility"] = f"{visibility / 1000:g} km"
    intruder = meta.get("intruder")
    if isinstance(intruder, dict) and isinstance(intruder.get("kind"), str):
        conditions["intruder"] = intruder["kind"]
    return conditions


def _number(value: object) -> float:
    """A number of meta.json: ``null`` (an empty sky's range, say) is NaN."""
    return math.nan if value is None else float(value)


def _read_gt_txt(path: Path, frames: int) -> tuple[np.ndarray, np.ndarray]:
    """MOTChallenge ground truth: the rows to count as ``frame, id, x, y, w, h``, and those not to
    (``consider`` 0, the seventh column) as ``frame, x, y, w, h``."""
    rows = [
        row + [1.0] * (7 - len(row))
        for row in read_mot_rows(path, frames, 7, "object", optional="")
    ]
    table = np.array(rows, dtype=np.float64).reshape(-1, 7)
    considered = table[:, 6] != 0
    return table[considered, :6], table[~considered][:, [0, 2, 3, 4, 5]]


def _image_files(folder: Path) -> list[Path]:
    if not folder.is_dir():
        raise InputValueError(f"{folder}: no image folder")
    files = image_files(folder)
    if not files:
        raise InputValueError(f"{folder}: no images ({', '.join(IMAGE_SUFFIXES)})")
    return files
