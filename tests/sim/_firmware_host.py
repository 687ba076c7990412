"""A host-role radio link to a ``SimCrazyflie`` in memory, built from our own codecs.

``HostLink`` plays the ground station: it stamps packets with ``HostSafelink``, calls the
vehicle's ``on_unicast`` directly (no dongle), polls with ``FF`` as cflib does, and sorts what
comes back into console text and CRTP replies. Time is an explicit number that advances by
``step`` per radio packet, so tests are exact and never sleep. Not collected (underscore).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from swarmctl import protocol as p
from swarmctl.model import DataRate
from swarmctl.sim.air import RadioPipe
from swarmctl.sim.firmware.crazyflie import SimCrazyflie
from swarmctl.sim.firmware.param_table import FirmwareBuild
from swarmctl.sim.params import VehicleParams
from swarmctl.sim.swarm import SimSwarm

if TYPE_CHECKING:
    from collections.abc import Callable

ADDRESS = 0xE7E7E7E707
PIPE = RadioPipe(80, DataRate.RATE_2M, ADDRESS)
PARAMS = VehicleParams().quiet()  # the exact-zero world: no sensor noise
HOVER = round(PARAMS.hover_command)


def make_vehicle(n: int = 1, build: FirmwareBuild | None = None) -> tuple[SimSwarm, SimCrazyflie]:
    """A swarm of ``n`` vehicles on the floor and the firmware of lane 0 on ``PIPE``.

    Without ``build`` the firmware carries the ``sim`` group of every wire type, which the
    param tests exercise; pass ``FirmwareBuild()`` for the TOC of a stock vehicle.
    """
    build = FirmwareBuild(every_type_group=True) if build is None else build
    starts = np.zeros((n, 3))
    starts[:, 0] = np.arange(n) * 0.5
    swarm = SimSwarm(PARAMS, starts)
    return swarm, SimCrazyflie(swarm, 0, PIPE, build=build)


def packet(port: p.Port, channel: int, data: bytes = b"") -> p.CrtpPacket:
    """A host packet (cflib sets header bits 2-3; safelink overwrites them)."""
    return p.CrtpPacket(port, channel, data)


@dataclass
class HostLink:
    """The ground-station half of one radio link (see the module docstring)."""

    vehicle: SimCrazyflie
    t: float = 0.0
    step: float = 0.0025
    safelink: bool = True
    link: p.HostSafelink = field(default_factory=p.HostSafelink)
    inbox: deque[p.CrtpPacket] = field(default_factory=deque)
    console: list[bytes] = field(default_factory=list)
    transmissions: int = 0

    def __post_init__(self) -> None:
        self.connect()

    def connect(self) -> None:
        """(Re)start the link: a fresh safelink handshake, as cflib does on connect."""
        self.link = p.HostSafelink()
        if self.safelink:
            for _ in range(10):
                self.t += self.step
                if self.link.on_handshake_ack(self.vehicle.on_unicast(p.SAFELINK_ENABLE, self.t)):
                    break
            assert self.link.enabled

    def exchange(self, raw: bytes) -> bytes | None:
        """One radio transaction one ``step`` later: the new downlink payload, if any."""
        self.t = round(self.t + self.step, 9)
        self.transmissions += 1
        ack = self.vehicle.on_unicast(self.link.transmit(raw), self.t)
        assert ack is not None, "a Crazyflie always acks"
        payload = self.link.on_ack(ack)
        # A null-class ack (bare, or the nRF's ``F3 01 rssi``) carries no CRTP packet.
        if payload and not p.is_null_header(payload[0]):
            reply = p.CrtpPacket.decode(payload)
            if reply.port is p.Port.CONSOLE:
                self.console.append(reply.data)
            else:
                self.inbox.append(reply)
        return payload

    def send(self, message: p.CrtpPacket | p.RoutedRecord) -> None:
        """Transmit one CRTP packet or routed record."""
        if not isinstance(message, p.CrtpPacket):
            message = p.to_packet(message)
        self.exchange(message.encode())

    def poll(self, count: int = 1) -> None:
        """Send ``count`` null pings."""
        for _ in range(count):
            self.exchange(p.NULL_PACKET)

    def poll_until(self, when: float) -> None:
        """Keep pinging until time ``when``."""
        while self.t + self.step <= when + 1e-9:
            self.exchange(p.NULL_PACKET)

    def take(self, match: Callable[[p.CrtpPacket], bool], polls: int = 60) -> p.CrtpPacket:
        """Poll until a reply matching ``match`` arrives; remove and return it."""
        for _ in range(polls + 1):
            for reply in list(self.inbox):
                if match(reply):
                    self.inbox.remove(reply)
                    return reply
            self.poll()
        raise AssertionError(f"no matching reply after {polls} polls; inbox {list(self.inbox)}")

    def request(
        self,
        message: p.CrtpPacket | p.RoutedRecord,
        *,
        port: p.Port,
        channel: int,
        prefix: bytes = b"",
    ) -> p.CrtpPacket:
        """Send ``message`` and wait for a reply on (port, channel) starting with ``prefix``."""
        self.send(message)
        return self.take(
            lambda r: r.port is port and r.channel == channel and r.data.startswith(prefix)
        )

    def settle(self, polls: int = 40) -> None:
        """Ping until the vehicle has nothing left to send, then forget the console."""
        self.poll(polls)
        self.console.clear()

    def nothing_on(self, port: p.Port, channel: int, polls: int = 20) -> bool:
        """True when ``polls`` pings bring nothing back on (port, channel)."""
        self.poll(polls)
        return not any(r.port is port and r.channel == channel for r in self.inbox)
