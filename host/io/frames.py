"""Camera frames from a video file or a folder of images, with every skipped frame counted.

A folder's image files (``.png``, ``.jpg``, ``.jpeg``, ``.bmp``, ``.tif``, ``.tiff``, ``.pgm``,
``.ppm``) are taken in name order and numbered from 1 by their place in that order, so a skipped
file keeps its number free.  A video is anything OpenCV's ``VideoCapture`` opens; its frames are
numbered from 1 as decoded.

What is never silent: a file that cannot be decoded, or whose size differs from the first frame's,
is skipped and recorded in :attr:`FrameSource.skipped` with the reason; a video that ends before
the frame count its container announces is recorded as truncated.  An empty folder, a video that
cannot be opened, or a source without one usable frame is a ``ValueError``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from foveacl.errors import InputValueError
from foveacl.frontend.frame_input import check_frame

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm")
DEFAULT_FOLDER_FPS = 20.0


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
    """

    path: Path
    fps: float
    count: int
    skipped: list[Skip] = field(default_factory=list)
    _files: list[Path] = field(default_factory=list, repr=False)

    @property
    def files(self) -> tuple[Path, ...]:
        """A folder's image files, frame 1 first (empty for a video)."""
        return tuple(self._files)

    def __iter__(self) -> Iterator[tuple[int, np.ndarray]]:
        """Yield (frame number from 1, gray uint8 frame) for every usable frame."""
        frames = self._folder_frames() if self._files else self._video_frames()
        shape = None
        for number, image, error in frames:
            if error is None:
                try:
                    image = check_frame(image)
                except ValueError as bad:
                    error = str(bad)
            if error is None and shape is not None and image.shape != shape:
                error = f"size {image.shape[1]}x{image.shape[0]} differs from the first frame's "
                error += f"{shape[1]}x{shape[0]}"
            if error is not None:
                self.skipped.append(Skip(number, error))
                continue
            shape = image.shape
            yield number, image
        if shape is None:
            raise InputValueError(f"{self.path}: no usable frame ({self._skip_summary()})")

    def _folder_frames(self) -> Iterator[tuple[int, np.ndarray | None, str | None]]:
        for number, path in enumerate(self._files, start=1):
            image = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
            yield number, image, None if image is not None else f"{path.name}: cannot be decoded"

    def _video_frames(self) -> Iterator[tuple[int, np.ndarray | None, str | None]]:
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


def open_frames(path: str | Path, fps: float | None = None) -> FrameSource:
    """Open a video file or an image folder.

    Parameters
    ----------
    path : str or Path
    fps : float, optional
        Frame rate; overrides a video's own.  Default: the video's, or 20 for a folder.

    Raises
    ------
    ValueError
        The path does not exist, a folder holds no image file, a video cannot be opened, or
        ``fps`` is not positive.
    """
    path = Path(path)
    if fps is not None and not fps > 0:
        raise InputValueError(f"fps: expected a positive frame rate, got {fps}")
    if path.is_dir():
        files = image_files(path)
        if not files:
            raise InputValueError(
                f"{path}: the folder holds no image file ({', '.join(IMAGE_SUFFIXES)})"
            )
        return FrameSource(path, fps or DEFAULT_FOLDER_FPS, len(files), _files=files)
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
    return FrameSource(path, fps or (own_fps if own_fps > 0 else DEFAULT_FOLDER_FPS), count)
