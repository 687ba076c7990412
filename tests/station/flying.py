"""Fly a configuration through the real station in lockstep, then read back what it logged.

``fly(config, tmp_path, script)`` builds the simulated lab (``open_sim_world``), reaches it
through the real driver (simulated pyusb dongle) and the real VRPN client (loopback), runs a
``Station`` with ``script(handle, world, marks)`` as an extra task (given the station's
``StationHandle``) on the virtual clock, and returns
the result (or the error it ended with) plus the parsed tick and event CSVs. The helpers below
wait on the station's snapshots in virtual time, so tests never pace themselves on the wall
clock.
"""

from __future__ import annotations

import asyncio
import csv
import math
from contextlib import AsyncExitStack
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from swarmctl import commands as cmd
from swarmctl.config import load, loads
from swarmctl.errors import SwarmctlError
from swarmctl.mocap.client import open_vrpn
from swarmctl.radio.setup import open_schedulers
from swarmctl.recording.csv_sink import CsvSink
from swarmctl.runtime import run_lockstep
from swarmctl.sim.world import SimWorld, open_sim_world
from swarmctl.station import Backends, Station, StationHandle, StationResult
from swarmctl.vehicle.toc_cache import TocCache

if TYPE_CHECKING:
    from collections.abc import Callable, Coroutine, Sequence

    from swarmctl.config.schema import StationConfig
    from swarmctl.model import SwarmSnapshot, VehicleSnapshot
    from swarmctl.station import UiRunner

REPO = Path(__file__).resolve().parents[2]
FOUR = REPO / "configs" / "four.yaml"
ONE = REPO / "configs" / "one.yaml"
TWO_DONGLES_TWO_VEHICLES = """
radios: [{index: 0, arc: 3}, {index: 1, arc: 3}]
mocap: {server: tcp://127.0.0.1:3883, rate_hz: 100, stale_after_s: 0.1}
vehicles:
  - {name: cf1, uri: radio://0/80/2M/E7E7E7E701, start: [-0.5, 0.0, 0.0]}
  - {name: cf2, uri: radio://1/90/2M/E7E7E7E702, start: [0.5, 0.0, 0.0]}
flight: {takeoff_height_m: 0.5, landing_speed_mps: 0.3}
sim:
  seed: 3
  faults: FAULTS
"""


def four_config(faults: str = "[]") -> StationConfig:
    """``configs/four.yaml`` with ``sim.faults`` replaced by ``faults`` (YAML flow text)."""
    text = FOUR.read_text()
    assert "faults: []" in text
    return loads(text.replace("faults: []", f"faults: {faults}"), "four.yaml+faults")


def two_config(faults: str = "[]") -> StationConfig:
    """Two vehicles, one per dongle, with ``sim.faults`` = ``faults``."""
    return loads(TWO_DONGLES_TWO_VEHICLES.replace("FAULTS", faults), "two.yaml")


def one_config() -> StationConfig:
    """``configs/one.yaml`` as shipped."""
    return load(ONE)


@dataclass
class Flight:
    """What one lockstep flight produced."""

    config: StationConfig
    result: StationResult | None
    error: SwarmctlError | None
    header: list[str]
    ticks: list[dict[str, str]]
    event_header: list[str]
    events: list[dict[str, str]]
    marks: dict[str, float] = field(default_factory=dict)
    """Times (virtual s) the script noted, e.g. ``"takeoff"``."""

    def rows(
        self, vehicle: str, start: float = -math.inf, end: float = math.inf
    ) -> list[dict[str, str]]:
        """Tick rows of one vehicle with ``start <= t_s < end``."""
        return [r for r in self.ticks if r["vehicle"] == vehicle and start <= float(r["t_s"]) < end]

    def states(self, vehicle: str) -> list[str]:
        """The vehicle's flight states in order, consecutive repeats removed."""
        seq: list[str] = []
        for row in self.rows(vehicle):
            if not seq or seq[-1] != row["state"]:
                seq.append(row["state"])
        return seq

    def hover_error_m(self, vehicle: str, start: float, end: float) -> float:
        """Largest distance between measured position and setpoint over ``[start, end)``."""
        rows = self.rows(vehicle, start, end)
        assert rows, f"{vehicle}: no rows in [{start}, {end})"
        errors = []
        for r in rows:
            assert r["state"] == "HOVER", f"{vehicle} is {r['state']} at {r['t_s']}"
            measured = (float(r["x_m"]), float(r["y_m"]), float(r["z_m"]))
            target = (float(r["sp_x_m"]), float(r["sp_y_m"]), float(r["sp_z_m"]))
            errors.append(math.dist(measured, target))
        return max(errors)

    def event_texts(self, kind: str | None = None, vehicle: str | None = None) -> list[str]:
        """Texts of the events of ``kind`` (all kinds when None) for ``vehicle`` (any)."""
        return [
            e["text"]
            for e in self.events
            if (kind is None or e["kind"] == kind) and (vehicle is None or e["vehicle"] == vehicle)
        ]

    def reached(self) -> set[str]:
        """Vehicles the safety stop reached, over every dongle."""
        assert self.result is not None, f"the flight failed: {self.error}"
        return {name for report in self.result.stop_reports for name in report.reached}


def read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    """Header and rows of a CSV file."""
    with path.open(newline="") as stream:
        reader = csv.DictReader(stream)
        rows = list(reader)
        return list(reader.fieldnames or ()), rows


def fly(
    config: StationConfig,
    directory: Path,
    script: Callable[[StationHandle, SimWorld, dict[str, float]], Coroutine[Any, Any, None]],
    *,
    ui: UiRunner | None = None,
    extras: Sequence[Callable[[StationHandle], Coroutine[Any, Any, None]]] = (),
) -> Flight:
    """Fly ``config`` in lockstep with ``script`` as an extra station task (see module doc)."""
    marks: dict[str, float] = {}
    paths: list[Path] = []

    async def main() -> StationResult:
        async with AsyncExitStack() as stack:
            world = await stack.enter_async_context(open_sim_world(config, lockstep=True))
            bodies = tuple(v.body for v in config.vehicles)
            if config.flight.gesture is not None:
                bodies += (config.flight.gesture.body,)
            radios = world.radios
            backends = Backends(
                open_mocap=lambda: open_vrpn(world.mocap, bodies=bodies, draw=world.redial_draws()),
                open_radios=lambda: open_schedulers(
                    config, backend=radios.backend, executor=radios.executor
                ),
            )
            sink = CsvSink.create(directory / "logs", datetime(2024, 1, 2, 3, 4, 5))
            stack.callback(sink.close)
            paths.extend(p for p in (sink.tick_path, sink.event_path) if p is not None)

            async def scripted(station: StationHandle) -> None:
                await script(station, world, marks)

            station = Station(
                config,
                backends,
                toc_cache=TocCache(directory / "toc"),
                sink=sink,
                ui=ui,
                extras=[scripted, *extras],
            )
            return await station.run()

    result: StationResult | None = None
    error: SwarmctlError | None = None
    try:
        result = run_lockstep(main())
    except SwarmctlError as exc:
        error = exc
    header, ticks = read_csv(paths[0])
    event_header, events = read_csv(paths[1])
    return Flight(config, result, error, header, ticks, event_header, events, marks)


# -- waiting on the station, in virtual time ---------------------------------------------------


async def until(
    station: StationHandle,
    predicate: Callable[[SwarmSnapshot], bool],
    what: str,
    timeout_s: float = 15.0,
) -> SwarmSnapshot:
    """Wait (virtual time) for a snapshot satisfying ``predicate``; fail the test on timeout."""
    loop = asyncio.get_running_loop()
    deadline = loop.time() + timeout_s
    while loop.time() < deadline:
        snap = station.snapshot()
        if snap is not None and predicate(snap):
            return snap
        await asyncio.sleep(0.02)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what}")


def _fresh(vehicle: VehicleSnapshot) -> bool:
    return vehicle.mocap_age_ms is not None and vehicle.mocap_age_ms < 50.0


async def until_ready(station: StationHandle) -> None:
    """Wait until every vehicle is ready to fly (connected, telemetry, yaw sync, mocap)."""
    await until(
        station,
        lambda s: all(v.progress == "" and _fresh(v) for v in s.vehicles),
        "every vehicle ready",
    )


def in_state(
    *states: str, vehicles: Sequence[str] | None = None
) -> Callable[[SwarmSnapshot], bool]:
    """A predicate: the named vehicles (all when None) are in one of ``states``."""

    def check(snap: SwarmSnapshot) -> bool:
        chosen = [v for v in snap.vehicles if vehicles is None or v.name in vehicles]
        return bool(chosen) and all(v.state in states for v in chosen)

    return check


def now() -> float:
    """The running loop's (virtual) time."""
    return asyncio.get_running_loop().time()


@dataclass(frozen=True, slots=True)
class Truth:
    """The simulator's true state of one vehicle (not what the station measured)."""

    t_s: float
    z_m: float
    motors_on: bool


def truth(world: SimWorld, vehicle_index: int) -> Truth:
    """Advance the simulated fleet to now and read one vehicle's true height and motors."""
    t = now()
    fleet = world.radios.fleet
    with world.radios.backend.lock:
        fleet.advance(t)
        z = float(fleet.swarm.position[vehicle_index][2])
        motors = bool((fleet.swarm.motor_pwm[vehicle_index] > 0).any())
    return Truth(t, z, motors)


def standard_script(
    hover_s: float,
    *,
    watch: Callable[[SimWorld, dict[str, float]], None] | None = None,
    land_timeout_s: float = 8.0,
) -> Callable[[StationHandle, SimWorld, dict[str, float]], Coroutine[Any, Any, None]]:
    """Take off all when ready, hover ``hover_s``, land all, quit once all have settled.

    ``watch(world, marks)`` runs every 20 ms of virtual time from take-off to quit.
    Marks: ``takeoff``, ``hover`` (all in HOVER), ``land``, ``settled``.
    """

    async def script(station: StationHandle, world: SimWorld, marks: dict[str, float]) -> None:
        await until_ready(station)
        marks["takeoff"] = now()
        watcher = None
        if watch is not None:

            async def watching() -> None:
                while True:
                    watch(world, marks)
                    await asyncio.sleep(0.02)

            watcher = asyncio.ensure_future(watching())
        try:
            await station.commands.put(cmd.Takeoff())
            await until(station, in_state("HOVER"), "all hovering")
            marks["hover"] = now()
            await asyncio.sleep(hover_s)
            marks["land"] = now()
            await station.commands.put(cmd.Land())
            await until(station, in_state("GROUNDED", "EMERGENCY"), "all settled", land_timeout_s)
            marks["settled"] = now()
        finally:
            if watcher is not None:
                watcher.cancel()
            await station.commands.put(cmd.Quit())

    return script
