"""A track's looming: the growth of its contrast that tells an approaching aircraft from clutter.

An aircraft on a collision course holds its bearing, and so does a cloud's fragment: against the
sky's distant clouds both stand still once the camera's own motion is taken out.  What tells them
apart is the approach.  An object smaller than a pixel, or than the optics' blur, shows a contrast
proportional to the solid angle it covers, ``A / R^2``, times the atmosphere's transmission
``exp(-3.912 R / V)`` (Koschmieder); at a closing speed ``v`` its logarithm grows at

    d ln|c| / dt = 2 v / R + 3.912 v / V = 2 / tau + 3.912 v / V,

with ``tau = R / v`` the time to collision: about 0.07 a second at 3 km and 100 m/s, 0.1 at 2 km.
A fragment's contrast wanders with its cloud's evolution and does not grow for long.

:class:`Looming` keeps the times and ``ln|contrast|`` of a track's detections and fits a line
to those of the last ``window_s`` seconds; it also keeps the sums of a line through every one of
them since the track began (:meth:`Looming.lifelong_slope`).  A fragment that lives for half a
minute and wanders can show a few seconds of steep growth, but over its life it hardly grows;
an aircraft's growth only steepens as it comes closer, so over its track's life it grew at least
half as fast as it does now when it was first seen at no more than about twice its range.

The window's slope has a standard error from the residuals,
with the number of points reduced for their correlation from frame to frame (a fragment's contrast
drifts slowly, which would otherwise read as many independent measurements):
``n_eff = n (1 - r1) / (1 + r1)``, ``r1`` the residuals' lag-one autocorrelation (at least 0).

The growth's bend, :meth:`Looming.curvature`: at a constant closing speed the approach never
slows, ``d^2 ln|c| / dt^2 = 2 / tau^2`` (the atmosphere's part is linear in time), which is half
the square of the point target's ``2 / tau``: a looming track's ``ln|c|`` bends up by
``slope^2 / 2`` (slightly less, for the atmosphere's share of the slope).  A fragment's contrast
that rises as its cloud forms or as a gap opens beside it rises and levels off: it bends down.
The parabola through the window's points gives the bend and its standard error, inflated for the
residuals' correlation as the slope's is.
The contrast's scatter, :meth:`Looming.scatter`: an unresolved aircraft's contrast in one frame is
its looming curve plus the sensor's noise on its core and on its ring's mean, about one ring
deviation (the detector's noise scale about the object, where it reports one); a fragment's
contrast follows its shape and the cloud's texture behind it as they evolve, frame by frame, by
more.  The scatter is the standard deviation of ``|contrast|`` from frame to frame, from its second
differences (their RMS over sqrt 6 is the noise's standard deviation for independent noise, and is
blind to a smooth trend such as the looming curve itself), in units of the window's median ring
deviation (at least :data:`DEVIATION_FLOOR`).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from foveacl.track.line_sums import LineSums


@dataclass(frozen=True)
class Growth:
    """The fitted growth of ``ln|contrast|``: slope (1/s), its standard error and the points."""

    slope: float
    sigma: float
    points: int

    @property
    def z(self) -> float:
        """The slope in standard errors (0 when it is not defined)."""
        return self.slope / self.sigma if self.sigma > 0 and math.isfinite(self.sigma) else 0.0


@dataclass(frozen=True)
class Curvature:
    """The bend of ``ln|contrast|`` in a window: the parabola's second derivative (1/s^2) and
    its standard error (infinite where the window has too few points to tell)."""

    value: float
    sigma: float

    def below_looming(self, slope: float, sigmas: float) -> bool:
        """Whether the growth bends down against an approach: the bend more than ``sigmas``
        standard errors below a looming point target's, ``slope^2 / 2`` at a growth ``slope``
        (1/s, taken as 0 where it is negative).  Never where the bend is unknown (an infinite
        standard error) or ``sigmas`` is infinite (the test off)."""
        if math.isinf(sigmas) or not math.isfinite(self.sigma):
            return False
        return self.value < max(slope, 0.0) ** 2 / 2 - sigmas * self.sigma


DEVIATION_FLOOR = 0.5
"""Gray levels: the least ring deviation the scatter is measured in (an 8-bit ring on a flat sky
after compression can read almost 0)."""

CURVATURE_MIN_POINTS = 5
"""Fewest points of a window whose parabola has a bend with a standard error (two degrees of
freedom left)."""


def _correlation_inflation(residuals: np.ndarray) -> float:
    """The variance's inflation for residuals correlated from frame to frame, ``(1 + r1) / (1 -
    r1)`` with ``r1`` their lag-one autocorrelation, clipped to [0, 0.95]."""
    lag = float((residuals[1:] * residuals[:-1]).sum() / max((residuals**2).sum(), 1e-12))
    return (1 + max(lag, 0.0)) / (1 - min(max(lag, 0.0), 0.95))


@dataclass
class Looming:
    """The contrasts of a track's detections over the last ``window_s`` seconds."""

    window_s: float
    samples: deque[tuple[float, float]] = field(default_factory=deque)
    lifelong: LineSums = field(default_factory=lambda: LineSums(1))
    """Every ``(t, ln|contrast|)`` of the track's life, t from its first detection."""
    first_time: float | None = None
    deviations: deque[float] = field(default_factory=deque)
    """The window's ring deviations, one per sample (NaN where the detector reported none)."""

    def add(self, time: float, contrast: float, ring_deviation: float | None = None) -> None:
        """One detection's ``contrast`` (gray levels, either sign, not 0) at ``time`` (s), with
        its ring deviation where the detector measures one."""
        value = math.log(max(abs(contrast), 1e-6))
        self.samples.append((time, value))
        self.deviations.append(math.nan if ring_deviation is None else float(ring_deviation))
        while self.samples and self.samples[0][0] <= time - self.window_s:
            self.samples.popleft()
            self.deviations.popleft()
        if self.first_time is None:
            self.first_time = time
        self.lifelong.add(time - self.first_time, (value,))

    def lifelong_slope(self) -> float:
        """The slope (1/s) of the line through every ``ln|contrast|`` since the first detection;
        0 with fewer than 2 points or no spread in time."""
        line = self.lifelong
        n = line.count
        if n < 2 or n * line.spread() <= 1e-12:
            return 0.0
        return line.slope()[0]

    def growth(self) -> Growth:
        """The line through the window's ``(time, ln|contrast|)``; an infinite standard error
        with fewer than 4 points or no spread in time."""
        if len(self.samples) < 4:
            return Growth(0.0, math.inf, len(self.samples))
        times, values = np.asarray(self.samples).T
        centred = times - times.mean()
        spread = float((centred**2).sum())
        if spread <= 0:
            return Growth(0.0, math.inf, len(times))
        slope = float((centred * (values - values.mean())).sum() / spread)
        residuals = values - values.mean() - slope * centred
        variance = float((residuals**2).sum()) / (len(times) - 2)
        inflation = _correlation_inflation(residuals)
        return Growth(slope, math.sqrt(variance * inflation / spread), len(times))

    def scatter(self) -> float | None:
        """The window's ``|contrast|`` scatter from frame to frame, the RMS of its second
        differences over sqrt 6, over the median of its ring deviations (at least
        :data:`DEVIATION_FLOOR`); None with fewer than 4 points or where a detection had no ring
        deviation."""
        if len(self.samples) < 4 or any(map(math.isnan, self.deviations)):
            return None
        contrast = np.exp(np.asarray(self.samples)[:, 1])
        second = contrast[2:] - 2.0 * contrast[1:-1] + contrast[:-2]
        noise = math.sqrt(float(np.mean(second**2)) / 6.0)
        return noise / max(float(np.median(np.asarray(self.deviations))), DEVIATION_FLOOR)

    def curvature(self) -> Curvature:
        """The bend of the window's ``(time, ln|contrast|)``: the second derivative of the
        least-squares parabola, and its standard error; an infinite one with fewer than
        :data:`CURVATURE_MIN_POINTS` points or no spread in time."""
        if len(self.samples) < CURVATURE_MIN_POINTS:
            return Curvature(0.0, math.inf)
        times, values = np.asarray(self.samples).T
        centred = times - times.mean()
        design = np.stack([np.ones_like(centred), centred, centred**2], axis=1)
        normal = design.T @ design
        if np.linalg.cond(normal) > 1e12:
            return Curvature(0.0, math.inf)
        inverse = np.linalg.inv(normal)  # for the coefficients and their covariance
        coefficients = inverse @ (design.T @ values)
        residuals = values - design @ coefficients
        variance = float((residuals**2).sum()) / (len(times) - 3)
        covariance = inverse * variance * _correlation_inflation(residuals)
        return Curvature(2.0 * float(coefficients[2]), 2.0 * math.sqrt(float(covariance[2, 2])))
