"""The built-in scenario suite: encounters across geometries and backgrounds.

``standard``: 3 geometries (head-on, crossing from the left, converging from above) x 4 skies
(clear, cumulus, broken cloud with many edges, overcast) = 12 encounters, each starting at
3200 m and ending inside 500 m at 100 m/s closing, with terrain below the horizon for the
converging ones.

``long``: where the detectors' first detections differ - 4 encounters (head-on against cumulus
and overcast, crossing from the left on clear sky, converging from above over broken cloud)
from 5000 m to 2500 m, where the intruder is 2 to 4 pixels wide and twinkles with its sub-pixel
position.

Sub-folder names are ``GEOMETRY-SKY``.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from foveacl.errors import InputValueError
from foveacl.sim.geometry import Encounter
from foveacl.sim.sequence import Scenario, render

SUITES = {
    "standard": [
        Scenario(Encounter(geometry), sky=sky, seed=seed, terrain=geometry.startswith("conv"))
        for seed, (geometry, sky) in enumerate(
            (g, s)
            for g in ("headon", "crossing-left", "converging-above")
            for s in ("clear", "cumulus", "broken", "overcast")
        )
    ],
    "long": [
        Scenario(
            Encounter(geometry, 5000.0),
            sky=sky,
            seed=seed,
            end_range=2500.0,
            terrain=geometry.startswith("conv"),
        )
        for seed, (geometry, sky) in enumerate(
            [
                ("headon", "cumulus"),
                ("headon", "overcast"),
                ("crossing-left", "clear"),
                ("converging-above", "broken"),
            ],
            start=100,
        )
    ],
}


def render_suite(name: str, out: str | Path, **overrides: object) -> list[Path]:
    """Render every scenario of suite ``name`` into ``out/GEOMETRY-SKY``; return the folders.

    ``overrides`` replace scenario fields (``fps``, ``camera``, ``frames``...) for all of them.
    """
    if name not in SUITES:
        raise InputValueError(f"suite: expected one of {', '.join(SUITES)}, got {name!r}")
    folders = []
    for scenario in SUITES[name]:
        scenario = replace(scenario, **overrides)
        folder = Path(out) / f"{scenario.encounter.geometry}-{scenario.sky}"
        render(scenario, folder)
        folders.append(folder)
    return folders
