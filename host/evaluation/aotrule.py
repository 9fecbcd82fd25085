"""The constants and the two rule sets of the AOT metrics, and one sequence's counts behind them.

See :mod:`foveacl.evaluation.aot` for the metrics and where each constant comes from.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from foveacl.errors import InputValueError
from foveacl.evaluation.truth import GroundTruth

RULES = ("published", "official")
"""``published``: the benchmark's text, in seconds and metres; ``official``: its metric code."""
OFFICIAL_FPS = 10.0
"""The code counts frames of 10 Hz flights: its 30 frames are 3 s, its 3-frame gap 0.3 s."""
OFFICIAL_FLIGHT_HOURS = 2 / 60
"""The code's hours per flight (``MINS_PER_FLIGHT = 2``), whatever the flight's length."""
HORIZON_CLASSES = ("below", "mixed", "above")
"""An encounter's class by the mean ``is_above_horizon`` of its boxes: -1, between, 1."""
UNLABELLED = "unlabelled"
"""The class of an encounter none of whose boxes has ``is_above_horizon``."""


@dataclass(frozen=True)
class AotRule:
    """How the AOT metrics are taken (distances in metres, durations in seconds).

    Under ``rules="official"`` durations are turned into frames at 10 Hz whatever the sequence's
    frame rate (the code counts frames), a flight is 2 minutes, AFDR's range limit is the largest
    range in a valid encounter, and one encounter runs on across a change of object.
    """

    max_range: float = 700.0
    """Encounters take planned objects up to this range (``DEFAULT_MAX_RANGE_M``); the
    published AFDR too."""
    min_range_upper_bound: float = 330.0
    """A valid encounter comes at least this close (``ENC_END_RANGE_SCALE`` x 300 m)."""
    detect_before: float = 300.0
    """An encounter counts as detected when its detection happens at this range or farther
    (``RANGES_TO_DETECT``)."""
    window: float = 3.0
    """The sliding window of annotated frames for the track's detection rate (30 frames,
    ``DEFAULT_TEMPORAL_WINDOW_FOR_FL_DR_``)."""
    window_rate: float = 0.5
    """The share of the window's frames in which one track must match (``DEFAULT_MIN_FL_DR_``)."""
    fast: float = 3.0
    """...or the detection happens this soon after the encounter starts (30 frames,
    ``FAST_DETECTION_WINDOW_``)."""
    max_gap: float = 0.3
    """Annotations further apart than this split an encounter (3 frames, ``DEFAULT_MAX_GAP_``)."""
    min_length: float = 3.0
    """A valid encounter has at least this much annotated time (30 frames,
    ``DEFAULT_MIN_LENGTH_``)."""
    rules: str = "published"
    """``published`` or ``official`` (see :data:`RULES`)."""
    min_score: float = 0.0
    """Reports of a lower score (conf) are left out first (``--detection-score-threshold``)."""
    min_track_length: int = 0
    """...and so are those less than this many frames into their track (``--min-track-len``)."""

    def __post_init__(self) -> None:
        if self.rules not in RULES:
            raise InputValueError(
                f"AOT rules: expected one of {', '.join(RULES)}, got {self.rules!r}"
            )
        if self.min_score < 0 or self.min_track_length < 0:
            raise InputValueError("AOT rules: the least score and track length must be >= 0")

    @property
    def official(self) -> bool:
        """Whether these are the metric code's rules."""
        return self.rules == "official"

    def frames(self, seconds: float, fps: float) -> int:
        """A duration in frames at ``fps`` (10 Hz under the official rules; at least 1)."""
        return max(1, round(seconds * (OFFICIAL_FPS if self.official else fps)))

    def hours(self, gt: GroundTruth) -> float:
        """The hours ``gt`` counts for HFAR: its duration, or the code's 2 minutes a flight."""
        return OFFICIAL_FLIGHT_HOURS if self.official else gt.hours


@dataclass(frozen=True)
class AotCounts:
    """One sequence's counts behind the AOT metrics; they add up over sequences.

    ``planned_ranges`` and ``planned_hits`` are, per annotation of a planned object (one with a
    range), its range and whether a report matches it; ``range_limit`` is how far out this
    sequence takes them for AFDR (official: its largest range in a valid encounter, NaN without
    one; the total takes the largest over sequences).  ``horizons`` and ``hits`` are, per valid
    encounter, its horizon class and whether it was detected.
    """

    official: bool
    frames: int
    hours: float
    false_positives: int
    false_tracks: int
    planned_ranges: np.ndarray
    planned_hits: np.ndarray
    range_limit: float
    horizons: tuple[str, ...]
    hits: tuple[bool, ...]

    @property
    def encounters(self) -> int:
        """Valid encounters."""
        return len(self.hits)

    @property
    def encounters_detected(self) -> int:
        """Valid encounters detected."""
        return sum(self.hits)

    @property
    def planned(self) -> int:
        """Annotations of planned objects within this sequence's range limit."""
        return int(self.within(self.range_limit).sum())

    @property
    def planned_detected(self) -> int:
        """...of which a report matches."""
        return int(self.planned_hits[self.within(self.range_limit)].sum())

    def within(self, limit: float) -> np.ndarray:
        """Which planned annotations lie within ``0 .. limit`` m (none for a NaN limit)."""
        return (self.planned_ranges >= 0) & (self.planned_ranges <= limit)
