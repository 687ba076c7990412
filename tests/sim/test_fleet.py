"""``SimFleet``: a configuration becomes physics, firmwares and air; vehicle faults happen on
time; poses come out for the VRPN server; the simulated dongle reaches the firmware."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import usb.core

from swarmctl import protocol as p
from swarmctl.config import StationConfig, loads
from swarmctl.config.schema import FaultConfig
from swarmctl.errors import ConfigError
from swarmctl.model import BROADCAST_ADDRESS, DataRate
from swarmctl.protocol.crazyradio import (
    CRAZYRADIO_PRODUCT_ID,
    CRAZYRADIO_VENDOR_ID,
    ENDPOINT_IN,
    ENDPOINT_OUT,
    VendorRequest,
)
from swarmctl.sim.air import RadioPipe
from swarmctl.sim.clock import ManualClock
from swarmctl.sim.fleet import SimFleet
from swarmctl.sim.usb.backend import sim_backend_from_config

CONFIGS = Path(__file__).resolve().parents[2] / "configs"

BASE = """
radios: [{index: 0}]
mocap: {server: "tcp://127.0.0.1:3883"}
vehicles:
  - {name: a, uri: "radio://0/80/2M/E7E7E7E701", start: [0.0, 0.0, 0.0], yaw_deg: 30}
  - {name: b, uri: "radio://0/80/2M/E7E7E7E702", start: [1.0, 0.0, 0.0]}
  - {name: c, uri: "radio://0/90/1M/E7E7E7E703", start: [0.0, 1.0, 0.0]}
sim:
  seed: 3
  vehicle: {mass_kg: 0.031, att_rp_kp: 5.5}
  bodies: [{name: hand, position: [0.0, -1.5, 1.0], yaw_deg: 90}]
"""


def _config(faults: str = "") -> StationConfig:
    text = BASE + (f"  faults:\n{faults}" if faults else "")
    return loads(text, "fleet.yaml")


def test_from_config_builds_one_firmware_per_vehicle_on_its_pipe() -> None:
    fleet = SimFleet.from_config(_config())
    assert fleet.names == ("a", "b", "c")
    assert fleet.swarm.n == 3
    assert fleet.vehicle("c").pipe == RadioPipe(90, DataRate.RATE_1M, 0xE7E7E7E703)
    assert fleet.swarm.vehicle_params(1).mass_kg == 0.031
    assert fleet.vehicle("b").parameter("pid_attitude.roll_kp") == pytest.approx(5.5)
    on_80 = fleet.air.listeners(80, DataRate.RATE_2M, 0xE7E7E7E702)
    assert on_80 == [fleet.vehicle("b")]
    assert len(fleet.air.listeners(80, DataRate.RATE_2M, BROADCAST_ADDRESS)) == 2
    assert all(v.timeline is fleet.timeline for v in fleet.vehicles)
    with pytest.raises(KeyError):
        fleet.vehicle("nobody")


def test_body_poses_give_true_poses_of_vehicles_then_static_bodies() -> None:
    fleet = SimFleet.from_config(_config())
    poses = fleet.body_poses(0.5)
    assert [name for name, _, _ in poses] == ["a", "b", "c", "hand"]
    _name, position, quaternion = poses[0]
    assert position == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    assert quaternion == pytest.approx(
        (0.0, 0.0, math.sin(math.radians(15)), math.cos(math.radians(15)))
    )
    hand, spot, turned = poses[3]
    assert (hand, spot) == ("hand", (0.0, -1.5, 1.0))
    assert turned == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))
    assert fleet.swarm.t == pytest.approx(0.5)
    assert all(isinstance(v, float) for v in position)


def test_faults_happen_at_their_time() -> None:
    faults = """\
    - {kind: weak_battery, vehicle: a, voltage_v: 3.3}
    - {kind: wind, force_n: [0.001, 0.0, 0.0], at_s: 0.2}
    - {kind: motor_failure, vehicle: b, motor: 2, at_s: 0.5}
    - {kind: silent, vehicle: c, at_s: 1.0}
    - {kind: reboot, vehicle: a, at_s: 1.5}
    - {kind: uplink_loss, vehicle: a, percent: 10}
"""
    fleet = SimFleet.from_config(_config(faults))
    a, b, c = fleet.vehicles
    assert [f.kind for f in fleet.applied] == ["weak_battery"]
    assert float(fleet.swarm.battery_terminal_v[0]) < 3.31
    assert c.on_unicast(b"\xff", 0.1) is not None
    fleet.advance(0.3)
    assert [f.kind for f in fleet.applied] == ["weak_battery", "wind"]
    fleet.advance(1.2)
    assert c.on_unicast(b"\xff", 1.2) is None  # silent from 1.0
    assert a.statistics().reboots == 0
    fleet.advance(1.6)
    assert a.statistics().reboots == 1
    assert [f.kind for f in fleet.applied][-1] == "reboot"
    assert "uplink_loss" not in {f.kind for f in fleet.applied}  # the dongle's business
    # Motor 2 of b is dead: spun up together, a and b now differ in motor force.
    for vehicle in (a, b):
        vehicle.on_unicast(p.to_packet(p.Rpyt(0.0, 0.0, 0.0, 0)).encode(), 1.61)
        vehicle.on_unicast(p.to_packet(p.Rpyt(0.0, 0.0, 0.0, 30000)).encode(), 1.62)
    fleet.advance(1.8)
    forces = fleet.swarm.motor_forces
    assert forces[1][1] == 0.0
    assert forces[1][0] > 0.01
    assert forces[0][1] > 0.01


def test_same_address_puts_a_second_firmware_on_the_other_pipe() -> None:
    fleet = SimFleet.from_config(
        _config("    - {kind: same_address, vehicle: c, other: a, at_s: 0.5}\n")
    )
    a, _, c = fleet.vehicles
    fleet.advance(0.4)
    assert fleet.air.listeners(80, DataRate.RATE_2M, a.pipe.address) == [a]
    fleet.advance(0.6)
    assert set(map(id, fleet.air.listeners(80, DataRate.RATE_2M, a.pipe.address))) == {id(a), id(c)}
    assert fleet.air.listeners(90, DataRate.RATE_1M, 0xE7E7E7E703) == []
    c.reboot(0.7)
    assert c.pipe == a.pipe  # the wrong address is stored: it survives a reboot


def test_a_fault_naming_an_unknown_vehicle_is_refused() -> None:
    fleet = SimFleet.from_config(_config())
    with pytest.raises(ConfigError, match="ghost"):
        SimFleet(
            fleet.swarm,
            fleet.names,
            fleet.bodies,
            fleet.timeline,
            fleet.vehicles,
            faults=(FaultConfig(kind="silent", vehicle="ghost"),),
        )


def test_the_simulated_dongle_reaches_the_fleet_firmware() -> None:
    config = loads((CONFIGS / "four.yaml").read_text(), "four.yaml")
    fleet = SimFleet.from_config(config)
    clock = ManualClock()
    backend = sim_backend_from_config(config, fleet.air, clock)
    device = next(
        iter(
            usb.core.find(
                find_all=True,
                idVendor=CRAZYRADIO_VENDOR_ID,
                idProduct=CRAZYRADIO_PRODUCT_ID,
                backend=backend,
            )
        )
    )
    device.set_configuration(1)
    device.ctrl_transfer(0x40, VendorRequest.SET_RADIO_CHANNEL, 80, 0, b"")
    device.ctrl_transfer(0x40, VendorRequest.SET_RADIO_ADDRESS, 0, 0, bytes.fromhex("E7E7E7E702"))
    device.write(ENDPOINT_OUT, p.to_packet(p.SourceRequest()).encode())
    device.read(ENDPOINT_IN, 64)
    replies = []
    for _ in range(30):
        device.write(ENDPOINT_OUT, b"\xff")
        answer = bytes(device.read(ENDPOINT_IN, 64))
        assert answer[0] & 0x01  # acked
        if len(answer) > 1 and not p.is_empty_ack(answer[1:]):
            replies.append(p.CrtpPacket.decode(answer[1:]))
    sources = [r for r in replies if r.port is p.Port.LINK and r.channel == 1]
    assert len(sources) == 1
    assert p.SourceReply.decode(sources[0].data).is_crazyflie
    assert fleet.vehicle("cf2").statistics().unicast_packets >= 31
    assert fleet.vehicle("cf1").statistics().unicast_packets == 0
    assert 0.0 <= fleet.timeline.now - fleet.swarm.t < 0.001  # whole physics ticks
