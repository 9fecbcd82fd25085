"""The processing elements of the two fovea processors: the op registry, the grayscale (section
5.3) and binary (section 5.4) ops, and their OpenCV / scikit-image references.
"""
