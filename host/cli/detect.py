"""``foveacl detect``: a video or an image folder through the pipeline, tracks out.

Tracks are written as MOTChallenge rows (``--format mot``, the default) or as the Airborne Object
Tracking challenge's results file (``--format aot``, :mod:`foveacl.io.aotjson`: per image of the
folder its ``img_name`` and detections, ``x, y`` the box's centre, ``s`` the track's confidence,
``track_id`` its id), which ``foveacl evaluate --results`` and the challenge's own code read.

Outputs are written whole or not at all (a temporary file beside each, then a rename).  When the
run stops part-way (a device that fails, say), the rows of every frame finished before are still
written, the report says where and why it stopped, and the command exits with status 2 (a
foveacl error, with the reason).
"""

from __future__ import annotations

import argparse
import io
import json
import math
import sys
from dataclasses import asdict

import cv2
import numpy as np
from tqdm import tqdm

from foveacl.errors import FoveaclError, InputValueError, error_kind
from foveacl.frontend.rig import CameraRig
from foveacl.io.aotjson import results_json
from foveacl.io.files import write_atomically
from foveacl.io.frames import FrameSource, open_frames
from foveacl.io.overlay import OverlayWriter, contact_sheet, crop, draw
from foveacl.parameters import DETECTORS, detector_defaults, load_params, split_params
from foveacl.pipeline import FrameResult, SequenceResult, detect_sequence, track_rows
from foveacl.track.report import TrackReport

FORMATS = ("mot", "aot")
"""``--format``: MOTChallenge rows, or the AOT challenge's results JSON."""
SHEET_TILES = 24
"""Tiles of the contact sheet, spread evenly over the frames with a confirmed, updated track."""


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
    detect.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Run ``foveacl detect``; returns the exit status."""
    params = load_params(args.params) if args.params else {}
    split_params(args.detector, params)
    rig = CameraRig.from_json(args.rig) if args.rig else None
    source = open_frames(args.input, args.fps)
    _check_format(args, source)
    overlay = OverlayWriter(args.overlay, source.fps) if args.overlay else None
    rows: list[tuple[float, ...]] = []
    tracks: list[TrackReport] = []
    tiles: list[tuple[str, np.ndarray]] = []
    progress = tqdm(total=source.count or None, unit="frame", disable=not sys.stderr.isatty())

    done = [0, 0]  # frames and detections finished, also when the run stops part-way

    def on_frame(number: int, image: np.ndarray, result: FrameResult) -> None:
        rows.extend(track_rows(result.tracks))
        tracks.extend(result.tracks)
        done[0] += 1
        done[1] += len(result.detections)
        progress.update(1)
        if overlay is None and args.contact_sheet is None:
            return
        canvas = draw(image, result.detections, result.tracks)
        if overlay is not None:
            overlay.write(number, canvas)
        updated = [t for t in result.tracks if not t.coasting]
        if args.contact_sheet and updated:
            best = max(updated, key=lambda t: t.confidence)
            tiles.append((f"#{number} id {best.track_id}", crop(image, best)))

    failure = None
    result = None
    try:
        result = detect_sequence(
            source, detector=args.detector, params=params, device=args.device, rig=rig,
            on_frame=on_frame,
        )  # fmt: skip
    except Exception as error:  # a device, a file or an overlay failing part-way
        failure = f"{error_kind(error)}: {error}"
    finally:
        progress.close()
        if overlay is not None:
            overlay.close()
    _write(args.out, _tracks_file(args.format, rows, source))
    if args.contact_sheet:
        spread = np.unique(np.linspace(0, len(tiles) - 1, SHEET_TILES).astype(int)) if tiles else []
        _ok, png = cv2.imencode(".png", contact_sheet([tiles[i] for i in spread]))
        _write(args.contact_sheet, png.tobytes())
    frames_done = done[0]
    report = _report(args, source, params, result, rows, tracks, done, failure)
    if args.report:
        _write(args.report, json.dumps(report, indent=1).encode())
    _print_summary(report)
    if failure is not None:
        raise FoveaclError(
            f"{args.input}: stopped after {frames_done} frames: {failure}; the tracks of those "
            f"frames were written"
        )
    return 0


def _check_format(args: argparse.Namespace, source: FrameSource) -> None:
    """``--format aot`` gives each detection's image name: it needs a folder of images."""
    if args.format == "aot" and not source.files:
        raise InputValueError(
            f"{args.input}: --format aot names each detection's image: give a folder of images"
        )


def _tracks_file(format_name: str, rows: list[tuple[float, ...]], source: FrameSource) -> bytes:
    """The tracks file's content in ``--format``."""
    if format_name == "aot":
        return results_json(rows, [path.name for path in source.files])
    return _rows_text(rows)


def _rows_text(rows: list[tuple[float, ...]]) -> bytes:
    text = io.StringIO()
    for frame, track, x, y, w, h, conf, *_unused in rows:
        text.write(f"{frame},{track},{x:.2f},{y:.2f},{w:.2f},{h:.2f},{conf:.4f},-1,-1,-1\n")
    return text.getvalue().encode()


def _write(path: str | None, data: bytes) -> None:
    """Write ``data`` whole to ``path`` (standard output when None)."""
    if path is None:
        sys.stdout.write(data.decode())
        sys.stdout.flush()
        return
    write_atomically(path, data)


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _report(
    args: argparse.Namespace,
    source: FrameSource,
    params: dict[str, object],
    result: SequenceResult | None,
    rows: list[tuple[float, ...]],
    reports: list[TrackReport],
    done: list[int],
    failure: str | None,
) -> dict:
    """The JSON report: the run, its skips, and per confirmed track its first and last frame."""
    tracks: dict[int, dict] = {}
    for t in reports:
        entry = tracks.setdefault(
            t.track_id,
            {"id": t.track_id, "first_frame": t.frame, "first_azimuth": t.azimuth,
             "first_elevation": t.elevation, "frames": 0},
        )  # fmt: skip
        entry.update(
            last_frame=t.frame, frames=entry["frames"] + 1, last_azimuth=t.azimuth,
            last_elevation=t.elevation, time_to_collision=_finite(t.time_to_collision),
            time_to_collision_sigma=_finite(t.time_to_collision_sigma),
        )  # fmt: skip
    seconds = result.seconds if result else 0.0
    frames_done, detections = done
    return {
        "input": str(args.input),
        "detector": args.detector,
        "params": {**detector_defaults(args.detector), **params},
        "fps": source.fps,
        "frames": frames_done,
        "skipped": [asdict(skip) for skip in source.skipped],
        "detections": detections,
        "rows": len(rows),
        "tracks": list(tracks.values()),
        "seconds": seconds,
        "frames_per_second": frames_done / seconds if seconds else None,
        "stage_seconds": result.stage_seconds if result else {},
        "soft_core": result.soft_core if result else {},
        "stopped": failure,
    }


def _print_summary(report: dict) -> None:
    err = sys.stderr
    rate = report["frames_per_second"]
    print(
        f"foveacl detect: {report['frames']} frames, {len(report['skipped'])} skipped, "
        f"{report['detections']} detections, {len(report['tracks'])} confirmed tracks"
        + (f", {rate:.1f} frames/s (decode excluded)" if rate else ""),
        file=err,
    )
    for skip in report["skipped"][:5]:
        print(f"  skipped frame {skip['frame']}: {skip['reason']}", file=err)
    if len(report["skipped"]) > 5:
        print(f"  ({len(report['skipped']) - 5} more skips in the report)", file=err)
    for track in report["tracks"]:
        ttc = track.get("time_to_collision")
        print(
            f"  track {track['id']}: frames {track['first_frame']}-{track['last_frame']}, "
            f"azimuth {track['first_azimuth']:+.2f} deg, elevation {track['first_elevation']:+.2f}"
            + (f", TTC {ttc:.1f} s at its last frame" if ttc is not None else ""),
            file=err,
        )
    total = sum(report["stage_seconds"].values())
    if total and report["frames"]:
        print(f"  {'stage':<14}{'ms/frame':>9}{'share':>7}", file=err)
        for stage, seconds in report["stage_seconds"].items():
            print(
                f"  {stage:<14}{1e3 * seconds / report['frames']:>9.2f}{seconds / total:>7.0%}",
                file=err,
            )
