"""The ``swarmctl`` command line: argv in, exit code out.

This package is the only reader of ``sys.argv`` and ``os.environ``; before anything else,
``main`` points numba's compiled-kernel cache at the user's cache directory (``numba_cache``).
Each subcommand lives in its own module exposing ``register(subparsers)``; the module's
``run(args)`` returns the exit code.
Every ``SwarmctlError`` becomes one red line on stderr and exit code 1; ``--debug`` adds the
traceback. Heavy imports happen inside the subcommands, so ``swarmctl --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import TYPE_CHECKING

from swarmctl import __version__
from swarmctl.errors import SwarmctlError

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = ["add_common_options", "build_parser", "main", "run_command"]

#: Subcommand modules, in the order ``--help`` lists them.
SUBCOMMAND_MODULES: tuple[str, ...] = (
    "swarmctl.cli.fly_cmd",
    "swarmctl.cli.campaign_cmd",
    "swarmctl.cli.config_cmd",
    "swarmctl.cli.doctor_cmd",
    "swarmctl.cli.mocap_cmd",
    "swarmctl.cli.sim_cmd",
    "swarmctl.cli.scan_cmd",
    "swarmctl.cli.report_cmd",
)

EXIT_OK = 0
EXIT_ERROR = 1
EXIT_USAGE = 2
EXIT_INTERNAL = 70
EXIT_INTERRUPTED = 130


def add_common_options(parser: argparse.ArgumentParser) -> None:
    """Options every subcommand accepts after its name (``swarmctl fly X --debug``)."""
    parser.add_argument(
        "--debug",
        action="store_true",
        default=argparse.SUPPRESS,
        help="show full tracebacks instead of one-line errors",
    )


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="swarmctl",
        description="Fly Crazyflie swarms under motion capture (real or simulated).",
    )
    parser.add_argument("--version", action="version", version=f"swarmctl {__version__}")
    parser.add_argument(
        "--debug", action="store_true", help="show full tracebacks instead of one-line errors"
    )
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def _error_line(message: str) -> None:
    """Print one red line on stderr (colour only when stderr is a terminal)."""
    text = f"swarmctl: error: {message}"
    if sys.stderr.isatty():
        text = f"\x1b[31m{text}\x1b[0m"
    print(text, file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line and return the process exit code."""
    from swarmctl.cli.numba_cache import use_numba_cache

    use_numba_cache(os.environ)  # before any subcommand imports numba
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "run", None) is None:
        parser.print_help()
        return EXIT_USAGE
    return run_command(args)


def run_command(args: argparse.Namespace) -> int:
    """Run a parsed command (``args.run``); errors become one line on stderr and an exit code."""
    debug: bool = args.debug
    try:
        code: int = args.run(args)
    except SwarmctlError as exc:
        if debug:
            raise
        _error_line(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)
        return EXIT_ERROR
    except KeyboardInterrupt:
        if debug:
            raise
        _error_line("interrupted")
        return EXIT_INTERRUPTED
    except Exception as exc:  # the one logged top-level handler: no traceback for users
        if debug:
            raise
        _error_line(f"internal error: {type(exc).__name__}: {exc} (run with --debug for details)")
        return EXIT_INTERNAL
    return code
