"""Optics and sensor: the radiance image to the 8-bit frame a camera records.

In order (each a parameter of :class:`Sensor`, defaults in brackets):

1. **PSF**: a Gaussian of standard deviation ``psf_sigma_px`` [0.7 px], the diffraction and
   defocus blur of a small machine-vision lens (the Airy core of f/4 at 550 nm alone has sigma
   0.42 lambda N = 0.9 um, a quarter of a 3.75 um pixel; with aberrations, defocus and the pixel's
   own aperture the system blur of such cameras is 0.5-1 px);
2. **vignetting**: the cos^4 law of the field angle (natural illumination falloff; about 55% at the
   corners of a 48 x 64 degree camera), ``vignetting`` [0.5] of it left after the camera's lens
   shading correction;
3. **auto-exposure drift**: the gain wanders slowly, an Ornstein-Uhlenbeck process of relative
   standard deviation ``exposure_drift`` [0.03] and time constant ``exposure_tau_s`` [10 s];
4. **shot and read noise**: the signal in electrons is ``DN * full_well_e / 255`` [full well
   10,000 e-]; its noise is Poisson (variance equal to the signal, drawn as a Gaussian, which
   Poisson is from some 20 electrons up) plus a Gaussian read noise of ``read_noise_e`` [10 e-],
   on a black level of ``black_level_dn`` [0]: the EMVA 1288 photon-transfer model (EMVA Standard
   1288, release 4.0), with a full well and read noise typical of small-pixel CMOS sensors
   (5-20 ke- and 2-20 e- in their data sheets);
5. **quantisation** to 8 bits, clipped at 0 and 255 (saturation);
6. **compression**: JPEG at ``jpeg_quality`` [90], as a recorder stores frames; None keeps the
   frame lossless (PNG).

The noise is drawn from OpenCV's generator seeded per frame, so the same seed gives the same bytes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from foveacl.errors import InputValueError

FULL_SCALE_DN = 255.0


@dataclass(frozen=True)
class Sensor:
    """The optics and sensor parameters (see the module's documentation for their sources)."""

    psf_sigma_px: float = 0.7
    vignetting: float = 0.5
    exposure_drift: float = 0.03
    exposure_tau_s: float = 10.0
    full_well_e: float = 10_000.0
    read_noise_e: float = 10.0
    black_level_dn: float = 0.0
    jpeg_quality: int | None = 90

    def __post_init__(self) -> None:
        if not (
            0 <= self.psf_sigma_px <= 5
            and 0 <= self.vignetting <= 1
            and 0 <= self.exposure_drift < 0.5
            and self.exposure_tau_s > 0
            and self.full_well_e > 0
            and self.read_noise_e >= 0
            and 0 <= self.black_level_dn < FULL_SCALE_DN
        ):
            raise InputValueError(
                "sensor: expected a PSF sigma of 0-5 px, vignetting 0-1, an exposure drift below "
                "0.5, a positive time constant and full well, and non-negative read noise and "
                "black level"
            )
        if self.jpeg_quality is not None and not 1 <= self.jpeg_quality <= 100:
            raise InputValueError(f"sensor: JPEG quality 1-100, got {self.jpeg_quality}")

    @property
    def electrons_per_dn(self) -> float:
        """Conversion gain: electrons per grey level."""
        return self.full_well_e / FULL_SCALE_DN

    @property
    def suffix(self) -> str:
        """The frames' file suffix."""
        return ".png" if self.jpeg_quality is None else ".jpg"


class Exposure:
    """One sequence's sensor: its vignetting, exposure gains and noise, frame by frame."""

    def __init__(
        self, sensor: Sensor, shape: tuple[int, int], focal_px: float, fps: float, frames: int,
        seed: int,
    ) -> None:  # fmt: skip
        self.sensor, self.seed = sensor, seed
        rows, cols = shape
        yy, xx = np.mgrid[:rows, :cols].astype(np.float32)
        off_axis = np.hypot(xx + 0.5 - cols / 2, yy + 0.5 - rows / 2)
        cos4 = (focal_px / np.hypot(focal_px, off_axis)) ** 4
        self.vignette = (1 - sensor.vignetting * (1 - cos4)).astype(np.float32)
        rng = np.random.default_rng([seed, 1288])
        decay = math.exp(-1.0 / (fps * sensor.exposure_tau_s))
        log_gain = np.zeros(frames)
        log_gain[0] = sensor.exposure_drift * rng.normal()
        for k in range(1, frames):
            log_gain[k] = (
                decay * log_gain[k - 1]
                + sensor.exposure_drift * math.sqrt(1 - decay**2) * rng.normal()
            )
        self.gains = np.exp(log_gain)
        self._noise = np.empty(shape, np.float32)

    def frame(self, radiance: np.ndarray, index: int) -> np.ndarray:
        """The 8-bit frame ``index`` (from 0) of a radiance image in grey levels (float32)."""
        sensor = self.sensor
        signal = radiance
        if sensor.psf_sigma_px > 0:
            signal = cv2.GaussianBlur(radiance, (0, 0), sensor.psf_sigma_px)
        signal = cv2.multiply(signal, self.vignette, scale=float(self.gains[index]))
        np.maximum(signal, 0, out=signal)
        gain = sensor.electrons_per_dn
        sigma = cv2.sqrt(signal * (1 / gain) + (sensor.read_noise_e / gain) ** 2)
        cv2.setRNGSeed((self.seed * 1_000_003 + index) % 2**31)
        cv2.randn(self._noise, 0.0, 1.0)
        recorded = signal + sigma * self._noise + sensor.black_level_dn
        return np.clip(np.rint(recorded), 0, FULL_SCALE_DN).astype(np.uint8)

    def encode(self, pixels: np.ndarray) -> bytes:
        """The frame's file: JPEG at the sensor's quality, or PNG."""
        if self.sensor.jpeg_quality is None:
            _ok, data = cv2.imencode(".png", pixels)
        else:
            _ok, data = cv2.imencode(".jpg", pixels, [cv2.IMWRITE_JPEG_QUALITY,
                                                      self.sensor.jpeg_quality])  # fmt: skip
        return data.tobytes()
