"""``swarmctl fly CONFIG``: fly the configured swarm, on real hardware or fully simulated.

With ``--sim`` the simulated dongles, Crazyflies and VRPN server are built from the same
configuration and run in this process; the station reaches them through its real driver (over
the simulated pyusb backend) and its real VRPN client (over loopback). ``--lockstep`` runs the
same code on a virtual clock, as fast as the CPU allows (it implies ``--headless``).

Exit codes: 0 after a normal quit, 1 for a one-line error, 128 + the signal's number after a
signal (130 SIGINT/Ctrl-C, 143 SIGTERM, 129 SIGHUP, 131 SIGQUIT; the rule is in
``cli.fly_signals``). Every one of them comes after the safety stop: stop setpoints to every
vehicle, and the emergency-stop broadcast only where a vehicle is not confirmed landed with its
motors stopped.
"""

from __future__ import annotations

import asyncio
import dataclasses
import gc
import logging
import os
import signal
import sys
import time
from contextlib import AsyncExitStack
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from swarmctl.cli import EXIT_ERROR, EXIT_OK, add_common_options
from swarmctl.cli.fly_signals import SignalExits
from swarmctl.cli.numbers import positive_seconds

if TYPE_CHECKING:
    import argparse
    from collections.abc import Callable, Coroutine, Sequence

    from swarmctl.config.schema import StationConfig
    from swarmctl.mocap.recording_file import RecordingWriter
    from swarmctl.recording.csv_sink import CsvSink
    from swarmctl.scripts import Script
    from swarmctl.sim.vrpn_reports import PoseSource
    from swarmctl.station import StationHandle, StationResult, UiRunner

__all__ = ["register", "run_fly", "toc_cache_directory"]

EXIT_TERMINATED = 143


def toc_cache_directory() -> Path:
    """Where TOCs are cached by CRC: ``$XDG_CACHE_HOME/swarmctl/toc`` (or ``~/.cache``)."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "swarmctl" / "toc"


def _bodies(config: StationConfig) -> tuple[str, ...]:
    bodies = [v.body for v in config.vehicles]
    if config.flight.gesture is not None:
        bodies.append(config.flight.gesture.body)
    return tuple(bodies)


def _hand_poses(script: Script | None, config: StationConfig, origin: float) -> PoseSource | None:
    """The scripted gesture body as an extra VRPN pose source (docs/scripts.md ``hand``)."""
    gesture = config.flight.gesture
    if script is None or not script.hand or gesture is None:
        return None
    from swarmctl.scripts import HandTrajectory

    rest = next((b.position for b in config.sim.bodies if b.name == gesture.body), (0.0, 0.0, 0.0))
    hand = HandTrajectory(gesture.body, rest, script.hand)
    return lambda now: [hand.pose(now - origin)]


def _world_apart(args: argparse.Namespace, script: Script | None) -> bool:
    """Whether ``--sim`` runs the world in a process of its own: on the wall clock, unless a
    script reaches into it (a scripted hand, mocap or simulator faults)."""
    if not args.sim or args.lockstep:
        return False
    if script is None:
        return True
    from swarmctl.scripts.schema import CommandStep

    return not script.hand and all(isinstance(step, CommandStep) for step in script.steps)


async def _fly(
    args: argparse.Namespace,
    config: StationConfig,
    script: Script | None,
    exits: SignalExits,
    tasks: Sequence[Callable[[StationHandle], Coroutine[Any, Any, None]]],
    config_path: str | None = None,
) -> tuple[StationResult, Path | None, float]:
    """Fly; return how it ended, the tick log's path and the script's time origin."""
    from swarmctl.mocap.client import open_vrpn
    from swarmctl.radio.setup import open_schedulers
    from swarmctl.recording.csv_sink import CsvSink
    from swarmctl.station import Backends, Station
    from swarmctl.vehicle.toc_cache import TocCache

    loop = asyncio.get_running_loop()
    task = asyncio.current_task()
    if task is not None:
        exits.install(loop, task)
    origin = loop.time()
    extras = list(tasks)
    if script is not None:
        from swarmctl.scripts import bind_script

        config = bind_script(script, config, origin)
    bodies = _bodies(config)
    recorder: RecordingWriter | None = None  # logging.record_mocap: set beside the CSV below
    async with AsyncExitStack() as stack:
        if config_path is not None and _world_apart(args, script):
            from swarmctl.sim.remote.process import open_world_process

            apart = await stack.enter_async_context(
                open_world_process(config_path, vrpn_port=config.sim.vrpn_port)
            )
            if script is not None:
                from swarmctl.scripts import play_script

                steps = script
                extras.append(lambda st: play_script(st, steps, origin=origin, world=None))
            scheme = "tcp://" if config.mocap.tcp_only else ""
            address = f"{apart.vrpn_host}:{apart.vrpn_port}"
            remote_mocap = dataclasses.replace(
                config.mocap, host=apart.vrpn_host, port=apart.vrpn_port, server=scheme + address
            )
            remote_backend = apart.backend
            backends = Backends(
                open_mocap=lambda: open_vrpn(remote_mocap, bodies=bodies, tap=recorder),
                open_radios=lambda: open_schedulers(config, backend=remote_backend),
                open_radios_for=lambda part: open_schedulers(part, backend=remote_backend),
            )
        elif args.sim:
            from swarmctl.sim.world import open_sim_world

            hand = _hand_poses(script, config, origin)
            world = await stack.enter_async_context(
                open_sim_world(config, lockstep=args.lockstep, extra_poses=hand)
            )
            if script is not None:
                from swarmctl.scripts import play_script

                played = script
                extras.append(lambda st: play_script(st, played, origin=origin, world=world))
            mocap_config, radios, draws = world.mocap, world.radios, world.redial_draws
            backends = Backends(
                open_mocap=lambda: open_vrpn(
                    mocap_config, bodies=bodies, tap=recorder, draw=draws()
                ),
                open_radios=lambda: open_schedulers(
                    config, backend=radios.backend, executor=radios.executor
                ),
                open_radios_for=lambda part: open_schedulers(
                    part, backend=radios.backend, executor=radios.executor
                ),
            )
        else:
            backends = Backends(
                open_mocap=lambda: open_vrpn(config.mocap, bodies=bodies, tap=recorder),
                open_radios=lambda: open_schedulers(config),
                open_radios_for=open_schedulers,
            )
        log_dir = args.log_dir or config.logging.directory
        sink = CsvSink.create(log_dir, datetime.now())
        stack.callback(_close_log, sink)
        print(f"flight log: {sink.tick_path} (events: {sink.event_path})", file=sys.stderr)
        if config.logging.record_mocap and sink.tick_path is not None:
            from swarmctl.mocap.recording_file import RecordingWriter

            recorder = RecordingWriter(sink.tick_path.with_suffix(".vrpn"))
            stack.callback(_close_recording, recorder)
            print(f"mocap recording: {recorder.path}", file=sys.stderr)
        station = Station(
            config,
            backends,
            toc_cache=TocCache(toc_cache_directory()),
            sink=sink,
            duration_s=args.duration if script is None else None,
            ui=_ui(args, config, exits),
            extras=extras,
        )
        exits.station = station
        # Everything imported and built so far (numba, numpy, the simulator) lives for the
        # whole flight: keep it out of the cyclic collector, whose full passes over it stalled
        # the event loop for 50-75 ms, close to the 100 ms mocap-stale failsafe.
        gc.collect()
        gc.freeze()
        return await station.run(), sink.tick_path, origin


def _close_recording(recorder: RecordingWriter) -> None:
    """Close the mocap recording; say what it holds, or why it stopped early."""
    recorder.close()
    line = recorder.error or (
        f"mocap recording: {recorder.messages} VRPN messages in {recorder.reads} reads "
        f"to {recorder.path}"
    )
    print(line, file=sys.stderr)


def _close_log(sink: CsvSink) -> None:
    """Close the flight log; print what it could not keep (a write error, removed files)."""
    sink.close()
    report = sink.exit_report()
    if report:
        sys.stderr.write(report)


def _ui(args: argparse.Namespace, config: StationConfig, exits: SignalExits) -> UiRunner:
    """The terminal UI, or plain log lines with ``--headless`` (or when not on a terminal).

    Log lines still take keys when stdin is a terminal in the foreground (``… | tee log``).
    """
    from swarmctl.ui import SwarmLayout, ViewThresholds, run_headless, run_ui

    thresholds = ViewThresholds.from_config(config)
    if args.headless or args.lockstep or not sys.stdout.isatty():
        from swarmctl.ui.keys import keyboard_fd, read_keys

        keys = None if args.lockstep else keyboard_fd(sys.stdin)
        if not (args.headless or args.lockstep):
            print(f"swarmctl: {_no_terminal_notice(keys is not None)}", file=sys.stderr)

        async def headless(
            snapshots: Callable[[], Any], commands: asyncio.Queue[Any], done: asyncio.Event
        ) -> None:
            async with asyncio.TaskGroup() as group:
                if keys is not None:
                    group.create_task(read_keys(commands, keys, done))
                await run_headless(snapshots, sys.stdout, done=done, thresholds=thresholds)

        return headless
    return lambda snapshots, commands, done: run_ui(
        snapshots,
        commands,
        done=done,
        thresholds=thresholds,
        on_interrupt=lambda: exits.handle(signal.SIGINT),
        layout=SwarmLayout.from_config(config),
    )


def _no_terminal_notice(keys: bool) -> str:
    """The one line that says why there is no live view, and whether the keys work."""
    if keys:
        return "stdout is not a terminal: log lines instead of the live view; keys still work"
    return (
        "stdout is not a terminal: log lines instead of the live view; stdin is not a "
        "terminal either, so no keys (end with --duration, Ctrl-C or kill)"
    )


def _summary(result: StationResult) -> None:
    states = ", ".join(f"{name} {state}" for name, state in result.final_states.items())
    timing = result.timing
    print(
        f"flight ended after {result.duration_s:.1f} s: {states or 'no ticks'}; "
        f"tick period mean {timing.period_mean_ms:.2f} ms p99 {timing.period_p99_ms:.2f} ms, "
        f"{timing.late_ticks} late",
        file=sys.stderr,
    )
    if result.safety_stop is not None:
        from swarmctl.station.stop_plan import stop_lines

        for line in stop_lines(result.safety_stop):
            print(f"safety stop: {line}", file=sys.stderr)
    if result.reboot is not None:
        from swarmctl.station.reboot_plan import reboot_lines

        for line in reboot_lines(result.reboot):
            print(f"reboot: {line}", file=sys.stderr)


def _log_to_stderr() -> None:
    """Warnings on stderr, a repeated line once and then counted (``ui.log_limit``)."""
    from swarmctl.ui.log_limit import RepeatFilter

    root = logging.getLogger()
    before = list(root.handlers)
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    for handler in root.handlers:
        if handler not in before:
            handler.addFilter(RepeatFilter())


def _prepare_kernels(args: argparse.Namespace) -> None:
    """Compile or load the flight kernels now, with a line on stderr when that takes long."""
    from swarmctl.cli.kernels import prepare_flight_kernels
    from swarmctl.cli.numba_cache import numba_cache_directory

    def say(line: str) -> None:
        print(f"swarmctl: {line}", file=sys.stderr, flush=True)

    prepare_flight_kernels(sim=args.sim, cache=numba_cache_directory(os.environ), say=say)


def run_fly(
    args: argparse.Namespace,
    *,
    extras: Sequence[Callable[[StationHandle], Coroutine[Any, Any, None]]] = (),
) -> int:
    """Load the configuration and fly; the exit code tells how it ended.

    ``extras`` are more tasks for the station's TaskGroup, given its ``StationHandle`` (a test
    puts a failing one there).

    Raises:
        SwarmctlError: for an invalid configuration, a missing dongle, an unreachable mocap
            server … (after the safety stop when anything was already running).
    """
    from swarmctl.config import load
    from swarmctl.errors import ConfigError
    from swarmctl.runtime import run_lockstep, run_realtime

    if args.lockstep and not args.sim:
        raise ConfigError("--lockstep needs --sim: real hardware cannot run on a virtual clock")
    script = None
    if args.script is not None:
        from swarmctl.scripts import load_script

        if not args.sim:
            raise ConfigError("--script needs --sim: scripts inject simulated faults")
        script = load_script(args.script)
    config_path = args.config or (script.config if script is not None else None)
    if config_path is None:
        raise ConfigError("give a CONFIG, or a --script whose 'config:' names one")
    config = load(config_path)
    _check_log_room(args, config, script)
    _log_to_stderr()
    _prepare_kernels(args)
    started = time.perf_counter()
    exits = SignalExits()
    try:
        if args.lockstep:
            result, tick_path, origin = run_lockstep(_fly(args, config, script, exits, extras))
        else:
            path = str(Path(config_path).resolve())
            flight = _fly(args, config, script, exits, extras, path)
            result, tick_path, origin = run_realtime(flight)
    except asyncio.CancelledError:
        # A signal before the station flew (nothing was airborne), or a cancellation held off
        # until the safety stop had finished (its lines are in the events file and above).
        when = f"{exits.first_name} before any vehicle flew" if exits.first_name else "cancelled"
        print(f"swarmctl: {when}: exit", file=sys.stderr)
        return exits.exit_code or EXIT_TERMINATED
    _summary(result)
    if args.lockstep:
        # Issue #7 asks for the speed factor of every lockstep flight: simulated seconds per
        # wall second, station start-up and shut-down included (imports are not).
        wall_s = max(time.perf_counter() - started, 1e-9)
        print(
            f"lockstep: {result.duration_s:.1f} s simulated in {wall_s:.2f} s wall, "
            f"{result.duration_s / wall_s:.1f}x real time",
            file=sys.stderr,
        )
    if exits.exit_code is not None:
        print(f"swarmctl: ended by {exits.first_name}: exit {exits.exit_code}", file=sys.stderr)
        return exits.exit_code
    if script is not None:
        return _judge(script, tick_path, origin)
    return EXIT_OK


def _check_log_room(args: argparse.Namespace, config: StationConfig, script: Script | None) -> None:
    """Refuse to start when the log directory is not writable or too full for the flight.

    Raises:
        ConfigError: naming the directory and what is wrong (recording/preflight.py).
    """
    from swarmctl.recording.preflight import LogBudget, check_log_directory

    if script is not None:
        duration, source = script.duration_s, f"{script.path} duration_s"
    elif args.duration is not None:
        duration, source = args.duration, "--duration"
    else:
        duration, source = config.logging.longest_flight_s, "logging.longest_flight_s"
    budget = LogBudget(len(config.vehicles), config.mocap.rate_hz, duration, source)
    check_log_directory(args.log_dir or config.logging.directory, budget)


def _judge(script: Script, tick_path: Path | None, origin: float) -> int:
    """Check the script's expectations against the flight's log and print the verdicts.

    Raises:
        ScriptError: when the flight left no log to judge.
    """
    from swarmctl.errors import ScriptError
    from swarmctl.report import load_flight_log

    if tick_path is None:
        raise ScriptError(f"{script.path}: the flight wrote no log, nothing to judge")
    from swarmctl.scripts import check_expectations
    from swarmctl.ui import print_expectations

    results = check_expectations(script.expectations, load_flight_log(tick_path), origin)
    print_expectations(results, sys.stdout)
    return EXIT_OK if all(result.passed for result in results) else EXIT_ERROR


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``fly`` to the top-level parser."""
    parser = subparsers.add_parser(
        "fly",
        help="fly the swarm of a configuration (real hardware, or --sim)",
        description=(
            "Connect to every vehicle and the mocap of CONFIG and fly them from the keyboard "
            "(t take off, l land, space emergency stop, q quit). q, the end of --duration and a "
            "first SIGINT/SIGTERM/SIGHUP/SIGQUIT land every vehicle (at most "
            "flight.quit_timeout_s), a second one stops the motors at once. Every exit sends "
            "stop setpoints to every vehicle, and the emergency-stop broadcast only where one "
            "is not confirmed landed with its motors stopped."
        ),
    )
    add_common_options(parser)
    parser.add_argument(
        "config",
        metavar="CONFIG",
        nargs="?",
        help="a station configuration (YAML); optional with a --script that names one",
    )
    parser.add_argument(
        "--sim", action="store_true", help="fly simulated dongles, vehicles and mocap"
    )
    parser.add_argument(
        "--headless", action="store_true", help="no terminal UI: progress as log lines"
    )
    parser.add_argument(
        "--duration", type=positive_seconds, metavar="S", help="land and quit after S seconds"
    )
    parser.add_argument("--log-dir", metavar="DIR", help="where the CSV log goes")
    parser.add_argument(
        "--lockstep",
        action="store_true",
        help="with --sim: run on a virtual clock, as fast as the CPU allows",
    )
    parser.add_argument(
        "--script",
        metavar="FILE",
        help="with --sim: play a scripted flight (docs/scripts.md); exit 0 only if every "
        "expectation holds",
    )
    parser.set_defaults(run=run_fly)
