"""The detectors' parameter records: every field is tunable by name in parameter files and sweeps.

- :class:`FoveaParams`: foveacl's detector (:mod:`foveacl.detect.fovea`);
- :class:`CmoParams`: the close-minus-open baseline (:mod:`foveacl.detect.cmo`).

Plain data without OpenCL, so that parameters can be listed and checked (``foveacl detect``,
the evaluation's sweeps) without loading a device layer.  Every record checks its fields when
made: each of its type (an integer for an ``int``, a finite real number for a ``float``, text for
a ``str``; a bool is none of them), and what needs no detector to know (the soft-core mode, the
order of the adaptation's band).  What the detector alone can tell (a program that does not
assemble, an even CMO length) it rejects when it starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from numbers import Integral, Real

from foveacl.errors import InputTypeError, InputValueError
from foveacl.machine.dimensions import POLARITIES

SOFTCORE_MODES = ("step", "batched", "fused")
"""The soft core's modes (``foveacl.scheduler.MODES``, which this module cannot import without
OpenCL; the suite checks that the two agree)."""

DETECTOR_MODES = (*SOFTCORE_MODES, "auto")
"""The detector's ``mode``: ``auto`` (the fastest the device supports) or a soft-core mode."""

_FIELD_KINDS = {
    "int": (lambda v: isinstance(v, Integral), "an integer"),
    "float": (lambda v: isinstance(v, Real), "a real number"),
    "str": (lambda v: isinstance(v, str), "text"),
}


def check_fields(record: object) -> None:
    """Check every field of a parameter record against its annotation (``int``, ``float``,
    ``str``); a float must be finite.

    Raises
    ------
    InputTypeError
        A value of another type (a bool is neither an int nor a float).
    InputValueError
        A float that is NaN or infinite.
    """
    for field in fields(record):
        value = getattr(record, field.name)
        accepts, kind = _FIELD_KINDS[str(field.type)]
        if isinstance(value, bool) or not accepts(value):
            raise InputTypeError(f"{field.name}: expected {kind}, got {value!r}")
        if field.type == "float" and not math.isfinite(value):
            raise InputValueError(f"{field.name}: expected a finite number, got {value!r}")


@dataclass(frozen=True)
class FoveaParams:
    """The parameters of foveacl's detector, :class:`~foveacl.detect.fovea.FoveaDetector`.

    Attributes
    ----------
    a, g : float
        Preprocessor: edge-density weight and initial global constant.
    polarity : str
        Preprocessor candidates: ``both`` (objects darker or brighter than their surround: a
        sunlit aircraft against cloud or terrain is brighter) or ``dark`` (the paper's).
    band_low, band_high : int
        Target band of candidate locations for the global adaptation.
    max_foveas : int
        Foveas per frame: 45, the paper's budget for its program on three HD streams; the FPGA's
        fovea units hold 57 of the ``detect`` program (8 gray and 13 binary ops, 874 us a fovea
        on the busier unit) in a 50 ms frame at 20 frames/s (:mod:`foveacl.machine.cycle_model`).
        On dev, 57 foveas (band 8-56) confirmed 10 of 24 encounters against 9, at 14 false tracks
        in 17,910 frames against 13 (``bench/evaluation/dev-sweeps.md``): more candidates
        covered, but more clutter, and false tracks are the gap that matters most.
    program : str
        Fovea program: a file or a built-in name.
    mode : str
        Soft-core mode: ``auto`` (the fastest the device supports: fused on CPUs and FPGAs,
        batched on GPUs; the report says which), ``fused``, ``batched`` or ``step``.
    contrast : float
        Level of the program's residue thresholds, gray levels.
    min_contrast : float
        Smallest |contrast| of a detection, gray levels.
    max_area : int
        Largest object, pixels.
    max_length : int
        Longest side of an object's box, pixels.
    ring_radius, ring_margin : float
        The cloud-edge circle: at least ``ring_radius`` pixels, else half the object's longer
        side plus ``ring_margin``.
    max_ring_std : float
        Ring standard deviation above which an object is a cloud edge, gray levels.
    merge_gap : float
        Objects closer than this, pixels, are one detection (:mod:`foveacl.detect.fovea`, step 5).
    min_snr : float
        Smallest ratio of |contrast| to the ring's standard deviation: a faint object on a
        textured background is texture.
    motion_frames : int
        How many frames back the background of each detection is matched (0: not at all): 4
        frames at 20 Hz, 0.2 s, in which a cloud drifting at up to 1 deg/s moves less than the
        probe's search range of 4 pixels.
    """

    a: float = 2.0
    g: float = 150.0
    polarity: str = "both"
    band_low: int = 8
    band_high: int = 44
    max_foveas: int = 45
    program: str = "detect"
    mode: str = "auto"
    contrast: float = 10.0
    min_contrast: float = 8.0
    max_area: int = 400
    max_length: int = 48
    ring_radius: float = 6.0
    ring_margin: float = 3.0
    max_ring_std: float = 8.0
    min_snr: float = 6.0
    merge_gap: float = 4.0
    motion_frames: int = 4

    def __post_init__(self) -> None:
        check_fields(self)
        if self.mode not in DETECTOR_MODES:
            raise InputValueError(
                f"mode: expected one of {', '.join(DETECTOR_MODES)}, got {self.mode!r}"
            )
        if self.polarity not in POLARITIES:
            raise InputValueError(
                f"polarity: expected one of {', '.join(POLARITIES)}, got {self.polarity!r}"
            )
        if self.motion_frames < 0:
            raise InputValueError(f"motion_frames: expected 0 or more, got {self.motion_frames}")
        if not 0 <= self.band_low <= self.band_high:
            raise InputValueError(
                f"band_low: expected 0 <= band_low <= band_high, got {self.band_low} and "
                f"{self.band_high}"
            )
        if self.max_foveas < 0:
            raise InputValueError(f"max_foveas: expected 0 or more, got {self.max_foveas}")


@dataclass(frozen=True)
class CmoParams:
    """The parameters of the CMO baseline, :class:`~foveacl.detect.cmo.CmoDetector`.

    Attributes
    ----------
    length : int
        Length of the line structuring elements, pixels (odd, at least 3).
    threshold : float
        CMO response that makes a pixel part of an object, gray levels.
    max_area : int
        Largest object, pixels.
    motion_frames : int
        As :attr:`FoveaParams.motion_frames`: the same background-motion rule, on the host.
    max_detections : int
        Detections per frame, strongest first.
    """

    length: int = 5
    threshold: float = 20.0
    max_area: int = 400
    max_detections: int = 20
    motion_frames: int = 4

    def __post_init__(self) -> None:
        check_fields(self)
