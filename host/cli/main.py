"""``foveacl``'s parser, and :func:`main`: a sub-command run, its errors mapped to exit statuses."""

from __future__ import annotations

import argparse
import signal
import sys
import warnings
from collections.abc import Sequence

from foveacl.cli import budget, detect, devices, evaluate, funnel, ops, run, simulate, trace
from foveacl.cli.signals import EXIT_SIGNAL_BASE, signals_raise
from foveacl.errors import FoveaclError

SUBCOMMANDS = (devices, ops, budget, run, trace, simulate, detect, evaluate, funnel)
"""The sub-command modules, in the order ``foveacl --help`` lists them."""

EXIT_DONE, EXIT_PARTLY_FAILED, EXIT_ERROR = 0, 1, 2
"""The exit statuses of :mod:`foveacl.cli`."""


def build_parser() -> argparse.ArgumentParser:
    """The ``foveacl`` argument parser with every sub-command."""
    parser = argparse.ArgumentParser(
        prog="foveacl",
        description="OpenCL fovea processors of an on-board see-and-avoid system.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in SUBCOMMANDS:
        module.add_parser(commands)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as one line on standard error, as errors are (``warnings.showwarning``)."""
    print(f"foveacl: warning: {message}", file=file or sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line and return its exit status (see :mod:`foveacl.cli`)."""
    args = build_parser().parse_args(argv)
    with warnings.catch_warnings(), signals_raise():
        warnings.showwarning = _show_warning
        try:
            return args.handler(args)
        except FoveaclError as error:
            print(f"foveacl: error: {error}", file=sys.stderr)
            return EXIT_ERROR
        except KeyboardInterrupt as stop:  # Ctrl-C, or Interrupted: SIGINT and SIGTERM
            signum = getattr(stop, "signum", signal.SIGINT)
            name = signal.Signals(signum).name
            print(f"foveacl: {args.command}: stopped by {name} before it finished", file=sys.stderr)
            return EXIT_SIGNAL_BASE + signum


if __name__ == "__main__":
    sys.exit(main())
