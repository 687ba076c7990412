"""Benchmark replay timing: does a replay on the wall clock reproduce the recorded
inter-frame times? Target: within 1 ms at the 99th percentile on loopback.

The replay server (``sim.vrpn_replay``) serves a recording over ``tcp://`` loopback to our
real client, whose ``tap`` keeps every read with its loop time. Those reads go through the
recorder's own :class:`~swarmctl.mocap.stream_log.StreamLogger` and parser, so each replayed
message gets the time it arrived; frame *i* arrived with its first message. The error of a
frame interval is ``|(arrived[i+1] - arrived[i]) - (recorded[i+1] - recorded[i])|``.

Recordings: the two captured real ``vrpn_server`` sessions (tests/mocap/vectors/vrpn), and a
synthetic one of ``--bodies`` trackers for ``--seconds`` at about 100 Hz with the jitter and
occasional long gaps a real server shows (vrpn.md §12). Each is replayed twice in the same
run: with the server's default short spin before each frame, and with plain ``asyncio.sleep``
(``spin_s=0``), the baseline; the ratio of their p99 errors is printed too. First it
measures the host's own timer jitter (plain sleeps, no VRPN): on a loaded machine that, not
the replay, sets the floor.

Usage: ``python tools/bench/bench_vrpn_replay.py [--seconds 10] [--bodies 10]``.
"""

from __future__ import annotations

import argparse
import asyncio
import itertools
import random
import sys
from pathlib import Path

from swarmctl.config.schema import MocapConfig
from swarmctl.mocap.client import open_vrpn
from swarmctl.mocap.codec import POS_QUAT_TYPE, VrpnEndpoint
from swarmctl.mocap.frames import IDENTITY_QUAT
from swarmctl.mocap.replay import ReplayScript, parse_recording
from swarmctl.mocap.stream_log import StreamLogger
from swarmctl.sim.vrpn_replay import SPIN_S, open_replay_vrpn_server

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))


class _Reads:
    """A client tap that keeps every server read with its loop time."""

    def __init__(self) -> None:
        self.reads: list[tuple[float, str, bytes]] = []

    def connection_opened(self) -> None:
        return

    def tcp(self, data: bytes, now: float) -> None:
        self.reads.append((now, "tcp", data))

    def datagram(self, data: bytes, now: float) -> None:
        self.reads.append((now, "udp", data))


def synthetic_recording(bodies: int, seconds: float, seed: int = 1) -> bytes:
    """A recording of ``bodies`` trackers at ~100 Hz: 10.2-10.9 ms steps, a rare 40 ms gap."""
    draw = random.Random(seed)
    server = VrpnEndpoint(tcp_only=True)
    names = [f"Body{i:02d}" for i in range(bodies)]
    for name in names:
        server.register_sender(name)
    server.register_type(POS_QUAT_TYPE)
    cookie = server.data_to_send()
    server.receive_data(VrpnEndpoint(tcp_only=True).data_to_send())
    logger = StreamLogger()
    start = 1_797_000_000.0
    out = bytearray(logger.preamble(start))
    logger.connection_opened()
    server.send_setup(start)
    out += logger.tcp(cookie + server.data_to_send(), start)
    t = start
    while t - start < seconds:
        t += 0.040 if draw.random() < 0.01 else draw.uniform(0.0102, 0.0109)
        for i, name in enumerate(names):
            server.send_tracker_report(name, 0, (i * 0.1, t - start, 1.0), IDENTITY_QUAT, t)
        out += logger.tcp(server.data_to_send(), t)
    return bytes(out)


def session_recording(name: str) -> bytes:
    from tests.mocap.recordings import session_recording as build

    return build(name)


def arrival_times(reads: list[tuple[float, str, bytes]]) -> list[float]:
    """When each replayed user message arrived, in order (via the recorder's own parser)."""
    logger = StreamLogger()
    out = bytearray(logger.preamble(0.0))
    logger.connection_opened()
    for now, kind, data in reads:
        out += logger.tcp(data, now) if kind == "tcp" else logger.datagram(data, now)
    script = parse_recording(bytes(out))
    first = reads[0][0]
    times = []
    for frame in script.frames:
        times += [first + frame.at_s] * len(frame.messages)
    return times


async def replay_once(script: ReplayScript, spin_s: float) -> list[float]:
    """Interval errors (s) of one wall-clock replay of ``script``."""
    tap = _Reads()
    async with open_replay_vrpn_server(script, spin_s=spin_s) as server:
        config = MocapConfig(f"tcp://{server.address}", server.host, server.port, tcp_only=True)
        async with open_vrpn(config, tap=tap):
            async with asyncio.timeout(script.duration_s * 2 + 10):
                await server.finished.wait()
            await asyncio.sleep(0.1)  # the last frame's read
    arrived = arrival_times(tap.reads)
    expected = [frame.at_s for frame in script.frames for _ in frame.messages]
    if len(arrived) != len(expected):
        raise SystemExit(f"replay lost messages: {len(arrived)} of {len(expected)} arrived")
    firsts: list[int] = []
    index = 0
    for frame in script.frames:
        firsts.append(index)
        index += len(frame.messages)
    at = [arrived[i] for i in firsts]
    recorded = [frame.at_s for frame in script.frames]
    return [abs((at[i + 1] - at[i]) - (recorded[i + 1] - recorded[i])) for i in range(len(at) - 1)]


async def host_timer_errors(count: int, period_s: float = 0.0105) -> list[float]:
    """The host's own wake-up jitter, no VRPN: interval errors of ``asyncio.sleep`` to
    absolute times ``period_s`` apart (what any wall-clock replay on this machine is up to)."""
    loop = asyncio.get_running_loop()
    start = loop.time()
    woke = []
    for i in range(count):
        await asyncio.sleep(max(0.0, start + i * period_s - loop.time()))
        woke.append(loop.time())
    return [abs((b - a) - period_s) for a, b in itertools.pairwise(woke)]


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--bodies", type=int, default=10)
    args = parser.parse_args()
    recordings = {
        "sessionA_udp_lob": session_recording("sessionA_udp_lob"),
        "sessionB_tcp_only": session_recording("sessionB_tcp_only"),
        f"synthetic {args.bodies} bodies": synthetic_recording(args.bodies, args.seconds),
    }
    host = asyncio.run(host_timer_errors(500))
    print(
        f"host timers (asyncio.sleep, no VRPN): interval error p50 "
        f"{percentile(host, 0.5) * 1e3:.3f} ms, p99 {percentile(host, 0.99) * 1e3:.3f} ms"
    )
    for name, data in recordings.items():
        script = parse_recording(data)
        spun = asyncio.run(replay_once(script, SPIN_S))
        plain = asyncio.run(replay_once(script, 0.0))
        p99_spun, p99_plain = percentile(spun, 0.99), percentile(plain, 0.99)
        print(
            f"{name}: {len(script.frames)} frames over {script.duration_s:.2f} s; "
            f"interval error p50 {percentile(spun, 0.5) * 1e3:.3f} ms, "
            f"p99 {p99_spun * 1e3:.3f} ms, max {max(spun) * 1e3:.3f} ms "
            f"(plain sleep: p99 {p99_plain * 1e3:.3f} ms, max {max(plain) * 1e3:.3f} ms; "
            f"{p99_plain / max(p99_spun, 1e-9):.1f}x); "
            f"{'meets' if p99_spun <= 1e-3 else 'MISSES'} the 1 ms p99 target"
        )


if __name__ == "__main__":
    main()
