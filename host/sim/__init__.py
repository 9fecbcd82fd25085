"""The encounter simulator: camera frames of an intruder on a collision course, with ground truth.

:mod:`host.sim.geometry` flies the encounter, :mod:`host.sim.aircraft` renders the intruder,
:mod:`host.sim.sky` paints the backgrounds and :mod:`host.sim.sequence` writes the frames, the
MOTChallenge ground truth and the per-frame metadata.
"""
