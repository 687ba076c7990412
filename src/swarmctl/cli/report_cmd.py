"""``swarmctl report LOG.csv``: step-response metrics and loop health of a recorded flight.

Per vehicle: rise time, settling time (``--band``, default 5 cm), overshoot and steady-state
error of every setpoint step (the seed's Fig. 6.3 figures, seed.md), RMS tracking error, tick
period mean/p99, ack rate and mocap age. ``--plot FILE.png`` also draws position against
setpoint per axis (Fig. 6.3 / 5.1) and the tick-period histogram. ``--compare OTHER.csv``
(repeatable) reports further logs too and draws them on the same plot, e.g. the same scripted
step flown with two gain profiles (docs/seed-gains.md).
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

from swarmctl.cli import EXIT_OK, add_common_options
from swarmctl.cli.numbers import positive_number

if TYPE_CHECKING:
    import argparse

__all__ = ["register", "run_report"]


def run_report(args: argparse.Namespace) -> int:
    """Analyse the log and print the table (and write the plot).

    Raises:
        ConfigError: for a log that cannot be read or a band that is not positive.
    """
    from swarmctl.errors import ConfigError
    from swarmctl.report import analyze_vehicle, load_flight_log
    from swarmctl.ui import print_report

    if not args.band > 0:
        raise ConfigError(f"--band must be positive, got {args.band:g}")
    logs = []
    for path in [args.log, *args.compare]:
        log = load_flight_log(path)
        if not log.ticks:
            raise ConfigError(f"{path}: the flight log has no tick rows")
        logs.append(log)
    for log in logs:
        if args.compare:
            print(log.path)
        reports = [analyze_vehicle(v, log.ticks_of(v), band_m=args.band) for v in log.vehicles]
        print_report(reports, args.band, sys.stdout)
    if args.plot:
        from swarmctl.report.plots import plot_flight

        plot_flight(logs[0], args.plot, compare=logs[1:])
        print(f"plot: {args.plot}", file=sys.stderr)
    return EXIT_OK


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``report`` to the top-level parser."""
    parser = subparsers.add_parser(
        "report",
        help="step-response metrics and loop health of a flight log",
        description=(
            "Read a flight log (the tick CSV; its .events.csv is read when present) and print "
            "per-vehicle rise time, settling time, overshoot, steady-state error, RMS tracking "
            "error, tick period, ack rate and mocap age."
        ),
    )
    add_common_options(parser)
    parser.add_argument("log", metavar="LOG.csv", help="a flight log (tick file)")
    parser.add_argument("--plot", metavar="FILE.png", help="also write plots to this PNG")
    parser.add_argument(
        "--compare",
        action="append",
        default=[],
        metavar="OTHER.csv",
        help="another flight log to report and draw on the same plot (repeatable)",
    )
    parser.add_argument(
        "--band",
        type=positive_number,
        default=0.05,
        metavar="M",
        help="settling band around the target in metres (default 0.05)",
    )
    parser.set_defaults(run=run_report)
