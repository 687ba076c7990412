"""``swarmctl sim``: run pieces of the simulated hardware on their own, for other programs.

A group of actions, one ``register_<action>`` function each (listed in :data:`SIM_ACTIONS`):

* ``swarmctl sim vrpn CONFIG [--host H] [--port P] [--duration S]`` serves the config's
  vehicles (at their start spots) and ``sim.bodies`` from the simulated VRPN server, in the
  config's mocap frame and with its ``sim`` mocap faults, so cfclient, Crazyswarm's
  libmotioncapture or ``swarmctl mocap --server`` can connect. It prints the address and runs
  until ``--duration`` has passed or Ctrl-C. With ``--replay FILE [--speed X] [--loop]`` it
  serves a VRPN recording instead (``swarmctl mocap --record``, or a VRPN log file) on the
  wall clock, and ends after the last frame unless ``--loop``; CONFIG is then optional.
* ``swarmctl sim exec CONFIG -- COMMAND`` runs COMMAND against the simulated dongles and
  vehicles (``swarmctl.cli.sim_exec``).
"""

from __future__ import annotations

import asyncio
import contextlib
from typing import TYPE_CHECKING

from swarmctl.cli import EXIT_OK, EXIT_USAGE, add_common_options
from swarmctl.cli.numbers import port_number, positive_number, positive_seconds
from swarmctl.cli.sim_exec import register_exec

if TYPE_CHECKING:
    import argparse
    from collections.abc import Callable

    from swarmctl.config.schema import StationConfig

__all__ = ["SIM_ACTIONS", "register", "register_vrpn", "run_vrpn"]


def _vrpn_port(config: StationConfig | None, requested: int | None) -> int:
    """``--port``, else ``sim.vrpn_port``, else the port ``mocap.server`` names, else 3883."""
    if requested is not None:
        return requested
    if config is None:
        from swarmctl.mocap.codec import DEFAULT_PORT

        return DEFAULT_PORT
    return config.sim.vrpn_port or config.mocap.port


async def _replay_vrpn(args: argparse.Namespace, host: str, port: int) -> None:
    from pathlib import Path

    from swarmctl.mocap.recording_file import read_recording
    from swarmctl.sim.vrpn_replay import open_replay_vrpn_server

    script = read_recording(Path(args.replay))
    async with open_replay_vrpn_server(
        script, host=host, port=port, speed=args.speed, loop=args.loop
    ) as server:
        looping = ", looping" if args.loop else ""
        print(
            f"replaying {args.replay} on {server.address} (classic) and tcp://{server.address}: "
            f"{', '.join(script.devices)}, {len(script.frames)} frames in "
            f"{script.duration_s:.2f} s at {args.speed:g}x{looping}; the clock starts with the "
            "first client; Ctrl-C to stop",
            flush=True,
        )
        try:
            async with asyncio.timeout(args.duration):
                await server.finished.wait()
        except TimeoutError:
            pass
        finally:
            progress = server.replay_statistics()
            print(
                f"served {server.statistics().connections} connections, "
                f"{progress.frames_sent} frames, {progress.passes} passes",
                flush=True,
            )


async def _serve_vrpn(config: StationConfig, host: str, port: int, duration: float | None) -> None:
    from swarmctl.sim.vrpn_replay import with_replayed_bodies
    from swarmctl.sim.vrpn_reports import faults_from_config, static_pose_source
    from swarmctl.sim.vrpn_server import open_sim_vrpn_server

    names = [v.body for v in config.vehicles] + [b.name for b in config.sim.bodies]
    async with open_sim_vrpn_server(
        with_replayed_bodies(config, static_pose_source(config)),
        host=host,
        port=port,
        rate_hz=config.sim.mocap_rate_hz,
        faults=faults_from_config(config.sim),
        seed=config.sim.seed,
        axes=config.mocap.axes,
        body_mode=config.mocap.body_mode,
    ) as server:
        print(
            f"simulated VRPN server on {server.address} (classic) and tcp://{server.address}: "
            f"{', '.join(names)} at {server.rate_hz:g} Hz, {config.mocap.up_axis}-up; "
            "Ctrl-C to stop",
            flush=True,
        )
        try:
            if duration is None:
                await asyncio.Event().wait()
            else:
                await asyncio.sleep(duration)
        finally:  # also on Ctrl-C, which cancels us
            stats = server.statistics()
            print(
                f"served {stats.connections} connections, {stats.reports_sent} reports in "
                f"{stats.ticks} ticks",
                flush=True,
            )


def run_vrpn(args: argparse.Namespace) -> int:
    """Load the config and serve its bodies until the duration ends or Ctrl-C.

    Raises:
        ConfigError: the configuration is missing or invalid.
        MocapError: the port cannot be bound.
    """
    from swarmctl.config import load
    from swarmctl.errors import ConfigError

    if args.config is None and args.replay is None:
        raise ConfigError("sim vrpn: give a CONFIG, or --replay FILE (a VRPN recording)")
    if args.replay is None and (args.loop or args.speed != 1.0):
        raise ConfigError("sim vrpn: --speed and --loop need --replay FILE")
    config = None if args.config is None else load(args.config)
    port = _vrpn_port(config, args.port)
    with contextlib.suppress(KeyboardInterrupt):  # Ctrl-C is how this command normally ends
        if args.replay is not None:
            asyncio.run(_replay_vrpn(args, args.host, port))
        else:
            assert config is not None
            asyncio.run(_serve_vrpn(config, args.host, port, args.duration))
    return EXIT_OK


def register_vrpn(actions: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``sim vrpn``."""
    parser = actions.add_parser(
        "vrpn",
        help="serve the config's bodies from a simulated VRPN server",
        description=(
            "Run the simulated VRPN server (TCP and UDP on one port, both connection styles) "
            "with the config's vehicles at their start spots and its sim.bodies, until "
            "--duration or Ctrl-C. The port defaults to sim.vrpn_port, else mocap.server's. "
            "With --replay FILE it serves a VRPN recording instead (docs/mocap.md)."
        ),
    )
    add_common_options(parser)
    parser.add_argument(
        "config",
        nargs="?",
        metavar="CONFIG",
        help="a station configuration (optional with --replay)",
    )
    parser.add_argument(
        "--replay", metavar="FILE", help="serve this VRPN recording (swarmctl mocap --record)"
    )
    parser.add_argument(
        "--speed",
        type=positive_number,
        default=1.0,
        metavar="X",
        help="replay speed (default 1: as recorded)",
    )
    parser.add_argument("--loop", action="store_true", help="replay again and again")
    parser.add_argument("--host", default="127.0.0.1", help="IPv4 address to listen on")
    parser.add_argument(
        "--port", type=port_number, metavar="P", help="TCP and UDP port (0 = any free)"
    )
    parser.add_argument(
        "--duration", type=positive_seconds, metavar="S", help="stop after S seconds"
    )
    parser.set_defaults(run=run_vrpn)


#: The ``sim`` actions; add ``register_exec`` and friends here.
SIM_ACTIONS: tuple[Callable[[argparse._SubParsersAction[argparse.ArgumentParser]], None], ...] = (
    register_vrpn,
    register_exec,  # swarmctl.cli.sim_exec
)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add the ``sim`` group and its actions to the top-level parser."""
    parser = subparsers.add_parser(
        "sim",
        help="run simulated hardware on its own (sim vrpn: a VRPN server)",
        description="Run pieces of the simulated hardware for other programs to use.",
    )
    add_common_options(parser)
    actions = parser.add_subparsers(dest="sim_action", metavar="ACTION")
    for register_action in SIM_ACTIONS:
        register_action(actions)

    def show_help(_args: argparse.Namespace) -> int:
        parser.print_help()
        return EXIT_USAGE

    parser.set_defaults(run=show_help)
