"""Camera frames from a video file or a folder of images, with every skipped frame counted.

A folder's image files (``.png``, ``.jpg``, ``.jpeg``, ``.bmp``, ``.tif``, ``.tiff``, ``.pgm``,
``.ppm``) are taken in name order and numbered from 1 by their place in that order, so a skipped
file keeps its number free.  A video is anything OpenCV's ``VideoCapture`` opens; its frames are
numbered from 1 as decoded.

The frame size is the one given (``size``), else the size most of the first
:data:`SIZE_VOTE_FRAMES` usable frames share (the earliest of them on a tie), so that one odd
frame at the start does not drop every good frame after it.

What is never silent: a file that cannot be decoded, or whose size differs from the frames' size,
is skipped and recorded in :attr:`FrameSource.skipped` with the reason; a video that ends before
the frame count its container announces is recorded as truncated.  An empty folder, a video that
cannot be opened, or a source without one usable frame is a ``ValueError``.
"""

from __future__ import annotations

import itertools
import math
from collections import Counter
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from numbers import Real
from pathlib import Path

import cv2
import numpy as np

from foveacl.errors import InputTypeError, InputValueError
from foveacl.frontend.frame_input import check_frame

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm")
DEFAULT_FOLDER_FPS = 20.0
SIZE_VOTE_FRAMES = 5
"""Usable frames at the start of a source whose most common size is the frame size."""

Decoded = tuple[int, "np.ndarray | None", "str | None"]
"""(frame number, the checked gray frame or None, why it cannot be used or None)."""


def image_files(folder: Path) -> list[Path]:
    """The image files of ``folder`` (by :data:`IMAGE_SUFFIXES`), in name order."""
    return sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)


@dataclass(frozen=True)
class Skip:
    """A frame that was not processed, and why."""

    frame: int
    reason: str


@dataclass
class FrameSource:
    """The frames of one input, read lazily.

    Attributes
    ----------
    path : Path
        The video file or image folder.
    fps : float
        Frames per second: the video's own, or the ``fps`` given (default 20 for a folder).
    count : int
        Frames the source announces (files in the folder, or the video's frame count; 0 when the
        container does not say).
    skipped : list of Skip
        Frames skipped so far, filled in while iterating.
    size : (int, int) or None
        The frame size (width, height) that was given; None: the first frames' (see the module
        docstring).
    files : list of Path
        A folder's image files, in frame order (empty for a video).
    """

    path: Path
    fps: float
    count: int
    skipped: list[Skip] = field(default_factory=list)
    size: tuple[int, int] | None = None
    files: list[Path] = field(default_factory=list, repr=False)

    def __iter__(self) -> Iterator[tuple[int, np.ndarray]]:
        """Yield (frame number from 1, gray uint8 frame) for every usable frame."""
        frames = _checked(self._folder_frames() if self.files else self._video_frames())
        first = _first_usable(frames, SIZE_VOTE_FRAMES)
        shape, whose = self._frame_shape(first)
        used = 0
        for number, image, error in itertools.chain(first, frames):
            if error is None and image.shape != shape:
                error = f"size {image.shape[1]}x{image.shape[0]} differs from {whose} "
                error += f"{shape[1]}x{shape[0]}"
            if error is not None:
                self.skipped.append(Skip(number, error))
                continue
            used += 1
            yield number, image
        if not used:
            raise InputValueError(f"{self.path}: no usable frame ({self._skip_summary()})")

    def _frame_shape(self, first: list[Decoded]) -> tuple[tuple[int, int] | None, str]:
        """The frames' (height, width), and how the messages name it."""
        if self.size is not None:
            return (self.size[1], self.size[0]), "the given size"
        shapes = [image.shape for _number, image, error in first if error is None]
        if not shapes:
            return None, "the frames' size"
        votes = Counter(shapes)
        shape = max(votes, key=lambda s: (votes[s], -shapes.index(s)))
        if shape == shapes[0]:
            return shape, "the first frame's"
        return shape, f"the size of {votes[shape]} of the first {len(shapes)} frames,"

    def _folder_frames(self) -> Iterator[Decoded]:
        for number, path in enumerate(self.files, start=1):
            try:
                image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
            except cv2.error as error:  # a header OpenCV refuses (a huge size, say)
                yield number, None, f"{path.name}: cannot be decoded ({error.err})"
                continue
            yield number, image, None if image is not None else f"{path.name}: cannot be decoded"

    def _video_frames(self) -> Iterator[Decoded]:
        capture = cv2.VideoCapture(str(self.path))
        number = 0
        try:
            while True:
                ok, image = capture.read()
                if not ok:
                    break
                number += 1
                yield number, image, None
        finally:
            capture.release()
        if self.count and number < self.count:
            self.skipped.append(
                Skip(number + 1, f"video truncated: decoded {number} of {self.count} frames")
            )

    def _skip_summary(self) -> str:
        if not self.skipped:
            return "it holds no frame"
        first = self.skipped[0]
        return f"{len(self.skipped)} skipped; first, frame {first.frame}: {first.reason}"


def _checked(frames: Iterable[Decoded]) -> Iterator[Decoded]:
    """The decoded frames with the input rule applied (:func:`check_frame`)."""
    for number, image, error in frames:
        if error is None:
            try:
                image = check_frame(image)
            except ValueError as bad:
                image, error = None, str(bad)
        yield number, image, error


def _first_usable(frames: Iterator[Decoded], wanted: int) -> list[Decoded]:
    """Frames taken from ``frames`` until ``wanted`` of them are usable (or none is left)."""
    taken: list[Decoded] = []
    usable = 0
    while usable < wanted:
        decoded = next(frames, None)
        if decoded is None:
            break
        taken.append(decoded)
        usable += decoded[2] is None
    return taken


def open_frames(
    path: str | Path, fps: float | None = None, size: tuple[int, int] | None = None
) -> FrameSource:
    """Open a video file or an image folder.

    Parameters
    ----------
    path : str or Path
    fps : float, optional
        Frame rate; overrides a video's own.  Default: the video's, or 20 for a folder.
    size : (int, int), optional
        The frame size, width and height; frames of another size are skipped.  Default: the
        size most of the first frames share.

    Raises
    ------
    ValueError
        The path does not exist, a folder holds no image file, a video cannot be opened,
        ``fps`` is not a positive finite number, or ``size`` not two positive integers.
    """
    path = Path(path)
    if fps is not None:
        _check_fps(fps)
    if size is not None:
        size = _check_size(size)
    if path.is_dir():
        files = image_files(path)
        if not files:
            raise InputValueError(
                f"{path}: the folder holds no image file ({', '.join(IMAGE_SUFFIXES)})"
            )
        return FrameSource(path, fps or DEFAULT_FOLDER_FPS, len(files), size=size, files=files)
    if not path.exists():
        raise InputValueError(f"{path}: no such video file or image folder")
    capture = cv2.VideoCapture(str(path))
    try:
        if not capture.isOpened():
            raise InputValueError(
                f"{path}: OpenCV cannot open this video (not a video, or a codec this OpenCV "
                "build lacks); convert it, or pass a folder of images"
            )
        own_fps = capture.get(cv2.CAP_PROP_FPS)
        count = max(int(capture.get(cv2.CAP_PROP_FRAME_COUNT)), 0)
    finally:
        capture.release()
    own_fps = own_fps if 0 < own_fps < math.inf else DEFAULT_FOLDER_FPS
    return FrameSource(path, fps or own_fps, count, size=size)


def _check_fps(fps: object) -> None:
    if isinstance(fps, bool) or not isinstance(fps, Real):
        raise InputTypeError(f"fps: expected a positive frame rate, got {fps!r}")
    if not 0 < fps < math.inf:
        raise InputValueError(f"fps: expected a positive finite frame rate, got {fps}")


def _check_size(size: object) -> tuple[int, int]:
    if not isinstance(size, (tuple, list)) or len(size) != 2:
        raise InputTypeError(f"size: expected (width, height), got {size!r}")
    if not all(isinstance(n, int) and not isinstance(n, bool) for n in size):
        raise InputTypeError(f"size: expected two integers, got {size!r}")
    if min(size) < 1:
        raise InputValueError(f"size: expected a positive width and height, got {size!r}")
    return int(size[0]), int(size[1])
