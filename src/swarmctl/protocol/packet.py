"""The CRTP packet: one header byte (port, link bits, channel) and up to 30 payload bytes.

Header layout (crtp.md §2.1)::

    bit  7 6 5 4 | 3  | 2    | 1 0
         port    | up | down | channel

Bits 2-3 are the safelink sequence bits. cflib sets both to 1 on every host packet "for legacy
bootloader support" (0x0C) and the radio driver overwrites them when safelink is on; firmware-made
headers leave them at 0 and the nRF stamps the down bit. Receivers mask with 0xF3 (crtp.md §2.1),
so ``decode`` keeps the two bits as fields instead of folding them into the port or channel.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Protocol

from swarmctl.errors import DecodeError
from swarmctl.protocol._wire import check_payload, check_range, to_enum
from swarmctl.protocol.ports import MAX_DATA, Port

__all__ = [
    "EMPTY_ACK_DOWN_0",
    "EMPTY_ACK_DOWN_1",
    "HEADER_MASK",
    "NULL_HEADER",
    "NULL_PACKET",
    "CrtpPacket",
    "RoutedRecord",
    "empty_ack",
    "is_empty_ack",
    "is_null_header",
    "stamp_link_bits",
    "to_packet",
]

#: Mask that removes the two link bits from a header (crtp.md §2.1).
HEADER_MASK = 0xF3
#: Header class of null packets: port 15, channel 3, any link bits (FW ``CRTP_IS_NULL_PACKET``).
NULL_HEADER = 0xF3
#: The one-byte uplink ping every library sends when it has nothing to say (crtp.md §2.3).
NULL_PACKET = b"\xff"
#: The Crazyflie's empty downlink ack, one byte ``0xF3 | down << 2`` (crtp.md §2.3).
EMPTY_ACK_DOWN_0 = b"\xf3"
EMPTY_ACK_DOWN_1 = b"\xf7"

_UP_BIT = 0x08
_DOWN_BIT = 0x04


def is_null_header(header: int) -> bool:
    """True for any header of the null class ``(h & 0xF3) == 0xF3`` (crtp.md §2.3)."""
    return header & HEADER_MASK == NULL_HEADER


def empty_ack(down: bool) -> bytes:
    """The one-byte empty ack a Crazyflie sends with its current down bit (crtp.md §2.3)."""
    return EMPTY_ACK_DOWN_1 if down else EMPTY_ACK_DOWN_0


def is_empty_ack(payload: bytes) -> bool:
    """True when an ack payload carries no CRTP data: nothing, or a lone null-class header.

    The longer RSSI/vbat variants (``[F3|d, 01, rssi, ...]``) are not empty acks; they carry
    link statistics (crtp.md §2.3).
    """
    return len(payload) == 0 or (len(payload) == 1 and is_null_header(payload[0]))


def stamp_link_bits(raw: bytes, *, up: bool, down: bool) -> bytes:
    """Return ``raw`` with header bits 3 (up) and 2 (down) replaced (crtp.md §2.5).

    This is what the host radio driver does to every outgoing packet when safelink is on, and
    what the nRF does to the down bit of every downlink packet.
    """
    if not raw:
        return raw
    header = (raw[0] & HEADER_MASK) | (_UP_BIT if up else 0) | (_DOWN_BIT if down else 0)
    return bytes((header,)) + raw[1:]


@dataclass(frozen=True, slots=True)
class CrtpPacket:
    """One CRTP packet: port, channel, link bits and payload (crtp.md §2.1, §2.2).

    ``up`` and ``down`` default to True, the cflib host convention (header bits 0x0C set). A
    vehicle-role encoder passes ``up=False, down=False`` as the firmware's ``CRTP_HEADER`` does.

    Raises:
        EncodeError: from the constructor when the channel is not 0-3 or the payload exceeds 30.
    """

    port: Port
    channel: int
    data: bytes = b""
    up: bool = True
    down: bool = True

    def __post_init__(self) -> None:
        # The checks' calls and message only when they fail: every packet built runs this.
        if not 0 <= self.channel <= 3:
            check_range(self.channel, 0, 3, "CRTP channel")
        if len(self.data) > MAX_DATA:
            check_payload(self.data, f"CRTP packet on port {self.port}")

    @property
    def header(self) -> int:
        """The header byte with the link bits as stored in this packet."""
        link = (_UP_BIT if self.up else 0) | (_DOWN_BIT if self.down else 0)
        return (int(self.port) << 4) | link | self.channel

    @property
    def is_null(self) -> bool:
        """True for port 15 channel 3, which every receiver drops (crtp.md §2.3)."""
        return self.port == Port.LINK and self.channel == 3

    def encode(self, *, up: bool | None = None, down: bool | None = None) -> bytes:
        """Header byte plus payload; ``up``/``down`` override the stored link bits."""
        link_up = self.up if up is None else up
        link_down = self.down if down is None else down
        link = (_UP_BIT if link_up else 0) | (_DOWN_BIT if link_down else 0)
        return bytes(((int(self.port) << 4) | link | self.channel,)) + self.data

    @classmethod
    def decode(cls, raw: bytes) -> CrtpPacket:
        """Parse a header byte and payload, keeping the link bits (crtp.md §2.1).

        Raises:
            DecodeError: for empty input, a payload over 30 bytes or an unused port (1, 10-12).
        """
        if not raw:
            raise DecodeError("CRTP packet: expected at least 1 byte (the header), got 0")
        if len(raw) > MAX_DATA + 1:
            raise DecodeError(f"CRTP packet: expected at most {MAX_DATA + 1} bytes, got {len(raw)}")
        header = raw[0]
        port = to_enum(Port, header >> 4, "CRTP header port")
        return cls(
            port=port,
            channel=header & 0x03,
            data=bytes(raw[1:]),
            up=bool(header & _UP_BIT),
            down=bool(header & _DOWN_BIT),
        )


class RoutedRecord(Protocol):
    """A payload record that always travels on one port and channel."""

    PORT: ClassVar[Port]
    CHANNEL: ClassVar[int]

    def encode(self) -> bytes:
        """The CRTP payload bytes."""
        ...


def to_packet(record: RoutedRecord, *, up: bool = True, down: bool = True) -> CrtpPacket:
    """Wrap a routed record in a packet on its own port and channel.

    Raises:
        EncodeError: when the record does not fit its wire format.
    """
    return CrtpPacket(record.PORT, record.CHANNEL, record.encode(), up=up, down=down)
