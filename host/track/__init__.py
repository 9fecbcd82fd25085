"""Data association and tracking (paper Fig. 2): detections in, confirmed intruder tracks with
their bearing, rates and time to collision out.
"""
