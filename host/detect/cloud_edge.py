"""The cloud-edge test (paper section 4.3): pixel statistics on a circle around each candidate.

A small singular object on flat sky, or inside a cloud, has a ring of nearly equal pixels around
it; a fragment of a cloud's edge has sky on one side of its ring and cloud on the other, so the
ring's standard deviation is high.  The kernel, ``kernels/dma/ring_probe.cl``, reads the circle
from the frame memory (see its header for why not from the fovea) and also returns the extremes of
the object's 3 x 3 core, from which the detector takes the object's contrast.
"""

from __future__ import annotations

import numpy as np
import pyopencl as cl

from foveacl.errors import InputValueError
from foveacl.frontend.frame_memory import DeviceFrame
from foveacl.runtime.launch import launch


def ring_probe(frame: DeviceFrame, probes: np.ndarray) -> np.ndarray:
    """Statistics of the circle of pixels around each probe.

    Parameters
    ----------
    frame : DeviceFrame
        The frame on the device (the preprocessor's).
    probes : numpy.ndarray, (P, 3)
        Per probe: centre x, centre y and radius, in frame pixels.

    Returns
    -------
    numpy.ndarray of float32, (P, 4)
        Per probe: mean and standard deviation of the RING_POINTS (32) pixels on the circle,
        minimum and maximum of the 3 x 3 pixels around the centre.

    Raises
    ------
    ValueError
        Probes of the wrong shape, values that are not finite, or a radius that is not positive.
    """
    probes = np.asarray(probes, np.float32)
    if probes.ndim != 2 or probes.shape[1] != 3:
        raise InputValueError(f"probes: expected shape (P, 3), got {probes.shape}")
    if not np.isfinite(probes).all():
        raise InputValueError("probes: expected finite values, got NaN or infinity")
    if (probes[:, 2] <= 0).any():
        raise InputValueError("probes: every radius must be positive")
    result = np.zeros((len(probes), 4), np.float32)
    if not len(probes):
        return result
    device = frame.device
    packed = np.zeros((len(probes), 4), np.float32)  # float4 per probe, the last lane unused
    packed[:, :3] = probes
    mf = cl.mem_flags
    probe_buffer = cl.Buffer(device.context, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=packed)
    out = cl.Buffer(device.context, mf.WRITE_ONLY, result.nbytes)
    launch(
        device,
        ("dma/ring_probe.cl", "dma_ring_probe"),
        len(probes),
        frame.buffer,
        probe_buffer,
        out,
        frame.width,
        frame.height,
        frame.pitch,
    )
    cl.enqueue_copy(device.queue, result, out)
    return result
