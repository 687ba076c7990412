"""The simulated air between simulated Crazyradio dongles and simulated Crazyflies.

A dongle (``sim.usb``) transmits one radio packet at a time on a (channel, data rate,
address); every peer listening there may answer with an ack payload. This module only defines
the contract and a registry; loss, latency and late-ack faults are the dongle's business, and
the firmware behaviour is the peer's (``swarmctl.sim.firmware.crazyflie``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

from swarmctl.model import BROADCAST_ADDRESS, DataRate

__all__ = ["Air", "AirPeer", "RadioPipe"]


@dataclass(frozen=True, slots=True)
class RadioPipe:
    """Where a radio listens: channel, data rate and 40-bit address."""

    channel: int
    datarate: DataRate
    address: int


class AirPeer(Protocol):
    """A simulated radio device (a Crazyflie's nRF51) reachable over the air."""

    @property
    def pipe(self) -> RadioPipe:
        """Its unicast channel, data rate and address (it also hears the broadcast address)."""
        ...

    def on_unicast(self, packet: bytes, now: float) -> bytes | None:
        """Receive one unicast radio packet at ``now``; return the ack payload or None.

        None means the device did not acknowledge at all (powered off, silent fault). A real
        Crazyflie always acks with at least one byte (the empty ack ``F3``/``F7``).
        """
        ...

    def on_broadcast(self, packet: bytes, now: float) -> None:
        """Receive one broadcast (no-ack) radio packet at ``now``."""
        ...


@dataclass
class Air:
    """The registry of peers, looked up by pipe; several peers may share one pipe (a fault)."""

    peers: list[AirPeer] = field(default_factory=list)

    def add(self, peer: AirPeer) -> None:
        """Put a peer on the air."""
        self.peers.append(peer)

    def listeners(self, channel: int, datarate: DataRate, address: int) -> list[AirPeer]:
        """Peers that hear a packet sent on this pipe (broadcast reaches every peer there)."""
        if address == BROADCAST_ADDRESS:
            return [
                p for p in self.peers if (p.pipe.channel, p.pipe.datarate) == (channel, datarate)
            ]
        # Every radio attempt asks: compare the fields (address first, it differs most)
        # instead of building and comparing ``RadioPipe``s.
        found: list[AirPeer] = []
        for peer in self.peers:
            pipe = peer.pipe
            if pipe.address == address and pipe.channel == channel and pipe.datarate == datarate:
                found.append(peer)
        return found
