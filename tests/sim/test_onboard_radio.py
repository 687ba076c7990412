"""Onboard mode end to end: the real radio driver, a simulated Crazyradio 2.0, the firmware.

What issue #15 §5 asks of the simulated firmware, each over the air as a flight would use it:
packed position broadcasts reach every vehicle on the channel and each takes only its own item
(id = the address's lowest byte); fed only by those broadcasts at 100 Hz, the estimator converges
and the high-level commander flies take-off, go-to and land; packed poses set the estimator's
attitude from the compressed quaternion; the e-stop watchdog, once armed and then starved, stops
the motors within its 1000 ms and stays locked; and a stream that stops leaves the estimator to
dead-reckon on the IMU while its variances grow, as the Kalman filter does. Lockstep virtual time.
"""

from __future__ import annotations

import asyncio
import math
from contextlib import asynccontextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pytest

from swarmctl import protocol as p
from swarmctl.config import loads
from swarmctl.model import DataRate
from swarmctl.radio.setup import open_schedulers
from swarmctl.runtime import run_lockstep
from swarmctl.sim.radios import simulated_radios
from tests.vehicle.fakes import station_yaml

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Callable, Coroutine

    from swarmctl.radio.scheduler import RadioScheduler
    from swarmctl.sim.firmware.crazyflie import SimCrazyflie
    from swarmctl.sim.swarm import SimSwarm

CHANNEL = 80
MOCAP_PERIOD = 0.01  # 100 Hz


@dataclass
class Rig:
    """One simulated Crazyradio 2.0 and its vehicles, all on one channel."""

    radio: RadioScheduler
    vehicles: list[SimCrazyflie]
    swarm: SimSwarm

    def ids(self) -> list[int]:
        """The packed-item id of every vehicle: its address's lowest byte."""
        return [v.pipe.address & 0xFF for v in self.vehicles]

    def broadcast(self, packet: p.RoutedRecord) -> None:
        """Queue one no-ack packet to every vehicle on the channel."""
        self.radio.broadcast_nowait(CHANNEL, DataRate.RATE_2M, p.to_packet(packet))

    def broadcast_positions(self) -> None:
        """The true positions of all vehicles, packed four to a packet, as mocap would."""
        items = [
            p.PackedPositionItem.from_host(ident, _vec3(self.swarm.position[v.index]))
            for ident, v in zip(self.ids(), self.vehicles, strict=True)
        ]
        for packet in p.pack_external_positions(items):
            self.broadcast(packet)

    async def to_all(self, command: p.RoutedRecord) -> None:
        """Send one acked unicast command to every vehicle."""
        for link in self.radio.links:
            await link.send(p.to_packet(command))

    def read(self, name: str) -> list[float]:
        """Firmware log variable ``name`` of every vehicle now."""
        return [v._read(name) for v in self.vehicles]


def _vec3(row: np.ndarray) -> tuple[float, float, float]:
    x, y, z = (float(c) for c in row)
    return x, y, z


def _run(n: int, body: Callable[[Rig], Coroutine[None, None, None]]) -> None:
    async def main() -> None:
        config = loads(station_yaml(n, model="CR2"))
        sim = simulated_radios(config, lockstep=True, compiled=False)
        async with open_schedulers(config, backend=sim.backend, executor=sim.executor) as radios:
            radio = radios[0]
            for link in radio.links:
                await link.wait_ready()
            vehicles = [sim.fleet.vehicle(link.name) for link in radio.links]
            await body(Rig(radio, vehicles, sim.fleet.swarm))

    run_lockstep(main())


@asynccontextmanager
async def _mocap(rig: Rig, send: Callable[[], None] | None = None) -> AsyncIterator[None]:
    """Broadcast the true positions at 100 Hz while the block runs."""
    tick = send or rig.broadcast_positions

    async def stream() -> None:
        while True:
            tick()
            await asyncio.sleep(MOCAP_PERIOD)

    task = asyncio.create_task(stream())
    try:
        yield
    finally:
        task.cancel()
        with pytest.raises(asyncio.CancelledError):
            await task


def test_a_packed_broadcast_reaches_every_vehicle_and_each_takes_its_own_item() -> None:
    places = [(1.0, 2.0, 0.5), (-1.0, 0.25, 0.75), (0.5, -0.5, 1.25), (2.0, 1.5, 0.0)]

    async def body(rig: Rig) -> None:
        assert rig.ids() == [1, 2, 3, 4]
        # Reversed order and an id nobody has: a vehicle picks its item, wherever it sits.
        items = [
            p.PackedPositionItem.from_host(i, at)
            for i, at in zip((4, 3, 2, 1), places, strict=True)
        ]
        stranger = p.PackedPositionItem.from_host(9, (5.0, 5.0, 5.0))
        packets = p.pack_external_positions([*items, stranger])
        assert len(packets) == 2  # four items fill the first packet
        before = rig.read("radio.numRxBc")
        for packet in packets:
            rig.broadcast(packet)
        await asyncio.sleep(0.1)
        estimates = rig.swarm.position_estimate
        for k in range(4):
            assert estimates[k] == pytest.approx(places[3 - k], abs=0.002)
        assert rig.read("locSrv.x") == pytest.approx([places[3 - k][0] for k in range(4)])
        received = [
            after - was for after, was in zip(rig.read("radio.numRxBc"), before, strict=True)
        ]
        assert received == [6.0] * 4  # two packets, each sent three times: no ack to wait for
        assert all(v.statistics().broadcast_packets == 6 for v in rig.vehicles)

    _run(4, body)


def test_broadcast_extpos_alone_lets_the_planner_take_off_go_to_and_land_every_vehicle() -> None:
    async def body(rig: Rig) -> None:
        start = np.array(rig.swarm.position)
        variances = ("kalman.varX", "kalman.varY", "kalman.varZ")
        at_boot = {name: rig.read(name) for name in variances}
        async with _mocap(rig):
            await asyncio.sleep(1.0)
            for name in variances:
                assert all(v > 1e-2 for v in at_boot[name])
                assert all(v < 1e-3 for v in rig.read(name)), name
            await rig.to_all(p.HlTakeoff(0.5, 2.0, use_current_yaw=True))
            await asyncio.sleep(3.0)
            assert rig.swarm.position[:, 2] == pytest.approx([0.5] * 4, abs=0.06)
            targets = start + np.array([0.3, 0.4, 0.8])
            for link, (x, y, z) in zip(rig.radio.links, targets, strict=True):
                await link.send(p.to_packet(p.HlGoTo(float(x), float(y), float(z), 0.0, 2.0)))
            await asyncio.sleep(5.0)
            assert np.abs(rig.swarm.position - targets).max() < 0.05
            assert np.abs(rig.swarm.position_estimate - rig.swarm.position).max() < 0.01
            await rig.to_all(p.HlLand(0.0, 2.0))
            await asyncio.sleep(3.0)
        assert rig.swarm.position[:, 2] == pytest.approx([0.0] * 4, abs=0.01)
        assert np.all(rig.swarm.motor_pwm == 0.0)  # a finished landing stops the planner
        assert all(v.statistics().unicast_packets > 0 for v in rig.vehicles)

    _run(4, body)


def _yaw_quaternion(yaw_deg: float) -> tuple[float, float, float, float]:
    half = math.radians(yaw_deg) / 2.0
    return (0.0, 0.0, math.sin(half), math.cos(half))


def test_packed_poses_set_the_estimators_attitude_from_the_compressed_quaternion() -> None:
    headings = (30.0, -135.0)  # the mocap frame's headings, not the power-on ones (0°)

    def poses(rig: Rig) -> Callable[[], None]:
        def send() -> None:
            items = [
                p.PackedPoseItem.from_host(
                    ident, _vec3(rig.swarm.position[v.index]), _yaw_quaternion(heading)
                )
                for ident, v, heading in zip(rig.ids(), rig.vehicles, headings, strict=True)
            ]
            for packet in p.pack_external_poses(items):
                rig.broadcast(packet)

        return send

    async def body(rig: Rig) -> None:
        assert rig.read("stateEstimate.yaw") == pytest.approx([0.0, 0.0], abs=0.5)
        attitude_at_boot = rig.read("kalman.varD2")
        async with _mocap(rig, poses(rig)):
            await asyncio.sleep(0.5)
        assert rig.read("stateEstimate.yaw") == pytest.approx(headings, abs=0.5)
        # The quaternion as the firmware decompresses it: 9-bit magnitudes, largest rebuilt.
        for k, heading in enumerate(headings):
            wire = p.decompress_quaternion(p.compress_quaternion(_yaw_quaternion(heading)))
            logged = [rig.read(f"locSrv.q{c}")[k] for c in "xyzw"]
            assert logged == pytest.approx(wire, abs=1e-6)
            assert logged != pytest.approx(_yaw_quaternion(heading), abs=1e-6)
        assert all(
            v < was / 10 for v, was in zip(rig.read("kalman.varD2"), attitude_at_boot, strict=True)
        )
        assert rig.swarm.position_estimate == pytest.approx(rig.swarm.position, abs=0.002)

    _run(2, body)


@pytest.mark.parametrize(
    "keepalive",
    [p.EmergencyStopWatchdog(), p.LegacyEmergencyStopWatchdog()],
    ids=["supervisor-port", "legacy-localization"],
)
def test_a_starved_estop_watchdog_stops_the_motors_within_a_second_and_stays_locked(
    keepalive: p.RoutedRecord,
) -> None:
    async def body(rig: Rig) -> None:
        loop = asyncio.get_running_loop()
        async with _mocap(rig):
            await asyncio.sleep(0.5)
            await rig.to_all(p.HlTakeoff(0.5, 1.5, use_current_yaw=True))
            for _ in range(8):  # kicked every 0.4 s for 3.2 s: it never fires
                await rig.to_all(keepalive)
                await asyncio.sleep(0.4)
            assert np.all(rig.swarm.motor_pwm > 0.0)
            await rig.to_all(keepalive)
            last_kick = loop.time()
            for _ in range(300):  # 3 s at most, in 10 ms steps
                if np.all(rig.swarm.motor_pwm == 0.0):
                    break
                await asyncio.sleep(0.01)
            stopped_after = loop.time() - last_kick
            # 1000 ms, seen by the 25 Hz supervisor, plus the packet's own trip
            assert 1.0 <= stopped_after <= 1.0 + 0.04 + 0.02
            bits = [p.SupervisorInfo.from_bitfield(int(b)) for b in rig.read("supervisor.info")]
            assert all(b.is_locked and not b.is_armed for b in bits)
            # Latched: neither keepalives nor a new take-off bring the motors back.
            await rig.to_all(keepalive)
            for link in rig.radio.links:
                reply = await link.request(
                    p.to_packet(p.HlTakeoff(0.5, 1.0)),
                    lambda r: r.port is p.Port.HIGH_LEVEL,
                )
                assert p.HighLevelReply.decode(reply.data).errno == p.Errno.EBUSY
            await asyncio.sleep(1.5)
            assert np.all(rig.swarm.motor_pwm == 0.0)
            assert all(p.SupervisorInfo.from_bitfield(int(b)).is_locked
                       for b in rig.read("supervisor.info"))  # fmt: skip

    _run(2, body)


def test_when_the_broadcast_stops_the_estimate_dead_reckons_and_its_variances_grow() -> None:
    async def body(rig: Rig) -> None:
        async with _mocap(rig):
            await asyncio.sleep(0.5)
            await rig.to_all(p.HlTakeoff(0.5, 2.0, use_current_yaw=True))
            await asyncio.sleep(4.0)
        hover = np.array(rig.swarm.position)
        names = ("kalman.varX", "kalman.varZ", "kalman.varPX", "kalman.varPZ")
        fed = {name: rig.read(name) for name in names}
        for _ in range(6):
            await asyncio.sleep(0.5)
            # The IMU carries the estimate: it stays with the body (no fly-away)...
            assert np.abs(rig.swarm.position_estimate - rig.swarm.position).max() < 0.06
            assert np.abs(rig.swarm.position - hover).max() < 0.1
        # ... while the filter's uncertainty grows without measurements.
        for name in names:
            assert all(
                now > 10 * was for now, was in zip(rig.read(name), fed[name], strict=True)
            ), name
        bits = [p.SupervisorInfo.from_bitfield(int(b)) for b in rig.read("supervisor.info")]
        assert all(b.is_flying for b in bits)  # the firmware keeps flying on its estimate

    _run(2, body)
