"""The camera frame input rule, shared by the frame sources, the preprocessor and the detectors.

2-D uint8 frames are used as they are; 3-channel uint8 frames (BGR, as OpenCV reads them) are
converted with ``cv2.cvtColor(..., COLOR_BGR2GRAY)``; uint16 frames are scaled to 8 bits by
``(x + 128) // 257`` (round to nearest of x * 255 / 65535).  Anything else is a ``ValueError``.

The rule needs no OpenCL, so that reading frames (and the evaluation, which reads the ground
truth's images) does not load a device layer.
"""

from __future__ import annotations

import cv2
import numpy as np
from foveacl.errors import InputTypeError, InputValueError


def check_frame(frame: object) -> np.ndarray:
    """A camera frame as C-contiguous uint8 (H, W), by the module's input rule.

    Raises
    ------
    ValueError
        Not a numpy array, an empty frame, or a shape or dtype the rule does not cover.
    """
    if not isinstance(frame, np.ndarray):
        raise InputTypeError(f"frame: expected a numpy array, got {type(frame).__name__}")
    if frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8:
        frame = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
    if frame.ndim != 2:
        raise InputValueError(
            f"frame: expected a gray (H, W) or BGR (H, W, 3) frame, got shape {frame.shape}"
        )
    if frame.size == 0:
        raise InputValueError(f"frame: empty frame of shape {frame.shape}")
    if frame.dtype == np.uint16:
        frame = ((frame.astype(np.uint32) + 128) // 257).astype(np.uint8)
    if frame.dtype != np.uint8:
        raise InputValueError(
            f"frame: expected uint8 (or uint16, or BGR uint8) pixels, got {frame.dtype}"
        )
    return np.ascontiguousarray(frame)
