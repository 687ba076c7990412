"""A flight log that fails mid-flight: the station alerts, flies on, and keeps the events.

The sink writes to injected raw files with room for about a second of tick rows (a disk that
fills up); the flight then takes off, hovers and lands as usual, on the virtual clock.
"""

from __future__ import annotations

from contextlib import AsyncExitStack
from typing import TYPE_CHECKING

from swarmctl import commands as cmd
from swarmctl.mocap.client import open_vrpn
from swarmctl.radio.setup import open_schedulers
from swarmctl.recording import CsvSink
from swarmctl.recording.line_file import LineFile
from swarmctl.runtime import run_lockstep
from swarmctl.sim.world import open_sim_world
from swarmctl.station import Backends, Station, StationHandle, StationResult
from swarmctl.vehicle.toc_cache import TocCache
from tests.recording.test_write_failures import SmallDisk
from tests.station.flying import in_state, one_config, until, until_ready

if TYPE_CHECKING:
    from pathlib import Path

    from swarmctl.model import SwarmSnapshot

TICK_ROOM_BYTES = 30_000
ALERT = "flight log write failed: No space left on device: recording stopped, flying on"


def _alerted(snap: SwarmSnapshot) -> bool:
    return any(a.level == "error" and a.text.startswith(ALERT) for a in snap.alerts)


def test_a_full_disk_mid_flight_alerts_and_the_flight_goes_on(tmp_path: Path) -> None:
    config = one_config()
    ticks, events = SmallDisk(TICK_ROOM_BYTES), SmallDisk(10**6)
    sink = CsvSink(LineFile(ticks), LineFile(events))
    seen: dict[str, str] = {}

    async def script(station: StationHandle) -> None:
        await until_ready(station)
        await station.commands.put(cmd.Takeoff())
        await until(station, in_state("HOVER"), "hovering", timeout_s=20)
        snap = await until(station, _alerted, "the recording alert", timeout_s=20)
        seen["state at the alert"] = snap.vehicles[0].state
        await station.commands.put(cmd.Land())
        await until(station, in_state("GROUNDED"), "landed", timeout_s=20)
        await station.commands.put(cmd.Quit())

    async def main() -> StationResult:
        async with AsyncExitStack() as stack:
            world = await stack.enter_async_context(open_sim_world(config, lockstep=True))
            radios = world.radios
            backends = Backends(
                open_mocap=lambda: open_vrpn(world.mocap, bodies=("cf1",)),
                open_radios=lambda: open_schedulers(
                    config, backend=radios.backend, executor=radios.executor
                ),
            )
            station = Station(
                config, backends, toc_cache=TocCache(tmp_path / "toc"), sink=sink, extras=[script]
            )
            return await station.run()

    result = run_lockstep(main())
    assert seen["state at the alert"] in {"HOVER", "TAKEOFF"}
    assert result.final_states == {"cf1": "GROUNDED"}
    assert {name for report in result.stop_reports for name in report.reached} == {"cf1"}
    assert [a.text for a in result.alerts if a.level == "error"] == [
        f"{ALERT}; the events go to stderr at exit"
    ]
    assert ticks.failures == 1
    assert ticks.getvalue().endswith(b"\r\n")
    report = sink.exit_report()
    dumped = report.split("follow:\n", 1)[1]
    assert ",cf1,state,HOVER -> LANDING" in dumped
    assert ",cf1,state,LANDING -> GROUNDED" in dumped
    assert "safety stop: stop setpoints to cf1" in dumped
    assert "safety stop: stop setpoints acked by cf1 (1 of 1) in " in dumped
