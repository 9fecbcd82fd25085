"""What ``foveacl detect`` writes and prints about a run: the tracks file, the JSON report and
the summary on standard error."""

from __future__ import annotations

import io
import math
import sys
from dataclasses import asdict, dataclass, field

import numpy as np

from foveacl.io.frames import FrameSource
from foveacl.parameters import detector_defaults
from foveacl.pipeline import FrameResult, SequenceResult, track_rows
from foveacl.track.tracker import TrackReport


@dataclass
class FramesDone:
    """What the frames finished so far gave, in memory that does not grow with their number:
    counts, and per confirmed track its first and last report.

    Attributes
    ----------
    frames, detections, rows : int
        Frames finished, detections before tracking, MOTChallenge rows written.
    tracks : dict of int to dict
        Per confirmed track id, the report's entry (see :func:`build_report`).
    """

    frames: int = 0
    detections: int = 0
    rows: int = 0
    tracks: dict[int, dict] = field(default_factory=dict)

    def add(self, result: FrameResult) -> bytes:
        """Count one finished frame; return its MOTChallenge rows as text."""
        self.frames += 1
        self.detections += len(result.detections)
        for report in result.tracks:
            self._note(report)
        rows = track_rows(result.tracks)
        self.rows += len(rows)
        return rows_text(rows)

    def _note(self, t: TrackReport) -> None:
        entry = self.tracks.setdefault(
            t.track_id,
            {"id": t.track_id, "first_frame": t.frame, "first_azimuth": t.azimuth,
             "first_elevation": t.elevation, "frames": 0},
        )  # fmt: skip
        entry.update(
            last_frame=t.frame, frames=entry["frames"] + 1, last_azimuth=t.azimuth,
            last_elevation=t.elevation, time_to_collision=_finite(t.time_to_collision),
            time_to_collision_sigma=_finite(t.time_to_collision_sigma),
        )  # fmt: skip


def rows_text(rows: list[tuple[float, ...]]) -> bytes:
    """The rows as lines of a MOTChallenge result file, the time to collision (s, -1: none) in
    the eighth column."""
    text = io.StringIO()
    for frame, track, x, y, w, h, conf, ttc, *_unused in rows:
        ttc_field = f"{ttc:.3f}" if ttc > 0 else "-1"
        text.write(
            f"{frame},{track},{x:.2f},{y:.2f},{w:.2f},{h:.2f},{conf:.4f},{ttc_field},-1,-1\n"
        )
    return text.getvalue().encode()


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def build_report(
    run: dict[str, object],
    source: FrameSource,
    result: SequenceResult | None,
    done: FramesDone,
    stopped: str | None,
) -> dict:
    """The JSON report: the run (``input``, ``detector``, ``params``), its skips, per confirmed
    track its first and last frame, the timing, and why it stopped early (None: it did not)."""
    seconds = result.seconds if result else 0.0
    detector = str(run["detector"])
    return {
        "input": str(run["input"]),
        "detector": detector,
        "params": {**detector_defaults(detector), **run["params"]},
        "fps": source.fps,
        "frames": done.frames,
        "skipped": [asdict(skip) for skip in source.skipped],
        "detections": done.detections,
        "rows": done.rows,
        "tracks": list(done.tracks.values()),
        "seconds": seconds,
        "frames_per_second": done.frames / seconds if seconds else None,
        "stage_seconds": result.stage_seconds if result else {},
        "soft_core": result.soft_core if result else {},
        "stopped": stopped,
    }


def print_summary(report: dict) -> None:
    """The run in a few lines on standard error: counts, skips, tracks, time per stage."""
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


class EvenSample:
    """An evenly spread sample of a stream of items, held in bounded memory.

    Every ``stride``-th item offered is kept; when ``2 * size`` are held, every other one goes
    and the stride doubles, so the kept items stay evenly spread over the stream (the contact
    sheet's tiles over any number of frames).
    """

    def __init__(self, size: int) -> None:
        self.size = size
        self.items: list = []
        self.stride = 1
        self.offered = 0

    def offer(self, item: object) -> None:
        if self.offered % self.stride == 0:
            self.items.append(item)
            if len(self.items) >= 2 * self.size:
                self.items = self.items[::2]
                self.stride *= 2
        self.offered += 1

    def spread(self) -> list:
        """At most ``size`` of the kept items, evenly spread from the first to the last."""
        if not self.items:
            return []
        picks = np.unique(np.linspace(0, len(self.items) - 1, self.size).astype(int))
        return [self.items[i] for i in picks]
