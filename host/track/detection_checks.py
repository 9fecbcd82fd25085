"""The tracker's input check: every detection a :class:`~foveacl.detect.detection.Detection` of
finite numbers, its box at least 1 x 1 pixels, its ring deviation None or a finite number >= 0."""

from __future__ import annotations

import math
from dataclasses import fields
from numbers import Real
from operator import attrgetter

from foveacl.detect.detection import Detection
from foveacl.errors import InputTypeError, InputValueError

_OPTIONAL_FIELDS = ("background", "ring_deviation")
_NUMBER_FIELDS = tuple(f.name for f in fields(Detection) if f.name not in _OPTIONAL_FIELDS)
"""A detection's numbers; ``background`` and ``ring_deviation`` are optional, the detector's
own records."""
_numbers_of = attrgetter(*_NUMBER_FIELDS)


def _finite_number(value: object) -> bool:
    """Whether ``value`` is a finite real number (``type`` first: a float is the common case,
    and the check against the ABC costs far more)."""
    return (type(value) is float or isinstance(value, Real)) and math.isfinite(value)


def check_detections(detections: list[Detection]) -> None:
    """Raise unless each detection is a Detection of finite values, its box 1 x 1 or more.

    Raises
    ------
    InputTypeError
        An item that is not a Detection.
    InputValueError
        A number that is not finite, a negative ring deviation, a box under 1 pixel; the message
        names the detection's index and field.
    """
    for index, detection in enumerate(detections):
        if not isinstance(detection, Detection):
            raise InputTypeError(
                f"detections[{index}]: expected a Detection, got {type(detection).__name__}"
            )
        for name, value in zip(_NUMBER_FIELDS, _numbers_of(detection), strict=True):
            if not _finite_number(value):
                raise InputValueError(
                    f"detections[{index}].{name}: expected a finite number, got {value!r}"
                )
        deviation = detection.ring_deviation
        if deviation is not None and not (_finite_number(deviation) and deviation >= 0):
            raise InputValueError(
                f"detections[{index}].ring_deviation: expected None or a finite number >= 0, "
                f"got {deviation!r}"
            )
        if detection.width < 1 or detection.height < 1:
            raise InputValueError(
                f"detections[{index}]: expected a box of at least 1 x 1 pixels, got "
                f"{detection.width} x {detection.height}"
            )
