"""``swarmctl mocap``: watch the rigid bodies a VRPN server streams, live or as JSON.

``swarmctl mocap CONFIG`` connects to the config's mocap server and shows its bodies;
``--server ADDRESS`` works without a config and shows every tracker the server announces (or
only the ``--body`` names); ``--sim`` starts the simulated server for the config's bodies in
this process and connects to it through the real client over loopback. On a terminal the
table redraws about 10 times a second; with ``--json``, or when stdout is not a terminal, it
prints once at the end: one JSON object per body (``--json``) or the final table.
``--record FILE`` also writes the server's raw stream, with receive times, to a VRPN log file
(``mocap.recording_file``) that ``swarmctl sim vrpn --replay FILE`` serves again.
"""

from __future__ import annotations

import asyncio
import contextlib
import dataclasses
import json
import math
import sys
from typing import TYPE_CHECKING

from swarmctl.cli import EXIT_OK, add_common_options
from swarmctl.cli.numbers import positive_seconds
from swarmctl.errors import ConfigError

if TYPE_CHECKING:
    import argparse
    from collections.abc import Sequence

    from swarmctl.config.schema import MocapConfig, StationConfig
    from swarmctl.mocap.bodies import BodyStatistics
    from swarmctl.mocap.client import MocapStatistics
    from swarmctl.mocap.recording_file import RecordingWriter

__all__ = ["mocap_config_for_server", "register", "run_mocap"]

#: How often the live table is redrawn.
REFRESH_S = 0.1


def mocap_config_for_server(address: str, base: MocapConfig | None = None) -> MocapConfig:
    """A mocap config for ``--server ADDRESS``, keeping ``base``'s axes and rates if given.

    The address is parsed by the configuration loader's own rules, so ``--server`` accepts
    exactly what ``mocap.server`` does (``host[:port]``, ``tcp://host[:port]``, ``Tracker@…``).

    Raises:
        ConfigError: a bad address, one line.
    """
    from swarmctl.config._node import Table, Where
    from swarmctl.config._sections import read_mocap

    section: dict[str, object] = {"server": address}
    if base is not None:
        section |= {
            "axes": list(base.axes),
            "rate_hz": base.rate_hz,
            "stale_after_s": base.stale_after_s,
            "body_mode": base.body_mode,
        }
    if "@" in address:
        section["body_mode"] = "sensors"  # Tracker0@host reads the sensors of one tracker
    return read_mocap(Table({"mocap": section}, Where("--server"), ("mocap",)))


@dataclasses.dataclass
class _Outcome:
    """What the run saw last; kept up to date so Ctrl-C can still print it."""

    bodies: tuple[BodyStatistics, ...] = ()
    client: MocapStatistics | None = None
    server: str = ""
    recorded: str = ""
    """What ``--record`` wrote (a line for stderr), or nothing."""


def _caption(stats: MocapStatistics) -> str:
    state = "connected" if stats.connected else f"reconnecting ({stats.last_error})"
    rtt = "-" if stats.rtt_ms is None else f"{stats.rtt_ms:.1f} ms"
    return (
        f"{state}; connections {stats.connections}; ping {rtt}; reports {stats.reports}; "
        f"ignored {stats.ignored_reports}"
    )


async def _watch(
    mocap: MocapConfig,
    bodies: Sequence[str] | None,
    station: StationConfig | None,
    args: argparse.Namespace,
    outcome: _Outcome,
    live: bool,
) -> None:
    """Connect (starting the simulated server first with ``--sim``) and watch until done."""
    from swarmctl.mocap.client import open_vrpn
    from swarmctl.sim.vrpn_replay import with_replayed_bodies
    from swarmctl.sim.vrpn_reports import faults_from_config, static_pose_source
    from swarmctl.sim.vrpn_server import open_sim_vrpn_server
    from swarmctl.ui.mocap_view import MocapLive, mocap_table

    loop = asyncio.get_running_loop()
    async with contextlib.AsyncExitStack() as stack:
        if station is not None and args.sim:
            server = await stack.enter_async_context(
                open_sim_vrpn_server(
                    with_replayed_bodies(station, static_pose_source(station)),
                    rate_hz=station.sim.mocap_rate_hz,
                    faults=faults_from_config(station.sim),
                    seed=station.sim.seed,
                    axes=mocap.axes,
                    body_mode=mocap.body_mode,
                )
            )
            prefix = "tcp://" if mocap.tcp_only else ""
            mocap = dataclasses.replace(
                mocap, server=prefix + server.address, host=server.host, port=server.port
            )
        outcome.server = mocap.server
        writer = None
        if args.record is not None:
            from pathlib import Path

            from swarmctl.mocap.recording_file import RecordingWriter

            writer = RecordingWriter(Path(args.record))
            stack.callback(_close_recording, writer, outcome)
        client = await stack.enter_async_context(
            open_vrpn(mocap, bodies=bodies, connect_timeout_s=args.connect_timeout, tap=writer)
        )
        screen = stack.enter_context(MocapLive()) if live else None
        frames = client.frames()
        end = None if args.duration is None else loop.time() + args.duration
        next_refresh = loop.time()
        while end is None or loop.time() < end:
            now = loop.time()
            if now >= next_refresh:
                outcome.bodies, outcome.client = client.snapshot(now), client.statistics()
                if screen is not None:
                    screen.show(
                        mocap_table(
                            outcome.bodies, title=client.server, caption=_caption(outcome.client)
                        )
                    )
                next_refresh = max(next_refresh + REFRESH_S, now)
            wake = next_refresh if end is None else min(next_refresh, end)
            with contextlib.suppress(TimeoutError):
                async with asyncio.timeout(max(0.0, wake - loop.time())):
                    await anext(frames)  # consuming frames keeps "skipped" meaningful
        outcome.bodies, outcome.client = client.snapshot(), client.statistics()


def _close_recording(writer: RecordingWriter, outcome: _Outcome) -> None:
    writer.close()
    outcome.recorded = writer.error or (
        f"recorded {writer.messages} messages in {writer.reads} reads "
        f"({writer.bytes_written} bytes) to {writer.path}"
    )


def _json_line(body: BodyStatistics) -> str:
    pose = body.pose
    record = {
        "name": body.name,
        "frames": body.frames,
        "rate_hz": round(body.mean_rate_hz, 2),
        "position": None if pose is None else list(pose.position),
        "quaternion": None if pose is None else list(pose.quaternion),
        "yaw_deg": None if pose is None else round(math.degrees(pose.yaw_rad), 3),
        "max_gap_ms": round(body.max_gap_ms, 2),
        "skipped": body.skipped,
        "stale": body.stale,
    }
    return json.dumps(record)


def run_mocap(args: argparse.Namespace) -> int:
    """Resolve the address, watch the bodies, print the result; return the exit code.

    Raises:
        ConfigError: no CONFIG and no --server, --sim without CONFIG, or a bad address/file.
        MocapUnreachable: the server cannot be reached.
    """
    from swarmctl.config import load

    if args.sim and (args.config is None or args.server is not None):
        raise ConfigError("--sim needs a CONFIG (its bodies are what it streams) and no --server")
    if args.config is None and args.server is None:
        raise ConfigError("give a CONFIG file or --server ADDRESS (e.g. tcp://192.168.1.5:3883)")
    station = None if args.config is None else load(args.config)
    base = None if station is None else station.mocap
    mocap = base if args.server is None else mocap_config_for_server(args.server, base)
    assert mocap is not None
    bodies: list[str] | None = args.bodies
    if bodies is None and station is not None:
        bodies = [v.body for v in station.vehicles] + [b.name for b in station.sim.bodies]
    as_json: bool = args.json
    live = not as_json and sys.stdout.isatty()
    outcome = _Outcome()
    with contextlib.suppress(KeyboardInterrupt):  # Ctrl-C ends a run; print what we saw
        asyncio.run(_watch(mocap, bodies, station, args, outcome, live))
    if as_json:
        for body in outcome.bodies:
            print(_json_line(body))
    elif not live and outcome.client is not None:
        from swarmctl.ui.mocap_view import mocap_table, print_mocap_table

        caption = _caption(outcome.client)
        table = mocap_table(outcome.bodies, title=outcome.server, caption=caption)
        print_mocap_table(table, sys.stdout)
    if outcome.recorded:
        print(outcome.recorded, file=sys.stderr)
    return EXIT_OK


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``mocap`` to the top-level parser."""
    parser = subparsers.add_parser(
        "mocap",
        help="show the rigid bodies a VRPN server streams (live table or JSON)",
        description=(
            "Connect to a VRPN server (the config's mocap.server, --server, or a simulated "
            "one with --sim) and show each body's position, yaw, rate, age and skipped "
            "samples; stale bodies in red. See docs/mocap.md."
        ),
    )
    add_common_options(parser)
    parser.add_argument("config", nargs="?", metavar="CONFIG", help="a station configuration")
    parser.add_argument(
        "--sim", action="store_true", help="stream the config's bodies from a simulated server"
    )
    parser.add_argument(
        "--server",
        metavar="ADDRESS",
        help="VRPN server: host[:port] (UDP lob, then TCP) or tcp://host[:port] (TCP only)",
    )
    parser.add_argument(
        "--body",
        action="append",
        dest="bodies",
        metavar="NAME",
        help="show only this body (repeatable); default: the config's bodies, or all",
    )
    parser.add_argument(
        "--duration", type=positive_seconds, metavar="S", help="stop after S seconds"
    )
    parser.add_argument(
        "--json", action="store_true", help="print one JSON object per body at the end"
    )
    parser.add_argument(
        "--record",
        metavar="FILE",
        help="also write the raw VRPN stream with receive times to FILE (a VRPN log file)",
    )
    parser.add_argument(
        "--connect-timeout",
        type=positive_seconds,
        default=3.0,
        metavar="S",
        help="give up if the server cannot be reached within S seconds (default 3)",
    )
    parser.set_defaults(run=run_mocap)
