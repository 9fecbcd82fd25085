"""The OpenCL C sources of every unit, shipped inside the package as ``foveacl.kernels``.

No Python lives here; this file only makes the folder a package, so that
:func:`foveacl.runtime.kernel_cache.kernel_root` finds the sources through ``importlib.resources``
in a checkout and in an installed wheel alike.
"""
