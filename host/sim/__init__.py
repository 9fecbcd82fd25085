"""The encounter simulator: camera frames of an intruder on a collision course, with ground truth.

:mod:`foveacl.sim.geometry` flies the encounter, :mod:`foveacl.sim.aircraft` renders the intruder,
:mod:`foveacl.sim.sky` paints the backgrounds and :mod:`foveacl.sim.sequence` writes the frames, the
MOTChallenge ground truth and the per-frame metadata.
"""
