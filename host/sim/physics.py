"""The physical effects of a scenario, each a parameter with a default from the literature.

A :class:`~foveacl.sim.sequence.Scenario` with ``physics`` set renders through
:mod:`foveacl.sim.physical`; without it, as it always did.  The effects and their sources:

=====================  =======================================  ==================================
effect                 default                                  module (source)
=====================  =======================================  ==================================
cloud fields           spectral exponent 3.3, several layers    :mod:`~foveacl.sim.clouds`
                                                                (Lovejoy 1982)
terrain and horizon    fields, roads, forest; 1000 m altitude   :mod:`~foveacl.sim.terrain`
sun glare              disc, 1 and 6 degree veiling glare        :mod:`~foveacl.sim.panorama`
atmosphere             visibility 20 km (5-50 km)               :mod:`~foveacl.sim.atmosphere`
                                                                (Koschmieder 1924)
intruder               Cessna, glider or twin; dark or sunlit,  :mod:`~foveacl.sim.traffic`
                       wobbling 4 / 1.5 degrees
distractors            a distant aircraft, birds (optional)     :mod:`~foveacl.sim.traffic`
own-ship turns         0-3 degrees/s yaw (default 0)            :mod:`~foveacl.sim.ownship`
PSF, noise, JPEG       sigma 0.7 px, 10 ke- / 10 e-, q 90       :mod:`~foveacl.sim.sensor`
                                                                (EMVA 1288)
=====================  =======================================  ==================================
"""

from __future__ import annotations

from dataclasses import dataclass, field

from foveacl.errors import InputValueError
from foveacl.sim.aircraft import AIRFRAMES
from foveacl.sim.atmosphere import DEFAULT_VISIBILITY_M
from foveacl.sim.ownship import Turn
from foveacl.sim.sensor import Sensor

INTRUDERS = ("cessna", "glider", "twin")


@dataclass(frozen=True)
class Physics:
    """The physical effects of one scenario.

    Attributes
    ----------
    visibility_m : float
        Meteorological visibility, m (5-50 km).
    intruder : str or None
        Airframe of the intruder (one of :data:`INTRUDERS`), None for an empty sky.
    lit : bool
        A sunlit intruder, brighter than the sky; else a dark one.
    sensor : Sensor
        Optics and sensor.
    turn : Turn
        The own aircraft's yaw motion.
    altitude_m : float
        The own aircraft's height above the terrain, m.
    distant_aircraft : bool
        A non-threat aircraft crossing far away (ground truth ``consider`` 0, class 2).
    birds : int
        Birds crossing nearby (ground truth ``consider`` 0, class 3).
    """

    visibility_m: float = DEFAULT_VISIBILITY_M
    intruder: str | None = "cessna"
    lit: bool = False
    sensor: Sensor = field(default_factory=Sensor)
    turn: Turn = field(default_factory=Turn)
    altitude_m: float = 1000.0
    distant_aircraft: bool = False
    birds: int = 0

    def __post_init__(self) -> None:
        if not 1000 <= self.visibility_m <= 100_000:
            raise InputValueError(
                f"physics: visibility 1-100 km expected, got {self.visibility_m} m"
            )
        if self.intruder is not None and self.intruder not in INTRUDERS:
            raise InputValueError(
                f"physics: intruder one of {', '.join(INTRUDERS)} or none, got {self.intruder!r}"
            )
        if self.altitude_m <= 0 or self.birds < 0:
            raise InputValueError("physics: the altitude must be positive, the birds not negative")

    @property
    def intruder_record(self) -> dict | None:
        """meta.json's ``intruder``: kind, span and lit/dark (None: no intruder)."""
        if self.intruder is None:
            return None
        return {"kind": self.intruder, "span": AIRFRAMES[self.intruder].span,
                "lit": self.lit}  # fmt: skip
