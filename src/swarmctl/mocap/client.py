"""The asyncio VRPN tracker client: ``async with open_vrpn(config) as mocap``.

This is the IO shell around :class:`~swarmctl.mocap.session.ClientSession` (and through it
the sans-IO codec) and the only client-side importer of ``socket`` (for name lookup; the
transports of one attempt live in :mod:`swarmctl.mocap.transports`). It connects in either
style VRPN offers (vrpn.md §2):

* ``tcp://host:port``: one TCP connection to the server's port, everything over it (§2.2);
* classic ``host:port``: a TCP listen socket on the local address of the route to the
  server, a UDP "lob" datagram ``"<ip> <port>\\0"`` every ~2 s until the server connects
  back (§2.1), our UDP description right after the cookie, and reports over UDP — believed
  only from the server's address — as well as over TCP (§8).

Once connected it never gives up: when the server goes away it reconnects by itself, and the
bodies simply age (go stale) in between. Redials back off (:mod:`swarmctl.mocap.backoff`):
0.1 s after a failure or a short-lived connection, doubling to a 2 s cap, with jitter; a
connection that lived ≥ 5 s resets the sequence. So a server that accepts and drops every
connection at once gets a few connections in six seconds, not thousands. A connection that
carries no data at all for ``silence_timeout_s`` is dropped and redialled, because VRPN has no
idle timeout of its own (§11). Only the *first* connection has a deadline: ``open_vrpn`` fails
with one clear line if the server cannot be reached within ``connect_timeout_s``.

Poses are kept newest-wins (:mod:`swarmctl.mocap.bodies`): :meth:`VrpnClient.frames` yields
one frame per read, but a consumer that falls behind gets the reads it missed merged into one
frame with only the newest pose of each body, never a backlog. All times are the running
loop's ``loop.time()``, so under ``swarmctl.runtime.VirtualTimeLoop`` the client follows
virtual time. ``open_vrpn`` runs the client as a service
(:func:`~swarmctl.runtime.service.run_service`): every task is a child of its TaskGroup.
"""

from __future__ import annotations

import asyncio
import contextlib
import ipaddress
import random
import socket
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.errors import MocapUnreachable
from swarmctl.mocap.backoff import BackoffPolicy, Redial
from swarmctl.mocap.bodies import BodyStore
from swarmctl.mocap.feed import FrameFeed, MocapFrame
from swarmctl.mocap.frames import AxisMap
from swarmctl.mocap.session import BodyNaming, ClientSession, SessionCounters
from swarmctl.mocap.transports import LobDialer, ReadHooks, StreamProtocol, StreamTap
from swarmctl.runtime.service import run_service

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Callable, Collection

    from swarmctl.config.schema import MocapConfig
    from swarmctl.mocap.bodies import BodyPose, BodyStatistics
    from swarmctl.runtime.service import ServiceStatus

__all__ = ["MocapFrame", "MocapStatistics", "VrpnClient", "open_vrpn"]


@dataclass(frozen=True, slots=True)
class MocapStatistics:
    """Counters of one client since it was opened (summed over reconnects)."""

    server: str
    connected: bool
    connections: int
    """Connections that came up; each one after the first is a reconnect."""
    rtt_ms: float | None
    """Ping → pong round trip of the latest answered ping (vrpn.md §10)."""
    reports: int
    ignored_reports: int
    foreign_datagrams: int
    malformed: int
    lobs_sent: int
    last_error: str | None
    refused_connect_backs: int = 0
    """Classic mode: TCP connections to our listen socket from an address other than the
    server's, closed unanswered (never sent our cookie)."""


class VrpnClient:
    """A VRPN tracker client; use :func:`open_vrpn` to get a running one.

    Read poses with ``async for frame in client.frames()`` or :meth:`latest`; read statistics
    with :meth:`snapshot` and :meth:`statistics`.
    """

    def __init__(
        self,
        config: MocapConfig,
        *,
        bodies: Collection[str] | None = None,
        stale_after_s: float | None = None,
        attempt_timeout_s: float = 2.0,
        ping_interval_s: float = 1.0,
        silence_timeout_s: float = 5.0,
        backoff: BackoffPolicy | None = None,
        draw: Callable[[], float] | None = None,
        tap: StreamTap | None = None,
    ) -> None:
        self.config = config
        self._store = BodyStore(
            stale_after_s=stale_after_s or config.stale_after_s, expected=bodies or ()
        )
        self._naming = BodyNaming.build(config.body_mode, config.tracker, bodies)
        self._axes = AxisMap.from_config(config)
        self._attempt_timeout_s = attempt_timeout_s
        self._redial = Redial(backoff or BackoffPolicy(), draw or random.Random().random)
        self._ping_interval_s = ping_interval_s
        self._silence_timeout_s = silence_timeout_s
        self._loop = asyncio.get_running_loop()
        self._epoch_offset = time.time() - self._loop.time()
        self._feed = FrameFeed(self._store)
        self._hooks = ReadHooks(self._now, self._delivered, tap)
        self._lob: LobDialer | None = None
        self._connected = asyncio.Event()
        self._server_ip: str | None = None
        self._last_rx = 0.0
        self._session: ClientSession | None = None
        self._totals = SessionCounters()
        self._connections = 0
        self._rtt_s: float | None = None
        self._last_error: str | None = None

    # -- reading -------------------------------------------------------------------------------

    @property
    def server(self) -> str:
        """The server address as configured (used in messages)."""
        return self.config.server

    @property
    def connected(self) -> bool:
        """True while a connection is up."""
        return self._connected.is_set()

    def frames(self) -> AsyncIterator[MocapFrame]:
        """An async iterator of frames, newest poses only; it ends when the client closes.

        Each frame holds the bodies one read updated; a consumer that falls behind gets the
        reads it missed merged into one frame (see :mod:`swarmctl.mocap.feed`).
        """
        return self._feed.stream()

    def latest(self, body: str) -> BodyPose | None:
        """The newest pose of ``body`` (None before its first report); marks it read."""
        return self._store.latest(body)

    def snapshot(self, now: float | None = None) -> tuple[BodyStatistics, ...]:
        """Per-body statistics at ``now`` (default: the loop's current time)."""
        return self._store.snapshot(self._now() if now is None else now)

    def statistics(self) -> MocapStatistics:
        """Client-wide counters."""
        totals = self._totals
        live = self._session.counters if self._session is not None else SessionCounters()
        rtt = self._rtt_s
        return MocapStatistics(
            server=self.server,
            connected=self.connected,
            connections=self._connections,
            rtt_ms=None if rtt is None else rtt * 1000.0,
            reports=totals.reports + live.reports,
            ignored_reports=totals.ignored_reports + live.ignored_reports,
            foreign_datagrams=totals.foreign_datagrams + live.foreign_datagrams,
            malformed=totals.malformed + live.malformed,
            lobs_sent=0 if self._lob is None else self._lob.lobs_sent,
            last_error=self._last_error,
            refused_connect_backs=0 if self._lob is None else self._lob.refused_connect_backs,
        )

    async def wait_connected(self) -> None:
        """Return once a connection is up (at once if one is)."""
        await self._connected.wait()

    # -- internals -----------------------------------------------------------------------------

    def _now(self) -> float:
        return self._loop.time()

    def _delivered(self, updates: dict[str, BodyPose]) -> None:
        """Note one trusted read; hand its updates to every frames() consumer, newest-wins."""
        now = self._now()
        self._last_rx = now
        session = self._session
        if session is not None and session.rtt_s is not None:
            self._rtt_s = session.rtt_s
        self._feed.publish(updates, now)

    def _new_session(self, udp_address: tuple[str, int] | None = None) -> ClientSession:
        return ClientSession(
            store=self._store,
            naming=self._naming,
            axes=self._axes,
            epoch_offset=self._epoch_offset,
            udp_address=udp_address,
            server_host=self._server_ip,
            ping_interval_s=self._ping_interval_s,
        )

    def _unreachable(self, reason: str) -> MocapUnreachable:
        return MocapUnreachable(f"mocap server {self.server}: {reason}")

    async def _resolve(self) -> str:
        """The server's IPv4 address (VRPN is IPv4 only, vrpn.md §1)."""
        host = self.config.host
        with contextlib.suppress(ValueError):
            return str(ipaddress.IPv4Address(host))
        try:
            infos = await self._loop.getaddrinfo(
                host, self.config.port, family=socket.AF_INET, type=socket.SOCK_STREAM
            )
        except OSError as exc:
            raise self._unreachable(f"cannot resolve host {host!r} ({exc})") from exc
        return str(infos[0][4][0])

    async def _run(self, status: ServiceStatus, connect_timeout_s: float) -> None:
        """Connect, serve the connection, reconnect; forever once the first one came up.

        ``status.started()`` is called when the first connection is up.

        Raises:
            MocapUnreachable: the host does not resolve, or no first connection in time.
        """
        self._server_ip = await self._resolve()
        deadline = self._now() + connect_timeout_s
        server = (self._server_ip, self.config.port)
        lob = None if self.config.tcp_only else LobDialer(self._hooks, server, self._new_session)
        self._lob = lob
        try:
            while True:
                started = self._now()
                limit = self._attempt_timeout_s
                if self._connections == 0:  # only the first connection has a deadline
                    if started >= deadline:
                        raise self._unreachable(self._last_error or "no answer")
                    limit = min(limit, deadline - started)
                if lob is None:
                    stream = await self._dial_tcp(limit)
                else:
                    stream = await lob.dial(limit)
                    self._last_error = lob.last_error if stream is None else self._last_error
                if stream is None:
                    wake = self._redial.attempt_failed(started)
                else:
                    connected_at = self._now()
                    await self._serve(stream, status)
                    wake = self._redial.connection_ended(connected_at, self._now())
                if self._connections == 0:
                    wake = min(wake, deadline)
                await asyncio.sleep(max(0.0, wake - self._now()))
        finally:
            if lob is not None:
                lob.close()
            self._feed.close()  # frames() ends for every reader

    async def _dial_tcp(self, limit: float) -> StreamProtocol | None:
        """One ``tcp://`` connection attempt; None (and ``_last_error``) if it failed."""
        assert self._server_ip is not None
        session = self._new_session(None)
        try:
            async with asyncio.timeout(limit):
                _, stream = await self._loop.create_connection(
                    lambda: StreamProtocol(self._hooks, session), self._server_ip, self.config.port
                )
        except ConnectionRefusedError:
            self._last_error = "connection refused"
            return None
        except TimeoutError:
            self._last_error = "no answer (the TCP connect timed out)"
            return None
        except OSError as exc:
            self._last_error = exc.strerror or str(exc)
            return None
        return stream

    async def _serve(self, stream: StreamProtocol, status: ServiceStatus) -> None:
        """Run one established connection until it ends, then fold its counters in."""
        session = stream.session
        self._session = session
        self._connections += 1
        self._connected.set()
        self._last_rx = self._now()
        if self._connections == 1:
            status.started()
        try:
            while True:
                quiet_until = self._last_rx + self._silence_timeout_s
                done, _ = await asyncio.wait({stream.closed}, timeout=quiet_until - self._now())
                if done:
                    self._last_error = stream.closed.result()
                    break
                if self._now() >= self._last_rx + self._silence_timeout_s:
                    stream.end(f"no data for {self._silence_timeout_s:g} s")
        finally:
            stream.end("closed")
            self._connected.clear()
            self._session = None
            totals, counters = self._totals, session.counters
            totals.reports += counters.reports
            totals.ignored_reports += counters.ignored_reports
            totals.foreign_datagrams += counters.foreign_datagrams
            totals.malformed += counters.malformed


@contextlib.asynccontextmanager
async def open_vrpn(
    config: MocapConfig,
    *,
    bodies: Collection[str] | None = None,
    stale_after_s: float | None = None,
    connect_timeout_s: float = 3.0,
    attempt_timeout_s: float = 2.0,
    ping_interval_s: float = 1.0,
    silence_timeout_s: float = 5.0,
    backoff: BackoffPolicy | None = None,
    draw: Callable[[], float] | None = None,
    tap: StreamTap | None = None,
) -> AsyncIterator[VrpnClient]:
    """Connect to the VRPN server ``config`` names and keep a connection up until exit.

    Args:
        config: the mocap section (address, connection style, axes, body mode).
        bodies: the body names to keep; None keeps every body the server announces.
        stale_after_s: staleness threshold (default ``config.stale_after_s``).
        connect_timeout_s: how long the first connection may take before we give up.
        attempt_timeout_s: how long one attempt waits for its TCP connect or, in classic
            mode, for the connect-back after the lob (VRPN's own client lobs every ~2 s).
        ping_interval_s: how often to ping for the round-trip time.
        silence_timeout_s: drop and redial a connection that carries nothing this long.
        backoff: the redial pauses (default :class:`BackoffPolicy`: 0.1 s doubling to 2 s).
        draw: uniform draws in [0, 1) for the jitter (default: a fresh ``random.Random``;
            a simulated world passes seeded ones, ``SimWorld.redial_draws``, so its flights
            replay exactly).
        tap: sees every read from the server first, raw (e.g. a
            :class:`~swarmctl.mocap.recording_file.RecordingWriter`).

    Raises:
        MocapUnreachable: no connection within ``connect_timeout_s`` (refused, no answer, no
            connect-back), or the host name does not resolve; one line naming the server.
    """
    client = VrpnClient(
        config,
        bodies=bodies,
        stale_after_s=stale_after_s,
        attempt_timeout_s=attempt_timeout_s,
        ping_interval_s=ping_interval_s,
        silence_timeout_s=silence_timeout_s,
        backoff=backoff,
        draw=draw,
        tap=tap,
    )
    async with run_service(
        lambda status: client._run(status, connect_timeout_s), name=f"vrpn {config.server}"
    ):
        yield client
