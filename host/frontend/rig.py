"""Camera rigs: mosaic pixels to azimuth and elevation and back, and mosaics from camera frames.

The paper's rig (section 5): 5 cameras of 960 x 1280 pixels (portrait), 47.5 degrees apart, each
seeing 49 degrees, so neighbours overlap by 1.5 degrees and the mosaic spans 239 x 66 degrees in
4650 x 1280 pixels, about 0.05 degrees a pixel.  Azimuth is 0 at the mosaic's centre, positive to
the right; elevation is 0 at its middle row, positive up.

A rig is configuration: :meth:`CameraRig.from_json` reads one from a file whose keys are the
fields below, and :meth:`CameraRig.single` describes one camera on its own.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, fields
from numbers import Integral, Real
from pathlib import Path

import cv2
import numpy as np

from foveacl.errors import InputTypeError, InputValueError


@dataclass(frozen=True)
class CameraRig:
    """Cameras side by side on one horizon.

    Attributes
    ----------
    cameras : int
    camera_width, camera_height : int
        Pixels of each camera's frame.
    spacing_deg : float
        Azimuth between neighbouring cameras' optical axes.
    camera_fov_deg : float
        Horizontal field of view of each camera.
    vertical_fov_deg : float
        Vertical field of view (of each camera and of the mosaic).
    mosaic_width : int
        Pixels across the mosaic; its height is camera_height.
    """

    cameras: int = 5
    camera_width: int = 960
    camera_height: int = 1280
    spacing_deg: float = 47.5
    camera_fov_deg: float = 49.0
    vertical_fov_deg: float = 66.0
    mosaic_width: int = 4650

    def __post_init__(self) -> None:
        for field in fields(self):
            _check_field(field.name, getattr(self, field.name), field.type == "int")
        if self.cameras < 1 or min(self.camera_width, self.camera_height, self.mosaic_width) < 1:
            raise InputValueError("rig: cameras and sizes must be positive")
        if min(self.camera_fov_deg, self.vertical_fov_deg) <= 0 or self.spacing_deg < 0:
            raise InputValueError(
                "rig: fields of view must be positive and the spacing 0 or more, got "
                f"{self.camera_fov_deg}, {self.vertical_fov_deg} and {self.spacing_deg} degrees"
            )
        if self.cameras > 1 and self.spacing_deg > self.camera_fov_deg:
            raise InputValueError(
                f"rig: cameras {self.spacing_deg} degrees apart with a {self.camera_fov_deg} "
                "degree field of view leave gaps"
            )

    @classmethod
    def single(cls, width: int, height: int, deg_per_px: float = 0.05) -> CameraRig:
        """One camera whose frame is the whole mosaic."""
        return cls(1, width, height, 0.0, width * deg_per_px, height * deg_per_px, width)

    @classmethod
    def from_json(cls, path: str | Path) -> CameraRig:
        """A rig from a JSON object with any of the fields (the rest keep the paper's values).

        Raises
        ------
        ValueError
            Unreadable JSON, unknown keys, or an impossible rig.
        """
        try:
            settings = json.loads(Path(path).read_text())
        except (OSError, ValueError) as error:  # ValueError: bad JSON, or text that is not UTF-8
            raise InputValueError(f"rig: cannot read {path}: {error}") from None
        if not isinstance(settings, dict):
            raise InputValueError(f"rig: {path} holds no JSON object of rig fields")
        known = {f.name for f in fields(cls)}
        unknown = set(settings) - known
        if unknown:
            raise InputValueError(f"rig: unknown keys {sorted(unknown)}; known: {sorted(known)}")
        return cls(**settings)

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=2)

    @property
    def horizontal_fov_deg(self) -> float:
        """Azimuth the mosaic spans (239 degrees for the paper's rig)."""
        return self.spacing_deg * (self.cameras - 1) + self.camera_fov_deg

    @property
    def mosaic_height(self) -> int:
        return self.camera_height

    @property
    def deg_per_px(self) -> tuple[float, float]:
        """Mosaic degrees per pixel, horizontally and vertically."""
        return (
            self.horizontal_fov_deg / self.mosaic_width,
            self.vertical_fov_deg / self.mosaic_height,
        )

    def camera_azimuth_deg(self, camera: int) -> float:
        """Azimuth of a camera's optical axis."""
        return (camera - (self.cameras - 1) / 2) * self.spacing_deg

    def to_angles(self, x: np.ndarray | float, y: np.ndarray | float) -> tuple:
        """Azimuth and elevation (degrees) of mosaic pixel centres (x, y)."""
        dx, dy = self.deg_per_px
        azimuth = (np.asarray(x, float) + 0.5) * dx - self.horizontal_fov_deg / 2
        elevation = self.vertical_fov_deg / 2 - (np.asarray(y, float) + 0.5) * dy
        return azimuth, elevation

    def to_pixels(self, azimuth: np.ndarray | float, elevation: np.ndarray | float) -> tuple:
        """Mosaic pixel coordinates (x, y) of directions; the inverse of :meth:`to_angles`."""
        dx, dy = self.deg_per_px
        x = (np.asarray(azimuth, float) + self.horizontal_fov_deg / 2) / dx - 0.5
        y = (self.vertical_fov_deg / 2 - np.asarray(elevation, float)) / dy - 0.5
        return x, y

    def build_mosaic(self, frames: list[np.ndarray]) -> np.ndarray:
        """Stitch the cameras' frames into the mosaic.

        Each mosaic column takes the camera whose axis is nearest its azimuth (the seam runs
        down the middle of each overlap), resampled linearly from that camera's own scale.

        Raises
        ------
        ValueError
            The wrong number of frames, or frames of the wrong size or dtype.
        """
        if len(frames) != self.cameras:
            raise InputValueError(
                f"frames: the rig has {self.cameras} cameras, got {len(frames)} frames"
            )
        for index, frame in enumerate(frames):
            if frame.shape != (self.camera_height, self.camera_width) or frame.dtype != np.uint8:
                raise InputValueError(
                    f"frames[{index}]: expected uint8 ({self.camera_height}, {self.camera_width}),"
                    f" got {frame.dtype} {frame.shape}"
                )
        azimuth, _ = self.to_angles(np.arange(self.mosaic_width), 0)
        if self.cameras == 1:
            camera = np.zeros(self.mosaic_width, int)
        else:  # the nearest optical axis
            nearest = np.rint(azimuth / self.spacing_deg + (self.cameras - 1) / 2)
            camera = np.clip(nearest, 0, self.cameras - 1).astype(int)
        camera_deg = self.camera_fov_deg / self.camera_width
        offset = azimuth - np.asarray([self.camera_azimuth_deg(c) for c in camera])
        source_x = (offset + self.camera_fov_deg / 2) / camera_deg - 0.5
        mosaic = np.empty((self.mosaic_height, self.mosaic_width), np.uint8)
        rows = np.arange(self.mosaic_height, dtype=np.float32)
        for index in range(self.cameras):
            columns = np.flatnonzero(camera == index)
            if not len(columns):
                continue
            map_x = np.broadcast_to(source_x[columns].astype(np.float32), (len(rows), len(columns)))
            map_y = np.broadcast_to(rows[:, None], map_x.shape)
            mosaic[:, columns] = cv2.remap(
                frames[index], np.ascontiguousarray(map_x), np.ascontiguousarray(map_y),
                cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE,
            )  # fmt: skip
        return mosaic


def _check_field(name: str, value: object, integer: bool) -> None:
    """A rig field: an integer, or a finite real number (a bool is neither)."""
    kind = Integral if integer else Real
    if isinstance(value, bool) or not isinstance(value, kind):
        expected = "an integer" if integer else "a number"
        raise InputTypeError(f"rig: {name}: expected {expected}, got {value!r}")
    if not math.isfinite(value):
        raise InputValueError(f"rig: {name}: expected a finite number, got {value!r}")


PAPER_RIG = CameraRig()
"""The paper's five-camera rig: a 4650 x 1280 mosaic of 239 x 66 degrees."""
