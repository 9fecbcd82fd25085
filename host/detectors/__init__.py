"""Detectors: per frame, a gray image in, a list of :class:`host.detection.Detection` out.

- :mod:`host.detectors.fovea`: foveacl's, the paper's chain on the kernel suite (the default);
- :mod:`host.detectors.cmo`: the close-minus-open baseline of Lai, Mejias and Ford, in OpenCV.
"""
