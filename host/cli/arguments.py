"""Argument types and arguments that several sub-commands share."""

from __future__ import annotations

import argparse
from pathlib import Path

MODES = ("step", "batched", "fused")
"""The soft core's execution modes (:data:`foveacl.scheduler.MODES`), for ``--mode``."""


def positive_int(text: str) -> int:
    """An ``argparse`` type: a whole number of at least 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text}")
    return value


def positive_float(text: str) -> float:
    """An ``argparse`` type: a positive, finite number (no NaN, no infinity)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not 0 < value < float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive finite number, got {text}")
    return value


def add_device_argument(parser: argparse.ArgumentParser) -> None:
    """``--device SPEC``: the OpenCL device, as ``PYOPENCL_CTX`` names one."""
    parser.add_argument(
        "--device", metavar="SPEC", help="OpenCL device: index P:D or a name substring "
        "(default: PYOPENCL_CTX, else PoCL's CPU)"
    )  # fmt: skip


def program_inputs(program: str) -> list[Path]:
    """The files a program argument reads: the program file, when it names one (a built-in
    program's name reads none of the user's files)."""
    return [Path(program)] if Path(program).is_file() else []
