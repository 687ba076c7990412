"""Telemetry: the log block against the simulated firmware, decoding and the 24-bit wrap."""

from __future__ import annotations

import asyncio

import pytest

from swarmctl.config import loads
from swarmctl.errors import EncodeError
from swarmctl.protocol import LOG_TIMESTAMP_MODULO, LogData, LogType, TocItem
from swarmctl.radio.setup import open_schedulers
from swarmctl.runtime import run_lockstep
from swarmctl.sim.radios import simulated_radios
from swarmctl.vehicle import (
    DEFAULT_VARIABLES,
    Telemetry,
    TimestampUnwrapper,
    connect_all,
    open_telemetry,
)
from swarmctl.vehicle.toc_cache import Toc
from tests.vehicle.fakes import station_yaml


def test_the_unwrapper_counts_past_the_24_bit_rollover() -> None:
    unwrap = TimestampUnwrapper()
    top = LOG_TIMESTAMP_MODULO
    assert unwrap(top - 20) == top - 20
    assert unwrap(top - 10) == top - 10
    assert unwrap(5) == top + 5
    assert unwrap(15) == top + 15
    assert unwrap(top - 1) == 2 * top - 1
    assert unwrap(0) == 2 * top


class _FakeVehicle:
    """Just enough of a ``Vehicle`` for decoding."""

    name = "cf1"

    def __init__(self) -> None:
        names = [name for name, _ in DEFAULT_VARIABLES]
        types = [LogType.FLOAT, LogType.FLOAT, LogType.FLOAT, LogType.FLOAT, LogType.UINT16,
                 LogType.FLOAT]  # fmt: skip
        self.log_toc = Toc(
            "log",
            1,
            tuple(
                TocItem(i, int(t), *name.split("."))
                for i, (name, t) in enumerate(zip(names, types, strict=True))
            ),
        )


def test_samples_decode_into_named_values_with_vehicle_time() -> None:
    async def main() -> Telemetry:
        telemetry = Telemetry(_FakeVehicle(), block_id=3, clock=lambda: 42.0)  # type: ignore[arg-type]
        layout = telemetry.layout
        assert layout.size == 14  # FP16 attitude and battery: 14 of 26 bytes
        for stamp in (LOG_TIMESTAMP_MODULO - 10, 90):
            values = layout.encode_values([1.5, -2.25, 179.0, 3.95, 0x41F, 38000.0])
            assert telemetry.decode(LogData(3, stamp, values).encode()) is not None
        assert telemetry.decode(LogData(4, 100, b"").encode()) is None  # another block
        assert telemetry.decode(b"\x03\x00") is None  # malformed: counted, never raised
        return telemetry

    telemetry = run_lockstep(main())
    sample = telemetry.latest
    assert sample is not None
    assert sample.vehicle_time_ms == LOG_TIMESTAMP_MODULO + 90
    assert sample.received_at == 42.0
    assert (sample.roll_deg, sample.pitch_deg, sample.yaw_deg) == (1.5, -2.25, 179.0)
    assert sample.vbat_v == pytest.approx(3.95, abs=0.002)  # FP16: 2 mV steps
    assert sample.supervisor_info == 0x41F
    assert sample.thrust == 38000.0
    assert (telemetry.samples, telemetry.rejected) == (2, 1)


def test_a_block_over_26_bytes_is_refused_before_anything_is_sent() -> None:
    async def main() -> None:
        vehicle = _FakeVehicle()
        too_much = [(name, LogType.FLOAT) for name, _ in DEFAULT_VARIABLES] * 2
        with pytest.raises(EncodeError, match="E2BIG"):
            Telemetry(vehicle, too_much)  # type: ignore[arg-type]

    run_lockstep(main())


def test_telemetry_streams_from_the_simulated_vehicle() -> None:
    async def main() -> dict[str, object]:
        config = loads(station_yaml(1))
        sim = simulated_radios(config, lockstep=True, compiled=False)
        loop = asyncio.get_running_loop()
        async with open_schedulers(config, backend=sim.backend, executor=sim.executor) as radios:
            (vehicle,) = (await connect_all(radios[0].links)).values()
            start = loop.time()
            async with open_telemetry(vehicle, period_ms=50) as telemetry:
                first = await telemetry.wait_first_sample()
                waited = loop.time() - start
                await asyncio.sleep(1.0)
                samples = telemetry.samples
                latest = telemetry.latest
            blocks_after = sim.fleet.vehicle("cf1").log.block_ids
        return {"first": first, "waited": waited, "samples": samples, "latest": latest,
                "blocks_after": blocks_after}  # fmt: skip

    result = run_lockstep(main())
    first, latest = result["first"], result["latest"]
    assert result["waited"] < 0.15  # type: ignore[operator]  # block set up + one period
    assert 19 <= result["samples"] <= 22  # type: ignore[operator]  # 20 Hz for a second
    assert 3.0 < first.vbat_v < 4.3  # type: ignore[attr-defined]
    assert first.supervisor_info is not None  # type: ignore[attr-defined]
    gap = latest.vehicle_time_ms - first.vehicle_time_ms  # type: ignore[attr-defined]
    assert gap == pytest.approx(1000, abs=60)
    assert result["blocks_after"] == ()  # stopped and deleted on exit
