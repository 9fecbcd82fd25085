"""The motion probe: how the background around each point moved, from one of the frame memory's
earlier frames to this one (``kernels/dma/motion_probe.cl``, whose header gives the rule).

A fragment of a cloud moves with its cloud; an aircraft on a collision course holds its bearing
and moves against a drifting cloud behind it; the camera's rotation moves both alike.  The
tracker compares a track's own motion with its background's, and the camera's own motion is the
median of probes spread over the frame (:mod:`foveacl.frontend.ego_motion`).
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from foveacl.errors import InputValueError
from foveacl.frontend.frame_memory import DeviceFrame
from foveacl.runtime.launch import launch


def motion_probe(
    now: DeviceFrame, before: DeviceFrame, probes: np.ndarray, prior: tuple[int, int] = (0, 0)
) -> np.ndarray:
    """The background's displacement around each probe from ``before`` to ``now``.

    Parameters
    ----------
    now, before : DeviceFrame
        Two frames of one size on one device.
    probes : numpy.ndarray, (P, 3)
        Per probe: centre x, centre y and the radius of the object to leave out, frame pixels.
    prior : (int, int)
        The displacement expected, pixels (the camera's motion): the search is about it.

    Returns
    -------
    numpy.ndarray of float32, (P, 4)
        Per probe: the displacement (dx, dy) in pixels, the best match's mean absolute
        difference and the mean over every shift (their gap says how well the motion is defined).

    Raises
    ------
    InputValueError
        Frames of different sizes, probes of the wrong shape, or values that are not finite.
    """
    probes = np.asarray(probes, np.float32)
    if probes.ndim != 2 or probes.shape[1] != 3:
        raise InputValueError(f"probes: expected shape (P, 3), got {probes.shape}")
    if not np.isfinite(probes).all():
        raise InputValueError("probes: expected finite values, got NaN or infinity")
    if (now.width, now.height) != (before.width, before.height):
        raise InputValueError(
            f"before: a {before.width}x{before.height} frame, now is {now.width}x{now.height}"
        )
    result = np.zeros((len(probes), 4), np.float32)
    if not len(probes):
        return result
    device = now.device
    packed = np.zeros((len(probes), 4), np.float32)  # float4 per probe, the last lane unused
    packed[:, :3] = probes
    mf = cl.mem_flags
    probe_buffer = cl.Buffer(device.context, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=packed)
    out = cl.Buffer(device.context, mf.WRITE_ONLY, result.nbytes)
    launch(
        device, ("dma/motion_probe.cl", "dma_motion_probe"), len(probes), now.buffer,
        before.buffer, probe_buffer, out, now.width, now.height, now.pitch, int(prior[0]),
        int(prior[1]),
    )  # fmt: skip
    cl.enqueue_copy(device.queue, result, out)
    return result
