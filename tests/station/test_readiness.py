"""The table's ``ready``: shown only when a take-off would really be accepted, else why not."""

from __future__ import annotations

import asyncio
from types import SimpleNamespace
from typing import Any

from swarmctl.config import load
from swarmctl.radio.link.stats import LinkCounters
from swarmctl.station.control_loop import ControlLoop
from swarmctl.station.vehicles import VehicleRuntime
from tests.station.test_control_loop import CONFIG, FakeLink, FakeMocap, FakeTelemetry, _pose


class CountedLink(FakeLink):
    def __init__(self) -> None:
        super().__init__()
        self.engine = SimpleNamespace(counters=LinkCounters())


def _loop() -> tuple[ControlLoop, list[VehicleRuntime], FakeMocap]:
    config = load(CONFIG)
    mocap = FakeMocap()
    vehicles = [VehicleRuntime(i, v, CountedLink()) for i, v in enumerate(config.vehicles)]  # type: ignore[arg-type]
    loop = ControlLoop(config, vehicles, mocap, asyncio.Queue[Any]())  # type: ignore[arg-type]
    return loop, vehicles, mocap


def _connected(vehicle: VehicleRuntime) -> None:
    vehicle.connection = SimpleNamespace(ready=True, progress="")  # type: ignore[assignment]
    vehicle.telemetry = FakeTelemetry(0.0, 0.0, 0.0, 4.1)  # type: ignore[assignment]


def test_a_vehicle_becomes_ready_step_by_step() -> None:
    loop, vehicles, mocap = _loop()
    cf1 = vehicles[0]
    snap = loop.vehicle_snapshots(0.0)[0]
    assert (snap.ready, snap.progress) == (False, "radio")
    cf1.connection = SimpleNamespace(ready=False, progress="TOC 40/152")  # type: ignore[assignment]
    assert loop.vehicle_snapshots(0.0)[0].progress == "TOC 40/152"
    _connected(cf1)
    assert loop.vehicle_snapshots(0.0)[0].progress == "yaw sync"
    for vehicle in vehicles:
        mocap.poses[vehicle.config.body] = _pose(vehicle.config.body, (0.0, 0.0, 0.0), 0.0, 0.0, 1)
    loop.tick(0.0, 0.0)  # the grounded tick does the yaw sync
    snap = loop.vehicle_snapshots(0.01)[0]
    assert (snap.ready, snap.progress, snap.state) == (True, "", "GROUNDED")
    # The other three never connected: not ready, whatever their mocap says.
    assert [s.ready for s in loop.vehicle_snapshots(0.01)[1:]] == [False] * 3


def test_stale_mocap_or_a_failed_flight_check_is_not_ready() -> None:
    loop, vehicles, mocap = _loop()
    cf1 = vehicles[0]
    _connected(cf1)
    body = cf1.config.body
    mocap.poses[body] = _pose(body, (0.0, 0.0, 0.0), 0.0, 0.0, 1)
    loop.tick(0.0, 0.0)
    assert loop.vehicle_snapshots(0.0)[0].ready
    snap = loop.vehicle_snapshots(5.0)[0]  # the same pose, five seconds later
    assert not snap.ready
    assert "not fresh" in snap.progress
    # Outside the geofence (four.yaml: x within ±2 m): the flight machine would refuse.
    mocap.poses[body] = _pose(body, (2.5, 0.0, 0.0), 0.0, 5.0, 2)
    loop.tick(5.0, 5.0)
    snap = loop.vehicle_snapshots(5.0)[0]
    assert not snap.ready
    assert snap.progress.startswith("cannot take off outside the geofence")
