"""Safelink: the 1-bit up/down sequence counters that make the radio link exactly-once.

Both halves are pure state machines over bytes (crtp.md §2.5):

* ``HostSafelink`` is the ground-station half. Keep one per (dongle, address): the counters
  belong to the vehicle link, not to the dongle (crtp.md §2.5, "packet swapping").
* ``VehicleSafelink`` is the Crazyflie nRF51 half. The simulated Crazyflie holds one per vehicle;
  it also owns the nRF's small downlink queue because the down bit decides when that queue moves.

How it works, in one paragraph: the host sends ``FF 05 01``; the nRF echoes it in the ack of that
same transmission and resets its counters to up=1, down=1, and the host sets its own to 0/0. From
then on the host stamps bit 3 (up) and bit 2 (down) of every header. The nRF passes an uplink
packet on only when bit 3 differs from its ``curr_up`` (a retransmission is acked but dropped).
When bit 2 differs from ``curr_down`` the previous downlink packet counts as delivered and the
next one is sent, stamped with the new ``curr_down``; otherwise the same packet is sent again
unchanged. The host accepts a downlink payload only when its bit 2 equals the bit it expects, and
toggles ``up`` only after an ack. Broadcast packets never touch the counters.
"""

from __future__ import annotations

import enum
from collections import deque
from dataclasses import dataclass

from swarmctl.errors import ProtocolError
from swarmctl.protocol.packet import HEADER_MASK, NULL_HEADER, empty_ack, stamp_link_bits

__all__ = [
    "SAFELINK_DISABLE",
    "SAFELINK_ENABLE",
    "HostSafelink",
    "VehicleReception",
    "VehicleSafelink",
    "is_safelink_handshake",
]

#: The enable handshake, exactly 3 bytes; ``FF 05 00`` turns safelink off (crtp.md §2.5).
SAFELINK_ENABLE = b"\xff\x05\x01"
SAFELINK_DISABLE = b"\xff\x05\x00"

_SAFELINK_COMMAND = 0x05
_BOOTLOADER_COMMAND = 0xFE
_UP_BIT = 0x08
_DOWN_BIT = 0x04


def is_safelink_handshake(packet: bytes) -> bool:
    """True for the 3-byte ``[F3-class, 05, enable]`` side-channel packet (crtp.md §2.3)."""
    return (
        len(packet) == 3
        and packet[0] & HEADER_MASK == NULL_HEADER
        and packet[1] == _SAFELINK_COMMAND
    )


def _bypasses_counters(packet: bytes) -> bool:
    """True for bootloader (``F3 FE``) and P2P (``F3 8p``) packets, which skip safelink.

    crtp.md §2.3 and §2.5 (nrf issues #19 and #33).
    """
    if len(packet) < 2 or packet[0] & HEADER_MASK != NULL_HEADER:
        return False
    return packet[1] == _BOOTLOADER_COMMAND or packet[1] & 0xF0 == 0x80


class HostSafelink:
    """The host half of safelink for one vehicle link (crtp.md §2.5).

    Use it as: ``handshake_packet()`` / ``on_handshake_ack()`` until it returns True (cflib tries
    10 times), then for each radio transaction ``transmit(packet)`` followed by ``on_ack(payload)``
    or ``on_no_ack()``. After a failure the caller sends ``on_no_ack()``'s bytes, which are the
    identical in-flight packet; a new packet may be transmitted only once that one is acked.

    Before the handshake succeeds (or if it never does) packets go out unchanged and every ack
    payload is passed on, which is plain ESB: duplicates and losses are possible.
    """

    __slots__ = ("_down", "_enabled", "_in_flight", "_up")

    def __init__(self) -> None:
        self._enabled = False
        self._up = False
        self._down = False
        self._in_flight: bytes | None = None

    @property
    def enabled(self) -> bool:
        """True once the vehicle echoed the enable handshake."""
        return self._enabled

    @property
    def up(self) -> bool:
        """The up bit the next new uplink packet carries."""
        return self._up

    @property
    def down(self) -> bool:
        """The down bit the next new downlink packet is expected to carry."""
        return self._down

    @property
    def in_flight(self) -> bytes | None:
        """The stamped packet awaiting an ack, or None."""
        return self._in_flight

    def reset(self) -> None:
        """Forget everything: the link is closed or must be handshaken again."""
        self._enabled = False
        self._up = False
        self._down = False
        self._in_flight = None

    def handshake_packet(self) -> bytes:
        """The enable handshake ``FF 05 01`` to transmit.

        Raises:
            ProtocolError: while a data packet is still in flight (its stamp would go stale).
        """
        if self._in_flight is not None:
            raise ProtocolError("safelink handshake while a packet is in flight; ack it first")
        return SAFELINK_ENABLE

    def on_handshake_ack(self, ack_payload: bytes | None) -> bool:
        """Record the ack of a handshake transmission; True when safelink is now on.

        Only an exact echo counts (cflib and the Rust link check it; crtp.md §2.5). ``None``
        means the transmission was not acked at all.
        """
        if ack_payload == SAFELINK_ENABLE:
            self._enabled = True
            self._up = False
            self._down = False
            return True
        return False

    def transmit(self, packet: bytes) -> bytes:
        """Stamp a new uplink packet (when enabled) and remember it as in flight.

        Raises:
            ProtocolError: when the previous packet has not been acked yet, or ``packet`` is empty.
        """
        if self._in_flight is not None:
            raise ProtocolError("safelink: previous packet not acked yet; resend it instead")
        if not packet:
            raise ProtocolError("safelink: cannot transmit an empty radio packet")
        stamped = stamp_link_bits(packet, up=self._up, down=self._down) if self._enabled else packet
        self._in_flight = stamped
        return stamped

    def on_no_ack(self) -> bytes:
        """The transmission failed: return the identical bytes to send again.

        Raises:
            ProtocolError: when nothing is in flight.
        """
        if self._in_flight is None:
            raise ProtocolError("safelink: no packet in flight to resend")
        return self._in_flight

    def on_ack(self, ack_payload: bytes) -> bytes | None:
        """The in-flight packet was acked; return the new downlink payload, or None for a repeat.

        With safelink on, ``up`` toggles, and the payload counts only when its bit 2 equals the
        expected ``down`` bit (then ``down`` toggles); a mismatch is the vehicle resending a
        payload we already have, which cflib forwards but we drop as LCPP and the Rust link do
        (crtp.md §2.5). The returned payload may be an empty ack (``F3``/``F7``).

        Raises:
            ProtocolError: when nothing is in flight.
        """
        if self._in_flight is None:
            raise ProtocolError("safelink: ack received with no packet in flight")
        self._in_flight = None
        if not self._enabled:
            return ack_payload
        self._up = not self._up
        if not ack_payload:
            return None
        if bool(ack_payload[0] & _DOWN_BIT) != self._down:
            return None
        self._down = not self._down
        return ack_payload


class _Sent(enum.Enum):
    """What the nRF put in its last ack, which decides what "delivered" means next time."""

    EMPTY = enum.auto()
    SERVICE = enum.auto()
    QUEUED = enum.auto()


@dataclass(frozen=True, slots=True)
class VehicleReception:
    """What the nRF does with one unicast radio packet.

    ``delivered`` is the packet to pass to the flight controller (None when it was a dropped
    retransmission or a handshake the nRF consumed); ``ack`` is the ack payload to send back.
    """

    delivered: bytes | None
    ack: bytes


class VehicleSafelink:
    """The Crazyflie nRF51 half of safelink plus its downlink queue (crtp.md §2.4, §2.5).

    Args:
        queue_capacity: downlink packets the nRF can hold (8 in the firmware, crtp.md §2.4).
        repeat_handshake_bug: reproduce nrf issue #120 (crtp.md §2.5): a handshake that arrives
            right after the previous handshake's echo gets no echo. Off by default.

    Broadcast packets bypass this object entirely: they are never acked and never touch the
    counters (crtp.md §1.7).
    """

    __slots__ = (
        "_capacity",
        "_curr_down",
        "_curr_up",
        "_enabled",
        "_last_ack",
        "_last_sent",
        "_queue",
        "_repeat_handshake_bug",
        "_service",
    )

    def __init__(self, *, queue_capacity: int = 8, repeat_handshake_bug: bool = False) -> None:
        if queue_capacity < 1:
            raise ProtocolError(f"downlink queue capacity must be at least 1, got {queue_capacity}")
        self._capacity = queue_capacity
        self._repeat_handshake_bug = repeat_handshake_bug
        self._enabled = False
        self._curr_up = True
        self._curr_down = True
        self._queue: deque[bytes] = deque()
        self._service: bytes | None = None
        self._last_sent = _Sent.EMPTY
        self._last_ack = empty_ack(self._curr_down)

    @property
    def enabled(self) -> bool:
        """True while safelink is on (set by the last handshake's enable byte)."""
        return self._enabled

    @property
    def curr_up(self) -> bool:
        """The up bit of the last accepted uplink packet."""
        return self._curr_up

    @property
    def curr_down(self) -> bool:
        """The down bit stamped on the current downlink packet."""
        return self._curr_down

    @property
    def queued(self) -> int:
        """Downlink packets waiting, including one that was sent but not yet confirmed."""
        return len(self._queue)

    def can_queue(self) -> bool:
        """True when ``queue_downlink`` would accept another packet."""
        return len(self._queue) < self._capacity

    def queue_downlink(self, packet: bytes) -> bool:
        """Append a downlink CRTP packet; False when the queue is full (try again later).

        Raises:
            ProtocolError: for an empty packet (a downlink packet always has a header byte).
        """
        if not packet:
            raise ProtocolError("cannot queue an empty downlink packet")
        if not self.can_queue():
            return False
        self._queue.append(bytes(packet))
        return True

    def on_unicast(self, packet: bytes) -> VehicleReception:
        """Handle one radio packet addressed to this vehicle; return what to deliver and ack."""
        if not packet:
            return VehicleReception(delivered=None, ack=self._last_ack)
        if is_safelink_handshake(packet):
            return VehicleReception(delivered=None, ack=self._on_handshake(packet))
        if _bypasses_counters(packet):
            return VehicleReception(delivered=bytes(packet), ack=empty_ack(self._curr_down))
        header = packet[0]
        accepted = not self._enabled or bool(header & _UP_BIT) != self._curr_up
        if accepted:
            self._curr_up = not self._curr_up
        if not self._enabled or bool(header & _DOWN_BIT) != self._curr_down:
            self._curr_down = not self._curr_down
            ack = self._advance()
        else:
            ack = self._last_ack
        return VehicleReception(delivered=bytes(packet) if accepted else None, ack=ack)

    def _on_handshake(self, packet: bytes) -> bytes:
        echo_lost = self._repeat_handshake_bug and self._last_sent is _Sent.SERVICE
        self._confirm_last()
        self._service = None if echo_lost else bytes(packet)
        self._enabled = packet[2] != 0
        self._curr_up = True
        self._curr_down = True
        return self._send_next()

    def _advance(self) -> bytes:
        self._confirm_last()
        return self._send_next()

    def _confirm_last(self) -> None:
        """The host has moved on: drop whatever the last ack carried."""
        if self._last_sent is _Sent.QUEUED and self._queue:
            self._queue.popleft()
        elif self._last_sent is _Sent.SERVICE:
            self._service = None

    def _send_next(self) -> bytes:
        if self._service is not None:
            ack, self._last_sent = self._service, _Sent.SERVICE
        elif self._queue:
            head = self._queue[0]
            if self._enabled:
                # The nRF rewrites bits 2-3 as (h & 0xF3) | curr_down << 2 (crtp.md §2.1).
                head = stamp_link_bits(head, up=False, down=self._curr_down)
                self._queue[0] = head
            ack, self._last_sent = head, _Sent.QUEUED
        else:
            ack, self._last_sent = empty_ack(self._curr_down), _Sent.EMPTY
        self._last_ack = ack
        return ack
