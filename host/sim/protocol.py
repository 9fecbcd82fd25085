"""The evaluation protocol's suites: ``dev`` for tuning, ``test`` for reporting, ``empty`` for
false alarms.

Every default of the detector and every sweep is tuned on ``dev`` only; ``test`` and ``empty`` are
for the numbers that are reported (bench/RESULTS.md).  All three render with physics
(:mod:`foveacl.sim.physics`).

``dev`` and ``test``: 24 encounters each, from disjoint seeds (1000.. and 2000..), drawn by the
same rules:

- geometries: head-on, crossing from either side, converging from above and below, head-on and
  crossing from above (the intruder against the clouds), in turn;
- skies: clear, cumulus, broken, stratocumulus, overcast, glare, in turn, with terrain below the
  horizon (every fourth clear one over haze instead);
- visibility 10, 15, 20, 30 or 40 km; intruder Cessna, glider or twin, dark or sunlit in turn,
  and every encounter from below dark (a dark aircraft against terrain) and every one from above
  under cloud sunlit (a light aircraft against bright cloud);
- start range 5-8 km, last frame at 450 m (so that time to collision can be scored from 1000 to
  500 m), closing speed 60-200 m/s and at least enough that the encounter lasts at most 1000
  frames at 20 fps;
- own-ship weaves of 0-3 degrees/s (period 12 s) in a third of them, a distant crossing aircraft
  in every fourth and birds in every fifth (not counted in the ground truth).

``empty``: 11 sequences of 950 frames (10,450 frames) with no intruder: heavy cumulus edges,
broken cloud, stratocumulus, overcast, glare and clear sky over terrain and the horizon, with
constant-rate turns (1-3 degrees/s) or weaves in most, distractors in some; seeds 3000...

Folder names say geometry, sky, visibility and intruder: ``headon-broken-v20-cessna-dark``, or
``empty-broken-v20-turn2`` for the empty suite.
"""

from __future__ import annotations

import numpy as np

from foveacl.sim.geometry import Encounter
from foveacl.sim.ownship import Turn
from foveacl.sim.physics import Physics
from foveacl.sim.scenario import Scenario

ENCOUNTERS = 24
GEOMETRY_CYCLE = ("headon", "crossing-left", "converging-below", "headon-above", "crossing-right",
                  "converging-above", "crossing-above")  # fmt: skip
SKY_CYCLE = ("clear", "cumulus", "broken", "stratocumulus", "overcast", "glare")
VISIBILITIES_KM = (10, 15, 20, 30, 40)
KINDS = ("cessna", "glider", "twin")
END_RANGE_M = 450.0
MAX_FRAMES, FPS = 1000, 20.0
SEEDS = {"dev": 1000, "test": 2000, "empty": 3000}
EMPTY_FRAMES = 950
EMPTY_SKIES = (
    ("cumulus", Turn(2.0)), ("broken", Turn(1.0)), ("cumulus", Turn(3.0, 20.0)),
    ("stratocumulus", Turn(2.0)), ("broken", Turn()), ("glare", Turn(1.5)),
    ("clear", Turn(3.0)), ("overcast", Turn(2.0, 15.0)), ("cumulus", Turn()),
    ("broken", Turn(2.5, 12.0)), ("glare", Turn(1.0, 20.0)),
)  # fmt: skip
"""The empty suite's skies and own-ship turns, all over terrain."""


def _closing_speed(rng: np.random.Generator, start: float) -> float:
    """60-200 m/s, and enough that the encounter lasts at most MAX_FRAMES frames."""
    fastest_needed = (start - END_RANGE_M) / ((MAX_FRAMES - 1) / FPS)
    return float(round(rng.uniform(max(60.0, fastest_needed), 200.0)))


def _encounter(index: int, seed: int, rng: np.random.Generator) -> Scenario:
    geometry = GEOMETRY_CYCLE[index % len(GEOMETRY_CYCLE)]
    sky = SKY_CYCLE[(index + index // len(SKY_CYCLE)) % len(SKY_CYCLE)]
    start = float(rng.choice([5000.0, 6000.0, 7000.0, 8000.0]))
    encounter = Encounter(geometry, start, _closing_speed(rng, start))
    lit = index % 2 == 1
    if geometry == "converging-below":
        lit = False  # a dark aircraft against terrain
    elif geometry.endswith("above") and sky != "clear":
        lit = True  # a light aircraft against bright cloud
    weave = index % 3 == 2
    rate = float(rng.choice([1.0, 2.0, 3.0])) if weave else 0.0
    if geometry.startswith("crossing"):
        rate = min(rate, 2.0)  # the weave keeps the intruder in view
    physics = Physics(
        visibility_m=1000.0 * VISIBILITIES_KM[(index * 2 + index // 5) % len(VISIBILITIES_KM)],
        intruder=KINDS[(index + index // 6) % len(KINDS)],
        lit=lit,
        turn=Turn(rate, 12.0) if rate else Turn(),
        distant_aircraft=index % 4 == 3,
        birds=2 if index % 5 == 4 else 0,
    )
    terrain = not (sky == "clear" and index % 4 == 0)
    return Scenario(encounter, sky, seed, fps=FPS, end_range=END_RANGE_M, terrain=terrain,
                    physics=physics)  # fmt: skip


def encounter_suite(name: str) -> list[Scenario]:
    """The 24 encounters of ``dev`` or ``test``."""
    first = SEEDS[name]
    rng = np.random.default_rng(first)
    offset = 0 if name == "dev" else 3  # the test suite pairs the factors differently
    return [_encounter(index + offset, first + index, rng) for index in range(ENCOUNTERS)]


def empty_suite() -> list[Scenario]:
    """The empty skies: no intruder, turns and clutter."""
    scenarios = []
    for index, (sky, turn) in enumerate(EMPTY_SKIES):
        physics = Physics(
            visibility_m=1000.0 * VISIBILITIES_KM[index % len(VISIBILITIES_KM)],
            intruder=None,
            turn=turn,
            distant_aircraft=index % 3 == 1,
            birds=3 if index % 4 == 2 else 0,
        )
        scenarios.append(
            Scenario(Encounter("headon", 5000.0), sky, SEEDS["empty"] + index, fps=FPS,
                     frames=EMPTY_FRAMES, terrain=True, physics=physics)
        )  # fmt: skip
    return scenarios


def folder_name(scenario: Scenario) -> str:
    """``GEOMETRY-SKY-vKM-KIND-LIT`` for an encounter, ``empty-SKY-vKM-turnRATE`` without one."""
    physics = scenario.physics
    visibility = f"v{physics.visibility_m / 1000:g}"
    if physics.intruder is None:
        turn = physics.turn
        motion = "straight" if not turn.rate_deg_s else f"turn{turn.rate_deg_s:g}"
        if turn.period_s is not None and turn.rate_deg_s:
            motion = f"weave{turn.rate_deg_s:g}"
        return f"empty-{scenario.sky}-{visibility}-{motion}-s{scenario.seed}"
    light = "lit" if physics.lit else "dark"
    terrain = "" if scenario.terrain else "-haze"
    return (f"{scenario.encounter.geometry}-{scenario.sky}{terrain}-{visibility}-"
            f"{physics.intruder}-{light}-s{scenario.seed}")  # fmt: skip


def frames_of(scenarios: list[Scenario]) -> int:
    """Total frames of a suite."""
    return sum(scenario.frame_count for scenario in scenarios)
