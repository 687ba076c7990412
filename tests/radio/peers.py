"""A link-level stand-in for a Crazyflie's nRF51, for the radio tests.

It answers like the real radio chip does at the link level (crtp.md §2.3-§2.4): every unicast
packet is acked; the ack carries the next queued downlink packet, or the empty ack ``F3`` when
there is none; a port 15 / channel 0 packet (echo) is queued back unchanged, so its echo
arrives in the ack of a *later* packet, as on a real Crazyflie. Broadcasts are recorded and
never acked. No safelink, no CRTP services beyond echo: that is the simulated firmware's job.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

from swarmctl.model import DataRate
from swarmctl.sim.air import RadioPipe

EMPTY_ACK = b"\xf3"
ECHO_HEADER = 0xF0  # port 15, channel 0; link bits 2-3 are masked off (crtp.md §2.1)


def is_echo(packet: bytes) -> bool:
    """True for a port 15 / channel 0 packet, whatever its link bits."""
    return bool(packet) and packet[0] & 0xF3 == ECHO_HEADER


@dataclass
class LinkPeer:
    """A fake nRF on one pipe (see the module docstring)."""

    channel: int = 80
    datarate: DataRate = DataRate.RATE_2M
    address: int = 0xE7E7E7E7E7
    silent: bool = False
    """When True the peer never acks (powered off)."""
    received: list[tuple[float, bytes]] = field(default_factory=list)
    broadcasts: list[tuple[float, bytes]] = field(default_factory=list)
    downlink: deque[bytes] = field(default_factory=deque)

    @property
    def pipe(self) -> RadioPipe:
        """Where the peer listens."""
        return RadioPipe(self.channel, self.datarate, self.address)

    def on_unicast(self, packet: bytes, now: float) -> bytes | None:
        """Answer with the next queued downlink packet (or ``F3``), then queue an echo.

        The ack payload is loaded before the packet arrives, so an echo comes back in the ack
        of a later packet, never of the same one.
        """
        self.received.append((now, bytes(packet)))
        if self.silent:
            return None
        answer = self.downlink.popleft() if self.downlink else EMPTY_ACK
        if is_echo(packet):
            self.downlink.append(bytes(packet))
        return answer

    def on_broadcast(self, packet: bytes, now: float) -> None:
        """Record a broadcast (never acked)."""
        self.broadcasts.append((now, bytes(packet)))
