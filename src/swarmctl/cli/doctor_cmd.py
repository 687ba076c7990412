"""``swarmctl doctor CONFIG [--sim] [--json] [--fix]``: go / no-go before anyone arms a vehicle.

Checks, in order, one line each (✔ / ⚠ / ✘, a ✘ with its fix): USB and permissions, motion
capture (every body streaming, near its start, on the floor, level), each vehicle (answers,
pings, battery, supervisor, TOC cache) and the radio plan (budget, shared pipes, URIs that
answer but are not configured); then the verdict. Exit 0 for GO, 1 for NO-GO. ``--sim`` runs
the same probe against the simulated lab of CONFIG (its ``sim.faults`` show each ✘);
``--json`` writes one object with the checks and the verdict instead of the lines; ``--fix``
reboots vehicles locked by an earlier emergency stop over the radio and checks them again.
"""

from __future__ import annotations

import json
import logging
import sys
import time
from typing import TYPE_CHECKING

from swarmctl.cli import EXIT_ERROR, EXIT_OK, add_common_options

if TYPE_CHECKING:
    import argparse

    from swarmctl.config.schema import StationConfig
    from swarmctl.doctor.measurements import Measurements
    from swarmctl.doctor.probe import ProbeSetup

__all__ = ["register", "run_doctor"]


async def _measure(config: StationConfig, args: argparse.Namespace) -> Measurements:
    """Build the backends (the simulated lab with ``--sim``) and run the probe on them."""
    from swarmctl.cli.fly_cmd import toc_cache_directory
    from swarmctl.doctor.probe import ProbeSetup, probe

    setup = ProbeSetup(
        mocap=config.mocap,
        toc_directory=toc_cache_directory(),
        linux=sys.platform.startswith("linux"),
        fix=args.fix,
    )
    if not args.sim:
        return await probe(config, setup)
    return await _measure_sim(config, setup)


async def _measure_sim(config: StationConfig, setup: ProbeSetup) -> Measurements:
    import dataclasses

    from swarmctl.doctor.probe import probe
    from swarmctl.sim.world import open_sim_world

    async with open_sim_world(config, lockstep=False) as world:
        radios = world.radios
        simulated = dataclasses.replace(
            setup,
            mocap=world.mocap,
            backend=radios.backend,
            executor=radios.executor,
            backend_label="simulated USB",
        )
        return await probe(config, simulated)


def _prepare_physics() -> None:
    """Load the simulator's physics kernel (compile it on a first run, saying so on stderr)."""
    import os

    from swarmctl.cli.kernels import prepare_flight_kernels
    from swarmctl.cli.numba_cache import numba_cache_directory

    def say(line: str) -> None:
        print(f"swarmctl: {line}", file=sys.stderr, flush=True)

    prepare_flight_kernels(sim=True, cache=numba_cache_directory(os.environ), say=say)


def run_doctor(args: argparse.Namespace) -> int:
    """Probe, judge, print; 0 for GO, 1 for NO-GO.

    Raises:
        ConfigError: for an invalid CONFIG.
    """
    from swarmctl.config import load
    from swarmctl.doctor import report_lines, report_object, run_checks, verdict
    from swarmctl.radio.budget import estimate_budget
    from swarmctl.radio.crazyradio import UDEV_RULE
    from swarmctl.runtime import run_realtime

    config = load(args.config)
    # The radio and vehicle layers log a lost link or a failed connect as a warning; here each
    # of those is a check line already, so only errors reach stderr.
    logging.getLogger("swarmctl").setLevel(logging.ERROR)
    if args.sim:
        _prepare_physics()
    started = time.perf_counter()
    measured = run_realtime(_measure(config, args))
    budgets = estimate_budget(config, models=measured.models)
    checks = run_checks(config, measured, budgets, rule=UDEV_RULE)
    elapsed = time.perf_counter() - started
    if args.json:
        print(json.dumps(report_object(checks, elapsed), ensure_ascii=False))
    else:
        for line in report_lines(checks, elapsed):
            print(line)
    return EXIT_OK if verdict(checks) else EXIT_ERROR


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``doctor`` to the top-level parser."""
    parser = subparsers.add_parser(
        "doctor",
        help="go / no-go checks of dongles, mocap, vehicles and radio plan before a flight",
        description=(
            "Check the USB dongles, the mocap stream, every vehicle and the radio plan of "
            "CONFIG, one line each (✔ / ⚠ / ✘, a ✘ with its fix), then print GO or NO-GO. "
            "Exit 0 for GO, 1 for NO-GO."
        ),
    )
    add_common_options(parser)
    parser.add_argument("config", metavar="CONFIG", help="a station configuration (YAML)")
    parser.add_argument(
        "--sim", action="store_true", help="check the simulated lab of CONFIG (with its faults)"
    )
    parser.add_argument(
        "--json", action="store_true", help="write one JSON object with the checks and verdict"
    )
    parser.add_argument(
        "--fix",
        action="store_true",
        help="reboot over the radio any vehicle locked by an earlier emergency stop",
    )
    parser.set_defaults(run=run_doctor)
