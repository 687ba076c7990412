"""A sans-IO VRPN endpoint: one side of one connection, for the client and the server role.

In the style of h11 and h2: the IO shell feeds received bytes in (:meth:`receive_data` for the
TCP stream, :meth:`receive_datagram` for UDP) and gets typed events back; it calls ``send_*``
methods, which only queue bytes, and then writes :meth:`data_to_send` to TCP and
:meth:`datagrams_to_send` to the peer's UDP address. Time is always an argument (``now``,
Unix-epoch seconds, which VRPN puts in every header).

Lifecycle (vrpn.md §3, §5, §11)::

    AWAITING_COOKIE --peer cookie accepted--> CONNECTED --framing error--> BROKEN
                    \\------------------framing error-------------------/

* Our cookie is queued at construction: both sides write theirs without waiting.
* Once the peer's cookie is in (:class:`CookieReceived`), call :meth:`send_setup` (optionally
  with our UDP address in lob mode). It queues our UDP description and a description of every
  registered sender and type, ids 0…N−1 in order, like the real library. Names first used
  later are described just before the first message that uses them. Any ``send_*`` in
  CONNECTED state sends the setup first if it has not been sent.
* Sending before the peer's cookie raises ``ProtocolError``; the real library would silently
  throw such messages away, which only hides bugs.
* A framing error on TCP (bad cookie, bad header, corrupt description) makes the endpoint
  BROKEN for good; the shell drops the connection and builds a new endpoint to reconnect,
  which also clears the remote name tables as VRPN does on every drop.

Names and ids (vrpn.md §7): ids belong to the side that sent them. Received user messages are
resolved through the peer's own descriptions; one whose type or sender has not been described
yet is dropped silently and counted (as the real library does), one whose payload does not
decode is skipped with a :class:`MalformedMessage` event (the real client would drop the
connection). Unknown negative types are ignored. Unlike the real library, we do not echo the
peer's names back as our own registrations: nothing on the wire depends on it.
"""

from __future__ import annotations

import enum
import struct
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError, ProtocolError
from swarmctl.mocap.codec._events import CookieReceived, EndpointStatistics, Event, MalformedMessage
from swarmctl.mocap.codec._outbox import OutgoingQueue
from swarmctl.mocap.codec._payloads import (
    POS_QUAT_STRUCT,
    AccelerationPayload,
    PosQuatPayload,
    TextPayload,
    TextSeverity,
    VelocityPayload,
)
from swarmctl.mocap.codec._router import IncomingRouter
from swarmctl.mocap.codec._stream import StreamDecoder, split_datagram
from swarmctl.mocap.codec._wire import (
    ACCELERATION_TYPE,
    PING_TYPE,
    PONG_TYPE,
    POS_QUAT_TYPE,
    TEXT_TYPE,
    VELOCITY_TYPE,
    Cookie,
    split_timestamp,
)

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping

    from swarmctl.mocap.codec._payloads import Quat
    from swarmctl.model import Vec3

__all__ = ["EndpointState", "VrpnEndpoint"]


class EndpointState(enum.Enum):
    """Where a VRPN endpoint is in its life (vrpn.md §3, §11)."""

    AWAITING_COOKIE = "awaiting cookie"
    CONNECTED = "connected"
    BROKEN = "broken"


class VrpnEndpoint:
    """One side of one VRPN connection: bytes in, events out; calls in, bytes out.

    Args:
        tcp_only: the connection runs in ``tcp://`` mode (vrpn.md §2.2): we never describe a
            UDP port, a peer's UDP description is ignored, and every message goes by TCP.
            Pass False for the classic lob mode, where reports go by UDP once the peer has
            described its UDP port.
    """

    def __init__(self, *, tcp_only: bool = True) -> None:
        self._tcp_only = tcp_only
        self._state = EndpointState.AWAITING_COOKIE
        self._stream = StreamDecoder(expect_cookie=True)
        self._router = IncomingRouter(tcp_only=tcp_only)
        self._outbox = OutgoingQueue()
        self._outbox.write_raw(Cookie().encode())
        self._setup_sent = False
        self._rejected_datagrams = 0

    # -- state -------------------------------------------------------------------------------

    @property
    def state(self) -> EndpointState:
        """AWAITING_COOKIE, CONNECTED or BROKEN."""
        return self._state

    @property
    def tcp_only(self) -> bool:
        """Whether this endpoint runs in ``tcp://`` mode."""
        return self._tcp_only

    @property
    def peer_cookie(self) -> Cookie | None:
        """The peer's accepted cookie, or None before it arrives."""
        return self._stream.cookie

    @property
    def peer_udp_address(self) -> tuple[str, int] | None:
        """Where the peer wants our UDP datagrams, once it has described it (lob mode only)."""
        return self._router.peer_udp_address

    @property
    def remote_senders(self) -> Mapping[int, str]:
        """The peer's sender ids → names, as described so far (read-only view)."""
        return self._router.remote_senders

    @property
    def remote_types(self) -> Mapping[int, str]:
        """The peer's type ids → names, as described so far (read-only view)."""
        return self._router.remote_types

    @property
    def local_senders(self) -> tuple[str, ...]:
        """Our sender names in id order (``VRPN Control`` is id 0)."""
        return self._outbox.local_senders

    @property
    def local_types(self) -> tuple[str, ...]:
        """Our type names in id order (the four connection events are ids 0–3)."""
        return self._outbox.local_types

    def statistics(self) -> EndpointStatistics:
        """A snapshot of this endpoint's counters."""
        router = self._router
        return EndpointStatistics(
            messages_received=router.messages_received,
            dropped_unknown_type=router.dropped_unknown_type,
            dropped_unknown_sender=router.dropped_unknown_sender,
            malformed_messages=router.malformed_messages,
            ignored_system_messages=router.ignored_system_messages,
            rejected_datagrams=self._rejected_datagrams,
            tcp_messages_sent=self._outbox.tcp_messages_sent,
            udp_messages_sent=self._outbox.udp_messages_sent,
        )

    # -- receiving ---------------------------------------------------------------------------

    def receive_data(self, data: bytes) -> list[Event]:
        """Take bytes read from the TCP stream (any split) and return the events they complete.

        Raises:
            DecodeError: the peer's cookie is unacceptable, the framing or a system message is
                corrupt, or the endpoint is already BROKEN. The endpoint is then BROKEN and its
                unsent output is discarded.
        """
        if self._state is EndpointState.BROKEN:
            raise DecodeError("VRPN endpoint is broken: drop the connection and reconnect")
        events: list[Event] = []
        try:
            frames = self._stream.feed_frames(data)
            cookie = self._stream.cookie
            if self._state is EndpointState.AWAITING_COOKIE and cookie is not None:
                self._state = EndpointState.CONNECTED
                events.append(CookieReceived(cookie))
            self._router.route(frames, events, tolerate_system_errors=False)
        except DecodeError:
            self._state = EndpointState.BROKEN
            self._outbox.discard()
            raise
        return events

    def receive_datagram(self, data: bytes) -> list[Event]:
        """Take one UDP datagram and return its events; never breaks the connection.

        A datagram with invalid framing is dropped whole and reported as one
        :class:`MalformedMessage` (anyone can send junk to a UDP port). Datagrams arriving
        after the endpoint broke are ignored.
        """
        if self._state is EndpointState.BROKEN:
            return []
        try:
            frames = split_datagram(data)
        except DecodeError as exc:
            self._rejected_datagrams += 1
            return [MalformedMessage(None, None, f"UDP datagram rejected: {exc}")]
        events: list[Event] = []
        self._router.route(frames, events, tolerate_system_errors=True)
        return events

    # -- sending -----------------------------------------------------------------------------

    def register_sender(self, name: str) -> int:
        """Register one of our sender names (a device such as ``Tracker0``) and return its id.

        Registering a known name returns its id. The name is described to the peer in the setup
        dump, or just before the first message that uses it.

        Raises:
            ProtocolError: the name has a NUL, is over 95 bytes, or the table is full.
        """
        return self._outbox.register_sender(name)

    def register_type(self, name: str) -> int:
        """Register one of our type names and return its id (see :meth:`register_sender`).

        Raises:
            ProtocolError: the name has a NUL, is over 95 bytes, or the table is full.
        """
        return self._outbox.register_type(name)

    def send_setup(self, now: float, *, udp_address: tuple[str, int] | None = None) -> None:
        """Queue the setup dump the real library sends after the peer's cookie (vrpn.md §5).

        Args:
            now: Unix-epoch seconds for the headers.
            udp_address: (our IPv4 host, our UDP port) in lob mode, so the peer sends its
                low-latency traffic there; None in ``tcp://`` mode.

        Raises:
            ProtocolError: not CONNECTED, setup already sent, or a UDP address in TCP-only mode.
        """
        self._require_connected()
        if self._setup_sent:
            raise ProtocolError("VRPN setup: expected to be sent once, got a second call")
        if udp_address is not None and self._tcp_only:
            raise ProtocolError("VRPN setup: a TCP-only endpoint has no UDP address to describe")
        sec, usec = split_timestamp(now)
        if udp_address is not None:
            self._outbox.queue_udp_description(sec, usec, *udp_address)
        self._setup_sent = True
        self._outbox.announce(sec, usec)

    def send_tracker_report(
        self, device: str, sensor: int, pos: Vec3, quat: Quat, now: float
    ) -> None:
        """Queue a Pos_Quat report (low latency: UDP when the peer described a port) (§9).

        Raises:
            ProtocolError: not CONNECTED, or a value does not fit the wire format.
        """
        payload = PosQuatPayload(sensor, pos, quat).encode()
        self._send(device, POS_QUAT_TYPE, payload, now, reliable=False)

    def send_tracker_reports(
        self, reports: Iterable[tuple[str, int, Vec3, Quat]], now: float
    ) -> None:
        """Queue one frame's Pos_Quat reports ``(device, sensor, pos, quat)``, all at ``now``.

        The same messages as ``send_tracker_report`` for each, in order: a server sends every
        body of a frame at once, so the connection check and the timestamp split are done once
        and the payloads are packed without a record each (100 Hz × bodies × connections).

        Raises:
            ProtocolError: not CONNECTED, or a value does not fit the wire format.
        """
        self._require_connected()
        sec, usec = split_timestamp(now)
        if not self._setup_sent:
            self._setup_sent = True
            self._outbox.announce(sec, usec)
        by_udp = self._router.peer_udp_address is not None
        queue, pack = self._outbox.queue, POS_QUAT_STRUCT.pack
        for device, sensor, (x, y, z), (qx, qy, qz, qw) in reports:
            try:
                payload = pack(sensor, sensor, x, y, z, qx, qy, qz, qw)
            except struct.error as exc:
                raise ProtocolError(f"Pos_Quat fields do not fit the wire format: {exc}") from exc
            queue(sec, usec, device, POS_QUAT_TYPE, payload, by_udp=by_udp)

    def send_velocity(
        self, device: str, sensor: int, velocity: Vec3, quat: Quat, dt: float, now: float
    ) -> None:
        """Queue a Velocity report (low latency) (vrpn.md §9).

        Raises:
            ProtocolError: not CONNECTED, or a value does not fit the wire format.
        """
        payload = VelocityPayload(sensor, velocity, quat, dt).encode()
        self._send(device, VELOCITY_TYPE, payload, now, reliable=False)

    def send_acceleration(
        self, device: str, sensor: int, acceleration: Vec3, quat: Quat, dt: float, now: float
    ) -> None:
        """Queue an Acceleration report (low latency) (vrpn.md §9).

        Raises:
            ProtocolError: not CONNECTED, or a value does not fit the wire format.
        """
        payload = AccelerationPayload(sensor, acceleration, quat, dt).encode()
        self._send(device, ACCELERATION_TYPE, payload, now, reliable=False)

    def send_ping(self, device: str, now: float) -> None:
        """Queue a ping from ``device`` (reliable) (vrpn.md §10).

        A server answers only pings whose sender and type it can map; the descriptions this
        endpoint queues before the first use of a name guarantee that.

        Raises:
            ProtocolError: not CONNECTED.
        """
        self._send(device, PING_TYPE, b"", now, reliable=True)

    def send_pong(self, device: str, now: float) -> None:
        """Queue the pong a device answers every ping with (reliable) (vrpn.md §10).

        Raises:
            ProtocolError: not CONNECTED.
        """
        self._send(device, PONG_TYPE, b"", now, reliable=True)

    def send_text(
        self,
        device: str,
        text: str,
        now: float,
        *,
        severity: TextSeverity = TextSeverity.NORMAL,
        level: int = 0,
    ) -> None:
        """Queue a text message (reliable, always 1032 payload bytes) (vrpn.md §10).

        Raises:
            ProtocolError: not CONNECTED, or the text cannot be encoded.
        """
        payload = TextPayload(severity, level, text).encode()
        self._send(device, TEXT_TYPE, payload, now, reliable=True)

    def send_message(
        self, device: str, type_name: str, payload: bytes, now: float, *, reliable: bool = True
    ) -> None:
        """Queue any user message; unreliable ones go by UDP when possible (vrpn.md §8).

        Raises:
            ProtocolError: not CONNECTED, or a name cannot be registered.
        """
        self._send(device, type_name, bytes(payload), now, reliable=reliable)

    def data_to_send(self) -> bytes:
        """Everything queued for the TCP stream since the last call (our cookie comes first)."""
        return self._outbox.take_tcp()

    def datagrams_to_send(self) -> list[bytes]:
        """The UDP datagrams queued since the last call, each at most 1472 bytes (§8).

        Send them to :attr:`peer_udp_address`.
        """
        return self._outbox.take_datagrams()

    def _require_connected(self) -> None:
        if self._state is not EndpointState.CONNECTED:
            raise ProtocolError(
                f"VRPN endpoint: expected state connected before sending, got {self._state.value}"
            )

    def _send(
        self, device: str, type_name: str, payload: bytes, now: float, *, reliable: bool
    ) -> None:
        self._require_connected()
        sec, usec = split_timestamp(now)
        if not self._setup_sent:
            self._setup_sent = True
            self._outbox.announce(sec, usec)
        by_udp = not reliable and self._router.peer_udp_address is not None
        self._outbox.queue(sec, usec, device, type_name, payload, by_udp=by_udp)
