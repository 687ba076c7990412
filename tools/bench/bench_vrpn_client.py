"""Benchmark the whole VRPN client path on loopback: poses per second into ``frames()``.

Two measurements, both through the real :func:`swarmctl.mocap.client.open_vrpn` (socket reads,
codec, session, axis mapping, body store, frame merging) with a consumer draining
``mocap.frames()``:

* ``blast``: a loopback ``tcp://`` server reads the client's cookie and then writes a
  pre-encoded stream of ``--bodies`` trackers as fast as the socket takes it. This is the
  client's ceiling; the server costs almost nothing.
* ``sim``: our simulated server (``sim.vrpn_server``) streams ``--bodies`` bodies at
  ``--rate`` Hz to the client, both on one :class:`~swarmctl.runtime.VirtualTimeLoop`, for
  ``--seconds`` of virtual time: wall-clock poses/s for server *and* client together (what a
  lockstep simulation pays for its mocap), in either connection style.

Usage: ``python tools/bench/bench_vrpn_client.py [--bodies 50] [--seconds 5] [--rate 100]``.
"""

from __future__ import annotations

import argparse
import asyncio
import time
from typing import TYPE_CHECKING

from swarmctl.config.schema import MocapConfig
from swarmctl.mocap.client import open_vrpn
from swarmctl.mocap.codec import POS_QUAT_TYPE, VrpnEndpoint
from swarmctl.mocap.frames import IDENTITY_QUAT
from swarmctl.runtime import run_lockstep
from swarmctl.sim.vrpn_server import open_sim_vrpn_server

if TYPE_CHECKING:
    from collections.abc import Iterable

    from swarmctl.mocap.codec import Quat
    from swarmctl.model import Vec3


def encode_stream(bodies: int, ticks: int) -> tuple[bytes, bytes, int]:
    """(server cookie + descriptions, ``ticks`` ticks of reports, poses per chunk)."""
    server = VrpnEndpoint(tcp_only=True)
    names = [f"Body{i:03d}" for i in range(bodies)]
    for name in names:
        server.register_sender(name)
    server.register_type(POS_QUAT_TYPE)
    head = server.data_to_send()
    server.receive_data(VrpnEndpoint(tcp_only=True).data_to_send())
    server.send_setup(1.0)
    head += server.data_to_send()
    for tick in range(ticks):
        for i, name in enumerate(names):
            server.send_tracker_report(name, 0, (i, tick * 1e-3, 1.0), IDENTITY_QUAT, 1.0 + tick)
    return head, server.data_to_send(), bodies * ticks


async def blast(bodies: int, seconds: float) -> tuple[int, float]:
    """Client-only ceiling: return (poses the client took in, elapsed seconds)."""
    head, chunk, _ = encode_stream(bodies, 100)
    stop, stopped = asyncio.Event(), asyncio.Event()

    async def serve(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        await reader.readexactly(24)
        writer.write(head)
        while not stop.is_set():
            writer.write(chunk)
            await writer.drain()
        writer.close()
        stopped.set()

    listener = await asyncio.start_server(serve, "127.0.0.1", 0)
    port = listener.sockets[0].getsockname()[1]
    config = MocapConfig(f"tcp://127.0.0.1:{port}", "127.0.0.1", port, tcp_only=True)
    loop = asyncio.get_running_loop()
    async with open_vrpn(config, stale_after_s=1.0) as mocap:
        start = loop.time()
        frames = mocap.frames()
        async for _ in frames:
            if loop.time() - start >= seconds:
                break
        elapsed = loop.time() - start
        poses = mocap.statistics().reports
        stop.set()
        await asyncio.wait_for(stopped.wait(), 10.0)  # the client reads on meanwhile
    listener.close()
    await listener.wait_closed()
    return poses, elapsed


def sim(bodies: int, rate: float, seconds: float, *, tcp: bool) -> tuple[int, float, float]:
    """Server + client in lockstep: (poses received, wall seconds, mean rate Hz per body)."""
    names = [f"Body{i:03d}" for i in range(bodies)]

    def poses(now: float) -> Iterable[tuple[str, Vec3, Quat]]:
        return [(name, (float(i), now, 1.0), IDENTITY_QUAT) for i, name in enumerate(names)]

    async def main() -> tuple[int, float]:
        async with open_sim_vrpn_server(poses, rate_hz=rate) as server:
            prefix = "tcp://" if tcp else ""
            config = MocapConfig(
                prefix + server.address, server.host, server.port, tcp_only=tcp, rate_hz=rate
            )
            async with open_vrpn(config) as mocap:
                loop = asyncio.get_running_loop()
                end = loop.time() + seconds
                async for _ in mocap.frames():
                    if loop.time() >= end:
                        break
                snapshot = mocap.snapshot()
                return mocap.statistics().reports, snapshot[0].mean_rate_hz

    wall = time.perf_counter()
    received, rate_hz = run_lockstep(main())
    return received, time.perf_counter() - wall, rate_hz


def main() -> int:
    """Run both measurements and print poses/s."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bodies", type=int, default=50)
    parser.add_argument("--rate", type=float, default=100.0)
    parser.add_argument("--seconds", type=float, default=5.0)
    args = parser.parse_args()
    poses, elapsed = asyncio.run(blast(args.bodies, args.seconds))
    print(f"blast: {args.bodies} bodies, {poses} poses in {elapsed:.2f} s: {poses / elapsed:,.0f}")
    for tcp in (True, False):
        received, wall, rate = sim(args.bodies, args.rate, args.seconds, tcp=tcp)
        label = "tcp" if tcp else "lob"
        print(
            f"sim {label}: {args.bodies} bodies x {args.rate:g} Hz x {args.seconds:g} s virtual "
            f"= {received} poses in {wall:.2f} s wall: {received / wall:,.0f} poses/s "
            f"(measured {rate:.1f} Hz per body)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
