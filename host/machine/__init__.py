"""The paper's FPGA as numbers: the dimensions its units share with the kernels, and its clocks.

Pure Python, no OpenCL: every layer may use it.
"""
