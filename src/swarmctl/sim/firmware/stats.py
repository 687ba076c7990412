"""What a simulated Crazyflie did with the packets it got: outcomes, counters, a snapshot.

Every packet that does not end in an action or a reply is counted under one
:class:`IgnoreReason`, so a test (or an operator debugging the sim) can see *why* the
firmware stayed silent: a safelink duplicate, a malformed payload, a port nothing listens on, a
feature the simulator does not model. ``statistics()`` returns :class:`FirmwareStatistics`
(design.md lesson 10). Each service answers a packet with an :class:`Outcome`: the reply
packets to queue, or the reason it ignored the packet. Pure.
"""

from __future__ import annotations

import enum
from collections import Counter
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING

from swarmctl.protocol import CrtpPacket, RoutedRecord, to_packet

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = ["FirmwareCounters", "FirmwareStatistics", "IgnoreReason", "Outcome", "reply_packet"]


class IgnoreReason(enum.Enum):
    """Why a packet produced neither an action nor a reply."""

    DUPLICATE = "safelink retransmission, dropped by the nRF"
    NULL_PACKET = "null packet (port 15, channel 3)"
    P2P = "P2P packet (no peers simulated)"
    MALFORMED = "wrong length or out-of-range field"
    UNKNOWN_PORT = "no service on this CRTP port"
    UNKNOWN_CHANNEL = "no service on this channel"
    UNKNOWN_COMMAND = "command byte the firmware ignores"
    UNSUPPORTED = "valid, but not modelled by the simulator"
    READ_ONLY = "write to a read-only parameter (no reply, as the firmware)"
    STM_OFF = "the STM32 is off or in the bootloader"
    LOCKED_OUT = "setpoint refused by the commander (lower priority)"


def reply_packet(record: RoutedRecord) -> CrtpPacket:
    """A downlink packet for ``record``: firmware headers carry no link bits (crtp.md §2.1)."""
    return to_packet(record, up=False, down=False)


@dataclass(frozen=True, slots=True)
class Outcome:
    """What a service made of one packet: replies to queue, or why it ignored the packet.

    An outcome with neither is a packet that was acted on without a reply (a setpoint).
    """

    replies: tuple[CrtpPacket, ...] = ()
    ignored: IgnoreReason | None = None

    @classmethod
    def of(cls, *packets: CrtpPacket) -> Outcome:
        """Replies (possibly none)."""
        return cls(replies=packets)

    @classmethod
    def answer(cls, *records: RoutedRecord) -> Outcome:
        """Replies built from routed records."""
        return cls(replies=tuple(reply_packet(record) for record in records))

    @classmethod
    def ignore(cls, reason: IgnoreReason) -> Outcome:
        """The packet was ignored for ``reason``."""
        return cls(ignored=reason)


@dataclass(frozen=True, slots=True)
class FirmwareStatistics:
    """A snapshot of one simulated Crazyflie's counters (see :class:`FirmwareCounters`)."""

    unicast_packets: int = 0
    broadcast_packets: int = 0
    crtp_packets: int = 0
    """CRTP packets handed to the STM32's services (after safelink and the side channel)."""
    replies_queued: int = 0
    log_packets: int = 0
    tx_overflows: int = 0
    """Downlink packets dropped because the CRTP TX queue was full."""
    log_resets: int = 0
    """Log resets because a block fired with no radio packet for over 1 s (crtp.md §2.4)."""
    reboots: int = 0
    side_channel: int = 0
    """``F3``-class packets the nRF consumed (radio control, bootloader, power)."""
    ignored: Mapping[IgnoreReason, int] = field(default_factory=lambda: MappingProxyType({}))

    def ignored_for(self, reason: IgnoreReason) -> int:
        """How many packets were ignored for ``reason``."""
        return self.ignored.get(reason, 0)


class FirmwareCounters:
    """The mutable counters behind :class:`FirmwareStatistics` (one per vehicle)."""

    __slots__ = (
        "broadcast_packets",
        "crtp_packets",
        "ignored",
        "log_packets",
        "log_resets",
        "reboots",
        "replies_queued",
        "side_channel",
        "tx_overflows",
        "unicast_packets",
    )

    def __init__(self) -> None:
        self.unicast_packets = 0
        self.broadcast_packets = 0
        self.crtp_packets = 0
        self.replies_queued = 0
        self.log_packets = 0
        self.tx_overflows = 0
        self.log_resets = 0
        self.reboots = 0
        self.side_channel = 0
        self.ignored: Counter[IgnoreReason] = Counter()

    def ignore(self, reason: IgnoreReason) -> None:
        """Count one packet ignored for ``reason``."""
        self.ignored[reason] += 1

    def snapshot(self) -> FirmwareStatistics:
        """A frozen copy."""
        return FirmwareStatistics(
            unicast_packets=self.unicast_packets,
            broadcast_packets=self.broadcast_packets,
            crtp_packets=self.crtp_packets,
            replies_queued=self.replies_queued,
            log_packets=self.log_packets,
            tx_overflows=self.tx_overflows,
            log_resets=self.log_resets,
            reboots=self.reboots,
            side_channel=self.side_channel,
            ignored=MappingProxyType(dict(self.ignored)),
        )
