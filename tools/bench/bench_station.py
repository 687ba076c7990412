"""Station performance: CPU per vehicle-tick, mocap-to-dongle latency, lockstep speed.

Three measurements (run ``.venv/bin/python tools/bench/bench_station.py [--quick]``):

(a) ``tick``: one mocap frame of 4, 16 and 49 hovering vehicles as the station handles it —
    the shell's per-tick telemetry check, ``SwarmCore.handle(PoseFrame)`` on a fresh noisy
    frame, and the outputs carried out as ``Station._feed`` does (offboard: setpoints to fake
    links; onboard, ``control.mode: onboard``: frame broadcasts and commands through
    ``send_onboard`` to fake schedulers that encode and keep them; both: records formatted
    into CSV rows by a ``CsvSink`` over ``StringIO``). Both modes on the same swarms and
    frames, interleaved in ``--rounds`` rounds, medians: µs per vehicle-frame, the ratio
    onboard/offboard (issue #15: ≤ 1) and offboard against the naive baseline of
    ``bench_control.py`` (the four scalar PIDs of every vehicle in a plain Python loop — the
    seed's per-vehicle callback, which does no flight logic and no logging at all).
    Target: ≤ 20 µs per vehicle-frame.
(b) ``latency``: a real-time 4-vehicle flight against the simulated hardware (worker-thread
    dongles, loopback VRPN), from the moment a mocap frame was received to the moment the
    setpoint computed from it is handed to the dongle (``RadioLink.send`` called by the
    scheduler), p50/p99. Target: p99 ≤ 2 ms.
(c) ``lockstep``: a 4-vehicle lockstep flight (take off, hover, land) on the virtual-time loop;
    simulated seconds per wall second, with startup (imports, numba cache) excluded: a short
    warm-up flight runs first, then the best of ``--repeat`` flights (by CPU time) is reported.
    Target (issue #7): ≥ 50× real time.

Process CPU time is used for (a), so other load on the machine disturbs it less.
"""

from __future__ import annotations

import argparse
import asyncio
import bisect
import collections
import csv
import io
import statistics
import sys
import tempfile
import time
from contextlib import AsyncExitStack, asynccontextmanager
from dataclasses import dataclass, replace
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from swarmctl import commands as cmd
from swarmctl.config import ControlMode, ControlModeConfig, load
from swarmctl.core import (
    BroadcastCommand,
    BroadcastFrame,
    LinkStatus,
    PoseFrame,
    SendCommands,
    SendSetpoints,
    SwarmCore,
    WriteRecord,
)
from swarmctl.flight import TakeoffDone, TakeoffRequested
from swarmctl.mocap.bodies import BodyPose
from swarmctl.radio.link import LinkState
from swarmctl.recording.csv_sink import CsvSink
from swarmctl.recording.records import TickRecord
from swarmctl.station.sending import send_onboard
from swarmctl.station.vehicles import VehicleRuntime
from swarmctl.vehicle.telemetry import TelemetrySample

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Mapping, Sequence

    from swarmctl.config.schema import StationConfig
    from swarmctl.model import Vec3
    from swarmctl.protocol import CrtpPacket
    from swarmctl.radio.scheduler import RadioScheduler

sys.path.insert(0, str(Path(__file__).parent))
from bench_control import PROFILE, ScalarPid, naive_tick

CONFIG_PATH = Path(__file__).resolve().parents[2] / "configs" / "four.yaml"
SIZES = (4, 16, 49)
PERIOD_S = 0.01


# -- (a) station CPU per vehicle-tick -----------------------------------------------------------


class FakeLink:
    """A ready link that encodes what it is given (as ``VehicleLink`` does) and keeps it."""

    state = LinkState.READY
    lost_reason = None
    name = "fake"

    def __init__(self) -> None:
        self.last: bytes = b""
        self.commands = 0

    def set_setpoint(self, packet: CrtpPacket) -> None:
        self.last = packet.encode()

    def send_nowait(self, packet: CrtpPacket, priority: Any) -> None:
        self.last = packet.encode()
        self.commands += 1


class FakeScheduler:
    """A dongle's scheduler that takes onboard broadcasts as ``RadioScheduler`` does (each
    frame's packets encoded on arrival) and records them: frames and commands per pipe."""

    error = None

    def __init__(self) -> None:
        self.frames: dict[tuple[int, Any], list[bytes]] = {}
        self.frame_count = 0
        self.commands = 0

    def broadcast_frame(
        self, channel: int, datarate: Any, packets: Sequence[CrtpPacket], *, stamp: float
    ) -> None:
        self.frames[channel, datarate] = [packet.encode() for packet in packets]
        self.frame_count += 1

    def broadcast_nowait(self, channel: int, datarate: Any, packet: CrtpPacket,
                         *, repeat: int = 3, priority: Any = None) -> None:  # fmt: skip
        packet.encode()
        self.commands += 1


class FakeTelemetry:
    """Holds one telemetry sample, as a running ``Telemetry`` would (onboard: with the
    vehicle's own estimate and target, ``ONBOARD_VARIABLES``)."""

    def __init__(self, yaw_deg: float, position: Vec3 | None = None) -> None:
        values = {
            "stabilizer.roll": 0.1,
            "stabilizer.pitch": -0.2,
            "stabilizer.yaw": yaw_deg,
            "pm.vbat": 3.9,
        }
        if position is not None:
            for axis, value in zip("xyz", position, strict=True):
                values[f"stateEstimate.{axis}"] = value
                values[f"ctrltarget.{axis}"] = value
        self.latest = TelemetrySample(
            vehicle_time_ms=0, received_at=0.0, values=MappingProxyType(values)
        )


def swarm_config(n: int, *, onboard: bool = False) -> StationConfig:
    """``configs/four.yaml`` grown (or cut) to ``n`` vehicles on a 0.4 m grid, no gestures;
    ``onboard``: the same swarm in ``control.mode: onboard``.

    The grid (7 × 7 at most, 2.4 m across) is centred on the origin so that every vehicle
    starts inside the ±2 m geofence and really hovers: a vehicle outside it is refused take-off
    and would be timed grounded, which costs less.
    """
    base = load(CONFIG_PATH)
    template = base.vehicles[0]
    vehicles = []
    for i in range(n):
        uri = replace(template.uri, address=0xE7E7E7E700 + i)
        start = (0.4 * (i % 7) - 1.2, 0.4 * (i // 7) - 1.2, 0.0)
        vehicles.append(replace(template, name=f"cf{i}", body=f"cf{i}", uri=uri, start=start))
    flight = replace(base.flight, gesture=None)
    config = replace(base, vehicles=tuple(vehicles), flight=flight)
    if onboard:
        control = ControlModeConfig(mode=ControlMode.ONBOARD, broadcast=config.control.broadcast)
        config = replace(config, control=control)
    return config


def _pose(name: str, position: Vec3, now: float, seq: int) -> BodyPose:
    return BodyPose(name, position, (0.0, 0.0, 0.0, 1.0), 0.0, now, now, seq)


class TickBench:
    """One hovering swarm in one mode, ticked as the station ticks it; ``run`` times a batch.

    Both modes carry out every output the way ``Station._feed`` does: offboard, setpoints to
    the links; onboard, frame broadcasts and commands through ``station.sending.send_onboard``
    to fake schedulers and links; in both, every record into CSV rows by a ``CsvSink``.
    """

    def __init__(self, n: int, *, onboard: bool) -> None:
        config = swarm_config(n, onboard=onboard)
        self.config = config
        self.links = [FakeLink() for _ in config.vehicles]
        vehicles = [
            VehicleRuntime(i, v, self.links[i], onboard=onboard)  # type: ignore[arg-type]
            for i, v in enumerate(config.vehicles)
        ]
        for vehicle, v in zip(vehicles, config.vehicles, strict=True):
            hover = (v.start[0], v.start[1], 0.5) if onboard else None
            vehicle.telemetry = FakeTelemetry(0.0, hover)  # type: ignore[assignment]
        self.vehicles = vehicles
        self.radios = {r.index: FakeScheduler() for r in config.radios}
        core = SwarmCore(config, -1.0, time.perf_counter)
        self.core = core
        self.sink = CsvSink(io.StringIO(), io.StringIO(), flush_period_s=1e9)
        self.bodies = [v.body for v in config.vehicles]
        self.ticks = 0
        ground = {
            v.body: _pose(v.body, (v.start[0], v.start[1], 0.02), 0.0, 1) for v in config.vehicles
        }
        for i in range(n):  # connected, as the station reports it once the connect is done
            self.feed(LinkStatus(i, "ready", ""), 0.0)
        self.tick(ground, 0.0)  # grounded: yaw sync happens
        core.pilot.broadcast(TakeoffRequested(), 0.0)
        core.pilot.broadcast(TakeoffDone(), 0.0)
        for scheduler in self.radios.values():
            scheduler.frame_count = 0  # the grounded frame's: ``check`` counts the timed ones

    def feed(self, event: Any, now: float) -> None:
        """What ``Station._feed`` does with the outputs the benchmark's ticks give."""
        vehicles, sink, lost = self.vehicles, self.sink, LinkState.LOST
        for output in self.core.handle(event, now):
            if isinstance(output, SendSetpoints):
                for vehicle, packet in zip(vehicles, output.packets, strict=True):
                    link = vehicle.link
                    if link.state is not lost:
                        link.set_setpoint(packet)
            elif isinstance(output, WriteRecord):
                sink.write(output.record)
            elif isinstance(output, BroadcastFrame | BroadcastCommand | SendCommands):
                send_onboard(output, self.radios, vehicles)  # type: ignore[arg-type]

    def tick(self, frame: Mapping[str, BodyPose], now: float) -> None:
        """What the station's frame task does: new telemetry first, then the frame."""
        for vehicle in self.vehicles:
            reading = vehicle.new_telemetry()
            if reading is not None:
                self.feed(reading, now)
        self.feed(PoseFrame(frame), now)

    def run(self, frames: Sequence[Sequence[Vec3]]) -> float:
        """Tick once per frame of positions; µs of process CPU per vehicle-tick."""
        total = 0.0
        bodies = self.bodies
        for frame in frames:
            self.ticks += 1
            k = self.ticks
            now = k * PERIOD_S
            poses = {b: _pose(b, frame[i], now, k + 1) for i, b in enumerate(bodies)}
            start = time.process_time()
            self.tick(poses, now)
            total += time.process_time() - start
            self.sink.flush()  # not timed: the OS write is the file's business
        self.check()
        return total / len(frames) / len(bodies) * 1e6

    def check(self) -> None:
        """Raise unless the swarm hovers and (onboard) every frame was broadcast."""
        core = self.core
        assert core.last_tick is not None
        states = {state.name for state in core.last_tick.states}
        if states != {"HOVER"} or not core.ready:
            raise RuntimeError(f"the benchmark swarm should hover, but its states are {states}")
        if core.onboard is not None:
            pipes = {(r.radio, r.channel, r.datarate) for r in core.onboard.routes}
            sent = sum(s.frame_count for s in self.radios.values())
            if sent != len(pipes) * self.ticks:
                raise RuntimeError(f"{sent} frame broadcasts for {self.ticks} frames")


def hover_frames(config: StationConfig, ticks: int, rng: np.random.Generator) -> list[list[Vec3]]:
    """``ticks`` frames of noisy hover positions (σ 0.5 mm) for ``config``'s vehicles."""
    hover = np.array([(v.start[0], v.start[1], 0.5) for v in config.vehicles])
    noise = rng.normal(0.0, 0.0005, size=(ticks, len(hover), 3))
    return [[tuple(row) for row in (hover + noise[k]).tolist()] for k in range(ticks)]


@dataclass(frozen=True, slots=True)
class ModeTiming:
    """Median µs per vehicle-frame of each mode over interleaved rounds, for one swarm."""

    n: int
    offboard_us: float
    onboard_us: float

    @property
    def ratio(self) -> float:
        """Onboard over offboard (issue #15: ≤ 1)."""
        return self.onboard_us / self.offboard_us


def bench_modes(n: int, ticks: int, rounds: int, rng: np.random.Generator) -> ModeTiming:
    """Both modes on the same swarm and the same frames, interleaved: each round ticks both
    benches over a fresh batch of frames, in alternating order; medians over the rounds."""
    offboard, onboard = TickBench(n, onboard=False), TickBench(n, onboard=True)
    times: dict[bool, list[float]] = {False: [], True: []}
    for k in range(rounds):
        frames = hover_frames(offboard.config, ticks, rng)
        order = (offboard, onboard) if k % 2 == 0 else (onboard, offboard)
        for bench in order:
            times[bench is onboard].append(bench.run(frames))
    return ModeTiming(n, statistics.median(times[False]), statistics.median(times[True]))


def bench_naive(n: int, ticks: int, rng: np.random.Generator) -> float:
    """µs per vehicle-tick of the naive per-vehicle PID loop (``bench_control.naive_tick``)."""
    pids = [
        [ScalarPid(PROFILE.xy), ScalarPid(PROFILE.xy), ScalarPid(PROFILE.z), ScalarPid(PROFILE.yaw)]
        for _ in range(n)
    ]
    sp = np.zeros((n, 3))
    positions = rng.normal(0.0, 0.0005, size=(ticks, n, 3))
    yaws = np.zeros(n)
    start = time.process_time()
    for k in range(ticks):
        naive_tick(pids, positions[k], yaws, sp)
    return (time.process_time() - start) / ticks / n * 1e6


def report_ticks(ticks: int, rounds: int) -> list[ModeTiming]:
    """Print (and return) both modes' µs per vehicle-frame, with the naive baseline."""
    rng = np.random.default_rng(0)
    print(f"(a) station CPU per vehicle-frame, tick + outputs + records, offboard and onboard"
          f" interleaved ({rounds} rounds of {ticks} frames, medians)")  # fmt: skip
    print(f"{'N':>4} {'offboard µs':>12} {'onboard µs':>11} {'on/off':>7} {'naive µs':>9}"
          f" {'off/naive':>10} {'offboard/tick':>14}")  # fmt: skip
    timings = []
    for n in SIZES:
        timing = bench_modes(n, ticks, rounds, rng)
        naive = statistics.median(bench_naive(n, ticks, rng) for _ in range(3))
        print(
            f"{n:>4} {timing.offboard_us:>12.1f} {timing.onboard_us:>11.1f}"
            f" {timing.ratio:>6.2f}x {naive:>9.1f} {timing.offboard_us / naive:>9.1f}x"
            f" {timing.offboard_us * n / 1000:>12.3f}ms"
        )
        timings.append(timing)
    return timings


# -- (b) mocap frame → setpoint handed to the dongle --------------------------------------------


@dataclass(slots=True)
class SendLog:
    """Times at which setpoint packets were handed to a dongle, per vehicle address."""

    sends: dict[int, list[float]]


class RecordingRadio:
    """Wraps a scheduler's ``RadioLink``; notes when each setpoint (port 3) goes to the dongle."""

    def __init__(self, inner: Any, log: SendLog, clock: Any) -> None:
        self._inner = inner
        self._log = log
        self._clock = clock

    def __getattr__(self, name: str) -> Any:
        return getattr(self._inner, name)

    async def send(self, target: Any, payload: bytes) -> Any:
        if len(payload) == 15 and payload[0] >> 4 == 3:  # commander RPYT (crtp.md §4.1)
            self._log.sends.setdefault(target.address, []).append(self._clock())
        return await self._inner.send(target, payload)


async def _fly(config: StationConfig, *, lockstep: bool, hover_s: float, log: SendLog | None,
               ticks_csv: io.StringIO) -> float:  # fmt: skip
    """Fly take off → hover → land with the station; return the simulated flight duration."""
    from swarmctl.mocap.client import open_vrpn
    from swarmctl.radio.setup import open_schedulers
    from swarmctl.sim.world import open_sim_world
    from swarmctl.station import Backends, Station, StationHandle
    from swarmctl.vehicle.toc_cache import TocCache

    loop = asyncio.get_running_loop()

    async def script(station: StationHandle) -> None:
        while True:
            snap = station.snapshot()
            if snap and all(v.progress == "" for v in snap.vehicles):
                break
            await asyncio.sleep(0.1)
        await station.commands.put(cmd.Takeoff())
        await asyncio.sleep(hover_s)
        await station.commands.put(cmd.Land())
        await asyncio.sleep(6.0)
        await station.commands.put(cmd.Quit())

    async with AsyncExitStack() as stack:
        world = await stack.enter_async_context(open_sim_world(config, lockstep=lockstep))
        bodies = tuple(v.body for v in config.vehicles)

        @asynccontextmanager
        async def radios() -> AsyncIterator[Mapping[int, RadioScheduler]]:
            opened = open_schedulers(
                config, backend=world.radios.backend, executor=world.radios.executor
            )
            async with opened as schedulers:
                if log is not None:
                    for scheduler in schedulers.values():
                        recording = RecordingRadio(scheduler.radio, log, loop.time)
                        scheduler.radio = recording  # type: ignore[assignment]
                yield schedulers

        backends = Backends(lambda: open_vrpn(world.mocap, bodies=bodies), radios)
        sink = CsvSink(ticks_csv, io.StringIO(), flush_period_s=0.5)
        with tempfile.TemporaryDirectory(prefix="swarmctl-bench-toc-") as cache_dir:
            station = Station(
                config, backends, toc_cache=TocCache(cache_dir), sink=sink, extras=[script]
            )
            result = await station.run()
        return result.duration_s


@dataclass(frozen=True, slots=True)
class FrameUse:
    """The first tick that used one mocap frame of one vehicle: when it came, when it left."""

    tick_t: float
    received_t: float
    handed_t: float
    """When the tick had handed every setpoint to its dongle's scheduler (tick start + compute)."""


def frame_uses(rows: list[TickRecord], vehicle: str) -> list[FrameUse]:
    """Per fresh frame of ``vehicle``, the tick that used it first (later ticks reuse it)."""
    per_tick = collections.Counter(r.t_s for r in rows)
    uses: list[FrameUse] = []
    last_seq = None
    for r in rows:
        if r.vehicle != vehicle or r.mocap_age_ms is None or r.mocap_seq == last_seq:
            continue
        if r.state == "GROUNDED":
            continue  # connecting (TOC download) or landed: flight latency is what counts
        last_seq = r.mocap_seq
        compute_s = (r.compute_us or 0.0) * per_tick[r.t_s] / 1e6
        uses.append(FrameUse(r.t_s, r.t_s - r.mocap_age_ms / 1e3, r.t_s + compute_s))
    return uses


def _percentiles(name: str, values_ms: list[float]) -> str:
    v = np.array(values_ms)
    return (
        f"    {name:<44} p50 {np.percentile(v, 50):6.3f} ms  p99 {np.percentile(v, 99):6.3f} ms"
        f"  max {v.max():7.3f} ms  (n={len(v)})"
    )


def report_latency(hover_s: float) -> None:
    """Frame received → handed to the scheduler → on the dongle, in a real-time sim flight.

    Two stages, because they have different owners: the station (decode, wake, tick, compute)
    and the dongle's queue (a PA carries one transaction per ≈2 ms, so the second vehicle of a
    dongle waits for the first one's transfer: crtp.md §1, sim/usb/timing.py).
    """
    config = load(CONFIG_PATH)
    log = SendLog({})
    ticks_csv = io.StringIO()
    asyncio.run(_fly(config, lockstep=False, hover_s=hover_s, log=log, ticks_csv=ticks_csv))
    ticks_csv.seek(0)
    rows = [TickRecord.from_row(row) for row in csv.DictReader(ticks_csv)]
    station: list[float] = []
    queued: list[float] = []
    total: list[float] = []
    queued_by_vehicle: dict[str, list[float]] = {}
    for vehicle in config.vehicles:
        uses = frame_uses(rows, vehicle.name)
        station.extend((u.handed_t - u.received_t) * 1e3 for u in uses)
        tick_t = [u.tick_t for u in uses]
        sent_for: set[int] = set()
        for sent in log.sends.get(vehicle.uri.address, []):
            k = bisect.bisect_right(tick_t, sent) - 1
            if k < 0 or k in sent_for:
                continue  # before the first frame, or a later send of the same setpoint
            sent_for.add(k)
            queued.append(max(0.0, sent - uses[k].handed_t) * 1e3)
            queued_by_vehicle.setdefault(vehicle.name, []).append(queued[-1])
            total.append((sent - uses[k].received_t) * 1e3)
    n = len(config.vehicles)
    print(f"(b) latency of a mocap frame, real time, {n} vehicles on {len(config.radios)} dongles"
          f" ({config.sim.dongle_model})")  # fmt: skip
    print(_percentiles("received → handed to the scheduler (station)", station))
    print(_percentiles("handed → on the dongle (RadioLink.send)", queued))
    print(_percentiles("received → on the dongle (total)", total))
    for name, values in queued_by_vehicle.items():  # the 2nd vehicle of a dongle waits for the 1st
        print(_percentiles(f"  {name}: handed → on the dongle", values))


# -- (c) lockstep speed ---------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class LockstepRun:
    """One lockstep flight: simulated and spent seconds, and how the virtual clock moved."""

    sim_s: float
    wall_s: float
    cpu_s: float
    idle_jumps: int
    shortcuts: int


def lockstep_flight(config: StationConfig, hover_s: float) -> LockstepRun:
    """Fly once on a fresh ``VirtualTimeLoop``; time it (wall and process CPU)."""
    from swarmctl.runtime import VirtualTimeLoop

    loop = VirtualTimeLoop()
    start, cpu = time.perf_counter(), time.process_time()
    with asyncio.Runner(loop_factory=lambda: loop) as runner:
        sim_s = runner.run(
            _fly(config, lockstep=True, hover_s=hover_s, log=None, ticks_csv=io.StringIO())
        )
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    return LockstepRun(sim_s, wall, cpu, loop.idle_jumps, loop.shortcuts)


def report_lockstep(hover_s: float, repeat: int) -> None:
    config = load(CONFIG_PATH)
    lockstep_flight(config, 1.0)  # imports, numba cache load, first-call costs: not timed
    runs = [lockstep_flight(config, hover_s) for _ in range(repeat)]
    best = min(runs, key=lambda run: run.cpu_s)
    ticks = best.sim_s / PERIOD_S
    print(f"(c) lockstep 4-vehicle flight, best of {repeat}: {best.sim_s:.1f} s simulated in"
          f" {best.wall_s:.2f} s wall ({best.cpu_s:.2f} s CPU): {best.sim_s / best.wall_s:.1f}x"
          f" real time, {best.sim_s / best.cpu_s:.1f}x per CPU second;"
          f" {best.cpu_s / ticks * 1e6:.0f} µs CPU per 10 ms tick, clock jumps"
          f" {best.idle_jumps / ticks:.1f}/tick, sleeps skipped {best.shortcuts}")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    """Run the three measurements (or the ones named) and print them."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("parts", nargs="*", choices=["tick", "latency", "lockstep", []],
                        help="which measurements (default: all)")  # fmt: skip
    parser.add_argument("--quick", action="store_true", help="fewer ticks, shorter flights")
    parser.add_argument("--repeat", type=int, default=3, help="lockstep flights (best is kept)")
    parser.add_argument("--rounds", type=int, default=9, help="interleaved rounds of (a)")
    args = parser.parse_args(argv)
    parts = args.parts or ["tick", "latency", "lockstep"]
    if "tick" in parts:
        report_ticks(100 if args.quick else 400, 3 if args.quick else args.rounds)
    if "latency" in parts:
        report_latency(2.0 if args.quick else 5.0)
    if "lockstep" in parts:
        report_lockstep(4.0 if args.quick else 10.0, max(1, args.repeat))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
