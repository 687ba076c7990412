"""One run of a fault campaign, flown inside a worker process of ``swarmctl campaign``.

A run is ``swarmctl fly --sim --lockstep --script`` with the run's seed and its drawn faults
(scripts/randomize.py), flown headless and silent, plus a watcher of the simulator's true
state for the fly-away check (scripts/campaign.py). Its log goes to a temporary directory that
is removed afterwards, unless ``--log-dir`` keeps it. Everything a run returns is a frozen,
picklable :class:`RunResult`; a run that cannot fly returns its one-line error instead.
"""

from __future__ import annotations

import asyncio
import dataclasses
import gc
import logging
import os
import shutil
import signal
import tempfile
import time
from contextlib import AsyncExitStack
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from swarmctl.errors import SwarmctlError
from swarmctl.scripts.campaign import RunResult, VehicleOutcome, box_excursion

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.config.schema import StationConfig
    from swarmctl.scripts import Script
    from swarmctl.sim.radios import SimRadios
    from swarmctl.station import StationHandle, StationResult

__all__ = ["RunJob", "TruthWatch", "drawn_script", "fly_run", "prepare_worker"]

#: How often the true state is sampled, in simulated seconds (the mocap's 100 Hz).
_SAMPLE_S = 0.01
#: A vehicle this close to the floor at the end counts as on it.
_GROUNDED_M = 0.02
#: How long after the end the vehicles are left to fall before "on the floor" is judged.
_SETTLE_S = 0.5


@dataclass(frozen=True, slots=True)
class RunJob:
    """What a worker needs to fly one run (picklable).

    The script and configuration travel as the text the campaign read at its start, so every
    run flies the same files even if they are edited while the campaign runs.
    """

    script: str
    script_text: str
    config_path: str
    config_text: str
    settings: tuple[str, ...]
    index: int
    seed: int
    log_dir: str | None = None
    """Keep the run's log under ``<log_dir>/seed-<seed>``; None: a temporary directory."""


def prepare_worker() -> None:
    """Worker start-up: leave Ctrl-C to the parent, keep logging quiet, load the kernels once.

    The kernels come from the numba cache the parent pointed ``NUMBA_CACHE_DIR`` at
    (cli/numba_cache.py); the environment is inherited, so every worker shares one cache.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    logging.getLogger().addHandler(logging.NullHandler())
    from swarmctl.cli.kernels import prepare_flight_kernels
    from swarmctl.cli.numba_cache import numba_cache_directory

    prepare_flight_kernels(sim=True, cache=numba_cache_directory(os.environ), say=lambda _: None)


class TruthWatch:
    """Samples the simulator's true positions: geofence excursions, touchdown speeds, the end."""

    def __init__(self, radios: SimRadios, config: StationConfig) -> None:
        self._radios = radios
        self._names = [v.name for v in config.vehicles]
        self._fence = config.flight.geofence
        n = len(self._names)
        self.excursion = [0.0] * n
        self.touchdown = [0.0] * n
        self._falling = [0.0] * n
        """Downward speed at the last sample while in the air (0 on the floor)."""
        self.grounded = [True] * n
        self.motors_off = [True] * n

    async def watch(self, _station: StationHandle) -> None:
        """Sample every 10 ms of simulated time until the station's task group ends."""
        while True:
            self.sample()
            await asyncio.sleep(_SAMPLE_S)

    def sample(self) -> None:
        """Read the current true state once."""
        swarm = self._radios.fleet.swarm
        with self._radios.backend.lock:
            positions = swarm.position.tolist()
            velocities = swarm.velocity.tolist()
        for lane, ((x, y, z), (_vx, _vy, vz)) in enumerate(zip(positions, velocities, strict=True)):
            self.excursion[lane] = max(
                self.excursion[lane], box_excursion((x, y, z), self._fence.min, self._fence.max)
            )
            if z <= 0.0:  # the floor clamps z to 0 on contact (sim/dynamics.py)
                self.touchdown[lane] = max(self.touchdown[lane], self._falling[lane])
                self._falling[lane] = 0.0
            else:
                self._falling[lane] = max(-vz, 0.0)

    def finish(self, now: float) -> None:
        """The state at the end of the run (the station has quit at ``now``).

        The motors are judged at ``now``; where the vehicle is, :data:`_SETTLE_S` later with
        nothing more sent: a landing ends with the motors cut a few centimetres up (the drop
        is part of it, and its touchdown is sampled), while a vehicle left flying is still up.
        """
        fleet = self._radios.fleet
        with self._radios.backend.lock:
            fleet.advance(now)
            pwm = fleet.swarm.motor_pwm.tolist()
        self.motors_off = [all(m == 0 for m in motors) for motors in pwm]
        for k in range(1, round(_SETTLE_S / _SAMPLE_S) + 1):
            self.sample()
            with self._radios.backend.lock:
                fleet.advance(now + k * _SAMPLE_S)
        self.sample()
        with self._radios.backend.lock:
            heights = fleet.swarm.position[:, 2].tolist()
        self.grounded = [h < _GROUNDED_M for h in heights]


async def _quiet_ui(_snapshots: Callable[[], Any], _commands: Any, done: asyncio.Event) -> None:
    await done.wait()


async def _flight(
    config: StationConfig, script: Script, log_dir: Path, toc_dir: Path
) -> tuple[StationResult, Path | None, float, TruthWatch]:
    """The lockstep branch of ``swarmctl fly``, silent, with the truth watcher beside it.

    ``toc_dir`` is the run's own, empty TOC cache: with the user's cache, a run's timeline
    would depend on whether an earlier run had filled it (a cold connect takes longer in
    virtual time), and a failed run's replay command would not reproduce it.
    """
    from swarmctl.mocap.client import open_vrpn
    from swarmctl.radio.setup import open_schedulers
    from swarmctl.recording.csv_sink import CsvSink
    from swarmctl.scripts import HandTrajectory, bind_script, play_script
    from swarmctl.sim.world import open_sim_world
    from swarmctl.station import Backends, Station
    from swarmctl.vehicle.toc_cache import TocCache

    origin = asyncio.get_running_loop().time()
    config = bind_script(script, config, origin)
    bodies = [v.body for v in config.vehicles]
    gesture = config.flight.gesture
    hand = None
    if gesture is not None:
        bodies.append(gesture.body)
        if script.hand:
            rest = next((b.position for b in config.sim.bodies if b.name == gesture.body), None)
            trajectory = HandTrajectory(gesture.body, rest or (0.0, 0.0, 0.0), script.hand)
            hand = lambda now: [trajectory.pose(now - origin)]  # noqa: E731
    async with AsyncExitStack() as stack:
        world = await stack.enter_async_context(
            open_sim_world(config, lockstep=True, extra_poses=hand)
        )
        truth = TruthWatch(world.radios, config)
        radios, mocap = world.radios, world.mocap
        backends = Backends(
            open_mocap=lambda: open_vrpn(mocap, bodies=tuple(bodies), draw=world.redial_draws()),
            open_radios=lambda: open_schedulers(
                config, backend=radios.backend, executor=radios.executor
            ),
        )
        sink = CsvSink.create(log_dir, datetime.now())
        stack.callback(sink.close)
        station = Station(
            config,
            backends,
            toc_cache=TocCache(toc_dir),
            sink=sink,
            duration_s=None,
            ui=_quiet_ui,
            extras=[lambda st: play_script(st, script, origin=origin, world=world), truth.watch],
        )
        result = await station.run()
        truth.finish(asyncio.get_running_loop().time())
        return result, sink.tick_path, origin, truth


def drawn_script(
    script: Script, config: StationConfig, seed: int
) -> tuple[Script, tuple[str, ...]]:
    """``script`` with the faults of the run with ``seed`` added to its steps, and their text."""
    from swarmctl.scripts.randomize import draw_faults

    drawn = draw_faults(
        script.randomize,
        seed,
        vehicles=[v.name for v in config.vehicles],
        bodies=[v.body for v in config.vehicles],
        radios=[r.index for r in config.radios],
    )
    steps = tuple(sorted((*script.steps, *(d.step for d in drawn)), key=lambda s: s.at))
    return dataclasses.replace(script, steps=steps, seed=seed), tuple(d.text for d in drawn)


def fly_run(job: RunJob) -> RunResult:
    """Fly one run and judge it (module docstring); errors become the result's ``error``."""
    from swarmctl.config import loads
    from swarmctl.report import load_flight_log
    from swarmctl.report.analysis import tracking_errors
    from swarmctl.runtime import run_lockstep
    from swarmctl.scripts import check_expectations, loads_script

    started = time.perf_counter()
    faults: tuple[str, ...] = ()
    keep = job.log_dir is not None
    log_dir = (
        Path(tempfile.mkdtemp()) if job.log_dir is None else Path(job.log_dir, f"seed-{job.seed}")
    )
    toc_dir = Path(tempfile.mkdtemp(prefix="swarmctl-campaign-toc-"))
    try:
        script = loads_script(job.script_text, job.script)
        config = loads(job.config_text, job.config_path, job.settings)
        script, faults = drawn_script(script, config, job.seed)
        gc.collect()
        gc.freeze()  # built once per run: keep the simulator out of the collector's full passes
        try:
            result, tick_path, origin, truth = run_lockstep(
                _flight(config, script, log_dir, toc_dir)
            )
        finally:
            gc.unfreeze()
        if tick_path is None:
            raise SwarmctlError(f"{job.script}: the flight wrote no log, nothing to judge")
        log = load_flight_log(tick_path)
        verdicts = tuple(
            (f"expect[{i}] {r.description}", r.passed, r.measured)
            for i, r in enumerate(check_expectations(script.expectations, log, origin))
        )
        vehicles = []
        for lane, vehicle in enumerate(config.vehicles):
            errors = tracking_errors(log.ticks_of(vehicle.name))
            vehicles.append(
                VehicleOutcome(
                    name=vehicle.name,
                    geofence_excursion_m=truth.excursion[lane],
                    touchdown_speed_mps=truth.touchdown[lane],
                    grounded=truth.grounded[lane],
                    motors_off=truth.motors_off[lane],
                    max_tracking_error_m=max(errors) if errors else None,
                )
            )
        wall = time.perf_counter() - started
        return RunResult(
            job.index, job.seed, faults, verdicts, tuple(vehicles), result.duration_s, wall
        )
    except SwarmctlError as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        wall = time.perf_counter() - started
        return RunResult(job.index, job.seed, faults, (), (), 0.0, wall, error=message)
    finally:
        shutil.rmtree(toc_dir, ignore_errors=True)
        if not keep:
            shutil.rmtree(log_dir, ignore_errors=True)
