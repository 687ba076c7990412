"""Recordings built from the captured real-VRPN sessions, as our recorder would have written
them had it received those bytes at the captured times (tests/mocap/vectors/vrpn)."""

from __future__ import annotations

import json
from functools import cache

from swarmctl.mocap.stream_log import StreamLogger
from tests.mocap.vrpn_vectors import VECTORS


def server_reads(name: str) -> list[tuple[float, str, bytes]]:
    """(capture time, "tcp" or "udp", bytes) of every server → client packet, in order."""
    folder = VECTORS / name
    index = json.loads((folder / "index.json").read_text())
    files = {
        "tcp": (folder / "tcp_s2c.bin").read_bytes(),
        "udp": (folder / "udp_s2c.bin").read_bytes() if (folder / "udp_s2c.bin").exists() else b"",
    }
    return [
        (r["t"], r["proto"], files[r["proto"]][r["offset"] : r["offset"] + r["length"]])
        for r in index["records"]
        if r["dir"] == "s2c" and r.get("kind", "vrpn") == "vrpn"
    ]


@cache
def session_recording(name: str) -> bytes:
    """The whole recording file of one captured session."""
    reads = server_reads(name)
    logger = StreamLogger()
    out = bytearray(logger.preamble(reads[0][0]))
    logger.connection_opened()
    for at, proto, data in reads:
        out += logger.tcp(data, at) if proto == "tcp" else logger.datagram(data, at)
    return bytes(out)
