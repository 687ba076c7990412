"""The sending half of a VRPN endpoint: our own names, sequence counters and output buffers.

Our ids are registration indices in our own tables (vrpn.md §7): sender 0 is ``VRPN Control``
and types 0–3 are the four connection events, pre-registered as every real connection does.
A message always carries our ids, so each name must be described to the peer before the first
message that uses it; the outbox guarantees that ordering on the TCP stream. Reliable messages
go by TCP; low-latency ones (tracker reports) by UDP once the peer has described a UDP port,
batched into datagrams of at most 1472 bytes (vrpn.md §8).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.errors import ProtocolError
from swarmctl.mocap.codec._payloads import NamePayload, UdpHostPayload
from swarmctl.mocap.codec._stream import DatagramPacker, MessageEncoder
from swarmctl.mocap.codec._wire import (
    CONNECTION_EVENT_TYPES,
    CONTROL_SENDER,
    HEADER_SIZE,
    MAX_NAMES_PER_SIDE,
    SystemType,
    padded_size,
)

if TYPE_CHECKING:
    from collections.abc import Iterable

__all__ = ["OutgoingQueue"]


class _LocalNames:
    """One of our name tables: a name's id is its registration index (vrpn.md §7)."""

    __slots__ = ("announced", "ids", "payloads")

    def __init__(self, preregistered: Iterable[str]) -> None:
        self.ids: dict[str, int] = {}
        self.payloads: list[bytes] = []  # encoded description payloads, indexed by id
        self.announced = 0  # ids below this have been described to the peer
        for name in preregistered:
            self.register(name)

    def register(self, name: str) -> int:
        known = self.ids.get(name)
        if known is not None:
            return known
        if len(self.payloads) >= MAX_NAMES_PER_SIDE:
            raise ProtocolError(f"local names: expected at most {MAX_NAMES_PER_SIDE}, got more")
        self.payloads.append(NamePayload(name).encode())  # validates the name at once
        self.ids[name] = len(self.payloads) - 1
        return len(self.payloads) - 1


class OutgoingQueue:
    """Frame, number and buffer everything one endpoint sends (vrpn.md §4, §5, §8).

    The queue only produces bytes; :class:`~swarmctl.mocap.codec._endpoint.VrpnEndpoint` decides
    *when* sending is allowed. Timestamps are header ``(sec, usec)`` pairs.
    """

    __slots__ = (
        "_packer",
        "_senders",
        "_tcp",
        "_tcp_out",
        "_types",
        "_udp",
        "tcp_messages_sent",
        "udp_messages_sent",
    )

    def __init__(self) -> None:
        self._senders = _LocalNames([CONTROL_SENDER])
        self._types = _LocalNames(CONNECTION_EVENT_TYPES)
        self._tcp = MessageEncoder()
        self._udp = MessageEncoder()
        self._tcp_out = bytearray()
        self._packer = DatagramPacker()
        self.tcp_messages_sent = 0
        self.udp_messages_sent = 0

    @property
    def local_senders(self) -> tuple[str, ...]:
        """Our sender names in id order."""
        return tuple(self._senders.ids)

    @property
    def local_types(self) -> tuple[str, ...]:
        """Our type names in id order."""
        return tuple(self._types.ids)

    def register_sender(self, name: str) -> int:
        """Register a sender name (or find it) and return its id.

        Raises:
            ProtocolError: the name has a NUL, is over 95 bytes, or the table is full.
        """
        return self._senders.register(name)

    def register_type(self, name: str) -> int:
        """Register a type name (or find it) and return its id.

        Raises:
            ProtocolError: the name has a NUL, is over 95 bytes, or the table is full.
        """
        return self._types.register(name)

    def write_raw(self, data: bytes) -> None:
        """Queue bytes that are not a message (our cookie) on the TCP stream."""
        self._tcp_out += data

    def queue_udp_description(self, sec: int, usec: int, host: str, port: int) -> None:
        """Queue our UDP description: the port travels in the header's sender field (§6).

        Raises:
            ProtocolError: the port is outside 1–65535 or the host cannot be encoded.
        """
        if not 0 < port <= 0xFFFF:
            raise ProtocolError(f"UDP description port: expected 1..65535, got {port}")
        payload = UdpHostPayload(host).encode()
        self._queue_tcp(sec, usec, port, SystemType.UDP_DESCRIPTION, payload)

    def announce(self, sec: int, usec: int) -> None:
        """Describe every not-yet-described sender, then every type, in id order (§5)."""
        for table, system_type in (
            (self._senders, SystemType.SENDER_DESCRIPTION),
            (self._types, SystemType.TYPE_DESCRIPTION),
        ):
            for local_id in range(table.announced, len(table.payloads)):
                self._queue_tcp(sec, usec, local_id, system_type, table.payloads[local_id])
            table.announced = len(table.payloads)

    def queue(
        self,
        sec: int,
        usec: int,
        device: str,
        type_name: str,
        payload: bytes,
        *,
        by_udp: bool,
    ) -> None:
        """Queue a user message from ``device``, describing its names first if needed.

        Args:
            sec: header seconds.
            usec: header microseconds.
            device: our sender name.
            type_name: our type name.
            payload: the unpadded payload.
            by_udp: send it in a datagram (low-latency class with a known peer UDP port);
                messages too big for one datagram go by TCP anyway.

        Raises:
            ProtocolError: a name cannot be registered or a header field does not fit.
        """
        sender_id = self._senders.register(device)
        type_id = self._types.register(type_name)
        if sender_id >= self._senders.announced or type_id >= self._types.announced:
            self.announce(sec, usec)
        if by_udp and self._packer.fits(HEADER_SIZE + padded_size(len(payload))):
            self._packer.add(self._udp.encode(sec, usec, sender_id, type_id, payload))
            self.udp_messages_sent += 1
        else:
            self._queue_tcp(sec, usec, sender_id, type_id, payload)

    def take_tcp(self) -> bytes:
        """Everything queued for the TCP stream since the last call."""
        data = bytes(self._tcp_out)
        self._tcp_out.clear()
        return data

    def take_datagrams(self) -> list[bytes]:
        """The datagrams queued since the last call."""
        return self._packer.drain()

    def discard(self) -> None:
        """Throw unsent output away, as VRPN does when a connection drops (vrpn.md §11)."""
        self._tcp_out.clear()
        self._packer.drain()

    def _queue_tcp(self, sec: int, usec: int, sender_id: int, type_id: int, payload: bytes) -> None:
        self._tcp_out += self._tcp.encode(sec, usec, sender_id, type_id, payload)
        self.tcp_messages_sent += 1
