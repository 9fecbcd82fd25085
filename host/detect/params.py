"""The detectors' parameter records: every field is tunable by name in parameter files and sweeps.

- :class:`FoveaParams`: foveacl's detector (:mod:`foveacl.detect.fovea`);
- :class:`CmoParams`: the close-minus-open baseline (:mod:`foveacl.detect.cmo`).

Plain data without OpenCL, so that parameters can be listed and checked (``foveacl detect``,
the evaluation's sweeps) without loading a device layer.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class FoveaParams:
    """The parameters of foveacl's detector, :class:`~foveacl.detect.fovea.FoveaDetector`.

    Attributes
    ----------
    a, g : float
        Preprocessor: edge-density weight and initial global constant.
    band_low, band_high : int
        Target band of candidate locations for the global adaptation.
    max_foveas : int
        Foveas per frame.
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
