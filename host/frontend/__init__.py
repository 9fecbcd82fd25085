"""The front end (paper sections 4.3 and 5.2): camera frames in, the camera rig and mosaic, the
full-frame preprocessor, fovea placement, the global adaptation and the fovea DMA.

:mod:`~foveacl.frontend.frame_input` (the input rule for camera frames, no OpenCL),
:mod:`~foveacl.frontend.frame_memory` (the frame on the device, the candidate mask),
:mod:`~foveacl.frontend.preproc_kernels` (contrast, density and adaptive thresholds),
:mod:`~foveacl.frontend.placement`, :mod:`~foveacl.frontend.dma`,
:mod:`~foveacl.frontend.adaptation`, :mod:`~foveacl.frontend.preprocessor` (all of them, frame
after frame) and :mod:`~foveacl.frontend.rig`.
"""
