"""``swarmctl config check FILE``: validate a configuration and summarise it.

A valid file prints its radios, vehicles, mocap source and the estimated radio load per dongle
for its ``control.mode`` (offboard: setpoints and polls; onboard: the mocap broadcasts and the
unicast share left for commands and telemetry), and exits 0 even when the budget warns. An
invalid one raises ``ConfigError``, which ``swarmctl.cli.main`` prints as one red line
(``<file>: <key.path>: <problem>``), exit 1.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

from swarmctl.cli import EXIT_OK, EXIT_USAGE, add_common_options

if TYPE_CHECKING:
    import argparse

__all__ = ["register", "run_check"]


def run_check(args: argparse.Namespace) -> int:
    """Load ``args.file``, print the summary, return the exit code.

    Raises:
        ConfigError: when the file is missing, unreadable or invalid.
    """
    from swarmctl.config import load
    from swarmctl.radio.budget import estimate_budget
    from swarmctl.ui.config_view import print_config_summary

    config = load(args.file)
    print_config_summary(config, estimate_budget(config), sys.stdout)
    return EXIT_OK


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``config`` and its ``check`` action to the top-level parser."""
    parser = subparsers.add_parser(
        "config",
        help="check a station configuration file",
        description="Work with station configuration files (see docs/configuration.md).",
    )
    add_common_options(parser)
    actions = parser.add_subparsers(dest="config_action", metavar="ACTION")
    check = actions.add_parser(
        "check",
        help="validate a configuration and show radios, vehicles, mocap and radio budget",
        description=(
            "Validate FILE and print a summary. Exit 0 when it is valid (budget warnings are "
            "allowed), 1 with a one-line error naming the key otherwise."
        ),
    )
    add_common_options(check)
    check.add_argument("file", metavar="FILE", help="a YAML configuration, e.g. configs/four.yaml")
    check.set_defaults(run=run_check)

    def show_help(_args: argparse.Namespace) -> int:
        parser.print_help()
        return EXIT_USAGE

    parser.set_defaults(run=show_help)
