"""The front end (paper sections 4.3 and 5.2): camera frames in, the camera rig and mosaic, the
full-frame preprocessor, fovea placement, the global adaptation and the fovea DMA.
"""
