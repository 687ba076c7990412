"""The connect sequence against the simulated Crazyflie firmware, on the virtual-time loop."""

from __future__ import annotations

import asyncio
import logging
from typing import TYPE_CHECKING

import pytest

from swarmctl.config import loads
from swarmctl.errors import EncodeError, ProtocolError
from swarmctl.protocol import LogChannel, ParamChannel, Port, SourceReply
from swarmctl.radio.setup import open_schedulers
from swarmctl.runtime import run_lockstep
from swarmctl.sim.air import Air
from swarmctl.sim.radios import simulated_radios
from swarmctl.vehicle import ConnectStage, TocCache, VehicleConnection, connect_all
from tests.vehicle.fakes import SafelinkPeer, Tap, make_rig, schedulers, station_yaml

if TYPE_CHECKING:
    from pathlib import Path


async def _connect_fleet(
    cache_dir: Path | None, vehicles: int = 2
) -> tuple[dict[str, object], list[Tap], object]:
    config = loads(station_yaml(vehicles))
    air = Air()
    sim = simulated_radios(config, lockstep=True, air=air, compiled=False)
    taps = [Tap(peer) for peer in sim.fleet.vehicles]
    for tap in taps:
        air.add(tap)
    loop = asyncio.get_running_loop()
    async with open_schedulers(config, backend=sim.backend, executor=sim.executor) as radios:
        progress: set[str] = set()
        overlap = 0
        connections = [VehicleConnection(link, TocCache(cache_dir)) for link in radios[0].links]

        async def watch() -> None:
            nonlocal overlap
            while not all(c.ready for c in connections):
                progress.update(c.progress for c in connections)
                overlap += all(c.stage is ConnectStage.TOC for c in connections)
                await asyncio.sleep(0.01)

        start = loop.time()
        async with asyncio.TaskGroup() as group:
            group.create_task(watch())
            vehicles_ = [group.create_task(c.connect()) for c in connections]
        result: dict[str, object] = {
            "elapsed": loop.time() - start,
            "progress": progress,
            "overlap": overlap,
            "vehicles": [task.result() for task in vehicles_],
            "transactions": sum(link.statistics().transactions for link in radios[0].links),
        }
    return result, taps, sim.fleet


def test_vehicles_on_a_dongle_connect_concurrently_with_their_tocs() -> None:
    result, taps, fleet = run_lockstep(_connect_fleet(None))
    vehicles = result["vehicles"]
    firmware = fleet.vehicles[0]  # type: ignore[attr-defined]
    for vehicle in vehicles:  # type: ignore[attr-defined]
        assert vehicle.protocol_version == 12
        assert [i.complete_name for i in vehicle.log_toc] == [
            i.complete_name for i in firmware.log.toc_items
        ]
        assert "pid_rate.roll_kp" in vehicle.param_toc
    assert any(text.startswith("TOC ") and "/" in text for text in result["progress"])
    # no param value was downloaded during the connect
    assert all(tap.count(Port.PARAM, ParamChannel.READ) == 0 for tap in taps)
    # both TOCs were fetched at the same time, and sharing the dongle cost little extra: the
    # dongle is the bottleneck, so two take about twice one (bursts keep address switches rare)
    assert result["overlap"] > 20  # type: ignore[operator]
    single, _, _ = run_lockstep(_connect_fleet(None, vehicles=1))
    assert result["elapsed"] < 2.2 * single["elapsed"]  # type: ignore[operator]


def test_the_toc_cache_makes_the_second_connect_far_cheaper(tmp_path: Path) -> None:
    first, first_taps, _ = run_lockstep(_connect_fleet(tmp_path))
    second, second_taps, _ = run_lockstep(_connect_fleet(tmp_path))
    toc_first = sum(t.count(Port.LOG, LogChannel.TOC) + t.count(Port.PARAM, 0) for t in first_taps)
    toc_second = sum(
        t.count(Port.LOG, LogChannel.TOC) + t.count(Port.PARAM, 0) for t in second_taps
    )
    assert toc_first > 300  # every item of both TOCs, for both vehicles
    assert toc_second == 4  # the two TOC info requests per vehicle, nothing else
    assert second["transactions"] < first["transactions"] / 5  # type: ignore[operator]
    assert second["elapsed"] < first["elapsed"] / 5  # type: ignore[operator]
    assert len(TocCache(tmp_path).entries()) == 2  # one log and one param TOC (same firmware)


def test_a_corrupt_cache_is_ignored_with_a_warning_and_refetched(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    run_lockstep(_connect_fleet(tmp_path, vehicles=1))
    for entry in TocCache(tmp_path).entries():
        entry.write_text('{"format": 1, "items": [[0, 7, "oops"', encoding="utf-8")
    with caplog.at_level(logging.WARNING, logger="swarmctl.vehicle"):
        result, taps, _ = run_lockstep(_connect_fleet(tmp_path, vehicles=1))
    assert sum("ignoring the TOC cache file" in r.message for r in caplog.records) == 2
    assert taps[0].count(Port.LOG, LogChannel.TOC) > 30  # fetched again...
    log_toc = result["vehicles"][0].log_toc  # type: ignore[index]
    assert TocCache(tmp_path).load("log", log_toc.crc, len(log_toc.items)) is not None


def test_params_are_read_and_written_only_when_asked() -> None:
    async def main() -> dict[str, object]:
        config = loads(station_yaml(1))
        sim = simulated_radios(config, lockstep=True, compiled=False)
        async with open_schedulers(config, backend=sim.backend, executor=sim.executor) as radios:
            (vehicle,) = (await connect_all(radios[0].links)).values()
            before = await vehicle.read_param("pid_rate.roll_kp")
            await vehicle.write_param("pid_rate.roll_kp", 123.5)
            after = await vehicle.read_param("pid_rate.roll_kp")
            on_board = sim.fleet.vehicle("cf1").parameter("pid_rate.roll_kp")
            with pytest.raises(EncodeError, match="read-only"):
                await vehicle.write_param("cpu.id0", 1)
            with pytest.raises(EncodeError, match="not in the vehicle"):
                await vehicle.read_param("no.such")
            with pytest.raises(EncodeError):
                await vehicle.write_param("stabilizer.controller", 300)  # a u8
        return {"before": before, "after": after, "on_board": on_board}

    values = run_lockstep(main())
    assert values == {"before": 250.0, "after": 123.5, "on_board": 123.5}


def test_every_param_wire_type_reads_back() -> None:
    async def main() -> dict[str, object]:
        config = loads(station_yaml(1, extra="  test_params: true\n"))
        sim = simulated_radios(config, lockstep=True, compiled=False)
        async with open_schedulers(config, backend=sim.backend, executor=sim.executor) as radios:
            (vehicle,) = (await connect_all(radios[0].links)).values()
            names = [i.complete_name for i in vehicle.param_toc if i.group == "sim"]
            return {name: await vehicle.read_param(name) for name in names}

    assert run_lockstep(main()) == {
        "sim.i8": -8, "sim.u8": 8, "sim.i16": -1600, "sim.u16": 1600, "sim.i32": -320000,
        "sim.u32": 320000, "sim.i64": -(2**40), "sim.u64": 2**40, "sim.half": 0.5,
        "sim.float": 1.25, "sim.double": 2.5,
    }  # fmt: skip


class _Impostor(SafelinkPeer):
    """Answers the link source request, but not as a Crazyflie."""

    def on_unicast(self, packet: bytes, now: float) -> bytes | None:
        ack = super().on_unicast(packet, now)
        if self.delivered and self.delivered[-1][1][0] & 0xF3 == 0xF1:  # port 15 channel 1
            self.delivered.pop()
            self.nrf.queue_downlink(bytes((0xF1,)) + SourceReply("Acme drone").encode())
        return ack


def test_a_peer_that_is_not_a_crazyflie_is_refused() -> None:
    async def main() -> VehicleConnection:
        rig = make_rig({"A": _Impostor()})
        async with schedulers(rig, [["A"]]) as (sched,):
            connection = VehicleConnection(sched.link("A"))
            with pytest.raises(ProtocolError, match="Acme drone"):
                await connection.connect()
            with pytest.raises(ProtocolError):
                await connection.wait_ready()
        return connection

    connection = run_lockstep(main())
    assert connection.stage is ConnectStage.FAILED
    assert connection.progress.startswith("failed:")
