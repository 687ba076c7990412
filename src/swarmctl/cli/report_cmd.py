"""``swarmctl report LOG.csv …``: step-response metrics and loop health of a recorded flight.

Per vehicle: rise time, settling time (``--band``, default 5 cm), overshoot and steady-state
error of every setpoint step (the seed's Fig. 6.3 figures, seed.md), RMS tracking error, tick
period mean/p99, ack rate and mocap age; for a log with a trajectory run (onboard mode), the
tracking error during it per vehicle and for the formation (``report.tracking``).
``--plot FILE.png`` also draws position against setpoint per axis (Fig. 6.3 / 5.1) and the
tick-period histogram. ``--compare OTHER.csv`` (repeatable) reports further logs too and draws
them on the same plot, e.g. the same scripted step flown with two gain profiles
(docs/seed-gains.md).

Several logs may be given (``swarmctl report logs/flight-*.csv``): each is reported, and the
plot draws them together. That glob also matches the ``.events.csv`` files, which are read with
their tick log anyway: they are skipped with a note (an events file alone stands for its tick
log). What the reader found wrong in a log (a torn last line, ``nan`` cells, rows out of time
order) is printed as warnings on stderr, and the report goes on.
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
    from swarmctl.report import analyze_vehicle, formation_tracking, load_flight_log
    from swarmctl.ui import print_report, print_tracking

    logs = []
    for path in _tick_logs([*args.logs, *args.compare]):
        log = load_flight_log(path)
        for warning in log.warnings:
            print(f"swarmctl: warning: {warning}", file=sys.stderr)
        if not log.ticks:
            raise ConfigError(f"{path}: the flight log has no tick rows")
        logs.append(log)
    for log in logs:
        if len(logs) > 1:
            print(log.path)
        reports = [analyze_vehicle(v, log.ticks_of(v), band_m=args.band) for v in log.vehicles]
        print_report(reports, args.band, sys.stdout)
        tracking = formation_tracking(log)
        if tracking is not None:
            print_tracking(tracking, sys.stdout)
    if args.plot:
        from swarmctl.report.plots import plot_flight

        plot_flight(logs[0], args.plot, compare=logs[1:])
        print(f"plot: {args.plot}", file=sys.stderr)
    return EXIT_OK


def _tick_logs(paths: list[str]) -> list[str]:
    """The tick logs to report: an events file stands for its tick log, named once.

    Raises:
        ConfigError: for an events file whose tick log does not exist.
    """
    from pathlib import Path

    from swarmctl.errors import ConfigError
    from swarmctl.report import is_event_path

    named = {Path(path).resolve() for path in paths if not is_event_path(path)}
    chosen: list[str] = []
    for path in paths:
        if not is_event_path(path):
            chosen.append(path)
            continue
        tick = Path(path).with_name(Path(path).name.removesuffix(".events.csv") + ".csv")
        if not tick.exists():
            raise ConfigError(f"{path}: an events file without its tick log {tick}")
        if tick.resolve() in named:
            print(f"swarmctl: note: skipping {path}: read with {tick}", file=sys.stderr)
        else:
            print(f"swarmctl: note: {path} is an events file: reporting {tick}", file=sys.stderr)
            chosen.append(str(tick))
    return list(dict.fromkeys(chosen))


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
    parser.add_argument(
        "logs",
        nargs="+",
        metavar="LOG.csv",
        help="flight logs (tick files; an .events.csv stands for its tick file)",
    )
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
