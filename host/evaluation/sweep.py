"""Parameter files and sweeps: which detector runs with which parameter sets.

A **parameter file** (``--params P.toml``) sets detector parameters, one ``name = value`` a line::

    threshold = 25
    max_coast = 10

A **sweep file** (``--sweep S.toml``) names the detector and the parameter sets::

    detector = "cmo"            # optional; default: --detector, else foveacl
    [params]                    # optional: fixed for every set
    max_coast = 10
    [grid]                      # optional: every combination of these lists is one set
    threshold = [10, 20, 30]
    min_area = [1, 4]
    [baseline]                  # optional: one more set, another detector to compare against
    detector = "foveacl"
    max_ring_std = 6.0          # its parameters (the rest: its defaults)

Every combination of the grid's values, in the file's order (the last key varying fastest), is
one parameter set, named ``set1``, ``set2``, ... (zero-padded to a common width); without a grid
there is one set, ``default``.  A set's parameters are the parameter file's, overridden by the
sweep's ``[params]``, overridden by its grid values; the detector's defaults
(``foveacl.parameters.detector_defaults``) fill in the rest.  A ``[baseline]`` table (or
``--baseline NAME``) adds the set ``baseline-NAME``: that detector with its defaults and the
table's parameters, nothing else, so that every table and plot shows the sweep beside it.  Every
sequence x parameter set is one job.

A name the detector does not have, a value of another type than the parameter's default (the
pipeline's own check), a grid entry that is not a non-empty list, a key outside ``detector``,
``[params]``, ``[grid]`` and ``[baseline]``, or a detector that does not exist is a
``ValueError`` naming the file and the line.  Values the detector rejects only when it starts
(an even CMO ``length``, say) fail that parameter set's jobs.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from foveacl.errors import InputValueError
from foveacl.io.tomlfile import read_toml
from foveacl.parameters import DETECTORS, detector_defaults, load_params, split_params

SWEEP_KEYS = ("detector", "params", "grid", "baseline")


@dataclass(frozen=True)
class ParameterSet:
    """One parameter set of a sweep.

    Attributes
    ----------
    name : str
        ``default``, or ``set1``, ``set2``...: the name of its report folder.
    params : dict
        The parameters given to the detector (the ones set by files; defaults fill in the rest).
    varied : dict
        This set's values of the grid's parameters (empty without a grid).
    detector : str, optional
        The detector of this set when it is not the plan's (a baseline).
    """

    name: str
    params: dict[str, object]
    varied: dict[str, object]
    detector: str | None = None


@dataclass(frozen=True)
class Plan:
    """The detector and its parameter sets."""

    detector: str
    sets: tuple[ParameterSet, ...]


def _line(lines: list[str], table: str | None, key: str | None) -> int:
    """The line (from 1) of ``key`` in ``[table]`` (None: the top level), or of the table."""
    current = None
    for number, line in enumerate(lines, start=1):
        header = re.match(r"\s*\[\s*([^\[\]]+?)\s*\]\s*(#.*)?$", line)
        if header:
            current = header.group(1).strip("\"'")
            if key is None and current == table:
                return number
        elif current == table and key and re.match(rf"\s*([\"']?){re.escape(key)}\1\s*=", line):
            return number
    return 1


def _check(
    where: tuple[Path, list[str], str | None], detector: str, values: Mapping, grid: bool = False
) -> None:
    """Every name a parameter of ``detector`` and every value of its type (the pipeline's own
    check, one key at a time so that the error can name the key's line)."""
    path, lines, table = where
    known = detector_defaults(detector)
    for name, value in values.items():
        line = f"{path}:{_line(lines, table, name)}"
        if name not in known:
            raise InputValueError(
                f"{line}: detector {detector!r} has no parameter {name!r}; its parameters: "
                f"{', '.join(sorted(known))}"
            )
        if grid and (not isinstance(value, list) or not value):
            raise InputValueError(
                f"{line}: {name}: expected a non-empty list of values, got {value!r}"
            )
        for one in value if grid else [value]:
            try:
                split_params(detector, {name: one})
            except ValueError as error:
                raise InputValueError(f"{line}: {error}") from None


def plan(
    detector: str | None = None,
    params_file: str | Path | None = None,
    sweep_file: str | Path | None = None,
    baseline: str | None = None,
) -> Plan:
    """The parameter sets of a detector run.

    Parameters
    ----------
    detector : str, optional
        The detector (``--detector``); the sweep file may name it instead, default foveacl.
    params_file, sweep_file : path, optional
        A parameter file and a sweep file (see the module docstring).
    baseline : str, optional
        A detector to run beside the sweep with its defaults (``--baseline``).

    Raises
    ------
    ValueError
        Bad files, unknown names, values of the wrong type or a detector named twice
        differently; the message names the file and the line.
    """
    path = Path(sweep_file or "")
    sweep, lines = _read_sweep(path) if sweep_file is not None else ({}, [])
    detector = _choose_detector(detector, sweep.get("detector"), path, lines)
    params: dict[str, object] = {}
    if params_file is not None:
        params = load_params(params_file)
        _check((Path(params_file), Path(params_file).read_text().splitlines(), None), detector,
               params)  # fmt: skip
    for table in ("params", "grid"):
        if not isinstance(sweep.get(table, {}), dict):
            raise InputValueError(f"{path}:{_line(lines, None, table)}: expected a table [{table}]")
        _check((path, lines, table), detector, sweep.get(table, {}), grid=table == "grid")
    params.update(sweep.get("params", {}))
    sets = _grid_sets(params, sweep.get("grid", {}))
    table = _baseline(path, lines, sweep.get("baseline"), baseline)
    if table is not None:
        name, values = table
        sets.append(ParameterSet(f"baseline-{name}", values, {}, detector=name))
    return Plan(detector, tuple(sets))


def _read_sweep(path: Path) -> tuple[dict[str, object], list[str]]:
    """A sweep file's tables and its lines; a key outside :data:`SWEEP_KEYS` is a ValueError."""
    sweep, lines = read_toml(path)
    for key in sweep:
        if key not in SWEEP_KEYS:
            raise InputValueError(
                f"{path}:{_line(lines, None, key)}: unknown key {key!r}; a sweep has "
                f"detector = NAME, [params] and [grid]"
            )
    return sweep, lines


def _choose_detector(option: str | None, named: object, path: Path, lines: list[str]) -> str:
    """The detector: ``--detector``, else the sweep's ``detector``, else the default; both given
    must agree, and the one chosen must exist."""
    if named is not None:
        line = f"{path}:{_line(lines, None, 'detector')}"
        if option is not None and named != option:
            raise InputValueError(f"{line}: detector {named!r} here, but --detector {option!r}")
        try:
            detector_defaults(str(named))
        except ValueError as error:
            raise InputValueError(f"{line}: {error}") from None
    detector = option or named or DETECTORS[0]
    detector_defaults(detector)
    return detector


def _grid_sets(params: dict[str, object], grid: dict[str, list]) -> list[ParameterSet]:
    """``default`` without a grid, else one set per combination of the grid's values."""
    if not grid:
        return [ParameterSet("default", params, {})]
    combinations = list(itertools.product(*grid.values()))
    width = len(str(len(combinations)))
    sets = []
    for number, combination in enumerate(combinations, start=1):
        varied = dict(zip(grid, combination, strict=True))
        sets.append(ParameterSet(f"set{number:0{width}d}", {**params, **varied}, varied))
    return sets


def _baseline(
    path: Path, lines: list[str], table: object, option: str | None
) -> tuple[str, dict[str, object]] | None:
    """The baseline's detector and parameters, from ``[baseline]`` or ``--baseline``."""
    if table is None:
        if option is not None:
            detector_defaults(option)
        return None if option is None else (option, {})
    where = f"{path}:{_line(lines, 'baseline', None)}"
    if not isinstance(table, dict) or "detector" not in table:
        raise InputValueError(f'{where}: expected a table [baseline] with detector = "NAME"')
    values = dict(table)
    name = str(values.pop("detector"))
    if option is not None and option != name:
        raise InputValueError(f"{where}: baseline {name!r} here, but --baseline {option!r}")
    try:
        detector_defaults(name)
    except ValueError as error:
        raise InputValueError(f"{where}: {error}") from None
    _check((path, lines, "baseline"), name, values)
    return name, values
