"""Cloud layers: thresholded fractal fields that drift, evolve and are lit from above.

Each :class:`CloudLayer` is a pair of independent power-law fields ``A`` and ``B``
(:func:`~foveacl.sim.fractal.power_law_field`, spectral exponent 3.3: cloud perimeters of fractal
dimension 1.35, Lovejoy 1982) on a grid periodic in azimuth, in azimuth-elevation angles.  At time
``t`` the layer's field is ``cos(phi) A + sin(phi) B`` with ``phi = pi/2 * t / evolution_s``: a
cross-fade that keeps the field's statistics (so its cover) while the clouds grow, merge and
dissolve; ``A`` becomes ``B`` in ``evolution_s``.  The layer drifts in azimuth at ``drift_deg_s``
(a wind of 10 m/s across the line of sight at 5 km is 0.11 degrees/s), a shift of the sampling
coordinates on the periodic grid.

The cloud's opacity is the field above a threshold, ramped over ``softness`` (in the field's
standard deviations): hard-edged cumulus (0.05) or soft stratocumulus (0.3-0.5).  The threshold
is the field's quantile for ``cover`` inside the layer's elevation band and rises outside it; a
fractal field thresholded has ragged edges, wisps (islands) and small holes along its edges, at
every scale.  A cloud is brighter where its field falls with elevation (its lit top) and darker
where it rises (its shaded base), and darker with thickness (the field far above the threshold):
``top`` and ``base`` are radiances relative to the clear sky at the horizon (sunlit cumulus tops
are 1.2-1.5 times the horizon sky, bases 0.6-0.9 times).

:data:`SKY_LAYERS` gives the physical skies' layers: ``clear`` (none), ``cumulus`` (scattered, 30%),
``broken`` (cumulus 55% under a soft stratocumulus layer), ``stratocumulus`` (60%, soft,
elongated), ``overcast`` (a deck of 97%) and ``glare`` (scattered cumulus, 12%, with the sun in
view).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from statistics import NormalDist

import cv2
import numpy as np

from foveacl.sim.fractal import CLOUD_SPECTRAL_EXPONENT, power_law_field

GRADIENT_GAIN = (
    0.7  # the field's vertical gradient (in standard deviations) at which shading saturates
)
CORE_DEPTH = 1.5  # field units above the threshold at which a cloud is thick
SHADING_SCALE = 8.0  # shading follows the field smoothed over an eighth of the cloud cells' size


@dataclass(frozen=True)
class CloudLayer:
    """One layer of cloud (see the module's documentation).

    Attributes
    ----------
    cover : float
        Fraction of the layer's band that is cloud.
    softness : float
        Edge ramp, in the field's standard deviations: 0.05 hard cumulus, 0.3-0.5 stratocumulus.
    cell_deg : float
        The field's outer scale, degrees: the size of the largest clouds.
    bottom_deg, top_deg : float
        The layer's elevation band, degrees.
    stretch : float
        Clouds this much longer in azimuth than in elevation.
    top, base, thick : float
        Radiance of lit tops and of shaded bases, and the darkening of thick cores, relative to
        the horizon sky.
    drift_deg_s : float
        Drift in azimuth, degrees/s.
    evolution_s : float
        Time for the field to become an independent one, s.
    exponent : float
        Spectral exponent of the field.
    """

    cover: float
    softness: float
    cell_deg: float
    bottom_deg: float = 0.3
    top_deg: float = 30.0
    stretch: float = 1.0
    top: float = 1.3
    base: float = 0.8
    thick: float = 0.15
    drift_deg_s: float = 0.1
    evolution_s: float = 300.0
    exponent: float = CLOUD_SPECTRAL_EXPONENT

    def threshold(self, elevation_deg: np.ndarray) -> np.ndarray:
        """The field's threshold per elevation: the cover's quantile in the band, rising outside
        it over a tenth of the band's height."""
        inside = NormalDist().inv_cdf(1 - min(max(self.cover, 1e-4), 1 - 1e-4))
        feather = max((self.top_deg - self.bottom_deg) / 10, 0.2)
        below = np.clip((self.bottom_deg - elevation_deg) / feather, 0, None)
        above = np.clip((elevation_deg - self.top_deg) / feather, 0, None)
        return inside + 4.0 * np.maximum(below, above) ** 2


CUMULUS = CloudLayer(cover=0.3, softness=0.05, cell_deg=7.0, top_deg=24.0)
SKY_LAYERS: dict[str, tuple[CloudLayer, ...]] = {
    "clear": (),
    "cumulus": (CUMULUS,),
    "broken": (
        CloudLayer(
            cover=0.3,
            softness=0.4,
            cell_deg=14.0,
            bottom_deg=6.0,
            top_deg=45.0,
            stretch=3.0,
            top=1.1,
            base=0.85,
            drift_deg_s=0.05,
        ),
        CloudLayer(cover=0.55, softness=0.05, cell_deg=9.0, top_deg=30.0),
    ),
    "stratocumulus": (
        CloudLayer(
            cover=0.6,
            softness=0.35,
            cell_deg=12.0,
            bottom_deg=0.5,
            top_deg=45.0,
            stretch=2.5,
            top=1.12,
            base=0.78,
            thick=0.2,
            drift_deg_s=0.06,
        ),
    ),
    "overcast": (
        CloudLayer(
            cover=0.97,
            softness=0.8,
            cell_deg=20.0,
            bottom_deg=0.2,
            top_deg=90.0,
            stretch=3.0,
            top=0.92,
            base=0.8,
            thick=0.12,
            drift_deg_s=0.04,
        ),
    ),
    "glare": (CloudLayer(cover=0.12, softness=0.05, cell_deg=6.0, top_deg=20.0),),
}
"""Cloud layers of each physical sky, drawn far to near."""


class LayerTexture:
    """A layer's two fields and their vertical gradients, on the sky's grid, sampled per frame.

    The grid has ``shape`` (rows of elevation, columns of azimuth) at ``texel_deg``; it is
    periodic in azimuth.
    """

    def __init__(
        self, layer: CloudLayer, shape: tuple[int, int], texel_deg: float, rng: np.random.Generator
    ) -> None:
        self.layer = layer
        cells = layer.cell_deg / texel_deg
        first, first_gradient, second, second_gradient = (
            part
            for _ in range(2)
            for part in power_law_field(
                rng, shape, layer.exponent, layer.stretch, cells, cells / SHADING_SCALE
            )
        )
        scale = 1.0 / layer.softness
        # channels: A and B in units of the edge ramp, their gradients (rows: elevation up)
        self.texture = cv2.merge([first * scale, second * scale, first_gradient, second_gradient])
        self.drift_texels_s = layer.drift_deg_s / texel_deg

    def composite(
        self, sky: np.ndarray, columns: np.ndarray, rows: np.ndarray, threshold: np.ndarray,
        t: float, horizon: float,
    ) -> None:  # fmt: skip
        """Paint the layer over ``sky`` (in place) at time ``t``.

        ``columns``, ``rows`` are the pixels' grid coordinates, ``threshold`` the layer's threshold
        per pixel in units of the edge ramp, ``horizon`` the horizon sky's radiance.
        """
        layer = self.layer
        shifted = columns + np.float32(self.drift_texels_s * t)
        sampled = cv2.remap(self.texture, shifted, rows, cv2.INTER_LINEAR,
                            borderMode=cv2.BORDER_WRAP)  # fmt: skip
        phi = 0.5 * math.pi * t / layer.evolution_s
        c, s = math.cos(phi), math.sin(phi)
        first, second, first_gradient, second_gradient = cv2.split(sampled)
        field = cv2.addWeighted(first, c, second, s, 0.0)
        field -= threshold  # opacity before the ramp's clipping
        gradient = cv2.addWeighted(first_gradient, c * GRADIENT_GAIN, second_gradient,
                                   s * GRADIENT_GAIN, 0.0)  # fmt: skip
        core = np.clip(field * np.float32(layer.softness / CORE_DEPTH), 0, 1, out=first)
        np.clip(field, 0, 1, out=field)
        np.clip(gradient, -1, 1, out=gradient)
        mid, half = (layer.top + layer.base) / 2, (layer.top - layer.base) / 2
        radiance = cv2.addWeighted(gradient, -horizon * half, core, -horizon * layer.thick,
                                   horizon * mid)  # fmt: skip
        radiance -= sky
        radiance *= field
        sky += radiance
