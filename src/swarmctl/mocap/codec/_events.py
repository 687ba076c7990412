"""High-level events a :class:`~swarmctl.mocap.codec._endpoint.VrpnEndpoint` reports (h11 style).

Every event that comes from a user message already carries *names*, resolved through the
peer's own sender and type descriptions (vrpn.md §7), and the header time (``sec``/``usec``,
the sender's wall clock: vrpn.md §9 says it is the only report time there is).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeAlias

if TYPE_CHECKING:
    from swarmctl.mocap.codec._payloads import Quat, TextSeverity
    from swarmctl.mocap.codec._wire import Cookie
    from swarmctl.model import Vec3

__all__ = [
    "AccelerationReport",
    "CookieReceived",
    "EndpointStatistics",
    "Event",
    "LogRequested",
    "MalformedMessage",
    "NameKind",
    "PeerDescribed",
    "Ping",
    "Pong",
    "TextReceived",
    "TrackerReport",
    "UdpDescribed",
    "UserMessage",
    "VelocityReport",
]


class NameKind(enum.Enum):
    """Which of the peer's two name tables a description fills (vrpn.md §7)."""

    SENDER = "sender"
    TYPE = "type"


@dataclass(frozen=True, slots=True)
class CookieReceived:
    """The peer's cookie arrived and was accepted; the endpoint is now connected (§3, §5).

    ``cookie.same_minor`` is false when the peer runs another 07.xx version; the real library
    accepts that and only prints a note, so callers may log it.
    """

    cookie: Cookie


@dataclass(frozen=True, slots=True)
class PeerDescribed:
    """The peer defined one of its sender or type ids (system messages −1/−2, vrpn.md §6)."""

    kind: NameKind
    remote_id: int
    name: str


@dataclass(frozen=True, slots=True)
class UdpDescribed:
    """The peer listens for our UDP traffic at ``host:port`` (system message −3, vrpn.md §6, §8).

    From now on the endpoint sends low-latency messages (tracker reports) as datagrams; the IO
    shell must send :meth:`VrpnEndpoint.datagrams_to_send` to this address.
    """

    host: str
    port: int


@dataclass(frozen=True, slots=True)
class LogRequested:
    """The peer asked us to write log files (system message −4); we never do (vrpn.md §6)."""

    mode: int
    incoming: str
    outgoing: str


@dataclass(frozen=True, slots=True)
class TrackerReport:
    """One sensor's pose from a ``vrpn_Tracker Pos_Quat`` message (vrpn.md §9).

    ``device`` is the sender name (``Tracker0``), ``pos`` is in metres in the tracker frame,
    ``quat`` is (x, y, z, w).
    """

    device: str
    sensor: int
    pos: Vec3
    quat: Quat
    sec: int
    usec: int

    @property
    def timestamp(self) -> float:
        """The header time as Unix-epoch seconds."""
        return self.sec + self.usec * 1e-6


@dataclass(frozen=True, slots=True)
class VelocityReport:
    """One sensor's velocity from a ``vrpn_Tracker Velocity`` message (vrpn.md §9)."""

    device: str
    sensor: int
    velocity: Vec3
    quat: Quat
    dt: float
    sec: int
    usec: int


@dataclass(frozen=True, slots=True)
class AccelerationReport:
    """One sensor's acceleration from a ``vrpn_Tracker Acceleration`` message (vrpn.md §9)."""

    device: str
    sensor: int
    acceleration: Vec3
    quat: Quat
    dt: float
    sec: int
    usec: int


@dataclass(frozen=True, slots=True)
class Ping:
    """A ``vrpn_Base ping_message`` from ``device``; a server answers with a pong (§10)."""

    device: str
    sec: int
    usec: int


@dataclass(frozen=True, slots=True)
class Pong:
    """A ``vrpn_Base pong_message``; its header time is the server's clock (vrpn.md §9, §10)."""

    device: str
    sec: int
    usec: int

    @property
    def timestamp(self) -> float:
        """The header time as Unix-epoch seconds."""
        return self.sec + self.usec * 1e-6


@dataclass(frozen=True, slots=True)
class TextReceived:
    """A ``vrpn_Base text_message`` (vrpn.md §10)."""

    device: str
    severity: TextSeverity
    level: int
    text: str
    sec: int
    usec: int


@dataclass(frozen=True, slots=True)
class UserMessage:
    """A message of a described type this codec does not decode (requests, To_Room, …).

    The payload is handed over raw so a server can still act on, say, a Reset_Origin request.
    """

    device: str
    type_name: str
    payload: bytes
    sec: int
    usec: int


@dataclass(frozen=True, slots=True)
class MalformedMessage:
    """A message was skipped because its payload could not be decoded (vrpn.md §9, §14).

    The reference client drops the whole connection on a wrong payload size; we log and skip.
    ``device``/``type_name`` are resolved names, or ``None`` for a rejected UDP datagram.
    """

    device: str | None
    type_name: str | None
    reason: str


#: Everything :meth:`VrpnEndpoint.receive_data` and ``receive_datagram`` may return.
Event: TypeAlias = (
    CookieReceived
    | PeerDescribed
    | UdpDescribed
    | LogRequested
    | TrackerReport
    | VelocityReport
    | AccelerationReport
    | Ping
    | Pong
    | TextReceived
    | UserMessage
    | MalformedMessage
)


@dataclass(frozen=True, slots=True)
class EndpointStatistics:
    """Counters of one endpoint, for diagnostics and the staleness watchdog of the client.

    Attributes:
        messages_received: every framed message taken in (TCP and UDP).
        dropped_unknown_type: user messages whose type the peer had not described yet; the
            real library drops these silently too (vrpn.md §7).
        dropped_unknown_sender: user messages whose sender the peer had not described yet.
        malformed_messages: messages skipped because their payload did not decode.
        ignored_system_messages: disconnect markers, unknown negative types, and UDP
            descriptions received in TCP-only mode.
        rejected_datagrams: UDP datagrams whose framing was invalid, dropped whole.
        tcp_messages_sent: messages queued for the TCP stream (the cookie not included).
        udp_messages_sent: messages queued for UDP datagrams.
    """

    messages_received: int
    dropped_unknown_type: int
    dropped_unknown_sender: int
    malformed_messages: int
    ignored_system_messages: int
    rejected_datagrams: int
    tcp_messages_sent: int
    udp_messages_sent: int
