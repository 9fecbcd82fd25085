"""Rendering a scenario with physics (:class:`~foveacl.sim.physics.Physics`).

Per frame: the own aircraft's attitude (shake and turn, :mod:`~foveacl.sim.ownship`) gives every
pixel's world azimuth and elevation (:mod:`~foveacl.sim.viewing`); the sky's radiance is sampled
there (:mod:`~foveacl.sim.panorama`); every flyer in view (:mod:`~foveacl.sim.traffic`) is
ray-cast and blended in through the atmosphere, ``sky + coverage * t * (intrinsic - sky)`` with
Koschmieder's ``t`` for its range (:mod:`~foveacl.sim.atmosphere`); the sensor turns the radiance
into the recorded 8-bit frame (:mod:`~foveacl.sim.sensor`).

Output, for a folder DIR: ``DIR/img/000001.jpg`` (``.png`` without JPEG), ...; ``DIR/gt/gt.txt``
with ``frame,id,x,y,w,h,consider,class,visibility`` rows (the intruder ``1,1,1``, a distant
aircraft ``0,2,1``, birds ``0,3,1``); ``DIR/meta.json`` with the scenario (``visibility_m``,
``intruder``, ``sky``, ``terrain``, ``physics``) and per frame the intruder's range, azimuth,
elevation, angular size, time to collision (null without an intruder), the attitude (the INS
record: yaw includes the turn), the yaw rate of the turn, the exposure gain and ``visible``.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from foveacl.sim.aircraft import coverage
from foveacl.sim.atmosphere import transmission
from foveacl.sim.camera import Camera, rotation
from foveacl.sim.ownship import attitudes
from foveacl.sim.panorama import HORIZON_DN, PhysicalSky
from foveacl.sim.scenario import Scenario
from foveacl.sim.sensor import Exposure
from foveacl.sim.traffic import Flyer, birds, distant_aircraft, intruder
from foveacl.sim.viewing import PixelAngles

COVERED = 0.05
"""Coverage from which a pixel counts in a ground-truth box (as for the plain renderer); a flyer
too small for that anywhere (the intruder beyond some 4 km) is boxed by the pixels of at least
half its largest coverage, so that it has a box in every frame where it is in view."""
SHAKE_MARGIN_DEG = 0.5


def _flyers(scenario: Scenario, rng: np.random.Generator, duration: float) -> list[Flyer]:
    physics, encounter = scenario.physics, scenario.encounter
    half_width = scenario.camera.half_angles[0]
    flyers = []
    if physics.intruder is not None:
        flyers.append(
            intruder(physics.intruder, physics.lit, encounter.position(0.0),
                     -encounter.bearing * encounter.closing_speed,
                     encounter.intruder_velocity(), rng)
        )  # fmt: skip
    if physics.distant_aircraft:
        flyers.append(distant_aircraft(rng, half_width, duration, encounter.own_speed))
    flyers.extend(birds(rng, physics.birds, half_width, duration))
    return flyers


def _draw(
    radiance: np.ndarray, flyer: Flyer, t: float, camera: Camera, attitude: np.ndarray,
    visibility: float,
) -> tuple[int, int, int, int] | None:  # fmt: skip
    """Blend ``flyer`` into ``radiance`` (in place); return its ground-truth box (None: not in
    view)."""
    position = flyer.position(t)
    distance = float(np.linalg.norm(position))
    if distance <= 1.0 or (attitude @ position)[0] <= 0:
        return None
    u, v = camera.project(position, attitude)
    reach = flyer.airframe.span / distance / math.radians(camera.deg_per_px) + 3
    x0, y0 = max(int(u - reach), 0), max(int(v - reach), 0)
    x1, y1 = min(int(u + reach) + 1, camera.width), min(int(v + reach) + 1, camera.height)
    if x1 <= x0 or y1 <= y0:
        return None
    axes, airframe = flyer.pose(t)
    unproject = functools.partial(camera.unproject, attitude=attitude)
    cover = coverage(position, axes, unproject, (x0, y0, x1, y1), airframe).astype(np.float32)
    patch = radiance[y0:y1, x0:x1]
    through = float(transmission(distance, visibility))
    patch += cover * np.float32(through) * (np.float32(flyer.intrinsic * HORIZON_DN) - patch)
    if cover.max() <= 0:  # smaller than the rays between: the pixel it is in, if in view
        inside = 0 <= u < camera.width and 0 <= v < camera.height
        return (int(u), int(v), 1, 1) if inside else None
    rows, cols = np.nonzero(cover >= min(COVERED, cover.max() / 2))
    return (x0 + int(cols.min()), y0 + int(rows.min()), int(cols.max() - cols.min()) + 1,
            int(rows.max() - rows.min()) + 1)  # fmt: skip


def _sky(scenario: Scenario, headings: np.ndarray, duration: float) -> PhysicalSky:
    """The sky's grid over every direction the camera sees during the sequence."""
    camera, physics = scenario.camera, scenario.physics
    half_width, half_height = camera.half_angles
    margin = SHAKE_MARGIN_DEG
    return PhysicalSky(
        scenario.sky, scenario.terrain,
        (float(headings.min()) - half_width - margin, float(headings.max()) + half_width + margin),
        (-half_height - margin, half_height + margin), duration, camera.deg_per_px,
        scenario.seed, physics.visibility_m, physics.altitude_m,
    )  # fmt: skip


def _keep_freed_memory() -> None:
    """Let glibc's malloc keep freed blocks of up to 32 MB instead of unmapping them: a frame's
    NumPy temporaries (5 MB each at 960 x 1280) would otherwise be mapped and page-faulted anew,
    which costs as much as the arithmetic.  Nothing happens where the C library is not glibc."""
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name)
        libc.mallopt(-3, 32 * 2**20)  # M_MMAP_THRESHOLD
        libc.mallopt(-1, 512 * 2**20)  # M_TRIM_THRESHOLD
    except (OSError, AttributeError, TypeError):
        pass


def render_physical(scenario: Scenario, out: Path) -> dict:
    """Render ``scenario`` (with ``physics``) into ``out``; return the metadata of meta.json."""
    _keep_freed_memory()
    camera, encounter, physics = scenario.camera, scenario.encounter, scenario.physics
    frames = scenario.frame_count
    duration = frames / scenario.fps
    rng = np.random.default_rng([scenario.seed, 11])
    attitude_record = attitudes(rng, frames, scenario.fps, physics.turn)
    times = np.arange(frames) / scenario.fps
    sky = _sky(scenario, attitude_record[:, 0], duration)
    flyers = _flyers(scenario, rng, duration)
    angles = PixelAngles(camera.width, camera.height, camera.unproject)
    exposure = Exposure(physics.sensor, (camera.height, camera.width), camera.focal,
                        scenario.fps, frames, scenario.seed)  # fmt: skip
    suffix = physics.sensor.suffix
    records, gt_rows = [], []
    for k, t in enumerate(times):
        attitude = rotation(*attitude_record[k])
        radiance = sky.paint(*angles.angles(attitude), float(t))
        visible = False
        for flyer in flyers:
            box = _draw(radiance, flyer, float(t), camera, attitude, physics.visibility_m)
            if box is not None:
                consider = 1 if flyer.counted else 0
                gt_rows.append(f"{k + 1},{flyer.identity},{box[0]},{box[1]},{box[2]},{box[3]},"
                               f"{consider},{flyer.klass},1")  # fmt: skip
                visible |= flyer.counted
        pixels = exposure.frame(radiance, k)
        (out / "img" / f"{k + 1:06d}{suffix}").write_bytes(exposure.encode(pixels))
        records.append(_record(scenario, k, float(t), attitude_record[k], visible,
                               float(exposure.gains[k])))  # fmt: skip
    (out / "gt" / "gt.txt").write_text("\n".join(gt_rows) + ("\n" if gt_rows else ""))
    meta = {
        "encounter": asdict(encounter),
        "sky": scenario.sky,
        "terrain": scenario.terrain,
        "visibility_m": physics.visibility_m,
        "intruder": physics.intruder_record,
        "seed": scenario.seed,
        "camera": asdict(camera),
        "fps": scenario.fps,
        "physics": asdict(physics),
        "frames": records,
    }
    (out / "meta.json").write_text(json.dumps(meta, indent=1))
    return meta


def _record(
    scenario: Scenario, k: int, t: float, attitude: np.ndarray, visible: bool, gain: float
) -> dict:
    """meta.json's entry for frame ``k`` (from 0)."""
    encounter, physics = scenario.encounter, scenario.physics
    record = {"frame": k + 1, "time": t, "range": None, "azimuth": None, "elevation": None,
              "angular_size": None, "time_to_collision": None}  # fmt: skip
    if physics.intruder is not None:
        position = encounter.position(t)
        distance = float(np.linalg.norm(position))
        span = physics.intruder_record["span"]
        record.update(
            range=distance,
            azimuth=math.degrees(math.atan2(position[1], position[0])),
            elevation=math.degrees(math.asin(position[2] / max(distance, 1e-9))),
            angular_size=math.degrees(2 * math.atan(span / 2 / max(distance, 1e-9))),
            time_to_collision=distance / encounter.closing_speed,
        )
    record.update(
        attitude={"yaw": attitude[0], "pitch": attitude[1], "roll": attitude[2]},
        yaw_rate=float(physics.turn.yaw_rate(np.array(t))),
        exposure=gain,
        visible=visible,
    )
    return record
