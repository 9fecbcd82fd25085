"""Fractal (power-law) random fields on a periodic grid, synthesised by FFT.

A field's power spectral density, averaged over rings of equal wavenumber ``k``, falls as
``k ** -exponent`` (below its outer scale).  For a Gaussian field with that spectrum the Hurst
exponent is ``H = (exponent - 2) / 2`` and its level sets (a thresholded field: a cloud's outline)
have the fractal dimension ``D = 2 - H``; the default exponent 3.3 gives ``D = 1.35``, the perimeter
dimension Lovejoy measured for clouds and rain areas over five decades of size (S. Lovejoy, "Area-
perimeter relation for rain and cloud areas", Science 216, 1982).  The grid is periodic, so a
drifting cloud is a shift of the sampling coordinates and a field wraps without a seam.
"""

from __future__ import annotations

import numpy as np

from foveacl.errors import InputValueError

CLOUD_SPECTRAL_EXPONENT = 3.3
"""Default ``exponent``: cloud perimeters of dimension 1.35 (Lovejoy 1982)."""


def power_law_field(
    rng: np.random.Generator,
    shape: tuple[int, int],
    exponent: float = CLOUD_SPECTRAL_EXPONENT,
    stretch: float = 1.0,
    outer_scale: float | None = None,
    gradient_scale: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """A zero-mean, unit-variance power-law field and its derivative along the rows' axis.

    Parameters
    ----------
    rng : numpy.random.Generator
        The source of the random phases and amplitudes.
    shape : tuple of int
        (rows, columns) of the periodic grid.
    exponent : float
        Slope of the ring-averaged power spectral density, ``k ** -exponent``.
    stretch : float
        Features are ``stretch`` times longer along the columns' axis (azimuth) than along the
        rows' (elevation): 1 for cumulus, 2-4 for stratiform layers.
    outer_scale : float or None
        The largest scale, in grid cells: above it the spectrum flattens (the von Karman form
        ``(k^2 + k0^2) ** (-exponent / 2)``, ``k0 = 1 / outer_scale``), so that clouds come in
        cells of about that size instead of one blob the size of the grid; None: the grid's size.
    gradient_scale : float
        The derivative is that of the field smoothed by a Gaussian of this standard deviation
        (grid cells): a cloud's shading follows its large-scale shape, not every wisp.

    Returns
    -------
    field, derivative : numpy.ndarray
        float32 arrays of ``shape``; ``derivative`` is the smoothed field's derivative along
        axis 0 (towards higher rows), scaled to unit variance.
    """
    rows, cols = shape
    if rows < 2 or cols < 2 or exponent <= 0 or stretch <= 0:
        raise InputValueError(
            f"fractal field: expected a grid of at least 2 x 2, a positive exponent and stretch, "
            f"got {shape}, {exponent}, {stretch}"
        )
    ky = np.fft.fftfreq(rows)[:, None]
    kx = np.fft.rfftfreq(cols)[None, :] * stretch
    k0 = 0.0 if outer_scale is None else 1.0 / outer_scale
    k = np.hypot(np.hypot(kx, ky), k0)
    k[0, 0] = np.inf  # no mean
    amplitude = k ** (-exponent / 2)
    spectrum = amplitude * (rng.standard_normal(k.shape) + 1j * rng.standard_normal(k.shape))
    field = np.fft.irfft2(spectrum, s=shape)
    smoothing = np.exp(-2 * (np.pi * gradient_scale) ** 2 * (kx**2 / stretch**2 + ky**2))
    derivative = np.fft.irfft2(spectrum * smoothing * (2j * np.pi * ky), s=shape)
    field = (field - field.mean()) / field.std()
    derivative /= derivative.std()
    return field.astype(np.float32), derivative.astype(np.float32)


def ring_spectrum(field: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The ring-averaged power spectral density of a square periodic field.

    Returns
    -------
    wavenumbers, power : numpy.ndarray
        Integer wavenumbers 1 .. n/2 (cycles per grid) and the mean ``|FFT|^2`` on each ring.
    """
    n = field.shape[0]
    power = np.abs(np.fft.fft2(field - field.mean())) ** 2
    ky, kx = np.meshgrid(np.fft.fftfreq(n) * n, np.fft.fftfreq(field.shape[1]) * field.shape[1],
                         indexing="ij")  # fmt: skip
    ring = np.rint(np.hypot(kx, ky)).astype(int)
    wavenumbers = np.arange(1, n // 2)
    sums = np.bincount(ring.ravel(), power.ravel())
    counts = np.bincount(ring.ravel())
    return wavenumbers, sums[wavenumbers] / counts[wavenumbers]
