"""The pipeline's parameters: one flat namespace per detector, checked without OpenCL.

Every field of the detector's parameter class (:class:`foveacl.detect.params.FoveaParams` or
:class:`foveacl.detect.params.CmoParams`) and of :class:`foveacl.track.params.TrackerParams` is
a parameter; a parameter file is a TOML file of ``name = value`` lines (see :func:`load_params`).
The pipeline (:mod:`foveacl.pipeline`) splits them into its detector's and tracker's records;
``foveacl detect`` and the evaluation's sweeps (:mod:`foveacl.evaluation.sweep`) check them here,
before any device is opened.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from foveacl.detect.params import CmoParams, FoveaParams
from foveacl.errors import InputValueError
from foveacl.io.tomlfile import read_toml
from foveacl.track.params import TrackerParams

DETECTORS = ("foveacl", "cmo")
"""Detector names, the default first."""

_DETECTOR_PARAMS = {"foveacl": FoveaParams, "cmo": CmoParams}


def _check_detector(name: str) -> type:
    if name not in _DETECTOR_PARAMS:
        raise InputValueError(f"detector: expected one of {', '.join(DETECTORS)}, got {name!r}")
    return _DETECTOR_PARAMS[name]


def detector_defaults(name: str) -> dict[str, object]:
    """Every tunable parameter of detector ``name`` (detector and tracker) with its default.

    Raises
    ------
    ValueError
        An unknown detector.
    """
    params = dataclasses.asdict(_check_detector(name)())
    params.update(dataclasses.asdict(TrackerParams()))
    return params


def split_params(
    name: str, params: Mapping[str, object] | None
) -> tuple[FoveaParams | CmoParams, TrackerParams]:
    """The detector's and the tracker's parameter objects from one flat mapping.

    Raises
    ------
    ValueError
        A name that is no parameter of this detector or the tracker, or a value of the wrong
        type.
    """
    detector_class = _check_detector(name)
    params = dict(params or {})
    known = detector_defaults(name)
    unknown = sorted(set(params) - set(known))
    if unknown:
        raise InputValueError(
            f"parameter {unknown[0]!r} does not exist for detector {name!r}; known: "
            f"{', '.join(sorted(known))}"
        )
    for key, value in params.items():
        default = known[key]
        if isinstance(default, bool) != isinstance(value, bool) or not isinstance(
            value, (type(default), int) if isinstance(default, float) else type(default)
        ):
            raise InputValueError(
                f"parameter {key!r}: expected {type(default).__name__}, like its default "
                f"{default!r}, got {value!r}"
            )
        if isinstance(value, float) and not np.isfinite(value):
            raise InputValueError(f"parameter {key!r}: expected a finite number, got {value!r}")
    tracker_names = {f.name for f in dataclasses.fields(TrackerParams)}
    detector_values = {k: v for k, v in params.items() if k not in tracker_names}
    tracker_values = {k: v for k, v in params.items() if k in tracker_names}
    return detector_class(**detector_values), TrackerParams(**tracker_values)


def load_params(path: str | Path) -> dict[str, object]:
    """A parameter file: a TOML table of ``name = value`` (checked when a pipeline uses it).

    Raises
    ------
    ValueError
        The file is missing, is not TOML, or holds a table instead of a value.
    """
    params, _lines = read_toml(path)
    tables = [key for key, value in params.items() if isinstance(value, dict)]
    if tables:
        raise InputValueError(
            f"{path}: a parameter file holds name = value lines only, found table [{tables[0]}]"
        )
    return params
