"""The VRPN 07.38 sans-IO codec: one import point for the client, the simulated server and tests.

VRPN has no Python package, so we speak it ourselves (vrpn.md). The codec is layered, each
layer usable on its own and none doing any IO:

1. **Records** (``_wire``, ``_payloads``): :class:`Cookie`, :class:`Message` (the
   24-byte header plus payload), :class:`LobRequest`, and the payloads — :class:`NamePayload`
   (sender/type descriptions), :class:`UdpHostPayload`, :class:`LogNamesPayload`,
   :class:`PosQuatPayload`, :class:`VelocityPayload`, :class:`AccelerationPayload`,
   :class:`TextPayload`. Frozen dataclasses with ``encode()``/``decode()``.
2. **Framing** (``_stream``): :class:`StreamDecoder` for TCP (any split, bounded buffer,
   broken for good after a framing error), :func:`decode_datagram` for UDP (both also return
   lightweight :data:`Frame` tuples: ``feed_frames``/:func:`split_datagram`),
   :class:`MessageEncoder` (per-transport sequence numbers) and :class:`DatagramPacker`.
3. **Connection** (``_endpoint``, ``_events``): :class:`VrpnEndpoint`, the per-
   connection state machine that resolves the peer's ids to names and turns messages into
   events such as :class:`TrackerReport`, and queues our own descriptions, reports and pongs.
   It composes an :class:`IncomingRouter` (``_router``: the peer's name tables) and an
   :class:`OutgoingQueue` (``_outbox``: our names, sequence counters, output buffers).

Typical client loop (``tcp://`` mode)::

    endpoint = VrpnEndpoint(tcp_only=True)
    write(endpoint.data_to_send())                 # our cookie
    for event in endpoint.receive_data(read()):
        if isinstance(event, CookieReceived):
            endpoint.send_setup(now)
            endpoint.send_ping("Tracker0", now)
        elif isinstance(event, TrackerReport) and event.device == "Tracker0":
            use(event.sensor, event.pos, event.quat, event.timestamp)
    write(endpoint.data_to_send())
"""

from __future__ import annotations

from swarmctl.mocap.codec._endpoint import EndpointState, VrpnEndpoint
from swarmctl.mocap.codec._events import (
    AccelerationReport,
    CookieReceived,
    EndpointStatistics,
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
from swarmctl.mocap.codec._outbox import OutgoingQueue
from swarmctl.mocap.codec._payloads import (
    AccelerationPayload,
    LogNamesPayload,
    NamePayload,
    PosQuatPayload,
    Quat,
    TextPayload,
    TextSeverity,
    UdpHostPayload,
    VelocityPayload,
    check_empty,
    check_size,
)
from swarmctl.mocap.codec._router import IncomingRouter
from swarmctl.mocap.codec._stream import (
    DatagramPacker,
    Frame,
    MessageEncoder,
    StreamDecoder,
    decode_datagram,
    split_datagram,
)
from swarmctl.mocap.codec._wire import (
    ACCELERATION_TYPE,
    CONNECTION_EVENT_TYPES,
    CONTROL_SENDER,
    COOKIE_SIZE,
    DEFAULT_PORT,
    DESCRIPTION_MAX_PAYLOAD,
    HEADER_SIZE,
    MAX_NAMES_PER_SIDE,
    PING_TYPE,
    PONG_TYPE,
    POS_QUAT_TYPE,
    TCP_MAX_PAYLOAD,
    TEXT_TYPE,
    UDP_MAX_DATAGRAM,
    VELOCITY_TYPE,
    VRPN_MAJOR,
    VRPN_MINOR,
    Cookie,
    LobRequest,
    Message,
    SystemType,
    padded_size,
    split_timestamp,
)

__all__ = [
    "ACCELERATION_TYPE",
    "CONNECTION_EVENT_TYPES",
    "CONTROL_SENDER",
    "COOKIE_SIZE",
    "DEFAULT_PORT",
    "DESCRIPTION_MAX_PAYLOAD",
    "HEADER_SIZE",
    "MAX_NAMES_PER_SIDE",
    "PING_TYPE",
    "PONG_TYPE",
    "POS_QUAT_TYPE",
    "TCP_MAX_PAYLOAD",
    "TEXT_TYPE",
    "UDP_MAX_DATAGRAM",
    "VELOCITY_TYPE",
    "VRPN_MAJOR",
    "VRPN_MINOR",
    "AccelerationPayload",
    "AccelerationReport",
    "Cookie",
    "CookieReceived",
    "DatagramPacker",
    "EndpointState",
    "EndpointStatistics",
    "Event",
    "Frame",
    "IncomingRouter",
    "LobRequest",
    "LogNamesPayload",
    "LogRequested",
    "MalformedMessage",
    "Message",
    "MessageEncoder",
    "NameKind",
    "NamePayload",
    "OutgoingQueue",
    "PeerDescribed",
    "Ping",
    "Pong",
    "PosQuatPayload",
    "Quat",
    "StreamDecoder",
    "SystemType",
    "TextPayload",
    "TextReceived",
    "TextSeverity",
    "TrackerReport",
    "UdpDescribed",
    "UdpHostPayload",
    "UserMessage",
    "VelocityPayload",
    "VelocityReport",
    "VrpnEndpoint",
    "check_empty",
    "check_size",
    "decode_datagram",
    "padded_size",
    "split_datagram",
    "split_timestamp",
]
