"""Files in and out: frame sources (videos and image folders), overlays and contact sheets,
atomic writes, TOML files.
"""
