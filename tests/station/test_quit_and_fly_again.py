"""Two flights in one simulated lab: what a quit leaves behind for the next flight.

A landed quit sends stop setpoints only, so every simulated Crazyflie can take off again at once;
a quit that stops vehicles in the air broadcasts the e-stop, which latches the simulated
firmware (Locked, ``supervisor.info`` bit 6) exactly as it latches a real one until it is
power-cycled — and the next flight refuses to take off, saying so. A graceful quit is bounded by
``flight.quit_timeout_s``. All in lockstep, on the virtual clock.
"""

from __future__ import annotations

import asyncio
from contextlib import AsyncExitStack
from datetime import datetime
from typing import TYPE_CHECKING, Any

from swarmctl import commands as cmd
from swarmctl.config import loads
from swarmctl.mocap.client import open_vrpn
from swarmctl.radio.setup import open_schedulers
from swarmctl.recording.csv_sink import CsvSink
from swarmctl.runtime import run_lockstep
from swarmctl.sim.supervisor import LOCKED, STATE_NAMES
from swarmctl.sim.world import SimWorld, open_sim_world
from swarmctl.station import Backends, Station, StationHandle, StationResult
from swarmctl.vehicle.toc_cache import TocCache
from tests.station.flying import (
    TWO_DONGLES_TWO_VEHICLES,
    four_config,
    in_state,
    now,
    read_csv,
    until,
    until_ready,
)

if TYPE_CHECKING:
    from collections.abc import Callable, Coroutine
    from pathlib import Path

    from swarmctl.config.schema import StationConfig


def fly_in_one_world(
    config: StationConfig,
    directory: Path,
    scripts: list[Callable[[StationHandle], Coroutine[Any, Any, None]]],
    *,
    pause_s: float = 0.0,
) -> tuple[list[StationResult], list[list[str]], list[list[str]]]:
    """Fly one station per script, one after the other, in the same simulated world.

    ``pause_s`` (virtual) passes after each flight, as between two flights in a lab.
    Returns each flight's result, its event notes, and the simulated supervisor state of
    every vehicle after it ended (and after the pause).
    """
    results: list[StationResult] = []
    notes: list[list[str]] = []
    supervisor: list[list[str]] = []

    async def main() -> None:
        async with AsyncExitStack() as stack:
            world: SimWorld = await stack.enter_async_context(open_sim_world(config, lockstep=True))
            radios = world.radios
            bodies = tuple(v.body for v in config.vehicles)
            backends = Backends(
                open_mocap=lambda: open_vrpn(world.mocap, bodies=bodies, draw=world.redial_draws()),
                open_radios=lambda: open_schedulers(
                    config, backend=radios.backend, executor=radios.executor
                ),
                open_radios_for=lambda part: open_schedulers(
                    part, backend=radios.backend, executor=radios.executor
                ),
            )
            for n, script in enumerate(scripts):
                sink = CsvSink.create(directory / f"logs{n}", datetime(2024, 1, 2, 3, 4, 5))
                try:
                    station = Station(
                        config, backends, toc_cache=TocCache(directory / "toc"), sink=sink,
                        extras=[script],
                    )  # fmt: skip
                    results.append(await station.run())
                finally:
                    sink.close()
                assert sink.event_path is not None
                _header, events = read_csv(sink.event_path)
                notes.append([e["text"] for e in events if e["kind"] in ("note", "alert")])
                await asyncio.sleep(pause_s)
                with radios.backend.lock:
                    radios.fleet.advance(now())
                    states = radios.fleet.swarm.supervisor_state
                    supervisor.append([STATE_NAMES[int(s)] for s in states])

    run_lockstep(main())
    return results, notes, supervisor


async def take_off_land_quit(station: StationHandle) -> None:
    """Take off all, hover a second, land all, then quit once all are on the floor."""
    await until_ready(station)
    await station.commands.put(cmd.Takeoff())
    await until(station, in_state("HOVER"), "all hovering")
    await asyncio.sleep(1.0)
    await station.commands.put(cmd.Land())
    await until(station, in_state("GROUNDED"), "all grounded")
    await station.commands.put(cmd.Quit())


async def take_off_then_quit_twice(station: StationHandle) -> None:
    """Take off all, then quit twice while hovering: the motors stop in the air."""
    await until_ready(station)
    await station.commands.put(cmd.Takeoff())
    await until(station, in_state("HOVER"), "all hovering")
    await station.commands.put(cmd.Quit())
    await station.commands.put(cmd.Quit())


def test_a_landed_quit_sends_no_estop_and_every_vehicle_takes_off_again(tmp_path: Path) -> None:
    results, notes, supervisor = fly_in_one_world(
        four_config(), tmp_path, [take_off_land_quit, take_off_land_quit]
    )
    for flight in (0, 1):
        stop = results[flight].safety_stop
        assert stop is not None
        assert stop.confirmed
        assert stop.acked == ("cf1", "cf2", "cf3", "cf4")
        assert not stop.plan.needed, stop.plan
        assert any(n.startswith("safety stop: no e-stop broadcast") for n in notes[flight])
        assert all(state != STATE_NAMES[LOCKED] for state in supervisor[flight]), supervisor
        assert results[flight].final_states == dict.fromkeys(
            ("cf1", "cf2", "cf3", "cf4"), "GROUNDED"
        )
    # The second flight took off and hovered like the first: nothing was latched.
    assert not any("not ready to fly" in n for n in notes[1])


def test_stopping_in_the_air_latches_the_simulated_firmware_until_power_cycled(
    tmp_path: Path,
) -> None:
    async def try_to_take_off(station: StationHandle) -> None:
        await until(
            station,
            lambda s: all(v.link == "ready" and "locked" in v.progress for v in s.vehicles),
            "connected, and shown as locked",
        )
        await asyncio.sleep(0.5)
        await station.commands.put(cmd.Takeoff())
        await asyncio.sleep(1.0)
        await station.commands.put(cmd.Quit())

    results, notes, supervisor = fly_in_one_world(
        four_config(), tmp_path, [take_off_then_quit_twice, try_to_take_off]
    )
    stop = results[0].safety_stop
    assert stop is not None
    assert stop.plan.needed
    assert set(stop.broadcast_pipes) == set(stop.plan.pipes)
    assert stop.plan.latched == ("cf1", "cf2", "cf3", "cf4")
    assert supervisor[0] == ["Locked"] * 4
    assert any("stay locked until power-cycled" in n for n in notes[0])
    # The next flight: still Locked, and the take-off is refused with the reason.
    assert supervisor[1] == ["Locked"] * 4
    refusals = [n for n in notes[1] if "not ready to fly" in n]
    assert len(refusals) == 4, notes[1]
    assert all("supervisor is locked (emergency stop): power-cycle it" in n for n in refusals)
    assert results[1].final_states == dict.fromkeys(("cf1", "cf2", "cf3", "cf4"), "GROUNDED")


def test_a_quit_is_bounded_by_quit_timeout_s_then_the_motors_stop(tmp_path: Path) -> None:
    text = TWO_DONGLES_TWO_VEHICLES.replace("FAULTS", "[]").replace(
        "landing_speed_mps: 0.3}", "landing_speed_mps: 0.3, quit_timeout_s: 2}"
    )
    config = loads(text, "two.yaml")
    assert config.flight.quit_timeout_s == 2.0
    marks: dict[str, float] = {}

    async def climb_then_quit(station: StationHandle) -> None:
        await until_ready(station)
        await station.commands.put(cmd.Takeoff())
        await until(station, in_state("HOVER"), "all hovering")
        await station.commands.put(cmd.GoTo(-0.5, 0.0, 1.5, vehicle="cf1"))
        await until(station, lambda s: (s.vehicles[0].position or (0, 0, 0))[2] > 1.45, "cf1 up")
        await asyncio.sleep(1.0)
        marks["quit"] = now()
        await station.commands.put(cmd.Quit())  # 1.5 m at 0.3 m/s: 5 s to land, more than 2

    results, notes, supervisor = fly_in_one_world(config, tmp_path, [climb_then_quit])
    deadline = [n for n in notes[0] if n.startswith("quit: not landed after 2 s")]
    assert deadline == ["quit: not landed after 2 s (cf1 LANDING): stopping the motors now"]
    stop = results[0].safety_stop
    assert stop is not None
    assert stop.plan.reasons == (("cf1", "in LANDING"),)
    assert stop.plan.latched == ("cf1",)  # cf2 had landed and is on another channel
    assert supervisor[0] == ["Locked", supervisor[0][1]]
    assert supervisor[0][1] != "Locked"


def test_a_take_off_during_a_quits_landing_is_refused_and_the_landing_completes(
    tmp_path: Path,
) -> None:
    async def quit_then_take_off(station: StationHandle) -> None:
        await until_ready(station)
        await station.commands.put(cmd.Takeoff())
        await until(station, in_state("HOVER"), "all hovering")
        await station.commands.put(cmd.Quit())
        await asyncio.sleep(0.3)  # landing: a scripted take-off step arrives
        await station.commands.put(cmd.Takeoff())

    results, notes, _supervisor = fly_in_one_world(
        loads(TWO_DONGLES_TWO_VEHICLES.replace("FAULTS", "[]"), "two.yaml"),
        tmp_path,
        [quit_then_take_off],
    )
    assert "info: quitting: Takeoff refused" in notes[0]
    assert results[0].final_states == {"cf1": "GROUNDED", "cf2": "GROUNDED"}
    stop = results[0].safety_stop
    assert stop is not None
    assert not stop.plan.needed
