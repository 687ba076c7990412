"""The simulated VRPN server's sockets seen from asyncio: one protocol object per client
connection, and one for its UDP port.

They are the parts of ``sim.vrpn_server.SimVrpnServer`` that asyncio calls back into — bytes
in, a VRPN endpoint in the server role, bytes out — kept apart from the server's own life
(listening, stops, ticks, connect-backs). They keep the server's books (its connection set and
counters) directly: they exist only as its parts, and the server creates every one of them.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError
from swarmctl.mocap.codec import POS_QUAT_TYPE, VELOCITY_TYPE, CookieReceived, Ping, VrpnEndpoint

if TYPE_CHECKING:
    from swarmctl.sim.vrpn_server import SimVrpnServer

__all__ = ["ClientConnection", "LobListener"]


class ClientConnection(asyncio.Protocol):
    """One client connection: a VRPN endpoint in the server role over a TCP transport."""

    def __init__(self, server: SimVrpnServer, *, tcp_only: bool) -> None:
        self.server = server
        self.endpoint = VrpnEndpoint(tcp_only=tcp_only)
        for device in server._devices:
            self.endpoint.register_sender(device)
        self.endpoint.register_type(POS_QUAT_TYPE)
        if server.send_velocity:
            self.endpoint.register_type(VELOCITY_TYPE)
        self.transport: asyncio.Transport | None = None

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        assert isinstance(transport, asyncio.Transport)
        self.transport = transport
        if self.server.stopped:
            transport.abort()
            return
        self.server._connections.add(self)
        self.server._connections_total += 1
        transport.write(self.endpoint.data_to_send())  # our cookie, without waiting (§2.1)

    def data_received(self, data: bytes) -> None:
        server = self.server
        try:
            events = self.endpoint.receive_data(data)
        except DecodeError:
            self.abort()  # a broken stream is dropped, as the real library does (§4)
            return
        now = server.header_time()
        for event in events:
            if isinstance(event, CookieReceived):
                udp = None
                if not self.endpoint.tcp_only and self.transport is not None:
                    udp = (str(self.transport.get_extra_info("sockname")[0]), server.port)
                self.endpoint.send_setup(now, udp_address=udp)
                server._client_ready()
            elif isinstance(event, Ping) and event.device in server._devices:
                self.endpoint.send_pong(event.device, now)
                server._pings_answered += 1
        self.flush()

    def flush(self) -> None:
        """Write queued TCP bytes and send queued datagrams to the client's UDP port."""
        transport = self.transport
        if transport is None or transport.is_closing():
            return
        out = self.endpoint.data_to_send()
        if out:
            transport.write(out)
        datagrams = self.endpoint.datagrams_to_send()
        peer = self.endpoint.peer_udp_address
        udp = self.server._udp
        if datagrams and peer is not None and udp is not None:
            for datagram in datagrams:
                udp.sendto(datagram, peer)

    def abort(self) -> None:
        """Drop the connection at once (a stopped or killed server)."""
        if self.transport is not None:
            self.transport.abort()
        self.server._connections.discard(self)

    def connection_lost(self, exc: Exception | None) -> None:
        self.server._connections.discard(self)


class LobListener(asyncio.DatagramProtocol):
    """The server's UDP port: lob requests in (vrpn.md §2.1), our reports out."""

    def __init__(self, server: SimVrpnServer) -> None:
        self.server = server

    def datagram_received(self, data: bytes, addr: tuple[str | bytes | int, ...]) -> None:
        self.server._on_lob(data)

    def error_received(self, exc: Exception) -> None:
        # ICMP errors for reports to a client that went away; the TCP side will notice.
        return
