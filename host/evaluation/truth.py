"""One sequence's ground truth, :class:`GroundTruth`, and what its two loaders share.

The loaders are :mod:`~foveacl.evaluation.groundtruth` (our sequence folders, and the search for
sequences) and :mod:`~foveacl.evaluation.aotgroundtruth` (the AOT dataset's ``groundtruth.json``);
this module sits below both.
"""

from __future__ import annotations

import dataclasses
import json
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from foveacl.errors import InputValueError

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
        Frames in the sequence, numbered 1 to ``frames`` (for AOT: its images in name order).
    fps : float
        Frames per second.
    width, height : int
        Frame size in pixels.
    boxes : numpy.ndarray
        ``(M, 6)`` float64 rows ``frame, object, x, y, w, h``: ``object`` indexes :attr:`objects`,
        ``x, y`` is the top-left corner in pixels.  A box of zero width or height is kept (AOT
        has them, on birds): it is an object that no report can match.
    objects : tuple of str
        Object names.
    range : numpy.ndarray
        ``(M,)`` range in metres of each box's object, NaN where unknown (AOT's unplanned objects).
    time_to_collision : numpy.ndarray
        ``(M,)`` seconds, NaN where unknown (always for AOT).
    images : Path or None
        The folder of the frames, or None when there is none.
    image_files : tuple of (Path or None)
        Per frame, frame 1 first, its image file, None where the folder lacks it (a partial AOT
        download); empty without images.
    frame_numbers : numpy.ndarray
        ``(frames,)`` int64: each frame's number in its recording (AOT's ``blob.frame``; ``1 ..
        frames`` for our folders).  Gaps between them are dropped frames.
    horizon : numpy.ndarray
        ``(M,)`` AOT's ``labels.is_above_horizon`` of each box (-1 below, 0 unclear, 1 above),
        NaN where not labelled (always for our folders).
    image_names : tuple of str
        Per frame its image name (AOT's ``img_name``; our folders: the file names).
    ignored : numpy.ndarray
        ``(K, 5)`` float64 rows ``frame, x, y, w, h`` of objects not to be counted (MOTChallenge's
        ``consider`` 0: the simulator's distractors, a far crossing aircraft or a bird).  A report
        on one is neither a detection of the intruder nor a false alarm: it is left out.
    conditions : dict of str to str
        What the sequence was taken in, for the per-condition tables: our folders' ``meta.json``
        ``sky``, ``visibility`` (from ``visibility_m``, in km) and ``intruder`` (its ``kind``)
        where given; empty for AOT.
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
    image_files: tuple[Path | None, ...]
    frame_numbers: np.ndarray
    horizon: np.ndarray
    image_names: tuple[str, ...]
    ignored: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 5)))
    conditions: dict[str, str] = dataclasses.field(default_factory=dict)

    @property
    def hours(self) -> float:
        """The sequence's duration in hours."""
        return self.frames / self.fps / 3600.0

    def labelled(self) -> GroundTruth:
        """The same sequence without its zero-area boxes (labels of no extent: no object)."""
        keep = self.boxes[:, 4] * self.boxes[:, 5] > 0
        return self._with_boxes(keep)

    def _with_boxes(self, keep: np.ndarray) -> GroundTruth:
        return dataclasses.replace(
            self, boxes=self.boxes[keep], range=self.range[keep],
            time_to_collision=self.time_to_collision[keep], horizon=self.horizon[keep],
        )  # fmt: skip

    def with_images_only(self) -> GroundTruth:
        """The frames that have an image file, renumbered 1, 2, ... in their order.

        A detector sees only these; their :attr:`frame_numbers` keep the gaps between them.
        """
        if not self.image_files or all(path is not None for path in self.image_files):
            return self
        kept = np.array([path is not None for path in self.image_files])
        renumbered = np.cumsum(kept)
        ignored = self.ignored[kept[self.ignored[:, 0].astype(int) - 1]].copy()
        ignored[:, 0] = renumbered[ignored[:, 0].astype(int) - 1]
        frame_index = self.boxes[:, 0].astype(int) - 1
        truth = self._with_boxes(kept[frame_index])
        boxes = truth.boxes.copy()
        boxes[:, 0] = renumbered[boxes[:, 0].astype(int) - 1]
        return dataclasses.replace(
            truth, frames=int(kept.sum()), boxes=boxes,
            image_files=tuple(p for p in self.image_files if p is not None),
            frame_numbers=self.frame_numbers[kept],
            image_names=tuple(n for n, k in zip(self.image_names, kept, strict=True) if k),
            ignored=ignored,
        )  # fmt: skip


def read_json(path: Path) -> dict:
    """A JSON object from ``path`` (``NaN`` allowed, as Python writes it); ValueError naming the
    file and line otherwise."""
    try:
        document = json.loads(path.read_text())
    except json.JSONDecodeError as error:
        raise InputValueError(f"{path}:{error.lineno}: not valid JSON: {error.msg}") from None
    except UnicodeDecodeError:
        raise InputValueError(f"{path}: not a text file") from None
    if not isinstance(document, dict):
        raise InputValueError(f"{path}:1: expected a JSON object")
    return document


def image_size(path: Path) -> tuple[int, int]:
    """Width and height of an image: from a PNG's header, or by decoding anything else."""
    with open(path, "rb") as handle:
        head = handle.read(24)
    if head[:8] == PNG_SIGNATURE and head[12:16] == b"IHDR":
        return struct.unpack(">II", head[16:24])
    try:
        image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    except cv2.error:  # a header OpenCV refuses to allocate for
        image = None
    if image is None:
        raise InputValueError(f"{path}: not a readable image")
    return image.shape[1], image.shape[0]


def check_sizes(files: Sequence[Path], width: int, height: int) -> None:
    """Every file is a ``width`` x ``height`` image; ValueError naming the first that is not."""
    for path in files:
        size = image_size(path)
        if size != (width, height):
            raise InputValueError(
                f"{path}: a {size[0]}x{size[1]} frame; the sequence's frames are "
                f"{width}x{height} (frames of mixed sizes)"
            )
