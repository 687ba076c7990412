"""A simulated VRPN server: a real asyncio TCP + UDP server on loopback that speaks VRPN 07.38.

It behaves like ``vrpn_server`` as far as a tracker client can tell (vrpn.md): one port for
both connection styles — a TCP connection to the listen port is TCP-only (§2.2), a UDP lob
datagram makes it connect back over TCP and, after the client's UDP description, send the
reports over UDP (§2.1, §8). It serves one tracker device per rigid body with sensor 0, as
Motive does (or ``Tracker0:2``-named bodies as sensors of one tracker), sends ``Pos_Quat``
(optionally ``Velocity``) at ``rate_hz``, answers pings from its own devices with pongs
(§10), and injects faults: timestamp jitter, latency, position noise, per-body dropouts and
whole-server stops (connections dropped, new ones refused, then accepted again).

Poses come from a **pose source** called with the loop's time at each tick (see
:data:`~swarmctl.sim.vrpn_reports.PoseSource`); what each tick says is decided by the pure
:class:`~swarmctl.sim.vrpn_reports.ReportMaker`. All timers run on the event loop, so under
``swarmctl.runtime.VirtualTimeLoop`` the server follows virtual time; header timestamps are an
injectable epoch offset plus loop time. What asyncio calls back for each connection and for the
UDP port is in ``sim.vrpn_connections``. This module and ``mocap.client`` are the only
importers of ``socket``.
"""

from __future__ import annotations

import asyncio
import contextlib
import socket
import time
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError, MocapError
from swarmctl.mocap.codec import EndpointState, LobRequest
from swarmctl.mocap.frames import IDENTITY_QUAT, AxisMap
from swarmctl.runtime.service import run_service
from swarmctl.sim.vrpn_connections import ClientConnection, LobListener
from swarmctl.sim.vrpn_reports import Dropout, ReportMaker, ServerStop, VrpnFaults

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Coroutine

    from swarmctl.runtime.service import ServiceStatus
    from swarmctl.sim.vrpn_reports import PoseSource, TrackerSample

__all__ = ["SimVrpnServer", "SimVrpnStatistics", "open_sim_vrpn_server"]

#: How long a connect-back to a lobbing client may take before we give up on it.
CONNECT_BACK_TIMEOUT_S = 2.0


@dataclass(frozen=True, slots=True)
class SimVrpnStatistics:
    """Counters of a simulated server since it started."""

    ticks: int
    reports_sent: int
    """Pos_Quat messages queued to clients (one per body per client per tick)."""
    clients: int
    """Connections open now."""
    connections: int
    """Connections accepted or connected back so far."""
    lobs_received: int
    lobs_rejected: int
    connect_back_failures: int
    pings_answered: int
    stopped: bool


class SimVrpnServer:
    """A running simulated VRPN server; get one from :func:`open_sim_vrpn_server`."""

    def __init__(
        self,
        pose_source: PoseSource,
        *,
        host: str,
        port: int,
        rate_hz: float,
        faults: VrpnFaults,
        seed: int,
        axes: tuple[str, str, str],
        body_mode: str,
        send_velocity: bool,
        epoch_offset: float | None,
    ) -> None:
        if rate_hz <= 0:
            raise MocapError(f"simulated VRPN server: rate_hz must be > 0, got {rate_hz}")
        self.host = host
        self.rate_hz = rate_hz
        self.send_velocity = send_velocity
        self._source = pose_source
        self._requested_port = port
        self._port = port
        self._faults = faults
        self._maker = ReportMaker(
            axes=AxisMap.from_axes(axes), faults=faults, body_mode=body_mode, seed=seed
        )
        self._tasks: asyncio.TaskGroup | None = None  # set by _serve
        self._background: set[asyncio.Task[None]] = set()
        self._loop = asyncio.get_running_loop()
        self._start = self._loop.time()
        self._epoch_offset = time.time() - self._start if epoch_offset is None else epoch_offset
        self._devices: dict[str, None] = {}  # an ordered set: ids follow first appearance
        self._connections: set[ClientConnection] = set()
        self._listener: asyncio.Server | None = None
        self._udp: asyncio.DatagramTransport | None = None
        self._scheduled_stops = sorted(faults.stops, key=lambda stop: stop.start_s)
        self._stopped_until: float | None = None
        self._ticks = 0
        self._reports_sent = 0
        self._connections_total = 0
        self._lobs_received = 0
        self._lobs_rejected = 0
        self._connect_back_failures = 0
        self._pings_answered = 0

    # -- public ------------------------------------------------------------------------------

    @property
    def port(self) -> int:
        """The TCP and UDP port (the same number for both, vrpn.md §1)."""
        return self._port

    @property
    def address(self) -> str:
        """``host:port``, the classic (UDP lob) address; prefix ``tcp://`` for TCP-only."""
        return f"{self.host}:{self._port}"

    @property
    def now(self) -> float:
        """Seconds since the server started (the time base of dropouts and stops)."""
        return self._loop.time() - self._start

    @property
    def stopped(self) -> bool:
        """True during a stop: no connections, nothing listening."""
        return self._stopped_until is not None

    def header_time(self) -> float:
        """The Unix time the headers carry now (epoch offset + loop time)."""
        return self._epoch_offset + self._loop.time()

    def stop_for(self, duration: float) -> None:
        """Stop now: drop every connection and refuse new ones for ``duration`` seconds."""
        until = self._loop.time() + duration
        if self._stopped_until is not None:
            self._stopped_until = max(self._stopped_until, until)
            return
        self._stopped_until = until
        for connection in list(self._connections):
            connection.abort()
        if self._listener is not None:
            self._listener.close()
            self._listener = None
        if self._udp is not None:
            self._udp.close()
            self._udp = None
        self._spawn(self._restart_later(), "vrpn server restart")

    def dropout(self, body: str, start: float, duration: float) -> None:
        """Occlude ``body`` from server time ``start`` (see :attr:`now`) for ``duration`` s."""
        self._maker.add_dropout(Dropout(body, start, duration))

    def peer_udp_addresses(self) -> tuple[tuple[str, int], ...]:
        """Where the server sends UDP reports: each lob-mode client's described port (§8)."""
        return tuple(
            address
            for connection in self._connections
            if (address := connection.endpoint.peer_udp_address) is not None
        )

    def statistics(self) -> SimVrpnStatistics:
        """The server's counters."""
        return SimVrpnStatistics(
            ticks=self._ticks,
            reports_sent=self._reports_sent,
            clients=len(self._connections),
            connections=self._connections_total,
            lobs_received=self._lobs_received,
            lobs_rejected=self._lobs_rejected,
            connect_back_failures=self._connect_back_failures,
            pings_answered=self._pings_answered,
            stopped=self.stopped,
        )

    def _client_ready(self) -> None:
        """A client's cookie arrived: it can take reports now (a replay starts its clock)."""

    # -- sockets -----------------------------------------------------------------------------

    def _spawn(self, work: Coroutine[object, object, None], name: str) -> None:
        """Start a child of the server's TaskGroup that ends with the server."""
        assert self._tasks is not None
        task = self._tasks.create_task(work, name=name)
        self._background.add(task)
        task.add_done_callback(self._background.discard)

    async def _open_sockets(self) -> None:
        """Listen on TCP and UDP with one port number; pick a free pair when port is 0."""
        last: OSError | None = None
        for _ in range(20):
            try:
                listener = await self._loop.create_server(
                    lambda: ClientConnection(self, tcp_only=True),
                    self.host,
                    self._port,
                    family=socket.AF_INET,
                    reuse_address=True,
                )
            except OSError as exc:
                raise MocapError(
                    f"simulated VRPN server: cannot listen on {self.address}: {exc.strerror or exc}"
                ) from exc
            port = int(listener.sockets[0].getsockname()[1])
            try:
                self._udp, _ = await self._loop.create_datagram_endpoint(
                    lambda: LobListener(self), local_addr=(self.host, port), family=socket.AF_INET
                )
            except OSError as exc:
                listener.close()
                last = exc
                if self._requested_port:
                    break
                continue
            self._listener, self._port = listener, port
            return
        detail = last.strerror if last is not None else "no free port"
        raise MocapError(f"simulated VRPN server: cannot bind UDP {self.address}: {detail}")

    async def _restart_later(self) -> None:
        while self._stopped_until is not None:  # a second stop_for may extend the stop
            remaining = self._stopped_until - self._loop.time()
            if remaining <= 0:
                break
            await asyncio.sleep(remaining)
        await self._open_sockets()
        self._stopped_until = None

    def _on_lob(self, data: bytes) -> None:
        try:
            request = LobRequest.decode(data)
        except DecodeError:
            self._lobs_rejected += 1
            return
        self._lobs_received += 1
        self._spawn(self._connect_back(request), "vrpn connect-back")

    async def _connect_back(self, request: LobRequest) -> None:
        """Connect to the host:port written in the lob, not the datagram's source (§2.1)."""
        try:
            async with asyncio.timeout(CONNECT_BACK_TIMEOUT_S):
                await self._loop.create_connection(
                    lambda: ClientConnection(self, tcp_only=False), request.host, request.port
                )
        except (OSError, TimeoutError):
            self._connect_back_failures += 1

    # -- ticking -----------------------------------------------------------------------------

    async def _run_ticks(self) -> None:
        """Sample at ``rate_hz``, send each tick's reports ``latency_s`` later, forever."""
        loop = self._loop
        period = 1.0 / self.rate_hz
        latency = self._faults.latency_s
        due: deque[tuple[float, float, list[TrackerSample]]] = deque()
        next_tick = loop.time()
        while True:
            now = loop.time()
            if now >= next_tick:
                self._run_scheduled_stops()
                samples = self._maker.make(self._source(now), now - self._start)
                stamp = self._epoch_offset + now + self._maker.timestamp_error()
                due.append((now + latency, stamp, samples))
                self._ticks += 1
                next_tick += period
                if next_tick <= now:  # fell behind (a busy host): skip, never burst
                    next_tick = now + period
            while due and due[0][0] <= now:
                _, stamp, samples = due.popleft()
                self._send(stamp, samples, period)
            wake = min(next_tick, due[0][0]) if due else next_tick
            await asyncio.sleep(max(0.0, wake - loop.time()))

    def _run_scheduled_stops(self) -> None:
        t = self.now
        while self._scheduled_stops and self._scheduled_stops[0].start_s <= t:
            stop: ServerStop = self._scheduled_stops.pop(0)
            self.stop_for(stop.duration_s)

    def _connected(self) -> list[ClientConnection]:
        """The connections whose handshake is done: those a tick's reports go to."""
        return [c for c in self._connections if c.endpoint.state is EndpointState.CONNECTED]

    def _send(self, stamp: float, samples: list[TrackerSample], period: float) -> None:
        for sample in samples:
            self._devices.setdefault(sample.device)
        # The usual case: one batch of Pos_Quat messages per frame (the same bytes).
        reports = [(s.device, s.sensor, s.position, s.quaternion) for s in samples]
        for connection in self._connected():
            endpoint = connection.endpoint
            if not self.send_velocity:
                endpoint.send_tracker_reports(reports, stamp)
            else:
                for s in samples:
                    endpoint.send_tracker_report(
                        s.device, s.sensor, s.position, s.quaternion, stamp
                    )
                    endpoint.send_velocity(
                        s.device, s.sensor, s.velocity, IDENTITY_QUAT, period, stamp
                    )
            self._reports_sent += len(samples)
            connection.flush()

    async def _serve(self, status: ServiceStatus) -> None:
        """Listen, then tick and connect back until ``_close()``; ready once listening.

        Raises:
            MocapError: the port cannot be bound (before ready) or rebound after a stop.
        """
        await self._open_sockets()
        try:
            async with asyncio.TaskGroup() as tasks:
                self._tasks = tasks
                self._spawn(self._run_ticks(), "vrpn server ticks")
                status.started()
        finally:
            self._close()  # also when a restart failed: nothing is left listening

    def _close(self) -> None:
        for task in list(self._background):
            task.cancel()
        for connection in list(self._connections):
            connection.abort()
        if self._listener is not None:
            self._listener.close()
        if self._udp is not None:
            self._udp.close()


@contextlib.asynccontextmanager
async def open_sim_vrpn_server(
    pose_source: PoseSource,
    *,
    host: str = "127.0.0.1",
    port: int = 0,
    rate_hz: float = 100.0,
    faults: VrpnFaults | None = None,
    seed: int = 0,
    axes: tuple[str, str, str] = ("x", "y", "z"),
    body_mode: str = "trackers",
    send_velocity: bool = False,
    epoch_offset: float | None = None,
    dropouts: tuple[Dropout, ...] = (),
) -> AsyncIterator[SimVrpnServer]:
    """Run a simulated VRPN server until the block exits.

    Args:
        pose_source: called with ``loop.time()`` each tick; yields world-frame
            ``(body, position, quaternion)``.
        host: IPv4 address to listen on (loopback by default).
        port: TCP and UDP port; 0 picks a free one (read it from ``server.port``).
        rate_hz: report rate.
        faults: jitter, latency, noise, dropouts and scheduled stops.
        seed: seeds the noise and jitter.
        axes: ``MocapConfig.axes`` of the client's configuration; the server streams in that
            mocap frame (e.g. ``("x", "-z", "y")`` streams Motive-style y-up).
        body_mode: ``"trackers"`` (one tracker per body, sensor 0) or ``"sensors"``
            (bodies named ``Tracker0:2`` are sensor 2 of tracker ``Tracker0``).
        send_velocity: also send a ``Velocity`` report per body and tick.
        epoch_offset: header time = this + loop time (default: wall clock at start).
        dropouts: extra occlusions, added to those in ``faults``.

    Raises:
        MocapError: the port cannot be bound, or ``rate_hz`` is not positive.
        ConfigError: ``axes`` is not a proper rotation.
    """
    server = SimVrpnServer(
        pose_source,
        host=host,
        port=port,
        rate_hz=rate_hz,
        faults=faults or VrpnFaults(),
        seed=seed,
        axes=axes,
        body_mode=body_mode,
        send_velocity=send_velocity,
        epoch_offset=epoch_offset,
    )
    for dropout in dropouts:
        server.dropout(dropout.body, dropout.start_s, dropout.duration_s)
    async with run_service(server._serve, name="vrpn server", stop=server._close):
        yield server
