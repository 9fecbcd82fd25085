"""Pictures of what the pipeline saw: frames with their tracks drawn, and contact sheets.

Colours (BGR): a confirmed track updated this frame green, a coasting one yellow, a detection that
no confirmed track took red.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from foveacl.detect.detection import Detection
from foveacl.errors import InputValueError
from foveacl.io.files import write_atomically
from foveacl.track.report import TrackReport

CONFIRMED, COASTING, DETECTION = (0, 200, 0), (0, 220, 255), (0, 0, 255)
CROP = 64
"""Side of a contact-sheet tile, pixels of the frame."""


def draw(image: np.ndarray, detections: list[Detection], tracks: list[TrackReport]) -> np.ndarray:
    """A BGR copy of the gray ``image`` with boxes around detections and tracks."""
    canvas = cv2.cvtColor(image, cv2.COLOR_GRAY2BGR)
    for d in detections:
        _box(canvas, d.x, d.y, d.width, d.height, DETECTION, 1)
    for t in tracks:
        colour = COASTING if t.coasting else CONFIRMED
        _box(canvas, t.x, t.y, t.width, t.height, colour, 2, margin=6)
        label = f"{t.track_id}"
        if np.isfinite(t.time_to_collision):
            label += f" TTC {t.time_to_collision:.1f}s"
        cv2.putText(
            canvas, label, (int(t.x + t.width / 2 + 10), int(t.y)), cv2.FONT_HERSHEY_SIMPLEX,
            0.5, colour, 1, cv2.LINE_AA,
        )  # fmt: skip
    return canvas


def _box(
    canvas: np.ndarray,
    x: float,
    y: float,
    w: float,
    h: float,
    colour: tuple[int, int, int],
    thickness: int,
    margin: int = 3,
) -> None:
    """A rectangle ``margin`` pixels outside the box centred on (x, y)."""
    top_left = (int(x - w / 2 - margin), int(y - h / 2 - margin))
    bottom_right = (int(x + w / 2 + margin), int(y + h / 2 + margin))
    cv2.rectangle(canvas, top_left, bottom_right, colour, thickness)


VIDEO_SUFFIXES = (".mp4", ".avi", ".mkv")
"""Overlay paths with these suffixes are videos; any other path is a folder of PNGs."""


def is_video(path: str | Path) -> bool:
    """An overlay path that names a video (:data:`VIDEO_SUFFIXES`), not a folder of PNGs."""
    return Path(path).suffix.lower() in VIDEO_SUFFIXES


class OverlayWriter:
    """Overlay frames into a video (a path ending in .mp4, .avi, .mkv) or a folder of PNGs.

    Write to a staged path (:class:`foveacl.io.outputs.Outputs`) to keep a half-written video or
    PNG away from the final path: each PNG is written whole under a temporary name and renamed.

    Raises
    ------
    ValueError
        A video that OpenCV cannot write.
    """

    def __init__(self, path: str | Path, fps: float) -> None:
        self.path = Path(path)
        self.fps = fps
        self.video: cv2.VideoWriter | None = None
        if not is_video(self.path):
            self.path.mkdir(parents=True, exist_ok=True)

    def write(self, number: int, canvas: np.ndarray) -> None:
        """Add frame ``number``'s overlay."""
        if not is_video(self.path):
            _ok, png = cv2.imencode(".png", canvas)
            write_atomically(self.path / f"{number:06d}.png", png.tobytes())
            return
        if self.video is None:
            fourcc = cv2.VideoWriter_fourcc(*("mp4v" if self.path.suffix == ".mp4" else "MJPG"))
            height, width = canvas.shape[:2]
            self.video = cv2.VideoWriter(str(self.path), fourcc, self.fps, (width, height))
            if not self.video.isOpened():
                raise InputValueError(f"{self.path}: OpenCV cannot write this video; give a folder")
        self.video.write(canvas)

    def close(self) -> None:
        """Finish the video (a folder of PNGs needs nothing)."""
        if self.video is not None:
            self.video.release()


def crop(image: np.ndarray, track: TrackReport, size: int = CROP) -> np.ndarray:
    """A contact-sheet tile: the gray ``image`` around ``track``, scaled 2x, the box drawn thin."""
    padded = cv2.copyMakeBorder(image, size, size, size, size, cv2.BORDER_REPLICATE)
    left, top = round(track.x) + size // 2, round(track.y) + size // 2
    tile = cv2.resize(
        padded[top : top + size, left : left + size], (2 * size, 2 * size),
        interpolation=cv2.INTER_NEAREST,
    )  # fmt: skip
    tile = cv2.cvtColor(tile, cv2.COLOR_GRAY2BGR)
    half_w, half_h = track.width + 4, track.height + 4  # 2 frame pixels of margin, scaled 2x
    cv2.rectangle(
        tile, (int(size - half_w), int(size - half_h)), (int(size + half_w), int(size + half_h)),
        COASTING if track.coasting else CONFIRMED, 1,
    )  # fmt: skip
    return tile


def contact_sheet(tiles: list[tuple[str, np.ndarray]], columns: int = 6) -> np.ndarray:
    """Tiles (caption, BGR image, all one size) in a grid with their captions."""
    if not tiles:
        sheet = np.zeros((2 * CROP, 4 * CROP, 3), np.uint8)
        cv2.putText(sheet, "no confirmed track", (10, CROP), cv2.FONT_HERSHEY_SIMPLEX, 0.6,
                    (255, 255, 255), 1, cv2.LINE_AA)  # fmt: skip
        return sheet
    height, width = tiles[0][1].shape[:2]
    rows = -(-len(tiles) // columns)
    sheet = np.zeros((rows * (height + 18), columns * width, 3), np.uint8)
    for index, (caption, tile) in enumerate(tiles):
        top, left = (index // columns) * (height + 18), (index % columns) * width
        sheet[top : top + height, left : left + width] = tile
        cv2.putText(sheet, caption, (left + 2, top + height + 13), cv2.FONT_HERSHEY_SIMPLEX, 0.4,
                    (255, 255, 255), 1, cv2.LINE_AA)  # fmt: skip
    return sheet
