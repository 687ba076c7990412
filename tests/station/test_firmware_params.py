"""``control.firmware_params`` are written to every vehicle once it is connected, before it may
fly: a parameter it has is confirmed and the vehicle becomes ready; one it does not have keeps
it grounded (not ready to fly) with a one-line problem naming the parameter."""

from __future__ import annotations

import asyncio
from dataclasses import replace
from types import MappingProxyType
from typing import TYPE_CHECKING

from tests.station.flying import fly, two_config

if TYPE_CHECKING:
    from pathlib import Path

    from swarmctl.sim.world import SimWorld
    from swarmctl.station import StationHandle


def test_a_parameter_the_vehicle_has_is_written_and_an_unknown_one_keeps_it_grounded(
    tmp_path: Path,
) -> None:
    config = two_config()
    config = replace(config, control=replace(config.control, firmware_params=MappingProxyType({})))
    seen: dict[str, object] = {}

    async def script(station: StationHandle, world: SimWorld, marks: dict[str, float]) -> None:
        await asyncio.sleep(4.0)  # virtual time: both would be ready well before
        snapshot = station.snapshot()
        assert snapshot is not None
        seen.update({v.name: (v.ready, v.progress) for v in snapshot.vehicles})
        station.finish()

    good = {"stabilizer.controller": 2.0}
    flight = fly(
        replace(config, control=replace(config.control, firmware_params=MappingProxyType(good))),
        tmp_path / "good",
        script,
    )
    assert flight.error is None, flight.error
    assert all(ready for ready, _progress in seen.values()), seen

    seen.clear()
    bad = {"stabilizer.nosuch": 1.0}
    flight = fly(
        replace(config, control=replace(config.control, firmware_params=MappingProxyType(bad))),
        tmp_path / "bad",
        script,
    )
    assert flight.error is None, flight.error
    assert not any(ready for ready, _progress in seen.values()), seen
    problems = [e["text"] for e in flight.events if "control.firmware_params" in e["text"]]
    assert problems, flight.events
    assert "stabilizer.nosuch" in problems[0]
