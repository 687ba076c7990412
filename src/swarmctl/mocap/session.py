"""One VRPN client connection's logic, sans-IO: reports in, world-frame body poses out.

:class:`ClientSession` sits between the codec's :class:`VrpnEndpoint` and the IO shell in
``mocap.client``. It answers the peer's cookie with our setup (and our UDP description in lob
mode, vrpn.md §2.1, §5), turns ``Pos_Quat`` reports into :class:`BodyPose` updates of a shared
:class:`BodyStore` (axis mapping, body naming, the device filter), accepts UDP reports only
from the server's address, pings after it has described itself and measures the round trip
(vrpn.md §10). Time is an argument: ``now`` is the event loop's monotonic clock, and
``epoch_offset`` turns it into the Unix time VRPN headers carry.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from swarmctl.mocap.codec import (
    CookieReceived,
    MalformedMessage,
    Pong,
    TrackerReport,
    VrpnEndpoint,
)

if TYPE_CHECKING:
    from collections.abc import Collection

    from swarmctl.mocap.bodies import BodyPose, BodyStore
    from swarmctl.mocap.codec import Event
    from swarmctl.mocap.frames import AxisMap

__all__ = ["BodyNaming", "ClientSession", "SessionCounters"]

#: A ping unanswered for this long counts as lost, and the next one may go out.
PING_LOST_AFTER_S = 5.0


@dataclass(frozen=True, slots=True)
class BodyNaming:
    """How VRPN (device, sensor) pairs become body names, and which ones we keep.

    Attributes:
        mode: ``"trackers"``: one body per tracker, named as the tracker, from its sensor 0
            (Motive streams every rigid body as sensor 0 of its own tracker); ``"sensors"``:
            one body per sensor, named ``<tracker>:<sensor>`` (e.g. ``Tracker0:2``).
        tracker: in sensors mode, the one tracker to read (None = every tracker).
        bodies: the body names to keep (None = every body the server announces).
    """

    mode: Literal["trackers", "sensors"] = "trackers"
    tracker: str | None = None
    bodies: frozenset[str] | None = None

    @classmethod
    def build(
        cls,
        mode: Literal["trackers", "sensors"],
        tracker: str | None,
        bodies: Collection[str] | None,
    ) -> BodyNaming:
        """A naming from config values; ``bodies`` may be any collection of names."""
        return cls(mode, tracker, None if bodies is None else frozenset(bodies))

    def name_of(self, device: str, sensor: int) -> str | None:
        """The body name of a report, or None when the report is not for a body we keep."""
        if self.mode == "trackers":
            if sensor != 0:
                return None
            name = device
        else:
            if self.tracker is not None and device != self.tracker:
                return None
            name = f"{device}:{sensor}"
        if self.bodies is not None and name not in self.bodies:
            return None
        return name


@dataclass(slots=True)
class SessionCounters:
    """Running counts of one connection (the client adds them up across reconnects)."""

    reports: int = 0
    """Pos_Quat reports that updated a body."""
    ignored_reports: int = 0
    """Pos_Quat reports for devices, sensors or bodies we did not ask for."""
    foreign_datagrams: int = 0
    """UDP datagrams from an address other than the server's, dropped unread."""
    malformed: int = 0
    """Messages or datagrams skipped because they did not decode."""
    pings_sent: int = 0
    pongs: int = 0


class ClientSession:
    """The client side of one VRPN connection, from cookie to disconnect.

    Args:
        store: where body poses go; shared by every session of one client.
        naming: body names and the device filter.
        axes: the mocap → world axis map.
        epoch_offset: Unix time minus ``now``, for the headers of what we send.
        udp_address: (our IPv4, our UDP port) in lob mode; None for ``tcp://``.
        server_host: the server's IPv4; UDP datagrams from anywhere else are ignored.
        ping_interval_s: how often to ping once a tracker has reported.
    """

    def __init__(
        self,
        *,
        store: BodyStore,
        naming: BodyNaming,
        axes: AxisMap,
        epoch_offset: float,
        udp_address: tuple[str, int] | None = None,
        server_host: str | None = None,
        ping_interval_s: float = 1.0,
    ) -> None:
        self.endpoint = VrpnEndpoint(tcp_only=udp_address is None)
        self.counters = SessionCounters()
        self.rtt_s: float | None = None
        self.connected = False
        self._store = store
        self._naming = naming
        self._axes = axes
        self._epoch_offset = epoch_offset
        self._udp_address = udp_address
        self._server_host = server_host
        self._ping_interval_s = ping_interval_s
        self._ping_device: str | None = None
        self._ping_sent_at: float | None = None
        self._next_ping_at = 0.0

    def receive_tcp(self, data: bytes, now: float) -> dict[str, BodyPose]:
        """Take bytes from the TCP stream; return the bodies this read updated (newest each).

        Raises:
            DecodeError: the stream is corrupt; drop the connection (vrpn.md §4, §11).
        """
        return self._handle(self.endpoint.receive_data(data), now)

    def receive_datagram(self, data: bytes, source_host: str, now: float) -> dict[str, BodyPose]:
        """Take one UDP datagram; only the server's own address is believed (vrpn.md §8)."""
        if source_host != self._server_host:
            self.counters.foreign_datagrams += 1
            return {}
        return self._handle(self.endpoint.receive_datagram(data), now)

    def poll(self, now: float) -> None:
        """Send a ping when one is due (vrpn.md §10); call it now and then, e.g. each second."""
        if self._ping_device is None or now < self._next_ping_at:
            return
        if self._ping_sent_at is not None and now - self._ping_sent_at < PING_LOST_AFTER_S:
            return
        self.endpoint.send_ping(self._ping_device, now + self._epoch_offset)
        self.counters.pings_sent += 1
        self._ping_sent_at = now
        self._next_ping_at = now + self._ping_interval_s

    def next_deadline(self) -> float | None:
        """When :meth:`poll` next has something to do, or None before any tracker reported."""
        return None if self._ping_device is None else self._next_ping_at

    def data_to_send(self) -> bytes:
        """Bytes for the TCP stream (our cookie first). Our UDP traffic is only the lob."""
        self.endpoint.datagrams_to_send()  # we send no low-latency messages; keep it empty
        return self.endpoint.data_to_send()

    def _handle(self, events: list[Event], now: float) -> dict[str, BodyPose]:
        updated: dict[str, BodyPose] = {}
        counters = self.counters
        for event in events:
            if type(event) is TrackerReport:
                name = self._naming.name_of(event.device, event.sensor)
                if name is None:
                    counters.ignored_reports += 1
                    continue
                counters.reports += 1
                updated[name] = self._store.update(
                    name,
                    self._axes.vector(event.pos),
                    self._axes.quaternion(event.quat),
                    event.sec + event.usec * 1e-6,
                    now,
                )
                if self._ping_device is None:
                    # Ping as a device the server has, or it cannot answer (vrpn.md §10).
                    self._ping_device = event.device
                    self.poll(now)
            elif isinstance(event, CookieReceived):
                self.connected = True
                self.endpoint.send_setup(now + self._epoch_offset, udp_address=self._udp_address)
            elif isinstance(event, Pong):
                if self._ping_sent_at is not None:
                    self.rtt_s = now - self._ping_sent_at
                    self._ping_sent_at = None
                counters.pongs += 1
            elif isinstance(event, MalformedMessage):
                counters.malformed += 1
        return updated
