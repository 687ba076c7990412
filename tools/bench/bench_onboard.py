"""Onboard-mode radio benchmark: mocap frames broadcast to 49-114 vehicles, telemetry beside them.

Everything runs on the virtual-time loop (``run_lockstep``) over the simulated dongles with the
calibrated timing model (docs/radio.md "Timing model"), the real driver and the real
``RadioScheduler``; the vehicles are link-level peers (safelink from the protocol core) that
answer every poll with a 30-byte log block naming their own id, and note when their item of
each mocap frame arrived. No wall-clock time is measured: every figure is a count or a ratio.

(a) **49 vehicles on 3 Crazyradio PA** (17/16/16, one channel per dongle), 100 Hz frames of
    packed positions through ``broadcast_frame``, plus unicast polls for telemetry. Reported:
    frames whose every packet reached every vehicle of its dongle within one frame period
    (target ≥ 99 %), the telemetry rate per vehicle (target ≥ 2 Hz each), and replies delivered
    to the wrong vehicle's link (must be 0; safelink rejections are shown too).
(b) **The largest swarm 3 Crazyradio 2.0 serve with full poses at 100 Hz** leaving ≥ 2 Hz of
    telemetry per vehicle, computed from the timing model (``radio.budget``), printed, then
    flown: a vehicle counts as served when ≥ 99 % of its poses arrived within one frame period
    and its telemetry came at ≥ 2 Hz; target ≥ 90 % of the limit served.
(c) **Mocap frame in → on the wire latency** (stamp → the vehicle's item on the air) p50/p99,
    against the offboard path (``set_setpoint`` → the setpoint on the air) measured in the
    same run on the same rig: 3 vehicles on a PA, 10 on a CR2 (what offboard mode carries).

The links use ``keepalive_s = ONBOARD_KEEPALIVE_S`` (0.5 s): in onboard mode the broadcasts keep
the firmware's 1 s radio-activity timer alive (crtp.md §2.4) and no setpoint stream needs the
0.1 s keep-alive. With 0.1 s, 17 vehicles on a PA need 170 keep-alives/s, which the scheduler
sends even when they delay a frame: 87 % of frames were then on time in a 3 s run.

Run: ``.venv/bin/python tools/bench/bench_onboard.py [--seconds 5]``.
"""

from __future__ import annotations

import argparse
import asyncio
import math
from contextlib import AsyncExitStack
from dataclasses import dataclass, field

from swarmctl.config.schema import RadioConfig
from swarmctl.model import DataRate
from swarmctl.protocol import CrtpPacket, Port, Rpyt, VehicleSafelink, to_packet
from swarmctl.protocol.crazyradio import RadioModel
from swarmctl.protocol.localization import (
    PackedExternalPose,
    PackedExternalPosition,
    PackedPoseItem,
    PackedPositionItem,
    pack_external_poses,
    pack_external_positions,
)
from swarmctl.radio.base import RadioTarget, open_radio
from swarmctl.radio.budget import DONGLE_COSTS, onboard_split, onboard_vehicles_that_fit
from swarmctl.radio.executors import InlineExecutor, LoopClock
from swarmctl.radio.link import ONBOARD_KEEPALIVE_S, LinkConfig, VehicleLink
from swarmctl.radio.scheduler import RadioScheduler, open_scheduler
from swarmctl.runtime import run_lockstep
from swarmctl.sim.air import Air, RadioPipe
from swarmctl.sim.usb.backend import SimDongleSpec, SimUsbBackend

RATE = DataRate.RATE_2M
FRAME_HZ = 100.0
PERIOD_S = 1.0 / FRAME_HZ
LINK = LinkConfig(keepalive_s=ONBOARD_KEEPALIVE_S)
_LOG_DATA = CrtpPacket(Port.LOG, 2, b"").encode()[0] & 0xF3  # port 5 channel 2, link bits off


@dataclass(eq=False)
class TelemetryPeer:
    """A vehicle at the link level: safelink, a log block per poll, frame arrival times."""

    vehicle_id: int
    channel: int
    nrf: VehicleSafelink = field(default_factory=VehicleSafelink)
    frames: dict[int, float] = field(default_factory=dict)
    """Frame index → when this vehicle's item of it arrived."""
    setpoints: dict[int, float] = field(default_factory=dict)
    """Tick index (carried as thrust) → when that setpoint arrived."""
    polls: int = 0
    sent = 0

    @property
    def pipe(self) -> RadioPipe:
        """Channel, 2M, address E7E7E7E7xx with xx = the id (the packed items' id, crtp.md §5)."""
        return RadioPipe(self.channel, RATE, 0xE7E7E7E700 + self.vehicle_id)

    def on_unicast(self, packet: bytes, now: float) -> bytes | None:
        """Keep one log block queued, so every poll brings telemetry back."""
        self.polls += 1
        if self.nrf.queued < 2:  # the head stays queued until the host confirms it
            body = bytes((0, self.vehicle_id)) + self.sent.to_bytes(2, "little") + bytes(26)
            self.nrf.queue_downlink(bytes((_LOG_DATA,)) + body)
            self.sent = (self.sent + 1) & 0xFFFF
        reception = self.nrf.on_unicast(packet)
        data = reception.delivered
        if data is not None and data[0] >> 4 == Port.COMMANDER:
            self.setpoints.setdefault(int.from_bytes(data[13:15], "little"), now)
        return reception.ack

    def on_broadcast(self, packet: bytes, now: float) -> None:
        """Note the arrival of this vehicle's item; its x in mm carries the frame index."""
        frame = CrtpPacket.decode(packet)
        if frame.port != Port.LOCALIZATION:
            return
        record = (
            PackedExternalPosition.decode(frame.data)
            if frame.channel == PackedExternalPosition.CHANNEL
            else PackedExternalPose.decode(frame.data)
        )
        for item in record.items:
            if item.vehicle_id == self.vehicle_id:
                self.frames.setdefault(item.x_mm, now)


def frame_packets(ids: list[int], index: int, payload: str) -> list[CrtpPacket]:
    """One frame's packed positions or poses for ``ids``; x = the frame index in mm."""
    x = index % 30000
    if payload == "positions":
        positions = [PackedPositionItem(i, x, 0, 500) for i in ids]
        return [to_packet(p) for p in pack_external_positions(positions)]
    poses = [PackedPoseItem(i, x, 0, 500, 0) for i in ids]
    return [to_packet(p) for p in pack_external_poses(poses)]


@dataclass
class Rig:
    """Peers on simulated dongles, one running scheduler per dongle."""

    peers: list[list[TelemetryPeer]]
    schedulers: list[RadioScheduler] = field(default_factory=list)
    received: dict[int, int] = field(default_factory=dict)
    """Telemetry packets each vehicle's link delivered to its reader."""
    misdelivered: int = 0
    """Telemetry packets a link delivered that name another vehicle."""
    readers: list[asyncio.Task[None]] = field(default_factory=list)


def _peers(counts: list[int]) -> list[list[TelemetryPeer]]:
    groups, first = [], 0
    for dongle, count in enumerate(counts):
        groups.append([TelemetryPeer(first + i, 80 + 5 * dongle) for i in range(count)])
        first += count
    return groups


async def _open_rig(
    stack: AsyncExitStack, counts: list[int], model: str, tasks: asyncio.TaskGroup
) -> Rig:
    """Dongles, peers and schedulers; every link READY and read by its own task."""
    rig = Rig(_peers(counts))
    air = Air()
    for group in rig.peers:
        for peer in group:
            air.add(peer)
            rig.received[peer.vehicle_id] = 0
    clock = LoopClock(asyncio.get_running_loop().time)
    specs = [SimDongleSpec(model=RadioModel(model)) for _ in counts]
    backend = SimUsbBackend(air, clock, specs, seed=1)
    for index, group in enumerate(rig.peers):
        executor = InlineExecutor(clock.now)
        radio = await stack.enter_async_context(
            open_radio(RadioConfig(index=index), backend=backend, executor=executor)
        )
        targets = {f"cf{p.vehicle_id}": RadioTarget(p.channel, RATE, p.pipe.address) for p in group}
        rig.schedulers.append(
            await stack.enter_async_context(open_scheduler(radio, targets, config=LINK))
        )
    for sched, group in zip(rig.schedulers, rig.peers, strict=True):
        for link, peer in zip(sched.links, group, strict=True):
            await link.wait_ready()
            rig.readers.append(tasks.create_task(_read_telemetry(rig, link, peer.vehicle_id)))
    return rig


async def _read_telemetry(rig: Rig, link: VehicleLink, vehicle_id: int) -> None:
    async for packet in link:
        if packet.port == Port.LOG and packet.data[1] == vehicle_id:
            rig.received[vehicle_id] += 1
        elif packet.port == Port.LOG:
            rig.misdelivered += 1


@dataclass(frozen=True, slots=True)
class OnboardResult:
    """One onboard run."""

    vehicles: int
    frames: int
    on_time: float
    """Share of frames whose every item reached every vehicle of its dongle within a period."""
    telemetry_hz: list[float]
    polls_hz: list[float]
    misdelivered: int
    rejected: int
    dropped: int
    served: int
    """Vehicles with ≥ 99 % of their items on time and ≥ 2 Hz of telemetry."""
    latencies: list[float]
    """Stamp → arrival of each vehicle's item of each frame (s)."""
    wire_age_p99_s: float
    """The schedulers' own p99 frame age on the wire (the worst dongle)."""


async def _onboard(counts: list[int], model: str, payload: str, seconds: float) -> OnboardResult:
    loop = asyncio.get_running_loop()
    async with asyncio.TaskGroup() as tasks, AsyncExitStack() as stack:
        rig = await _open_rig(stack, counts, model, tasks)
        await asyncio.sleep(0.1)  # let the handshakes' traffic settle
        for group in rig.peers:
            for peer in group:
                peer.polls = 0
        received = dict(rig.received)
        stamps: list[float] = []
        start = loop.time()
        for index in range(round(seconds * FRAME_HZ)):
            stamp = loop.time()
            stamps.append(stamp)
            for sched, group in zip(rig.schedulers, rig.peers, strict=True):
                packets = frame_packets([p.vehicle_id for p in group], index, payload)
                sched.broadcast_frame(group[0].channel, RATE, packets, stamp=stamp)
            await asyncio.sleep(start + (index + 1) * PERIOD_S - loop.time())
        elapsed = loop.time() - start
        stats = [sched.statistics() for sched in rig.schedulers]
        for reader in rig.readers:
            reader.cancel()
    everyone = [peer for group in rig.peers for peer in group]
    late = [0] * len(stamps)
    latencies, served = [], 0
    for peer in everyone:
        on_time = 0
        for index, stamp in enumerate(stamps):
            arrival = peer.frames.get(index % 30000)
            if arrival is not None and arrival - stamp <= PERIOD_S:
                on_time += 1
                latencies.append(arrival - stamp)
            else:
                late[index] = 1
        telemetry = (rig.received[peer.vehicle_id] - received[peer.vehicle_id]) / elapsed
        served += on_time >= 0.99 * len(stamps) and telemetry >= 2.0
    return OnboardResult(
        vehicles=len(everyone),
        frames=len(stamps),
        on_time=1.0 - sum(late) / len(stamps),
        telemetry_hz=[
            (rig.received[p.vehicle_id] - received[p.vehicle_id]) / elapsed for p in everyone
        ],
        polls_hz=[peer.polls / elapsed for peer in everyone],
        misdelivered=rig.misdelivered,
        rejected=sum(v.rejected_replies for s in stats for v in s.vehicles.values()),
        dropped=sum(s.frames_dropped for s in stats),
        served=served,
        latencies=latencies,
        wire_age_p99_s=max(s.frame_age_p99_s or 0.0 for s in stats),
    )


async def _offboard(counts: list[int], model: str, seconds: float) -> list[float]:
    """The offboard path on the same kind of rig: ``set_setpoint`` → the setpoint on the air."""
    loop = asyncio.get_running_loop()
    async with asyncio.TaskGroup() as tasks, AsyncExitStack() as stack:
        rig = await _open_rig(stack, counts, model, tasks)
        await asyncio.sleep(0.1)
        submitted: list[float] = []
        start = loop.time()
        for tick in range(round(seconds * FRAME_HZ)):
            submitted.append(loop.time())
            for sched in rig.schedulers:
                for link in sched.links:
                    link.set_setpoint(to_packet(Rpyt(0.0, 0.0, 0.0, tick)))
            await asyncio.sleep(start + (tick + 1) * PERIOD_S - loop.time())
        for reader in rig.readers:
            reader.cancel()
    return [
        peer.setpoints[tick] - stamp
        for group in rig.peers
        for peer in group
        for tick, stamp in enumerate(submitted)
        if tick in peer.setpoints
    ]


def percentile(values: list[float], share: float) -> float:
    """Nearest-rank percentile (nan when empty)."""
    if not values:
        return math.nan
    ordered = sorted(values)
    return ordered[max(1, math.ceil(len(ordered) * share)) - 1]


def run_onboard(counts: list[int], model: str, payload: str, seconds: float) -> OnboardResult:
    """(a) and (b)'s core: one onboard run on the virtual-time loop."""
    return run_lockstep(_onboard(counts, model, payload, seconds))


def run_offboard(counts: list[int], model: str, seconds: float) -> list[float]:
    """(c)'s baseline: setpoint latencies on the same rig in offboard mode."""
    return run_lockstep(_offboard(counts, model, seconds))


def largest_cr2_swarm(dongles: int = 3) -> tuple[int, str]:
    """(b)'s limit from the timing model, and the computation as text."""
    cost = DONGLE_COSTS["CR2"]
    per_dongle = onboard_vehicles_that_fit(cost, FRAME_HZ, "poses")
    lines = [f"timing model, Crazyradio 2.0 inline, poses, {FRAME_HZ:g} Hz, >= 2 Hz telemetry:"]
    for count in (per_dongle, per_dongle + 1):
        load = onboard_split(cost, {(80, RATE): count}, 0.0, FRAME_HZ, "poses")
        need = load.broadcast_share + 2.0 * count * load.poll_s
        lines.append(
            f"  {count} vehicles: {load.packets_per_frame} packets/frame x "
            f"{load.frame_s / load.transfers_per_frame * 1e3:.4f} ms = {load.frame_s * 1e3:.3f} ms"
            f" ({load.broadcast_share:.1%}), + {2 * count} polls/s x {load.poll_s * 1e3:.4f} ms"
            f" = {need:.1%} of the dongle -> {'fits' if need <= 1 else 'does not fit'}"
        )
    lines.append(f"  limit: {per_dongle} per dongle x {dongles} dongles = {per_dongle * dongles}")
    return per_dongle * dongles, "\n".join(lines)


def _latency_line(label: str, values: list[float]) -> str:
    return (
        f"  {label:<34} p50 {percentile(values, 0.5) * 1e3:6.2f} ms   "
        f"p99 {percentile(values, 0.99) * 1e3:6.2f} ms   ({len(values)} packets)"
    )


def _report(title: str, result: OnboardResult) -> None:
    print(f"{title}: {result.vehicles} vehicles, {result.frames} frames")
    print(f"  frames fully on the air within one period: {result.on_time:.2%}")
    print(
        f"  telemetry per vehicle: min {min(result.telemetry_hz):.2f} Hz, mean "
        f"{sum(result.telemetry_hz) / len(result.telemetry_hz):.2f} Hz "
        f"(polls min {min(result.polls_hz):.2f} Hz)"
    )
    print(
        f"  replies to the wrong vehicle: {result.misdelivered} (safelink rejected "
        f"{result.rejected}); frames dropped: {result.dropped}; "
        f"wire age p99 {result.wire_age_p99_s * 1e3:.2f} ms"
    )


def main() -> None:
    """Run (a), (b) and (c) and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per run")
    args = parser.parse_args()
    seconds = args.seconds

    pa = run_onboard([17, 16, 16], "PA", "positions", seconds)
    _report("(a) 3 Crazyradio PA, packed positions at 100 Hz", pa)
    ok = pa.on_time >= 0.99 and min(pa.telemetry_hz) >= 2.0 and pa.misdelivered == 0
    print(f"  target >= 99 % on time, >= 2 Hz each, 0 misdelivered: {'met' if ok else 'MISSED'}")

    limit, computation = largest_cr2_swarm()
    print(f"(b) {computation}")
    per_dongle = limit // 3
    cr2 = run_onboard([per_dongle] * 3, "CR2", "poses", seconds)
    _report("    flown at the limit", cr2)
    share = cr2.served / limit
    verdict = "met" if share >= 0.9 else "MISSED"
    print(
        f"  vehicles served (>= 99 % of poses within a period, >= 2 Hz telemetry): "
        f"{cr2.served} of {limit} = {share:.1%} (target >= 90 %: {verdict})"
    )

    print("(c) mocap frame in -> on the wire, against the offboard setpoint path (same rigs):")
    for counts, model, payload in (([3], "PA", "positions"), ([10], "CR2", "poses")):
        onboard = run_onboard(counts, model, payload, seconds)
        offboard = run_offboard(counts, model, seconds)
        ratio = percentile(onboard.latencies, 0.99) / percentile(offboard, 0.99)
        print(f"  {model}, {counts[0]} vehicles:")
        print(_latency_line(f"onboard frame ({payload})", onboard.latencies))
        print(_latency_line("offboard setpoint", offboard))
        print(f"  p99 onboard / offboard = {ratio:.2f}")
    print(_latency_line("(a)'s 49 vehicles, onboard frame", pa.latencies))
    print(_latency_line("(b)'s CR2 swarm, onboard frame", cr2.latencies))


if __name__ == "__main__":
    main()
