"""Tracker parameters for the short synthetic encounters of the input and output tests and the
benchmarks.

By default a track must show motion against its background or growth before it is confirmed
(``clear_surroundings`` 0), which takes 2 s and more.  The tests of files, reports, signals and
sweeps run 24-40 frames of an intruder on clear sky, and the pipeline benchmarks 12 mosaics or a
cycle of frames; with the clear-sky M-of-N rule they get their track within 8 frames, so the
benchmarks time the pipeline's whole work, tracks and their reports included.
"""

from __future__ import annotations

from pathlib import Path

M_OF_N = {"clear_surroundings": 0.5}
"""A track with clear surroundings in at least half its detections is confirmed by 4 of 6."""


def m_of_n_file(folder: Path) -> Path:
    """A parameter file (TOML) of :data:`M_OF_N` in ``folder``."""
    path = folder / "m_of_n.toml"
    path.write_text("".join(f"{name} = {value}\n" for name, value in M_OF_N.items()))
    return path
