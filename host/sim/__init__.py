"""The encounter simulator: camera frames of an intruder on a collision course, with ground truth.

:mod:`foveacl.sim.geometry` flies the encounter, :mod:`foveacl.sim.scenario` defines a sequence,
:mod:`foveacl.sim.sequence` writes the frames, the MOTChallenge ground truth and the per-frame
metadata.  The plain renderer (:mod:`foveacl.sim.aircraft` for the airframe, :mod:`foveacl.sim.sky`
for smooth backgrounds) is kept for the ``standard`` and ``long`` suites; a scenario with
:class:`~foveacl.sim.physics.Physics` renders through :mod:`foveacl.sim.physical`: fractal cloud
layers (:mod:`~foveacl.sim.fractal`, :mod:`~foveacl.sim.clouds`), terrain
(:mod:`~foveacl.sim.terrain`) and sun glare on a precomputed angle grid
(:mod:`~foveacl.sim.panorama`, sampled per pixel by :mod:`~foveacl.sim.viewing`), Koschmieder
extinction (:mod:`~foveacl.sim.atmosphere`), intruders and distractors
(:mod:`~foveacl.sim.traffic`), own-ship turns (:mod:`~foveacl.sim.ownship`) and the optics and
sensor (:mod:`~foveacl.sim.sensor`).  :mod:`foveacl.sim.protocol` defines the ``dev``, ``test``
and ``empty`` suites, :mod:`foveacl.sim.suite` renders suites.
"""
