"""Rendering an encounter to frames, MOTChallenge ground truth and per-frame metadata.

This is the plain renderer; a scenario with ``physics`` goes to :mod:`foveacl.sim.physical`
instead (same folder layout, JPEG frames, the physical effects and more metadata).

The camera is a pinhole, ``width`` x ``height`` pixels at ``deg_per_px`` at the centre (default: one
of the paper's 1.2 MP cameras, portrait, 960 x 1280 at 0.05 degrees), looking forward.  It shakes
with the airframe: yaw, pitch and roll each follow an Ornstein-Uhlenbeck process (time constant
0.5 s, 0.03 degrees standard deviation), written to ``meta.json`` as the INS record.  The sensor
adds Gaussian noise (2 grey levels), cos^4 vignetting (about 10% at the corners) and, optionally,
JPEG compression.

Output, for a folder DIR:

- ``DIR/img/000001.png``, ... : 8-bit grey frames;
- ``DIR/gt/gt.txt``: ``frame,id,x,y,w,h,1,1,1`` per frame where the intruder is in view (frames
  counted from 1; the box of the pixels it covers by at least :data:`COVERED`);
- ``DIR/meta.json``: the encounter, the camera, and per frame the range (m), azimuth and
  elevation (degrees), angular size (the span's angle, degrees), time to collision (s) and attitude.

The same seed gives the same files.  A render is written into a staged folder beside ``DIR``
(:class:`foveacl.io.outputs.Outputs`) that takes the place of ``DIR`` once whole: ``DIR`` is new,
empty or an earlier render (it holds ``meta.json``), and an error or a stop leaves it as it was,
with no frames of two renders mixed.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import asdict
from pathlib import Path

import cv2
import numpy as np

from foveacl.errors import InputValueError
from foveacl.io.outputs import Outputs
from foveacl.sim.aircraft import SPAN, airframe_axes, coverage
from foveacl.sim.camera import Camera, rotation
from foveacl.sim.ownship import shake
from foveacl.sim.physical import render_physical
from foveacl.sim.scenario import Scenario
from foveacl.sim.sky import SUN, Sky

__all__ = ["COVERED", "Camera", "Scenario", "render", "rotation"]

COVERED = 0.05
"""Coverage from which a pixel counts in the ground-truth box: the airframe's visible extent, so
that a head-on intruder's thin wing counts (11 m at 2000 m: about 6 pixels across)."""
META = "meta.json"
"""The file that marks a folder as a render (its metadata, written last)."""


def render(scenario: Scenario, out: str | Path) -> dict:
    """Render ``scenario`` into the folder ``out``; return the metadata written to meta.json.

    ``out`` (its parents made where missing) is replaced whole once the render is done; until
    then it stays as it was (the module's text).

    Raises
    ------
    ValueError
        An encounter that ends before it starts, a frame rate or frame count that is not
        positive, or ``out`` a file or a folder of other files than a render's.
    """
    if scenario.fps <= 0 or scenario.frame_count < 1:
        raise InputValueError("scenario: the frame rate and the frame count must be positive")
    out = Path(out)
    out.absolute().parent.mkdir(parents=True, exist_ok=True)
    with Outputs() as outputs:
        staged = outputs.folder("out", out, marker=META)
        meta = _render_into(scenario, staged.temporary)
        outputs.commit()
    return meta


def _render_into(scenario: Scenario, out: Path) -> dict:
    """Render ``scenario`` into the (staged) folder ``out``."""
    (out / "img").mkdir(parents=True, exist_ok=True)
    (out / "gt").mkdir(parents=True, exist_ok=True)
    if scenario.physics is not None:
        return render_physical(scenario, out)
    camera, encounter = scenario.camera, scenario.encounter
    rng = np.random.default_rng(scenario.seed)
    half_w = camera.width * camera.deg_per_px / 2
    half_h = camera.height * camera.deg_per_px / 2
    sky = Sky(scenario.sky, (-half_w, half_w), (-half_h, half_h), scenario.seed, scenario.terrain)
    attitudes = shake(rng, scenario.frame_count, scenario.fps)
    yy, xx = np.mgrid[: camera.height, : camera.width]
    radius = np.hypot(xx - camera.width / 2, yy - camera.height / 2) / np.hypot(
        camera.width / 2, camera.height / 2
    )
    vignette = np.cos(np.arctan(0.6 * radius)) ** 4
    axes = airframe_axes(encounter.intruder_velocity())
    lit = float(np.clip(SUN @ -encounter.bearing, 0, 1))  # the sun on the side we see
    contrast = 0.45 + 0.9 * lit  # below 1: a dark silhouette; above: a bright one
    frames, gt_rows = [], []
    for k in range(scenario.frame_count):
        t = k / scenario.fps
        attitude = rotation(*attitudes[k])
        image = sky.paint(camera.rays(attitude), t)
        position = encounter.position(t)
        distance = float(np.linalg.norm(position))
        box = None
        if distance > 1.0 and (attitude @ position)[0] > 0:
            u, v = camera.project(position, attitude)
            reach = SPAN / distance / math.radians(camera.deg_per_px) + 3
            x0, y0 = max(int(u - reach), 0), max(int(v - reach), 0)
            x1 = min(int(u + reach) + 1, camera.width)
            y1 = min(int(v + reach) + 1, camera.height)
            if x1 > x0 and y1 > y0:  # some of the intruder is in view
                unproject = functools.partial(camera.unproject, attitude=attitude)
                cover = coverage(position, axes, unproject, (x0, y0, x1, y1))
                patch = image[y0:y1, x0:x1]
                shaded = np.minimum(patch * contrast, 255.0)
                image[y0:y1, x0:x1] = patch * (1 - cover) + shaded * cover
                rows, cols = np.nonzero(cover >= COVERED)
                if len(rows):
                    box = (
                        x0 + int(cols.min()),
                        y0 + int(rows.min()),
                        int(cols.max() - cols.min()) + 1,
                        int(rows.max() - rows.min()) + 1,
                    )
        image = image * vignette + rng.normal(0, 2.0, image.shape)
        pixels = np.clip(np.rint(image), 0, 255).astype(np.uint8)
        if scenario.jpeg_quality is not None:
            quality = [cv2.IMWRITE_JPEG_QUALITY, scenario.jpeg_quality]
            _ok, encoded = cv2.imencode(".jpg", pixels, quality)
            pixels = cv2.imdecode(encoded, cv2.IMREAD_GRAYSCALE)
        cv2.imwrite(str(out / "img" / f"{k + 1:06d}.png"), pixels)
        if box is not None:
            gt_rows.append(f"{k + 1},1,{box[0]},{box[1]},{box[2]},{box[3]},1,1,1")
        azimuth = math.degrees(math.atan2(position[1], position[0]))
        elevation = math.degrees(math.asin(position[2] / max(distance, 1e-9)))
        frames.append(
            {
                "frame": k + 1,
                "time": t,
                "range": distance,
                "azimuth": azimuth,
                "elevation": elevation,
                "angular_size": math.degrees(2 * math.atan(SPAN / 2 / max(distance, 1e-9))),
                "time_to_collision": distance / encounter.closing_speed,
                "attitude": {
                    "yaw": attitudes[k][0],
                    "pitch": attitudes[k][1],
                    "roll": attitudes[k][2],
                },
                "visible": box is not None,
            }
        )
    (out / "gt" / "gt.txt").write_text("\n".join(gt_rows) + ("\n" if gt_rows else ""))
    meta = {
        "encounter": asdict(encounter),
        "sky": scenario.sky,
        "seed": scenario.seed,
        "camera": asdict(camera),
        "fps": scenario.fps,
        "frames": frames,
    }
    (out / META).write_text(json.dumps(meta, indent=1))
    return meta
