"""Detection (paper section 4.3): per frame, a gray image in,
:class:`~foveacl.detect.detection.Detection` objects out.

- :mod:`~foveacl.detect.fovea`: foveacl's detector, the paper's chain on the kernel suite;
- :mod:`~foveacl.detect.cmo`: the close-minus-open baseline of Lai, Mejias and Ford, in OpenCV;
- :mod:`~foveacl.detect.cloud_edge`: the cloud-edge ring probe on the frame memory;
- :mod:`~foveacl.detect.params`: both detectors' parameter records (no OpenCL).
"""
