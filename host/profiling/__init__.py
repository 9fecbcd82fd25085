"""Measuring the machine: the op table (catalogue, timing), sample foveas, the frame budget of a
stream against the FPGA model, and Perfetto traces.
"""
