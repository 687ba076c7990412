"""The asyncio transports of the VRPN client: one TCP stream, UDP receivers, the lob dialler.

``mocap.client`` decides *when* to connect; this module does the socket work of one attempt
or one connection (vrpn.md §2, §8) and hands every read to a :class:`~swarmctl.mocap.session.
ClientSession`, then the session's updates to :class:`ReadHooks`. No ``socket`` import:
every address here is already a dotted IPv4 string, which asyncio binds without it.
"""

from __future__ import annotations

import asyncio
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

from swarmctl.errors import DecodeError
from swarmctl.mocap.codec import LobRequest

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.mocap.bodies import BodyPose
    from swarmctl.mocap.session import ClientSession

__all__ = ["DatagramReceiver", "LobDialer", "ReadHooks", "StreamProtocol", "StreamTap"]


class StreamTap(Protocol):
    """Sees the server's raw traffic before the session does (a recorder, for one).

    ``now`` is the loop time of the read. Only the server's own datagrams are shown.
    """

    def connection_opened(self) -> None: ...

    def tcp(self, data: bytes, now: float) -> None: ...

    def datagram(self, data: bytes, now: float) -> None: ...


@dataclass(frozen=True, slots=True)
class ReadHooks:
    """What the transports need from the client: its clock, where a trusted read goes, and
    the tap that sees every read from the server (None: no one)."""

    now: Callable[[], float]
    delivered: Callable[[dict[str, BodyPose]], None]
    tap: StreamTap | None = None


class StreamProtocol(asyncio.Protocol):
    """The TCP connection of one session: bytes in, bytes out, ``closed`` when it ends."""

    def __init__(self, hooks: ReadHooks, session: ClientSession) -> None:
        self.hooks = hooks
        self.session = session
        self.closed: asyncio.Future[str] = asyncio.get_running_loop().create_future()
        self.transport: asyncio.Transport | None = None

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        assert isinstance(transport, asyncio.Transport)
        self.transport = transport
        if self.hooks.tap is not None:
            self.hooks.tap.connection_opened()
        transport.write(self.session.data_to_send())  # our cookie (vrpn.md §3)

    def data_received(self, data: bytes) -> None:
        now = self.hooks.now()
        if self.hooks.tap is not None:
            self.hooks.tap.tcp(data, now)
        try:
            self.hooks.delivered(self.session.receive_tcp(data, now))
        except DecodeError as exc:
            self.end(f"broken stream: {exc}")
            return
        self.session.poll(now)
        self.send_pending()

    def send_pending(self) -> None:
        """Write whatever the session queued (setup, pings)."""
        out = self.session.data_to_send()
        if out and self.transport is not None and not self.transport.is_closing():
            self.transport.write(out)

    def eof_received(self) -> bool:
        self.end("the server closed the connection")
        return False

    def connection_lost(self, exc: Exception | None) -> None:
        self.end(f"connection lost: {exc}" if exc else "the server closed the connection")

    def end(self, reason: str) -> None:
        """Close the transport and report why, once."""
        if self.transport is not None:
            self.transport.close()
        if not self.closed.done():
            self.closed.set_result(reason)


class DatagramReceiver(asyncio.DatagramProtocol):
    """A UDP socket: the lob sender (ICMP errors noted) or the report receiver of a session.

    Reports are believed only from ``trusted_host``, the server's address (vrpn.md §8).
    """

    def __init__(self, hooks: ReadHooks, trusted_host: str) -> None:
        self.hooks = hooks
        self.trusted_host = trusted_host
        self.stream: StreamProtocol | None = None
        self.refused = False

    def datagram_received(self, data: bytes, addr: tuple[str | bytes | int, ...]) -> None:
        stream = self.stream
        if stream is None:
            return
        host, now = str(addr[0]), self.hooks.now()
        updates = stream.session.receive_datagram(data, host, now)  # counts foreign ones
        if host == self.trusted_host:
            if self.hooks.tap is not None:
                self.hooks.tap.datagram(data, now)
            self.hooks.delivered(updates)
            stream.session.poll(now)
            stream.send_pending()  # a ping, say, goes by TCP (vrpn.md §8)

    def error_received(self, exc: Exception) -> None:
        # On a connected UDP socket, ICMP port unreachable surfaces here (vrpn.md §8).
        self.refused = self.refused or isinstance(exc, ConnectionRefusedError)


class _ConnectBack(asyncio.Protocol):
    """A connection to our listen socket: the server's connect-back, or one to close.

    Only the peer address tells who connected, and it is known only here, once the
    connection is made. A peer other than the server is closed before a byte is written: a
    stranger on the network never gets our cookie nor takes the server's place (vrpn.md
    §2.1). The server's connection, if we wait for one, is handed to the dialler, which gives
    it its stream; one we do not wait for (a second connect-back) is closed as well.
    """

    def __init__(self, dialer: LobDialer) -> None:
        self.dialer = dialer

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        assert isinstance(transport, asyncio.Transport)
        peer = transport.get_extra_info("peername")
        host = None if peer is None else str(peer[0])
        if host != self.dialer.server[0] or not self.dialer.take_connect_back(transport):
            self.dialer.refused_connect_backs += int(host != self.dialer.server[0])
            transport.close()


class LobDialer:
    """Classic-mode connection attempts: lob socket, listen socket, per-connection UDP port.

    Like the real client (vrpn.md §2.1, §11) it keeps one TCP listen socket, bound to the
    local address of the route to the server, for its whole life, and sends the same lob
    ``"<ip> <port>\\0"`` at every attempt. Each connection gets a fresh UDP report port.

    Args:
        hooks: the client's clock and read sink.
        server: the server's (IPv4, port).
        new_session: builds the session of a connection from our (IPv4, UDP port).
    """

    def __init__(
        self,
        hooks: ReadHooks,
        server: tuple[str, int],
        new_session: Callable[[tuple[str, int]], ClientSession],
    ) -> None:
        self.hooks = hooks
        self.server = server
        self.new_session = new_session
        self.lobs_sent = 0
        self.refused_connect_backs = 0
        self.last_error: str | None = None
        self._lob: asyncio.DatagramTransport | None = None
        self._lob_protocol = DatagramReceiver(hooks, server[0])
        self._listener: asyncio.Server | None = None
        self._receiver: tuple[asyncio.DatagramTransport, DatagramReceiver] | None = None
        self._accepting: asyncio.Future[StreamProtocol] | None = None
        self._local_ip = ""

    async def _open(self) -> None:
        """Lob socket (connected UDP, which also tells our route's local IP) and listener."""
        loop = asyncio.get_running_loop()
        if self._lob is None:
            self._lob, _ = await loop.create_datagram_endpoint(
                lambda: self._lob_protocol, remote_addr=self.server
            )
            self._local_ip = str(self._lob.get_extra_info("sockname")[0])
        if self._listener is None:
            self._listener = await loop.create_server(self._accept, self._local_ip, 0, backlog=1)
        if self._receiver is None:
            self._receiver = await loop.create_datagram_endpoint(
                lambda: DatagramReceiver(self.hooks, self.server[0]),
                local_addr=(self._local_ip, 0),
            )

    def _accept(self) -> asyncio.Protocol:
        """Protocol for a connection to the listen socket (it decides once it sees the peer)."""
        return _ConnectBack(self)

    def take_connect_back(self, transport: asyncio.Transport) -> bool:
        """Make ``transport`` (from the server's address) the awaited connection, if it is.

        False when no connect-back is awaited any more (one already came, or the wait ended).
        """
        if self._accepting is None or self._accepting.done() or self._receiver is None:
            return False
        udp, receiver = self._receiver
        udp_port = int(udp.get_extra_info("sockname")[1])
        stream = StreamProtocol(self.hooks, self.new_session((self._local_ip, udp_port)))
        receiver.stream = stream
        transport.set_protocol(stream)
        stream.connection_made(transport)  # writes our cookie
        self._accepting.set_result(stream)
        return True

    async def dial(self, limit: float) -> StreamProtocol | None:
        """Lob once and wait up to ``limit`` s for the connect-back; None and ``last_error``."""
        try:
            await self._open()
        except OSError as exc:
            self.last_error = exc.strerror or str(exc)
            return None
        assert self._lob is not None
        assert self._listener is not None
        port = int(self._listener.sockets[0].getsockname()[1])
        self._lob_protocol.refused = False
        self._accepting = asyncio.get_running_loop().create_future()
        self._lob.sendto(LobRequest(self._local_ip, port).encode())
        self.lobs_sent += 1
        try:
            async with asyncio.timeout(limit):
                stream = await self._accepting
        except TimeoutError:
            self.last_error = (
                "UDP port unreachable: nothing answers the VRPN lob there"
                if self._lob_protocol.refused
                else "no connect-back after the UDP lob (is a firewall blocking it?)"
            )
            return None
        finally:
            self._accepting = None
        receiver, self._receiver = self._receiver, None  # a reconnect gets a fresh port (§11)
        if receiver is not None:
            stream.closed.add_done_callback(lambda _: receiver[0].close())
        return stream

    def close(self) -> None:
        """Close every socket this dialler opened."""
        if self._lob is not None:
            self._lob.close()
        if self._listener is not None:
            self._listener.close()
        if self._receiver is not None:
            self._receiver[0].close()
