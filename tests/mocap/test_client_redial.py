"""How the VRPN client redials and whom it accepts, over loopback, in virtual time (lockstep).

A server that drops every connection is redialled on the backoff of
:mod:`swarmctl.mocap.backoff`, a connection that lived 5 s resets it, and in classic mode
only the server's own address may connect back (vrpn.md §2.1, §11)."""

from __future__ import annotations

import asyncio
import contextlib
import itertools

import pytest

from swarmctl.config.schema import MocapConfig
from swarmctl.mocap.client import open_vrpn
from swarmctl.mocap.codec import Cookie, LobRequest
from swarmctl.runtime import run_lockstep
from tests.mocap.vrpn_loopback import run_for

COOKIE = Cookie().encode()


def _tcp_config(port: int) -> MocapConfig:
    return MocapConfig(f"tcp://127.0.0.1:{port}", "127.0.0.1", port, tcp_only=True)


def test_a_server_that_drops_every_connection_is_redialled_with_backoff() -> None:
    async def main() -> None:
        loop = asyncio.get_running_loop()
        accepted: list[float] = []

        def drop(_reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
            accepted.append(loop.time())
            writer.close()

        listener = await asyncio.start_server(drop, "127.0.0.1", 0)
        port = listener.sockets[0].getsockname()[1]
        async with open_vrpn(_tcp_config(port), draw=lambda: 0.0) as mocap:
            await run_for(6.0 - (loop.time() - accepted[0]))
            stats = mocap.statistics()
        listener.close()
        await listener.wait_closed()
        since_first = [t - accepted[0] for t in accepted]
        assert since_first == pytest.approx([0.0, 0.1, 0.3, 0.7, 1.5, 3.1, 5.1], abs=0.01)
        assert stats.connections == len(accepted)
        assert not stats.connected
        # Closed with our cookie unread, the kernel may turn the close into a reset.
        assert stats.last_error in {
            "the server closed the connection",
            "connection lost: [Errno 104] Connection reset by peer",
        }

    run_lockstep(main())


def test_a_connection_that_lived_five_seconds_resets_the_backoff() -> None:
    async def main() -> None:
        loop = asyncio.get_running_loop()
        accepted: list[float] = []

        async def mute(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
            accepted.append(loop.time())
            writer.write(COOKIE)  # says hello, then nothing until the client gives up on it
            await reader.read()
            writer.close()

        listener = await asyncio.start_server(mute, "127.0.0.1", 0)
        port = listener.sockets[0].getsockname()[1]
        async with open_vrpn(_tcp_config(port), silence_timeout_s=5.0, draw=lambda: 0.0):
            await run_for(12.0)
        listener.close()
        await listener.wait_closed()
        gaps = [b - a for a, b in itertools.pairwise(accepted)]
        # Each connection lived the 5 s silence timeout, so every redial pauses the first 0.1 s.
        assert gaps == pytest.approx([5.1, 5.1], abs=0.01)

    run_lockstep(main())


async def stranger_hears(host: str, port: int) -> bytes:
    """Connect to ``host:port`` from 127.0.0.2; everything it sends until it closes."""
    reader, writer = await asyncio.open_connection(host, port, local_addr=("127.0.0.2", 0))
    heard = b""
    with contextlib.suppress(ConnectionError):
        heard = await reader.read()
    writer.close()
    return heard


class _ClassicServer(asyncio.DatagramProtocol):
    """Answers a lob with a stranger's connection first (from 127.0.0.2), then its own."""

    def __init__(self) -> None:
        self.stranger_heard: bytes | None = None
        self.server_heard: bytes | None = None
        self.listen_port: int | None = None
        self.done = asyncio.Event()
        self._tasks: set[asyncio.Task[None]] = set()
        self._writers: list[asyncio.StreamWriter] = []

    def datagram_received(self, data: bytes, addr: tuple[str | bytes | int, ...]) -> None:
        if self.done.is_set() or self._tasks:
            return  # one connect-back per test
        task = asyncio.ensure_future(self._connect_back(LobRequest.decode(data)))
        self._tasks.add(task)

    async def _connect_back(self, lob: LobRequest) -> None:
        self.listen_port = lob.port
        self.stranger_heard = await stranger_hears(lob.host, lob.port)
        reader, writer = await asyncio.open_connection(
            lob.host, lob.port, local_addr=("127.0.0.1", 0)
        )
        self._writers.append(writer)
        self.server_heard = await reader.readexactly(len(COOKIE))
        writer.write(COOKIE)
        self.done.set()

    def close(self) -> None:
        for writer in self._writers:
            writer.close()
        for task in self._tasks:
            task.cancel()


def test_classic_mode_accepts_the_connect_back_only_from_the_server_address() -> None:
    async def main() -> None:
        loop = asyncio.get_running_loop()
        server = _ClassicServer()
        udp, _ = await loop.create_datagram_endpoint(lambda: server, local_addr=("127.0.0.1", 0))
        port = int(udp.get_extra_info("sockname")[1])
        config = MocapConfig(f"127.0.0.1:{port}", "127.0.0.1", port, tcp_only=False)
        try:
            async with open_vrpn(config) as mocap:
                async with asyncio.timeout(2.0):
                    await server.done.wait()
                await run_for(0.1)
                assert server.listen_port is not None
                # Once connected, a stranger is still turned away, unanswered.
                late_stranger_heard = await stranger_hears("127.0.0.1", server.listen_port)
                stats = mocap.statistics()
        finally:
            server.close()
            udp.close()
        assert server.stranger_heard == b""  # closed unanswered: no cookie for a stranger
        assert server.server_heard == COOKIE  # the server's own connection got it
        assert late_stranger_heard == b""
        assert stats.refused_connect_backs == 2
        assert stats.connections == 1
        assert stats.connected

    run_lockstep(main())
