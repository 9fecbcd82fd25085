"""Files in and out: frame sources (videos and image folders), overlays and contact sheets,
atomic writes and output transactions (:mod:`foveacl.io.outputs`), TOML files.
"""
