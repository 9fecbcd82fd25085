"""The see-and-avoid pipeline: frames in, confirmed intruder tracks out.

A :class:`Pipeline` joins a detector (``foveacl``: the fovea processors, or ``cmo``: the
close-minus-open baseline) and the tracker.  Parameters are one flat namespace: every field of the
detector's parameter class and of the tracker's, listed and checked by :mod:`foveacl.parameters`
(which also reads parameter files).

Output rows are MOTChallenge result rows ``frame,id,x,y,w,h,conf,ttc,-1,-1``: frames from 1,
``id`` the confirmed track's id, the pixel box of its detection (its predicted box while it
coasts), the track's time to collision in seconds (-1 while it has none), one row per confirmed
track per frame.  :func:`run_on_sequence` is the runner that the
evaluation's jobs take (a :class:`foveacl.evaluation.jobs.DetectorRunner`).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from foveacl.detect.cmo import CmoDetector
from foveacl.detect.detection import Detection
from foveacl.detect.fovea import FoveaDetector, detector_program
from foveacl.detect.params import FoveaParams
from foveacl.detect.stages import StageRecord
from foveacl.errors import InputValueError
from foveacl.frontend.rig import CameraRig
from foveacl.io.frames import FrameSource, Skip, open_frames
from foveacl.parameters import split_params
from foveacl.runtime.device import open_device
from foveacl.track.report import TrackReport
from foveacl.track.tracker import Tracker


@dataclass
class FrameResult:
    """What the pipeline made of one frame."""

    frame: int
    detections: list[Detection]
    tracks: list[TrackReport]


class Pipeline:
    """Detector and tracker for frames of one size.

    Parameters
    ----------
    width, height : int
        Frame size.
    detector : str
        One of :data:`foveacl.parameters.DETECTORS`.
    params : mapping, optional
        Flat parameters (see the module docstring); unnamed ones keep their defaults.
    device : str, optional
        OpenCL device spec for the ``foveacl`` detector (default: PoCL's CPU).
    rig : CameraRig, optional
        Pixel to angle mapping; default: one camera of this size at 0.05 degrees a pixel.
    fps : float
        Frame rate of the input.
    record_stages : bool
        The ``foveacl`` detector keeps a record of what each of its stages kept of the last
        frame (``detector.last_stages``, :class:`~foveacl.detect.stages.StageRecord`).

    Attributes
    ----------
    stage_seconds : dict of str to float
        Wall seconds per stage so far (the detector's stages, then ``tracking``).

    Notes
    -----
    A pipeline holds the state of one sequence (its tracker, the preprocessor's adaptation and
    frame memory): feed it from one thread.  Pipelines of several threads may share a device.
    """

    def __init__(
        self,
        width: int,
        height: int,
        *,
        detector: str = "foveacl",
        params: Mapping[str, object] | None = None,
        device: str | None = None,
        rig: CameraRig | None = None,
        fps: float = 20.0,
        record_stages: bool = False,
    ) -> None:
        detector_params, tracker_params = split_params(detector, params)
        self.rig = rig or CameraRig.single(width, height)
        if (self.rig.mosaic_width, self.rig.mosaic_height) != (width, height):
            raise InputValueError(
                f"rig: its mosaic is {self.rig.mosaic_width}x{self.rig.mosaic_height}, the frames "
                f"are {width}x{height}"
            )
        if isinstance(detector_params, FoveaParams):
            self.detector = FoveaDetector(
                width, height, detector_params, open_device(device), record_stages=record_stages
            )
        else:
            self.detector = CmoDetector(width, height, detector_params)
        self.tracker = Tracker(self.rig, fps, tracker_params)
        self.tracking_seconds = 0.0

    @property
    def stage_seconds(self) -> dict[str, float]:
        return {**self.detector.stage_seconds, "tracking": self.tracking_seconds}

    @property
    def soft_core(self) -> dict[str, str]:
        """The ``foveacl`` detector's device and soft-core mode
        (:func:`foveacl.detect.fovea.choose_mode`); empty for the baseline."""
        return self.detector.soft_core if isinstance(self.detector, FoveaDetector) else {}

    def process(self, frame_number: int, frame: np.ndarray) -> FrameResult:
        """Detect and track in one frame (frame numbers from 1, increasing)."""
        detections = self.detector.detect(frame, frame_number)
        start = time.perf_counter()
        tracks = self.tracker.update(frame_number, detections)
        self.tracking_seconds += time.perf_counter() - start
        return FrameResult(frame_number, detections, tracks)


def check_detector(
    detector: str, params: Mapping[str, object] | None, device: str | None = None
) -> None:
    """Check what a :class:`Pipeline` needs before its first frame: the parameters, the fovea
    program and the OpenCL device (``foveacl``), or the CMO filter's settings (``cmo``).

    Raises
    ------
    FoveaclError
        An unknown detector or parameter, a value out of range, a program that does not load,
        or a device that does not open.
    """
    detector_params, _tracker_params = split_params(detector, params)
    if isinstance(detector_params, FoveaParams):
        detector_program(detector_params)
        open_device(device)
    else:
        CmoDetector.check(detector_params)


def track_rows(tracks: list[TrackReport]) -> list[tuple[float, ...]]:
    """MOTChallenge result rows of confirmed tracks, with the time-to-collision estimate in the
    eighth column (-1 where the track has none; :data:`foveacl.evaluation.results.TTC_COLUMN`)."""
    return [
        (t.frame, t.track_id, t.x - t.width / 2, t.y - t.height / 2, t.width, t.height,
         t.confidence, _ttc_field(t.time_to_collision), -1, -1)
        for t in tracks
    ]  # fmt: skip


def _ttc_field(time_to_collision: float) -> float:
    return time_to_collision if math.isfinite(time_to_collision) and time_to_collision > 0 else -1


@dataclass
class SequenceResult:
    """A whole input through the pipeline.

    Attributes
    ----------
    rows : numpy.ndarray of float64, (N, 10)
        MOTChallenge result rows (see the module docstring).
    frames : int
        Frames processed.
    skipped : list of Skip
        Frames not processed, with the reason.
    seconds : float
        Wall seconds of processing (decoding excluded).
    stage_seconds : dict of str to float
    fps : float
        The input's frame rate.
    detections : int
        Detections before tracking, all frames.
    tracks : list of TrackReport
        Every confirmed track report, frame by frame.
    soft_core : dict of str to str
        The device and soft-core mode the ``foveacl`` detector ran in (:attr:`Pipeline.soft_core`).
    """

    rows: np.ndarray
    frames: int
    skipped: list[Skip]
    seconds: float
    stage_seconds: dict[str, float]
    fps: float
    detections: int = 0
    tracks: list[TrackReport] = field(default_factory=list)
    soft_core: dict[str, str] = field(default_factory=dict)


def detect_sequence(
    images: str | Path | FrameSource,
    *,
    detector: str = "foveacl",
    params: Mapping[str, object] | None = None,
    device: str | None = None,
    fps: float | None = None,
    rig: CameraRig | None = None,
    on_frame: Callable[[int, np.ndarray, FrameResult], None] | None = None,
    stop: threading.Event | None = None,
    keep: bool = True,
) -> SequenceResult:
    """Run the pipeline over a video file or an image folder.

    Parameters
    ----------
    images : str, Path or FrameSource
        A video file, or a folder of image files taken in name order, or one opened already.
    detector, params, device, rig
        See :class:`Pipeline`.
    fps : float, optional
        Frame rate; default: the video's own, or 20 for a folder (ignored for a FrameSource).
    on_frame : callable, optional
        Called as ``on_frame(number, image, result)`` after each frame (progress, overlays).
    stop : threading.Event, optional
        Looked at after each frame: once set, the run ends there, as if the input had ended
        (``foveacl detect`` sets it on SIGINT and SIGTERM).
    keep : bool
        Keep every row and track report in the result; False leaves them to ``on_frame``, so
        that memory stays flat over a run of any length (the result's ``rows`` and ``tracks``
        are then empty).

    Raises
    ------
    ValueError
        An unknown detector or parameter, an input that cannot be opened, or one without a usable
        frame.
    FoveaclError
        The device does not open (see :func:`check_detector`).
    """
    source = images if isinstance(images, FrameSource) else open_frames(images, fps)
    pipeline: Pipeline | None = None
    rows: list[tuple[float, ...]] = []
    reports: list[TrackReport] = []
    frames = detections = 0
    seconds = 0.0
    processed = _processed(source, detector=detector, params=params, device=device, rig=rig)
    for number, image, current, result, spent in processed:
        pipeline = current  # made on the first frame: its stage times and soft core go out
        seconds += spent
        frames += 1
        detections += len(result.detections)
        if keep:
            reports.extend(result.tracks)
            rows.extend(track_rows(result.tracks))
        if on_frame is not None:
            on_frame(number, image, result)
        if stop is not None and stop.is_set():
            break
    return SequenceResult(
        rows=np.array(rows, np.float64).reshape(-1, 10),
        frames=frames,
        skipped=list(source.skipped),
        seconds=seconds,
        stage_seconds=pipeline.stage_seconds if pipeline else {},
        fps=source.fps,
        detections=detections,
        tracks=reports,
        soft_core=pipeline.soft_core if pipeline else {},
    )


def run_on_sequence(
    images: Path,
    *,
    detector: str,
    params: Mapping[str, object],
    device: str | None,
    fps: float,
) -> tuple[np.ndarray, int, float]:
    """:func:`detect_sequence` over an image folder, as the evaluation's jobs run it.

    A module-level function, so that the evaluation's worker processes and Dask workers receive
    it by reference (see :class:`foveacl.evaluation.jobs.DetectorRunner`).

    Parameters
    ----------
    images : Path
        The sequence's image folder.
    detector, params, device, fps
        See :func:`detect_sequence`.

    Returns
    -------
    rows : numpy.ndarray
        ``(N, 10)`` MOTChallenge result rows (see the module docstring).
    skipped : int
        Frames that could not be used.
    seconds : float
        The detector's wall seconds (decoding excluded).
    """
    result = detect_sequence(images, detector=detector, params=params, device=device, fps=fps)
    return result.rows, len(result.skipped), result.seconds


def stage_records(
    images: str | Path | FrameSource,
    *,
    params: Mapping[str, object] | None = None,
    device: str | None = None,
    fps: float | None = None,
    rig: CameraRig | None = None,
) -> Iterator[tuple[int, StageRecord, list[TrackReport]]]:
    """Run foveacl's pipeline over a sequence, yielding per frame what each stage of its detector
    kept: the frame's number, its :class:`~foveacl.detect.stages.StageRecord` and the confirmed
    tracks' reports (what :func:`foveacl.evaluation.funnel.funnel` takes).

    Parameters and errors are those of :func:`detect_sequence` with the ``foveacl`` detector;
    frames the source skips (counted in its ``skipped``) yield nothing.
    """
    source = images if isinstance(images, FrameSource) else open_frames(images, fps)
    processed = _processed(
        source, detector="foveacl", params=params, device=device, rig=rig, record_stages=True
    )
    for number, _image, pipeline, result, _seconds in processed:
        yield number, pipeline.detector.last_stages, result.tracks


def _processed(
    source: FrameSource,
    *,
    detector: str,
    params: Mapping[str, object] | None,
    device: str | None,
    rig: CameraRig | None,
    record_stages: bool = False,
) -> Iterator[tuple[int, np.ndarray, Pipeline, FrameResult, float]]:
    """Every frame of ``source`` through one pipeline, made on the first frame (its size): per
    frame its number, image, the pipeline, its result and the wall seconds of making the
    pipeline (first frame) and processing the frame, the source's reading left out.

    The detector and parameters are checked (:func:`check_detector`) before the first frame is
    read.
    """
    check_detector(detector, params, device)
    pipeline: Pipeline | None = None
    for number, image in source:
        start = time.perf_counter()
        if pipeline is None:
            height, width = image.shape
            pipeline = Pipeline(
                width, height, detector=detector, params=params, device=device, rig=rig,
                fps=source.fps, record_stages=record_stages,
            )  # fmt: skip
        result = pipeline.process(number, image)
        yield number, image, pipeline, result, time.perf_counter() - start
