"""Structured test foveas: the patterns that break border, word and beat handling."""

from __future__ import annotations

import numpy as np

from foveacl.runtime.checks import FOVEA


def structured_binary() -> np.ndarray:
    """Binary foveas that exercise every border, corner and 32/64-bit word boundary.

    All-white, all-black, a checkerboard, horizontal, vertical and diagonal lines, filled blobs,
    and single white pixels at each corner, along each border, on each side of every word boundary
    (columns 31/32, 63/64, 95/96) and on each side of every 4-row beat boundary.
    """
    foveas = [np.ones((FOVEA, FOVEA), bool), np.zeros((FOVEA, FOVEA), bool)]
    yy, xx = np.mgrid[:FOVEA, :FOVEA]
    foveas.append((yy + xx) % 2 == 0)
    foveas.append(yy % 5 == 0)
    foveas.append(xx % 7 == 3)
    foveas.append((yy - xx) % 9 == 0)
    foveas.append(((yy - 40) ** 2 + (xx - 70) ** 2 < 300) | ((yy - 100) ** 2 + (xx - 20) ** 2 < 90))
    edge_positions = [0, 1, 3, 4, 31, 32, 63, 64, 95, 96, 126, 127]
    for y in edge_positions:
        for x in (0, 31, 32, 63, 64, 127):
            single = np.zeros((FOVEA, FOVEA), bool)
            single[y, x] = True
            foveas.append(single)
    holes = np.ones((FOVEA, FOVEA), bool)
    holes[[0, 0, 127, 127, 64, 5], [0, 127, 0, 127, 63, 96]] = False
    foveas.append(holes)
    return np.stack(foveas)


def structured_gray() -> np.ndarray:
    """Gray foveas: flat, ramps, a checkerboard, steps at word-sized columns, corner spikes."""
    yy, xx = np.mgrid[:FOVEA, :FOVEA].astype(np.float32)
    spikes = np.zeros((FOVEA, FOVEA), np.float32)
    spikes[[0, 0, 127, 127, 64], [0, 127, 0, 127, 15]] = 255.0
    return np.stack(
        [
            np.full((FOVEA, FOVEA), 77.0, np.float32),
            xx * 2.0,
            yy * 2.0 - 100.0,
            ((yy + xx) % 2) * 255.0,
            np.where(xx >= 16, 200.0, 10.0).astype(np.float32),
            np.where((xx % 16 == 15) | (yy % 16 == 0), 255.0, 0.0).astype(np.float32),
            spikes,
        ]
    ).astype(np.float32)
