"""The Airborne Object Tracking (AOT) dataset's ``groundtruth.json``, read as its challenge does.

Amazon Prime Air's challenge ships, per part of its dataset, ``ImageSets/groundtruth.json``:
``{"metadata": ..., "samples": {FLIGHT_ID: {"metadata": {"fps", "resolution": {"width",
"height"}, "data_path", "number_of_frames", "duration"}, "entities": [...]}}}`` (the starter
kit's ``docs/DATASET.md``; its metric code reads it in
``core/metrics/airborne_metrics/pandas_utils.py``,
``normalize_json_deeplearning_groundtruth_to_dataframe``).  Each entity is one image
(``img_name``, ``time``, ``blob.frame``) and, when it has an ``id`` (``Airplane1``,
``Helicopter1``, ``Bird2``...), one labelled object in it: ``bb``, ``labels.is_above_horizon``
(-1 below, 1 above, 0 unclear) and, for the *planned* aircraft only, ``blob.range_distance_m``.
An entity without ``id`` is an image without objects.

What is read, and how (each as the metric code does):

- ``bb`` is ``[left, top, width, height]`` in pixels (``gt_left = bb[0]``; the challenge page's
  text says ``[top, left, ...]``).  A box of zero width or height is kept as an object that no
  report matches (``match_groundtruth_results.py``, ``_remove_invalid_groundtruth``: its box
  becomes NaN, so its IoU with any report is 0); the dataset has such boxes on birds.
- A range that is missing, ``null`` or ``NaN`` (JSON's bare ``NaN``, as Python writes it) makes
  the object unplanned.  ``time`` (a 19-digit timestamp in nanoseconds) is not needed; the
  metadata's ``data_path``, ``number_of_frames`` and ``duration`` are not used.
- Frames are the flight's images in the order of their sorted names (which start with the
  timestamp): the order in which a detector takes the images of the flight's folder.  Each also
  keeps its ``blob.frame``, which the AOT metrics use for gaps and latencies, as the code does
  (a dropped frame leaves a gap there); where ``blob.frame`` does not increase with the image
  names, a warning says so.
- Images are looked for in ``Images/FLIGHT_ID/`` and ``FLIGHT_ID/`` beside the ``ImageSets/``
  folder, or in a folder whose name ends with the flight id (the starter kit's ``Dataset(...,
  prefix=...)`` downloads into ``Images/PREFIXFLIGHT_ID/``).  A folder may hold only some of the
  flight's images (a partial download); images are optional: results can be evaluated without.

Everything that is wrong is a ``ValueError`` naming the file and the entry.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import NamedTuple

import numpy as np

from foveacl.errors import InputValueError
from foveacl.evaluation.truth import GroundTruth, check_sizes, read_json
from foveacl.io.frames import image_files

AOT_FILE = "groundtruth.json"


class Entity(NamedTuple):
    """One entity of ``groundtruth.json``: an image and, optionally, one object in it."""

    image: str
    frame: int
    object: str | None
    box: tuple[float, ...]
    range: float
    horizon: float


def load_aot(path: str | Path) -> list[GroundTruth]:
    """Read an Airborne Object Tracking ``groundtruth.json``: one :class:`GroundTruth` per flight.

    Raises
    ------
    ValueError
        Invalid JSON (with its line), a missing or malformed field (named by flight and entity
        index), an image folder holding an image the flight does not list, or images of another
        size than the flight's resolution.
    """
    path = Path(path)
    document = read_json(path)
    samples = document.get("samples")
    if not isinstance(samples, dict) or not samples:
        raise InputValueError(f"{path}: expected 'samples': {{FLIGHT_ID: {{metadata, entities}}}}")
    root = path.parent.parent if path.parent.name == "ImageSets" else path.parent
    folders = [
        child for parent in (root / "Images", root) if parent.is_dir()
        for child in sorted(parent.iterdir()) if child.is_dir()
    ]  # fmt: skip
    flights = sorted(str(flight) for flight in samples)
    # a folder named as another flight is that flight's, not a prefixed one
    folders = {folder.name: folder for folder in reversed(folders)}
    claimed = {name: folder for name, folder in folders.items() if name in flights}
    prefixed = [folder for name, folder in folders.items() if name not in claimed]
    return [
        _flight(path, claimed.get(flight) or _prefixed_folder(prefixed, flight), flight,
                samples[flight])
        for flight in flights
    ]  # fmt: skip


def _flight(path: Path, images: Path | None, flight: str, sample: object) -> GroundTruth:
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
    if not fps > 0 or not entities:
        raise InputValueError(f"{where}: expected a positive fps and at least one entity")
    parsed = [_entity(f"{where}.entities[{i}]", entity) for i, entity in enumerate(entities)]
    names = sorted({entity.image for entity in parsed})
    frame_numbers = _frame_numbers(where, parsed, names)
    labels = _labels(where, parsed)
    order = {name: k + 1 for k, name in enumerate(names)}
    objects = sorted({label.object for label in labels})
    boxes = np.array(
        [[order[e.image], objects.index(e.object), *e.box] for e in labels], dtype=np.float64
    ).reshape(-1, 6)
    files = _files(path, flight, images, names)
    check_sizes([f for f in files if f is not None], width, height)
    return GroundTruth(
        flight, path, len(names), fps, width, height, boxes, tuple(objects),
        np.array([e.range for e in labels], dtype=np.float64), np.full(len(labels), np.nan),
        images if files else None, files, frame_numbers,
        np.array([e.horizon for e in labels], dtype=np.float64), tuple(names),
    )  # fmt: skip


def _labels(where: str, parsed: list[Entity]) -> list[Entity]:
    """The entities with an object; ValueError when one object is twice in an image."""
    labels, seen = [], set()
    for i, entity in enumerate(parsed):
        if entity.object is None:
            continue
        if (entity.image, entity.object) in seen:
            raise InputValueError(
                f"{where}.entities[{i}]: {entity.object!r} twice in {entity.image}"
            )
        seen.add((entity.image, entity.object))
        labels.append(entity)
    return labels


def _frame_numbers(where: str, parsed: list[Entity], names: list[str]) -> np.ndarray:
    """Each image's ``blob.frame``, images in name order; a warning where they do not increase."""
    numbers: dict[str, int] = {}
    for i, entity in enumerate(parsed):
        if numbers.setdefault(entity.image, entity.frame) != entity.frame:
            raise InputValueError(
                f"{where}.entities[{i}]: {entity.image} has blob.frame {entity.frame} here and "
                f"{numbers[entity.image]} in an earlier entity"
            )
    frames = np.array([numbers[name] for name in names], dtype=np.int64)
    backwards = np.flatnonzero(np.diff(frames) <= 0)
    if len(backwards):
        k = int(backwards[0]) + 1
        warnings.warn(
            f"{where}: blob.frame does not increase with the image names ({names[k]} has frame "
            f"{frames[k]}, after frame {frames[k - 1]}; {len(backwards)} such places); the AOT "
            f"metrics take gaps and latencies from blob.frame, as the challenge's code does",
            stacklevel=4,
        )
    return frames


def _number(value: object) -> float:
    """A JSON number as a float (``None`` and non-numbers: ValueError)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"not a number: {value!r}")
    return float(value)


def _entity(where: str, entity: object) -> Entity:
    """One entity, checked."""
    if not isinstance(entity, dict) or not isinstance(entity.get("img_name"), str):
        raise InputValueError(f"{where}: expected an object with an img_name")
    blob = entity.get("blob")
    try:
        frame = _number(blob["frame"]) if isinstance(blob, dict) else math.nan
    except (KeyError, ValueError):
        frame = math.nan
    if not math.isfinite(frame) or frame != int(frame):
        raise InputValueError(f"{where}: {entity['img_name']}: expected blob.frame, a whole number")
    if entity.get("id") is None:
        return Entity(entity["img_name"], int(frame), None, (), math.nan, math.nan)
    return Entity(entity["img_name"], int(frame), str(entity["id"]), *_object(where, entity))


def _object(where: str, entity: dict) -> tuple[tuple[float, ...], float, float]:
    """(bb, range or NaN, is_above_horizon or NaN) of an entity with an object."""
    labels = entity.get("labels")
    try:
        box = tuple(_number(v) for v in entity.get("bb"))
        distance = entity["blob"].get("range_distance_m")
        distance = math.nan if distance is None else _number(distance)
        horizon = labels.get("is_above_horizon") if isinstance(labels, dict) else None
        horizon = math.nan if horizon is None else _number(horizon)
    except (TypeError, ValueError):
        box, distance, horizon = (), math.nan, math.nan
    if len(box) != 4 or not all(math.isfinite(v) for v in box) or min(box[2:]) < 0:
        raise InputValueError(
            f"{where}: object {entity['id']!r}: expected bb [left, top, w, h] with w, h >= 0, "
            f"a numeric blob.range_distance_m (or none) and labels.is_above_horizon (or none)"
        )
    if distance < 0 or not (math.isnan(horizon) or -1 <= horizon <= 1):
        raise InputValueError(
            f"{where}: object {entity['id']!r}: expected a range of at least 0 m and "
            f"labels.is_above_horizon -1, 0 or 1"
        )
    return box, distance, horizon


def _prefixed_folder(folders: list[Path], flight: str) -> Path | None:
    """The one folder whose name ends with the flight's id, or None."""
    prefixed = [folder for folder in folders if folder.name.endswith(flight)]
    if len(prefixed) > 1:
        raise InputValueError(
            f"flight {flight}: several image folders end with its id: "
            f"{', '.join(str(f) for f in prefixed)}"
        )
    return prefixed[0] if prefixed else None


def _files(
    path: Path, flight: str, folder: Path | None, names: list[str]
) -> tuple[Path | None, ...]:
    """Per image name its file in ``folder`` (None where it lacks it); empty without images."""
    files = {file.name: file for file in image_files(folder)} if folder is not None else {}
    strangers = sorted(set(files) - set(names))
    if strangers:
        raise InputValueError(
            f"{folder}: holds {strangers[0]}"
            + (f" and {len(strangers) - 1} more images" if len(strangers) > 1 else "")
            + f" that {path} does not list for flight {flight}"
        )
    return tuple(files.get(name) for name in names) if files else ()
