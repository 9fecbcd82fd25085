"""``foveacl detect``: a video or an image folder through the pipeline, tracks out.

Tracks are written as MOTChallenge rows (``--format mot``, the default) or as the Airborne Object
Tracking challenge's results file (``--format aot``, :mod:`foveacl.io.aotjson`: per image of the
folder its ``img_name`` and detections, ``x, y`` the box's centre, ``s`` the track's confidence,
``track_id`` its id), which ``foveacl evaluate --results`` and the challenge's own code read.

The outputs are one transaction (:class:`foveacl.io.outputs.Outputs`): every output path is
checked before the first frame is read, the run writes temporary files beside them, and they
replace the targets only at the end.  How a run ends:

- done: every output written, status 0;
- SIGINT or SIGTERM: the current frame is finished, then the tracks, the report, the contact sheet
  and a playable overlay of the frames done are written, and the command says so in one line
  and exits with 130 or 143 (a second signal stops at once and writes nothing);
- a failure part-way (a device that stops, say): the outputs of the frames finished before are
  written, the report says where and why it stopped, status 2;
- a failure before any frame was finished (a device that does not open, a bad parameter value,
  an output that cannot be written, no usable frame): nothing is written, the earlier files stay
  as they were, and the message says so, status 2.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from typing import BinaryIO

import cv2
import numpy as np
from tqdm import tqdm

from foveacl.cli.detect_report import EvenSample, FramesDone, build_report, print_summary
from foveacl.cli.signals import EXIT_SIGNAL_BASE, StopRequest
from foveacl.errors import FoveaclError, InputValueError, error_kind
from foveacl.frontend.rig import CameraRig
from foveacl.io.aotjson import results_json
from foveacl.io.frames import FrameSource, open_frames
from foveacl.io.outputs import Outputs, StagedFile, StagedFolder
from foveacl.io.overlay import OverlayWriter, contact_sheet, crop, draw, is_video
from foveacl.parameters import DETECTORS, load_params
from foveacl.pipeline import (
    FrameResult,
    SequenceResult,
    check_detector,
    detect_sequence,
    track_rows,
)

FORMATS = ("mot", "aot")
"""``--format``: MOTChallenge rows, or the AOT challenge's results JSON."""

SHEET_TILES = 24
"""Tiles of the contact sheet, spread evenly over the frames with a confirmed, updated track."""


def _size(text: str) -> tuple[int, int]:
    """An ``argparse`` type: ``WIDTHxHEIGHT`` in pixels."""
    width, _, height = text.partition("x")
    if not (width.isdigit() and height.isdigit() and int(width) > 0 and int(height) > 0):
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT such as 1280x960, got {text!r}")
    return int(width), int(height)


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add the ``detect`` sub-command to the ``foveacl`` parser."""
    detect = commands.add_parser("detect", help="detect and track intruders in a video or folder")
    detect.add_argument("input", help="video file (anything OpenCV reads) or folder of images")
    detect.add_argument("--out", help="tracks file (default: standard output)")
    detect.add_argument(
        "--format", choices=FORMATS, default=FORMATS[0],
        help="mot: MOTChallenge rows (default); aot: the AOT challenge's results JSON (x, y the "
        "box centre; needs a folder of images, whose names it gives)",
    )  # fmt: skip
    detect.add_argument("--overlay", help="overlay video (.mp4, .avi, .mkv) or folder of PNGs")
    detect.add_argument("--contact-sheet", help="PNG of crops around the confirmed detections")
    detect.add_argument("--report", help="JSON report: tracks, skips, timing per stage")
    detect.add_argument("--params", help="TOML parameter file (name = value lines)")
    detect.add_argument("--detector", choices=DETECTORS, default=DETECTORS[0])
    detect.add_argument("--device", metavar="SPEC", help="OpenCL device (default: PoCL's CPU)")
    detect.add_argument("--rig", help="camera rig JSON (default: one camera, 0.05 deg/pixel)")
    detect.add_argument(
        "--fps", type=float, help="frame rate (default: the video's, 20 for images)"
    )
    detect.add_argument(
        "--size", type=_size, metavar="WxH",
        help="frame size; frames of another size are skipped (default: most of the first frames')",
    )  # fmt: skip
    detect.set_defaults(handler=run)


class _Run:
    """One detect run: its staged outputs, and what the frames done gave."""

    def __init__(self, args: argparse.Namespace, source: FrameSource, outputs: Outputs) -> None:
        self.args = args
        self.source = source
        self.out = outputs.file("--out", args.out)
        self.report = outputs.file("--report", args.report)
        self.sheet = outputs.file("--contact-sheet", args.contact_sheet)
        self.overlay_output: StagedFile | StagedFolder | None = (
            outputs.file("--overlay", args.overlay) if args.overlay and is_video(args.overlay)
            else outputs.folder("--overlay", args.overlay)
        )  # fmt: skip
        self.done = FramesDone()
        self.tiles = EvenSample(SHEET_TILES)
        self.overlay: OverlayWriter | None = None
        self.rows: BinaryIO | None = None  # the staged tracks file, open while frames run
        self.aot_rows: list[tuple[float, ...]] | None = [] if args.format == "aot" else None

    def on_frame(self, number: int, image: np.ndarray, result: FrameResult) -> None:
        """After each frame: its overlay and contact-sheet tile, then its rows (into the staged
        tracks file, or onto standard output), so that memory stays flat over any run."""
        if self.overlay_output is not None or self.sheet is not None:
            canvas = draw(image, result.detections, result.tracks)
            if self.overlay_output is not None:
                if self.overlay is None:
                    self.overlay = OverlayWriter(self.overlay_output.temporary, self.source.fps)
                self.overlay.write(number, canvas)
            updated = [t for t in result.tracks if not t.coasting]
            if self.sheet is not None and updated:
                best = max(updated, key=lambda t: t.confidence)
                self.tiles.offer((f"#{number} id {best.track_id}", crop(image, best)))
        rows = self.done.add(result)
        if self.aot_rows is not None:  # the results JSON is one document: written at the end
            self.aot_rows.extend(track_rows(result.tracks))
        elif self.rows is not None:
            self.rows.write(rows)
        else:
            sys.stdout.write(rows.decode())

    def detect(
        self, params: dict[str, object], rig: CameraRig | None, stop: StopRequest
    ) -> tuple[SequenceResult | None, str | None]:
        """Run the pipeline over the frames; return its result and why it failed (or None)."""
        progress = tqdm(total=self.source.count or None, unit="frame",
                        disable=not sys.stderr.isatty())  # fmt: skip
        streaming = self.out is not None and self.aot_rows is None
        self.rows = self.out.temporary.open("wb") if streaming else None
        try:
            result = detect_sequence(
                self.source, detector=self.args.detector, params=params, device=self.args.device,
                rig=rig, on_frame=self._progressing(progress), stop=stop.event, keep=False,
            )  # fmt: skip
            return result, None
        except Exception as error:  # a device, a file or an overlay failing part-way
            return None, f"{error_kind(error)}: {error}"
        finally:
            progress.close()
            if self.overlay is not None:
                self.overlay.close()  # a playable video of the frames written
            if self.rows is not None:
                self.rows.close()
            sys.stdout.flush()

    def _progressing(self, progress: tqdm) -> Callable[[int, np.ndarray, FrameResult], None]:
        """:meth:`on_frame`, then a tick of the progress bar."""

        def on_frame(number: int, image: np.ndarray, result: FrameResult) -> None:
            self.on_frame(number, image, result)
            progress.update(1)

        return on_frame

    def write(self, params: dict, result: SequenceResult | None, stopped: str | None) -> dict:
        """Fill the staged outputs; return the report."""
        run = {"input": self.args.input, "detector": self.args.detector, "params": params}
        report = build_report(run, self.source, result, self.done, stopped)
        if self.aot_rows is not None:
            document = results_json(self.aot_rows, [path.name for path in self.source.files])
            if self.out is not None:
                self.out.write(document)
            else:
                sys.stdout.write(document.decode())
        if self.sheet is not None:
            _ok, png = cv2.imencode(".png", contact_sheet(self.tiles.spread()))
            self.sheet.write(png.tobytes())
        if self.report is not None:
            self.report.write(json.dumps(report, indent=1).encode())
        return report


def _check_format(args: argparse.Namespace, source: FrameSource) -> None:
    """``--format aot`` gives each detection's image name: it needs a folder of images."""
    if args.format == "aot" and not source.files:
        raise InputValueError(
            f"{args.input}: --format aot names each detection's image: give a folder of images"
        )


def run(args: argparse.Namespace) -> int:
    """Run ``foveacl detect``; returns the exit status."""
    params = load_params(args.params) if args.params else {}
    rig = CameraRig.from_json(args.rig) if args.rig else None
    source = open_frames(args.input, args.fps, args.size)
    _check_format(args, source)
    with Outputs([args.input, *source.files, args.params, args.rig]) as outputs:
        detect_run = _Run(args, source, outputs)
        check_detector(args.detector, params, args.device)
        with StopRequest() as stop:
            result, failure = detect_run.detect(params, rig, stop)
        frames = detect_run.done.frames
        if failure is not None and not frames:
            raise FoveaclError(
                f"{args.input}: {failure}; no frame was finished, so nothing was written and "
                "earlier files are as they were"
            )
        signalled = f"stopped by {stop.name} after {frames} frames" if stop.name else None
        stopped = failure or signalled
        report = detect_run.write(params, result, stopped)
        outputs.commit()
    print_summary(report)
    if failure is not None:
        raise FoveaclError(
            f"{args.input}: stopped after {frames} frames: {failure}; the tracks of those "
            f"frames were written"
        )
    if stop.signum is not None:
        print(f"foveacl: detect: stopped by {stop.name} after {frames} frames; the outputs of "
              "those frames were written", file=sys.stderr)  # fmt: skip
        return EXIT_SIGNAL_BASE + stop.signum
    return 0
