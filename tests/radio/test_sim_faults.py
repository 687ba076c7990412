"""Link and dongle faults of the simulated Crazyradio: loss, bursts, latency, unplug, config."""

from __future__ import annotations

from types import MappingProxyType

import pytest

from swarmctl.config.schema import (
    FaultConfig,
    GainProfile,
    MocapConfig,
    PidGains,
    RadioConfig,
    SimConfig,
    StationConfig,
    VehicleConfig,
)
from swarmctl.errors import RadioNotFound, RadioTimeout, RadioUnplugged
from swarmctl.model import DataRate, parse_radio_uri
from swarmctl.protocol.crazyradio import RadioModel
from swarmctl.radio.crazyradio import find_crazyradios
from swarmctl.sim.air import Air, RadioPipe
from swarmctl.sim.clock import ManualClock
from swarmctl.sim.usb.backend import SimDongleSpec, sim_backend_from_config
from swarmctl.sim.usb.faults import DongleFaults, LinkFaults, dongle_faults_from_config
from tests.radio.helpers import sim_bus
from tests.radio.peers import LinkPeer

PIPE = RadioPipe(80, DataRate.RATE_2M, 0xE7E7E7E7E7)


def _with(faults: LinkFaults, *, model: RadioModel = RadioModel.PA) -> SimDongleSpec:
    return SimDongleSpec(model=model, faults=DongleFaults().with_link(PIPE, faults))


def _ack_rate(radio_sends: list[bool]) -> float:
    return sum(radio_sends) / len(radio_sends)


@pytest.mark.parametrize("kind", ["uplink_loss", "ack_loss"])
def test_thirty_percent_loss_gives_seventy_percent_acks_with_arc_0(kind: str) -> None:
    peer = LinkPeer()
    bus = sim_bus(_with(LinkFaults(**{kind: 0.30})), peers=[peer], seed=7)
    radio = bus.open()
    radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
    radio.set_arc(0)
    acks = [radio.send(b"\xff").ack for _ in range(3000)]
    assert _ack_rate(acks) == pytest.approx(0.70, abs=0.03)
    delivered = len(peer.received)
    if kind == "ack_loss":
        assert delivered == 3000  # the vehicle got every packet; only its acks were lost
    else:
        assert delivered == pytest.approx(0.70 * 3000, rel=0.05)


def test_retries_hide_most_of_the_loss() -> None:
    bus = sim_bus(_with(LinkFaults(uplink_loss=0.30)), seed=3)
    radio = bus.open()
    radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
    results = [radio.send(b"\xff") for _ in range(3000)]
    assert _ack_rate([r.ack for r in results]) == pytest.approx(1 - 0.3**4, abs=0.01)
    first_try = sum(r.ack and r.retries == 0 for r in results) / len(results)
    assert first_try == pytest.approx(0.70, abs=0.03)


def test_runs_with_the_same_seed_are_identical() -> None:
    def run(seed: int) -> list[int]:
        radio = sim_bus(_with(LinkFaults(uplink_loss=0.5)), seed=seed).open()
        radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
        return [radio.send(b"\xff").retries for _ in range(200)]

    assert run(1) == run(1)
    assert run(1) != run(2)


def test_burst_loss_drops_everything_inside_its_window() -> None:
    bus = sim_bus(_with(LinkFaults(bursts=((0.5, 1.0),))))
    radio = bus.open()
    radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
    outcomes: list[tuple[float, bool]] = []
    while bus.clock.now() < 1.5:
        outcomes.append((bus.clock.now(), radio.send(b"\xff").ack))
    inside = [ack for t, ack in outcomes if 0.51 < t < 0.99]
    outside = [ack for t, ack in outcomes if t < 0.49 or t > 1.01]
    assert inside
    assert not any(inside)
    assert all(outside)


def test_extra_latency_slows_every_transaction() -> None:
    bus = sim_bus(_with(LinkFaults(extra_latency_s=0.005)))
    radio = bus.open()
    radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
    start = bus.clock.now()
    for _ in range(100):
        assert radio.send(b"\xff").ack
    assert (bus.clock.now() - start) / 100 == pytest.approx(0.002 + 0.005, rel=0.02)


def test_latency_beyond_the_read_timeout_leaves_a_stale_reply_that_drain_removes() -> None:
    bus = sim_bus(_with(LinkFaults(extra_latency_s=0.005)))
    radio = bus.open(timeout_ms=2)
    radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
    with pytest.raises(RadioTimeout):
        radio.send(b"\xff")
    assert radio.drain_if_needed() == 1
    assert radio.statistics().timeouts == 1


def test_unplug_at_a_time() -> None:
    bus = sim_bus(SimDongleSpec(faults=DongleFaults(unplug_at_s=0.5)))
    radio = bus.open()
    radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
    for _ in range(10):
        assert radio.send(b"\xff").ack
    bus.clock.sleep_until(0.499)
    with pytest.raises(RadioUnplugged):
        radio.send(b"\xff")  # the dongle leaves the bus in the middle of this transaction
    assert bus.clock.now() == pytest.approx(0.5)
    assert find_crazyradios(bus.backend) == []
    with pytest.raises(RadioNotFound):
        bus.open()
    radio.close()


def test_faults_from_config() -> None:
    vehicles = [
        _vehicle("a", "radio://0/80/2M/E7E7E7E7E7"),
        _vehicle("b", "radio://0/81/1M/E7E7E7E702"),
    ]
    faults = [
        FaultConfig("uplink_loss", vehicle="a", params=MappingProxyType({"percent": 30.0})),
        FaultConfig("uplink_loss", vehicle="a", params=MappingProxyType({"percent": 50.0})),
        FaultConfig("late_ack", vehicle="b", params=MappingProxyType({"percent": 10.0})),
        FaultConfig("latency", vehicle="b", params=MappingProxyType({"ms": 20.0})),
        FaultConfig(
            "burst_loss", at_s=2.0, vehicle="a", params=MappingProxyType({"duration_s": 0.5})
        ),
        FaultConfig("ack_loss", vehicle="elsewhere", params=MappingProxyType({"percent": 99.0})),
        FaultConfig("unplug", at_s=9.0, radio=0),
        FaultConfig("unplug", at_s=4.0, radio=0),
        FaultConfig("unplug", at_s=1.0, radio=1),
        FaultConfig("wind", params=MappingProxyType({"force_n": (0.1, 0.0, 0.0)})),
    ]
    result = dongle_faults_from_config(faults, vehicles, radio_index=0)
    a = result.for_pipe(RadioPipe(80, DataRate.RATE_2M, 0xE7E7E7E7E7))
    b = result.for_pipe(RadioPipe(81, DataRate.RATE_1M, 0xE7E7E7E702))
    assert a.uplink_loss == pytest.approx(1 - 0.7 * 0.5)
    assert a.bursts == ((2.0, 2.5),)
    assert (b.late_ack, b.extra_latency_s) == (pytest.approx(0.10), pytest.approx(0.020))
    assert len(result.links) == 2
    assert result.unplug_at_s == 4.0


def test_backend_from_config_builds_one_dongle_per_radio_index() -> None:
    config = StationConfig(
        source="test.yaml",
        radios=(RadioConfig(index=0), RadioConfig(index=2, serial="E7E7E7E7E7AA")),
        vehicles=(_vehicle("a", "radio://2/80/2M/E7E7E7E7E7"),),
        mocap=MocapConfig(server="localhost", host="localhost", port=3883, tcp_only=False),
        profiles=MappingProxyType({}),
        sim=SimConfig(
            dongle_model="PA",
            dongle_models=MappingProxyType({2: "CR2"}),
            faults=(FaultConfig("unplug", at_s=3.0, radio=2),),
        ),
    )
    backend = sim_backend_from_config(config, Air(), ManualClock())
    infos = find_crazyradios(backend)
    assert [(i.model, i.serial) for i in infos] == [
        (RadioModel.PA, "CAFE000000"),
        (RadioModel.PA, "CAFE000001"),
        (RadioModel.CR2, "E7E7E7E7E7AA"),
    ]
    assert backend.dongles[2].unplug_at_s == 3.0


def _vehicle(name: str, uri: str) -> VehicleConfig:
    gains = PidGains(1.0, 0.0, 0.0)
    profile = GainProfile(name="p", xy=gains, z=gains, yaw=gains, hover_thrust=36000)
    return VehicleConfig(
        name=name, uri=parse_radio_uri(uri), body=name, start=(0.0, 0.0, 0.0),
        start_yaw_deg=0.0, gains=profile,
    )  # fmt: skip
