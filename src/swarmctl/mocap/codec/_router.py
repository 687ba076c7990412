"""The receiving half of a VRPN endpoint: the peer's name tables and message → event decoding.

Ids belong to the side that sent them (vrpn.md §7): the peer's sender and type descriptions
(−1/−2) fill two tables indexed by the *peer's* ids, and every user message is resolved through
them. A message whose type or sender has no mapping yet is dropped silently and counted, as the
real library does (a UDP report may overtake its TCP description); a payload that does not
decode becomes a :class:`MalformedMessage` instead of dropping the connection (vrpn.md §14).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError
from swarmctl.mocap.codec._events import (
    AccelerationReport,
    Event,
    LogRequested,
    MalformedMessage,
    NameKind,
    PeerDescribed,
    Ping,
    Pong,
    TextReceived,
    TrackerReport,
    UdpDescribed,
    UserMessage,
    VelocityReport,
)
from swarmctl.mocap.codec._payloads import (
    POS_QUAT_STRUCT,
    AccelerationPayload,
    LogNamesPayload,
    NamePayload,
    TextPayload,
    UdpHostPayload,
    VelocityPayload,
    check_empty,
    check_size,
)
from swarmctl.mocap.codec._wire import (
    ACCELERATION_TYPE,
    MAX_NAMES_PER_SIDE,
    PING_TYPE,
    PONG_TYPE,
    POS_QUAT_TYPE,
    TEXT_TYPE,
    VELOCITY_TYPE,
    SystemType,
)

if TYPE_CHECKING:
    from swarmctl.mocap.codec._stream import Frame

__all__ = ["IncomingRouter"]

#: Turns a resolved user message (sender name, sec, usec, payload) into its event; raises
#: DecodeError. Handlers take the frame's fields, not a Message, to keep the hot path lean.
_Handler = Callable[[str, int, int, bytes], Event]
_UNPACK_POS_QUAT = POS_QUAT_STRUCT.unpack
_POS_QUAT_SIZE = POS_QUAT_STRUCT.size


def _on_pos_quat(device: str, sec: int, usec: int, payload: bytes) -> Event:
    # The hottest function of the mocap path (one call per pose): the size test is inlined and
    # the record class skipped, building the event straight from the unpacked fields.
    if len(payload) != _POS_QUAT_SIZE:
        check_size(payload, _POS_QUAT_SIZE, "Pos_Quat")
    sensor, _filler, x, y, z, qx, qy, qz, qw = _UNPACK_POS_QUAT(payload)
    return TrackerReport(device, sensor, (x, y, z), (qx, qy, qz, qw), sec, usec)


def _on_velocity(device: str, sec: int, usec: int, payload: bytes) -> Event:
    v = VelocityPayload.decode(payload)
    return VelocityReport(device, v.sensor, v.velocity, v.quat, v.dt, sec, usec)


def _on_acceleration(device: str, sec: int, usec: int, payload: bytes) -> Event:
    a = AccelerationPayload.decode(payload)
    return AccelerationReport(device, a.sensor, a.acceleration, a.quat, a.dt, sec, usec)


def _on_ping(device: str, sec: int, usec: int, payload: bytes) -> Event:
    check_empty(payload, "ping")
    return Ping(device, sec, usec)


def _on_pong(device: str, sec: int, usec: int, payload: bytes) -> Event:
    check_empty(payload, "pong")
    return Pong(device, sec, usec)


def _on_text(device: str, sec: int, usec: int, payload: bytes) -> Event:
    t = TextPayload.decode(payload)
    return TextReceived(device, t.severity, t.level, t.text, sec, usec)


_KNOWN_HANDLERS: Mapping[str, _Handler] = MappingProxyType(
    {
        POS_QUAT_TYPE: _on_pos_quat,
        VELOCITY_TYPE: _on_velocity,
        ACCELERATION_TYPE: _on_acceleration,
        PING_TYPE: _on_ping,
        PONG_TYPE: _on_pong,
        TEXT_TYPE: _on_text,
    }
)


def _handler_for(type_name: str) -> _Handler:
    """The decoder for a described type: a known one, or a pass-through to UserMessage."""
    known = _KNOWN_HANDLERS.get(type_name)
    if known is not None:
        return known

    def raw(device: str, sec: int, usec: int, payload: bytes) -> Event:
        return UserMessage(device, type_name, payload, sec, usec)

    return raw


def _check_remote_id(remote_id: int, what: str) -> None:
    if not 0 <= remote_id < MAX_NAMES_PER_SIDE:
        raise DecodeError(f"{what} id: expected 0..{MAX_NAMES_PER_SIDE - 1}, got {remote_id}")


class IncomingRouter:
    """Resolve the peer's ids to names and turn its messages into events (vrpn.md §6, §7).

    One router per connection: a new connection starts with empty tables, because ids may
    change after any reconnect (vrpn.md §11). The counters are plain attributes that
    :class:`~swarmctl.mocap.codec._endpoint.VrpnEndpoint` folds into its statistics.

    Args:
        tcp_only: ignore the peer's UDP descriptions, as a ``tcp://`` endpoint does (§2.2).
    """

    __slots__ = (
        "_handlers",
        "_peer_udp",
        "_senders",
        "_tcp_only",
        "_types",
        "dropped_unknown_sender",
        "dropped_unknown_type",
        "ignored_system_messages",
        "malformed_messages",
        "messages_received",
    )

    def __init__(self, *, tcp_only: bool) -> None:
        self._tcp_only = tcp_only
        self._senders: dict[int, str] = {}
        self._types: dict[int, str] = {}
        # One decoder per remote type id, so the hot path is a single dict lookup.
        self._handlers: dict[int, _Handler] = {}
        self._peer_udp: tuple[str, int] | None = None
        self.messages_received = 0
        self.dropped_unknown_type = 0
        self.dropped_unknown_sender = 0
        self.malformed_messages = 0
        self.ignored_system_messages = 0

    @property
    def remote_senders(self) -> Mapping[int, str]:
        """The peer's sender ids → names, as described so far (read-only view)."""
        return MappingProxyType(self._senders)

    @property
    def remote_types(self) -> Mapping[int, str]:
        """The peer's type ids → names, as described so far (read-only view)."""
        return MappingProxyType(self._types)

    @property
    def peer_udp_address(self) -> tuple[str, int] | None:
        """The (host, port) of the peer's last UDP description, unless TCP-only."""
        return self._peer_udp

    def route(
        self, frames: list[Frame], events: list[Event], *, tolerate_system_errors: bool
    ) -> None:
        """Append the events of ``frames`` to ``events``, in order.

        Args:
            frames: framed messages from one TCP read or one datagram.
            events: the list to extend.
            tolerate_system_errors: report a corrupt system message as a MalformedMessage
                instead of raising (for UDP, where anyone may send junk).

        Raises:
            DecodeError: a system message is corrupt and ``tolerate_system_errors`` is false.
        """
        self.messages_received += len(frames)
        handlers = self._handlers
        senders = self._senders
        append = events.append
        for sec, usec, sender_id, type_id, _sequence, payload in frames:
            if type_id >= 0:
                handler = handlers.get(type_id)
                if handler is None:
                    self.dropped_unknown_type += 1
                    continue
                device = senders.get(sender_id)
                if device is None:
                    self.dropped_unknown_sender += 1
                    continue
                try:
                    append(handler(device, sec, usec, payload))
                except DecodeError as exc:
                    self.malformed_messages += 1
                    append(MalformedMessage(device, self._types[type_id], str(exc)))
            elif tolerate_system_errors:
                try:
                    self._on_system(sender_id, type_id, payload, events)
                except DecodeError as exc:
                    self.malformed_messages += 1
                    append(MalformedMessage(None, None, f"system message {type_id}: {exc}"))
            else:
                self._on_system(sender_id, type_id, payload, events)

    def _on_system(self, sender_id: int, type_id: int, payload: bytes, events: list[Event]) -> None:
        """Apply one system message (vrpn.md §6); raise DecodeError if it is corrupt.

        ``sender_id`` is the header parameter: the id being defined, or the UDP port.
        """
        if type_id == SystemType.SENDER_DESCRIPTION:
            _check_remote_id(sender_id, "sender description")
            name = NamePayload.decode(payload).name
            self._senders[sender_id] = name
            events.append(PeerDescribed(NameKind.SENDER, sender_id, name))
        elif type_id == SystemType.TYPE_DESCRIPTION:
            _check_remote_id(sender_id, "type description")
            name = NamePayload.decode(payload).name
            self._types[sender_id] = name
            self._handlers[sender_id] = _handler_for(name)
            events.append(PeerDescribed(NameKind.TYPE, sender_id, name))
        elif type_id == SystemType.UDP_DESCRIPTION:
            port = sender_id
            if not 0 < port <= 0xFFFF:
                raise DecodeError(f"UDP description port: expected 1..65535, got {port}")
            host = UdpHostPayload.decode(payload).host
            if self._tcp_only:
                self.ignored_system_messages += 1  # vrpn.md §2.2: TCP-only ignores it
                return
            self._peer_udp = (host, port)
            events.append(UdpDescribed(host, port))
        elif type_id == SystemType.LOG_DESCRIPTION:
            names = LogNamesPayload.decode(payload)
            events.append(LogRequested(sender_id, names.incoming, names.outgoing))
        elif type_id == SystemType.DISCONNECT:
            check_empty(payload, "disconnect")
            self.ignored_system_messages += 1  # only ever written into log files (§6)
        else:
            self.ignored_system_messages += 1  # unknown negative types are ignored (§6)
