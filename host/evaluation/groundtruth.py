"""Ground truth of the sequences to evaluate: our simulator's folders and the AOT dataset's JSON.

Two layouts are read, each into one :class:`GroundTruth` per sequence:

- **Our sequence folder** (what ``foveacl simulate`` writes): ``img/`` with one image per frame
  (taken in name order, frame 1 first), ``gt/gt.txt`` with MOTChallenge rows
  ``frame,id,x,y,w,h,...`` (frames from 1; only frames where an object is visible have a row) and
  ``meta.json`` with ``fps``, ``camera`` ``{width, height}`` and one ``frames`` entry per frame
  carrying ``range`` (m) and ``time_to_collision`` (s) of the intruder.  Every object of gt.txt is
  taken to be that intruder: its range and time to collision are the frame's.
- **The Airborne Object Tracking (AOT) dataset** of Amazon Prime Air's challenge: a
  ``groundtruth.json`` (in the given folder or in its ``ImageSets/``) holding
  ``{"metadata": ..., "samples": {FLIGHT_ID: {"metadata": {"fps", "resolution": {"width",
  "height"}, ...}, "entities": [...]}}}``, ``samples`` keyed by flight id as the challenge's
  ``pandas_utils.normalize_json_deeplearning_groundtruth_to_dataframe`` reads it.  Each entity
  is one image (``img_name``, ``blob.frame``) and, optionally, one labelled object in it: ``id``
  (``Airplane1``, ``Helicopter1``, ``Bird2``...), ``bb`` and, for the *planned* aircraft only,
  ``blob.range_distance_m``.  ``bb`` is read as ``[left, top, width, height]`` in pixels, as the
  challenge's metric code reads it (``gt_left = bb[0]``; the challenge page's text says
  ``[top, left, ...]``).  Frames are numbered 1, 2, ... in the order of the flight's sorted
  image names (they start with a timestamp), the order in which a detector takes the images of
  the flight's folder; images are looked for in ``Images/FLIGHT_ID/`` and ``FLIGHT_ID/`` beside
  the JSON's folder, and may be absent (results can still be evaluated).

Everything that is wrong is a ``ValueError`` naming the file and the line (gt.txt, JSON syntax),
or the file and the entry (a JSON field).
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from foveacl.errors import InputValueError
from foveacl.evaluation.motfile import read_mot_rows
from foveacl.io.frames import IMAGE_SUFFIXES, image_files

AOT_FILE = "groundtruth.json"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@dataclass(frozen=True)
class GroundTruth:
    """The annotated objects of one sequence.

    Attributes
    ----------
    name : str
        The sequence's name: its folder's name, or the AOT flight id.  Result files are
        ``NAME.txt``.
    source : Path
        The file the annotations came from (for messages).
    frames : int
        Frames in the sequence, numbered 1 to ``frames``.
    fps : float
        Frames per second.
    width, height : int
        Frame size in pixels.
    boxes : numpy.ndarray
        ``(M, 6)`` float64 rows ``frame, object, x, y, w, h``: ``object`` indexes :attr:`objects`,
        ``x, y`` is the top-left corner in pixels.
    objects : tuple of str
        Object names.
    range : numpy.ndarray
        ``(M,)`` range in metres of each box's object, NaN where unknown (AOT's unplanned objects).
    time_to_collision : numpy.ndarray
        ``(M,)`` seconds, NaN where unknown (always for AOT).
    images : Path or None
        The folder of the frames (in name order), or None when there are none.
    image_files : tuple of Path
        The frames' files, frame 1 first (empty without images).
    """

    name: str
    source: Path
    frames: int
    fps: float
    width: int
    height: int
    boxes: np.ndarray
    objects: tuple[str, ...]
    range: np.ndarray
    time_to_collision: np.ndarray
    images: Path | None
    image_files: tuple[Path, ...]

    @property
    def hours(self) -> float:
        """The sequence's duration in hours."""
        return self.frames / self.fps / 3600.0


def discover(path: str | Path) -> list[GroundTruth]:
    """Every sequence under ``path``, sorted by name.

    ``path`` is one sequence folder (it holds ``meta.json``, ``gt/`` or ``img/``), a folder of
    such folders, or an AOT folder (``groundtruth.json`` in it or in its ``ImageSets/``).

    Raises
    ------
    ValueError
        ``path`` is not a folder, holds no sequence, or a sequence's files are missing or
        malformed (the message names the file and line).
    """
    root = Path(path)
    if not root.is_dir():
        raise InputValueError(f"{root}: not a folder of sequences")
    for candidate in (root / AOT_FILE, root / "ImageSets" / AOT_FILE):
        if candidate.is_file():
            return load_aot(candidate)
    if _is_sequence(root):
        return [load_sequence(root)]
    folders = sorted(child for child in root.iterdir() if child.is_dir() and _is_sequence(child))
    if not folders:
        raise InputValueError(
            f"{root}: no sequences: expected a folder with gt/gt.txt, meta.json and img/, "
            f"sub-folders of such folders, or an AOT {AOT_FILE}"
        )
    return [load_sequence(folder) for folder in folders]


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
    meta = _read_json(meta_path)
    try:
        fps = float(meta["fps"])
        width, height = int(meta["camera"]["width"]), int(meta["camera"]["height"])
        entries = meta["frames"]
        ranges = np.array([float(entry["range"]) for entry in entries])
        ttcs = np.array([float(entry["time_to_collision"]) for entry in entries])
    except (KeyError, TypeError, ValueError) as error:
        raise InputValueError(
            f"{meta_path}: expected fps, camera {{width, height}} and frames with range and "
            f"time_to_collision ({type(error).__name__}: {error})"
        ) from None
    if not entries or fps <= 0 or width < 1 or height < 1:
        raise InputValueError(f"{meta_path}: expected frames, a positive fps and a camera size")
    boxes = _read_gt_txt(gt_path, len(entries))
    files = _image_files(folder / "img")
    if len(files) != len(entries):
        raise InputValueError(
            f"{folder / 'img'}: holds {len(files)} images, {meta_path} describes "
            f"{len(entries)} frames"
        )
    _check_sizes(files, width, height)
    ids = sorted({int(object_id) for object_id in boxes[:, 1]})
    boxes[:, 1] = [ids.index(int(object_id)) for object_id in boxes[:, 1]]
    index = boxes[:, 0].astype(int) - 1
    return GroundTruth(
        folder.name, gt_path, len(entries), fps, width, height, boxes,
        tuple(str(object_id) for object_id in ids), ranges[index], ttcs[index],
        folder / "img", tuple(files),
    )  # fmt: skip


def _read_json(path: Path) -> dict:
    try:
        document = json.loads(path.read_text())
    except json.JSONDecodeError as error:
        raise InputValueError(f"{path}:{error.lineno}: not valid JSON: {error.msg}") from None
    if not isinstance(document, dict):
        raise InputValueError(f"{path}:1: expected a JSON object")
    return document


def _read_gt_txt(path: Path, frames: int) -> np.ndarray:
    """MOTChallenge ground truth rows as ``frame, id, x, y, w, h``."""
    rows = read_mot_rows(path, frames, 6, "object")
    return np.array(rows, dtype=np.float64).reshape(-1, 6)


def _image_files(folder: Path) -> list[Path]:
    if not folder.is_dir():
        raise InputValueError(f"{folder}: no image folder")
    files = image_files(folder)
    if not files:
        raise InputValueError(f"{folder}: no images ({', '.join(IMAGE_SUFFIXES)})")
    return files


def _image_size(path: Path) -> tuple[int, int]:
    """Width and height of an image: from a PNG's header, or by decoding anything else."""
    with open(path, "rb") as handle:
        head = handle.read(24)
    if head[:8] == PNG_SIGNATURE and head[12:16] == b"IHDR":
        return struct.unpack(">II", head[16:24])
    image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise InputValueError(f"{path}: not a readable image")
    return image.shape[1], image.shape[0]


def _check_sizes(files: list[Path], width: int, height: int) -> None:
    for path in files:
        size = _image_size(path)
        if size != (width, height):
            raise InputValueError(
                f"{path}: a {size[0]}x{size[1]} frame; the sequence's frames are "
                f"{width}x{height} (frames of mixed sizes)"
            )


def load_aot(path: str | Path) -> list[GroundTruth]:
    """Read an Airborne Object Tracking ``groundtruth.json``: one :class:`GroundTruth` per flight.

    Raises
    ------
    ValueError
        Invalid JSON (with its line), a missing or malformed field (named by flight and entity
        index), a flight without images where its images folder exists, or images of another
        size than the flight's resolution.
    """
    path = Path(path)
    document = _read_json(path)
    samples = document.get("samples")
    if not isinstance(samples, dict) or not samples:
        raise InputValueError(f"{path}: expected 'samples': {{FLIGHT_ID: {{metadata, entities}}}}")
    root = path.parent.parent if path.parent.name == "ImageSets" else path.parent
    return [_aot_flight(path, root, str(flight), samples[flight]) for flight in sorted(samples)]


def _aot_flight(path: Path, root: Path, flight: str, sample: object) -> GroundTruth:
    where = f"{path}: samples[{flight!r}]"
    try:
        metadata = sample["metadata"]
        fps = float(metadata["fps"])
        width = int(metadata["resolution"]["width"])
        height = int(metadata["resolution"]["height"])
        entities = list(sample["entities"])
    except (KeyError, TypeError, ValueError) as error:
        raise InputValueError(
            f"{where}: expected metadata with fps and resolution {{width, height}}, and "
            f"entities ({type(error).__name__}: {error})"
        ) from None
    if fps <= 0 or not entities:
        raise InputValueError(f"{where}: expected a positive fps and at least one entity")
    names, labels, seen = set(), [], set()
    for i, entity in enumerate(entities):
        label = _aot_entity(f"{where}.entities[{i}]", entity)
        names.add(label[0])
        if label[1] is not None:
            if label[:2] in seen:
                raise InputValueError(f"{where}.entities[{i}]: {label[1]!r} twice in {label[0]}")
            seen.add(label[:2])
            labels.append(label)
    order = {name: k + 1 for k, name in enumerate(sorted(names))}
    objects = sorted({label[1] for label in labels})
    boxes = np.array(
        [[order[name], objects.index(object_id), *bb] for name, object_id, bb, _r in labels],
        dtype=np.float64,
    ).reshape(-1, 6)
    ranges = np.array([r for *_rest, r in labels], dtype=np.float64)
    images = next((f for f in (root / "Images" / flight, root / flight) if f.is_dir()), None)
    files: list[Path] = []
    if images is not None:
        files = image_files(images)
        if [p.name for p in files] != sorted(names):
            raise InputValueError(
                f"{images}: holds {len(files)} images, not the {len(names)} that {path} "
                f"lists for flight {flight}"
            )
        _check_sizes(files, width, height)
    return GroundTruth(
        flight, path, len(names), fps, width, height, boxes, tuple(objects), ranges,
        np.full(len(ranges), np.nan), images, tuple(files),
    )  # fmt: skip


def _aot_entity(where: str, entity: object) -> tuple[str, str | None, list[float], float]:
    """(image name, object id or None, bb, range or NaN) of one AOT entity."""
    if not isinstance(entity, dict) or not isinstance(entity.get("img_name"), str):
        raise InputValueError(f"{where}: expected an object with an img_name")
    if "id" not in entity:
        return entity["img_name"], None, [], math.nan
    blob = entity.get("blob") if isinstance(entity.get("blob"), dict) else {}
    bb, distance = entity.get("bb"), blob.get("range_distance_m")
    try:
        bb = [float(v) for v in bb]
        distance = math.nan if distance is None else float(distance)
    except (TypeError, ValueError):
        bb = []
    if len(bb) != 4 or not all(math.isfinite(v) for v in bb) or bb[2] <= 0 or bb[3] <= 0:
        raise InputValueError(
            f"{where}: object {entity['id']!r}: expected bb [left, top, w, h] with w, h > 0 and "
            f"a numeric blob.range_distance_m"
        )
    return entity["img_name"], str(entity["id"]), bb, distance
