"""The simulated dongle's timing model against the published figures (docs/radio.md)."""

from __future__ import annotations

import pytest

from swarmctl.model import DataRate
from swarmctl.protocol.crazyradio import InlineMode, RadioModel
from swarmctl.radio.crazyradio import Crazyradio
from swarmctl.sim.air import Air
from swarmctl.sim.clock import WallClock
from swarmctl.sim.usb.backend import SimUsbBackend
from swarmctl.sim.usb.timing import PA_TIMING, datasheet_max_ack_bytes, on_air_s
from tests.radio.helpers import sim_bus
from tests.radio.peers import LinkPeer

SETPOINT = bytes(15)  # header + 14-byte legacy RPYT setpoint (crtp.md §4.1)


@pytest.mark.parametrize(
    ("rate", "size", "micros"),
    [
        (DataRate.RATE_2M, 1, 40.5),
        (DataRate.RATE_2M, 32, 164.5),
        (DataRate.RATE_1M, 1, 81.0),
        (DataRate.RATE_1M, 32, 329.0),
        (DataRate.RATE_250K, 1, 324.0),
        (DataRate.RATE_250K, 32, 1316.0),
    ],
)
def test_air_time_matches_crtp_md_section_12(rate: DataRate, size: int, micros: float) -> None:
    assert on_air_s(rate, size) * 1e6 == pytest.approx(micros)


@pytest.mark.parametrize(
    ("rate", "window_us", "largest"),
    [
        (DataRate.RATE_2M, 200, -1),
        (DataRate.RATE_2M, 250, 15),
        (DataRate.RATE_2M, 500, 32),
        (DataRate.RATE_1M, 250, 5),
        (DataRate.RATE_250K, 250, -1),
        (DataRate.RATE_250K, 500, 0),
        (DataRate.RATE_250K, 800, 7),
        (DataRate.RATE_250K, 1250, 23),
        (DataRate.RATE_250K, 1500, 32),
    ],
)
def test_datasheet_ack_window_rule(rate: DataRate, window_us: int, largest: int) -> None:
    assert datasheet_max_ack_bytes(rate, window_us) == largest


def _round_robin(radio: Crazyradio, now, vehicles: list[LinkPeer], rounds: int) -> float:  # type: ignore[no-untyped-def]
    """Seconds one round (one setpoint to every vehicle) takes, on average."""
    start = now()
    for _ in range(rounds):
        for peer in vehicles:
            radio.drain_if_needed()
            radio.configure(peer.channel, peer.datarate, peer.address)
            assert radio.send(SETPOINT).ack
    return (now() - start) / rounds


@pytest.mark.parametrize(("count", "fits"), [(1, True), (2, True), (3, True), (4, False)])
def test_a_pa_serves_three_vehicles_at_100_hz_but_not_four(count: int, fits: bool) -> None:
    vehicles = [LinkPeer(channel=20 + 10 * i) for i in range(count)]
    bus = sim_bus(peers=vehicles)
    period = _round_robin(bus.open(), bus.clock.now, vehicles, 100)
    assert (period <= 0.010) is fits
    if count > 1:  # one channel switch (≈1 ms) plus one ≈2.07 ms transaction per vehicle
        assert period / count == pytest.approx(1e-3 + 2.07e-3, rel=0.03)


def test_a_cr2_in_inline_mode_shares_about_1370_packets_among_three() -> None:
    vehicles = [LinkPeer(channel=20 + 10 * i, address=0xE7E7E7E700 + i) for i in range(3)]
    bus = sim_bus(RadioModel.CR2, peers=vehicles)
    radio = bus.open()
    radio.set_inline_mode(InlineMode.ON)
    start = bus.clock.now()
    for i in range(1500):
        peer = vehicles[i % 3]
        radio.configure(peer.channel, peer.datarate, peer.address)
        assert radio.send(b"\xff").ack
    assert 1500 / (bus.clock.now() - start) == pytest.approx(1370, rel=0.05)


def test_a_control_transfer_costs_a_millisecond() -> None:
    bus = sim_bus()
    radio = bus.open()
    start = bus.clock.now()
    for channel in range(10, 20):
        radio.set_channel(channel)
    assert bus.clock.now() - start == pytest.approx(10 * PA_TIMING.control_transfer_s)


def test_with_a_wall_clock_the_backend_really_waits() -> None:
    fake_now = [100.0]
    slept: list[float] = []

    def sleep(seconds: float) -> None:
        slept.append(seconds)
        fake_now[0] += seconds

    air = Air()
    air.add(LinkPeer())
    clock = WallClock(monotonic=lambda: fake_now[0], sleep=sleep)
    radio = Crazyradio.open(backend=SimUsbBackend(air, clock))
    radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
    slept.clear()
    for _ in range(10):
        assert radio.send(b"\xff").ack
    assert sum(slept) == pytest.approx(10 * 0.002, rel=0.01)
    assert clock.now() == pytest.approx(fake_now[0] - 100.0)
