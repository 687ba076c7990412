"""Benchmark VRPN decode throughput: Pos_Quat poses per second through our codec vs a naive one.

A synthetic ``tcp://`` server stream (our own :class:`VrpnEndpoint` in the server role) carries
``--bodies`` rigid bodies at ``--rate`` Hz for ``--seconds`` seconds, one device per body as a
mocap server with one tracker per body would send it. The stream is cut into ``--chunk``-byte
reads (1448 = one Ethernet TCP segment; 0 = one read per tick) and decoded by

* ``endpoint``: :meth:`VrpnEndpoint.receive_data` (framing + name resolution + events), the path
  the mocap client uses;
* ``stream``: :meth:`StreamDecoder.feed` alone (framing into :class:`Message` records);
* ``frames``: :meth:`StreamDecoder.feed_frames` alone (framing into plain tuples);
* ``naive``: a straightforward decoder in the same process, for comparison: it concatenates and
  re-slices ``bytes`` one message at a time, unpacks with format strings (no precompiled
  structs, no ``unpack_from``) and builds the same :class:`TrackerReport` events, so the
  comparison measures the decoding technique and not the output type.

Usage: ``python tools/bench/bench_vrpn_decode.py [--bodies 50] [--seconds 10] [--chunk 1448]``.
Target: at least 200 000 poses/s on one core for ``endpoint``.
"""

from __future__ import annotations

import argparse
import struct
import time
from typing import TYPE_CHECKING

from swarmctl.mocap.codec import (
    POS_QUAT_TYPE,
    StreamDecoder,
    TrackerReport,
    VrpnEndpoint,
)

if TYPE_CHECKING:
    from collections.abc import Callable

START = 1_797_059_513.0


def build_stream(bodies: int, rate: float, seconds: float) -> tuple[list[bytes], int]:
    """Return (per-tick byte chunks, pose count) of a server → client ``tcp://`` session."""
    server = VrpnEndpoint(tcp_only=True)
    client = VrpnEndpoint(tcp_only=True)
    names = [f"Body{i:03d}" for i in range(bodies)]
    for name in names:
        server.register_sender(name)
    server.register_type(POS_QUAT_TYPE)
    first = server.data_to_send()  # our cookie
    server.receive_data(client.data_to_send())
    server.send_setup(START)
    ticks = [first + server.data_to_send()]
    count = 0
    for tick in range(int(rate * seconds)):
        now = START + tick / rate
        for index, name in enumerate(names):
            angle = tick * 0.01 + index
            server.send_tracker_report(name, 0, (angle, -angle, 1.0), (0.0, 0.0, 0.0, 1.0), now)
            count += 1
        ticks.append(server.data_to_send())
    return ticks, count


def rechunk(ticks: list[bytes], chunk: int) -> list[bytes]:
    """Cut the stream into reads of ``chunk`` bytes (0 keeps one read per tick)."""
    if chunk <= 0:
        return ticks
    data = b"".join(ticks)
    return [data[i : i + chunk] for i in range(0, len(data), chunk)]


def decode_with_endpoint(chunks: list[bytes]) -> int:
    """Our client path: framing, name resolution and TrackerReport events."""
    endpoint = VrpnEndpoint(tcp_only=True)
    poses = 0
    for chunk in chunks:
        for event in endpoint.receive_data(chunk):
            if type(event) is TrackerReport:
                poses += 1
    return poses


def decode_with_stream(chunks: list[bytes]) -> int:
    """Framing only: count Pos_Quat-sized user messages."""
    decoder = StreamDecoder()
    poses = 0
    for chunk in chunks:
        for message in decoder.feed(chunk):
            if message.type_id >= 0 and len(message.payload) == 64:
                poses += 1
    return poses


def decode_frames(chunks: list[bytes]) -> int:
    """Framing only, as plain frame tuples (what the endpoint builds on)."""
    decoder = StreamDecoder()
    poses = 0
    for chunk in chunks:
        for frame in decoder.feed_frames(chunk):
            if frame[3] >= 0 and len(frame[5]) == 64:
                poses += 1
    return poses


def decode_naively(chunks: list[bytes]) -> int:
    """A straightforward decoder: bytes concatenation, format strings, same events as ours."""
    buffer = b""
    cookie_seen = False
    senders: dict[int, str] = {}
    types: dict[int, str] = {}
    poses: list[TrackerReport] = []
    for chunk in chunks:
        buffer = buffer + chunk
        if not cookie_seen:
            if len(buffer) < 24:
                continue
            buffer = buffer[24:]
            cookie_seen = True
        while len(buffer) >= 24:
            (length,) = struct.unpack(">I", buffer[0:4])
            (sec,) = struct.unpack(">i", buffer[4:8])
            (usec,) = struct.unpack(">i", buffer[8:12])
            (sender,) = struct.unpack(">i", buffer[12:16])
            (type_id,) = struct.unpack(">i", buffer[16:20])
            padded = (length - 24 + 7) // 8 * 8
            if len(buffer) < 24 + padded:
                break
            payload = buffer[24:length]
            buffer = buffer[24 + padded :]
            if type_id in (-1, -2):
                (n,) = struct.unpack(">I", payload[0:4])
                name = payload[4 : 4 + n - 1].decode()
                (senders if type_id == -1 else types)[sender] = name
            elif type_id >= 0 and types.get(type_id) == POS_QUAT_TYPE and sender in senders:
                values = struct.unpack(">ii3d4d", payload)
                poses.append(
                    TrackerReport(senders[sender], values[0], values[2:5], values[5:9], sec, usec)
                )
    return len(poses)


def best_rate(decode: Callable[[list[bytes]], int], chunks: list[bytes], repeats: int) -> float:
    """Best poses/s over ``repeats`` runs (the least disturbed by the rest of the machine)."""
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        poses = decode(chunks)
        elapsed = time.perf_counter() - start
        best = max(best, poses / elapsed)
    return best


def main() -> int:
    """Build the stream, check that all decoders agree, and print poses/s for each."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bodies", type=int, default=50)
    parser.add_argument("--rate", type=float, default=100.0)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--chunk", type=int, default=1448)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    ticks, count = build_stream(args.bodies, args.rate, args.seconds)
    chunks = rechunk(ticks, args.chunk)
    size = sum(map(len, chunks))
    print(
        f"stream: {args.bodies} bodies x {args.rate:g} Hz x {args.seconds:g} s = {count} poses, "
        f"{size} bytes in {len(chunks)} reads"
    )
    results = {}
    for label, decode in (
        ("endpoint", decode_with_endpoint),
        ("stream", decode_with_stream),
        ("frames", decode_frames),
        ("naive", decode_naively),
    ):
        poses = decode(chunks)
        if poses != count:
            print(f"{label}: decoded {poses} poses, expected {count}")
            return 1
        results[label] = best_rate(decode, chunks, args.repeats)
        print(f"{label:>9}: {results[label]:12,.0f} poses/s")
    print(f"  speedup: endpoint is {results['endpoint'] / results['naive']:.1f}x the naive decoder")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
