"""Load the captured real-VRPN sessions in tests/mocap/vectors/vrpn (see its README.md).

Shared by the codec tests and usable by client tests as the script of a replay peer.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

#: A copy of /work/shared/vectors/vrpn kept in the repo, so CI needs nothing outside it.
VECTORS = Path(__file__).resolve().parent / "vectors" / "vrpn"
SESSIONS = ("sessionA_udp_lob", "sessionB_tcp_only")


@dataclass(frozen=True)
class Session:
    """One captured session: byte streams, UDP datagrams and the independent decoding."""

    name: str
    tcp_s2c: bytes
    tcp_c2s: bytes
    udp_c2s: bytes
    #: (file offset, datagram bytes) of every server → client VRPN datagram, in capture order.
    udp_s2c: tuple[tuple[int, bytes], ...]
    #: messages.jsonl, one dict per line, in capture order.
    records: tuple[dict[str, Any], ...]

    def records_for(self, proto: str, direction: str) -> list[dict[str, Any]]:
        """The records of one transport and direction, cookies and lob requests excluded."""
        return [
            r
            for r in self.records
            if r["proto"] == proto
            and r["dir"] == direction
            and r.get("sys") not in ("cookie", "lob_request")
        ]

    def cookie_record(self, direction: str) -> dict[str, Any]:
        """The pseudo-record of the cookie sent in ``direction``."""
        (record,) = [r for r in self.records if r.get("sys") == "cookie" and r["dir"] == direction]
        return record


def _read_optional(path: Path) -> bytes:
    """A capture file, or no bytes for a session without that traffic (tcp:// has no UDP)."""
    return path.read_bytes() if path.exists() else b""


@cache
def load(name: str) -> Session:
    """Read one session folder."""
    folder = VECTORS / name
    index = json.loads((folder / "index.json").read_text())
    udp_s2c_file = _read_optional(folder / "udp_s2c.bin")
    datagrams = tuple(
        (r["offset"], udp_s2c_file[r["offset"] : r["offset"] + r["length"]])
        for r in index["records"]
        if r["proto"] == "udp" and r["dir"] == "s2c" and r.get("kind") == "vrpn"
    )
    records = tuple(
        json.loads(line) for line in (folder / "messages.jsonl").read_text().splitlines() if line
    )
    return Session(
        name=name,
        tcp_s2c=(folder / "tcp_s2c.bin").read_bytes(),
        tcp_c2s=(folder / "tcp_c2s.bin").read_bytes(),
        udp_c2s=_read_optional(folder / "udp_c2s.bin"),
        udp_s2c=datagrams,
        records=records,
    )
