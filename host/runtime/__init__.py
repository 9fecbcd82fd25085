"""The OpenCL runtime: devices (and the optional runtimes' ICDs), kernel builds, launches, fovea
batches, operands, active fovea lists, status lines and input checks.

The lowest layer that touches OpenCL; it knows no processing element.
"""
