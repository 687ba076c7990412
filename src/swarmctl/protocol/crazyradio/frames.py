"""Crazyradio bulk and scan data: status byte, IN transfers, CR2 inline frames (crtp.md §1.3-§1.9).

Every record here is a wire record (design.md lesson 3): frozen, one ``struct.Struct``, a
symmetric ``encode``/``decode``, and ``DecodeError`` — naming expected and actual — on any input
that is not a valid frame.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from swarmctl.errors import DecodeError
from swarmctl.model import DataRate
from swarmctl.protocol._wire import check_range, expect_length_between, pack, to_enum
from swarmctl.protocol.crazyradio.requests import (
    MAX_ARC,
    MAX_CHANNEL,
    MAX_RADIO_PAYLOAD,
    MAX_SCAN_CHANNELS,
    encode_address,
)

__all__ = ["InlineAckFrame", "InlineOutFrame", "RadioAck", "RadioStatus", "ScanResult"]

# -- Status byte and the legacy IN transfer (crtp.md §1.3) ----------------------------------------

_STATUS = struct.Struct("<B")
_ACK_BIT = 0x01
_POWER_BIT = 0x02
_INVALID_BIT = 0x04
_RETRY_SHIFT = 4


@dataclass(frozen=True, slots=True)
class RadioStatus:
    """The first IN byte: bit 0 ack, bit 1 power detector, bits 4-7 retransmissions used.

    The power detector is the nRF24 RPD bit on the PA (received power above −64 dBm) and "ack
    RSSI stronger than −64 dBm" on the CR2. Reserved bits 2-3 are ignored when decoding (LCPP
    reads the retry count from bits 2-5, crtp.md §13.3; both firmwares write bits 4-7).
    """

    ack: bool
    power_detector: bool = False
    retries: int = 0

    def encode(self) -> bytes:
        """The status byte.

        Raises:
            EncodeError: when ``retries`` is outside 0..15.
        """
        check_range(self.retries, 0, MAX_ARC, "status retries")
        byte = (self.retries << _RETRY_SHIFT) | (_POWER_BIT if self.power_detector else 0)
        return _STATUS.pack(byte | (_ACK_BIT if self.ack else 0))

    @classmethod
    def decode(cls, data: bytes) -> RadioStatus:
        """Parse exactly one status byte.

        Raises:
            DecodeError: when ``data`` is not one byte.
        """
        expect_length_between(data, 1, 1, "radio status")
        (byte,) = _STATUS.unpack(data)
        return cls(bool(byte & _ACK_BIT), bool(byte & _POWER_BIT), byte >> _RETRY_SHIFT)


@dataclass(frozen=True, slots=True)
class RadioAck:
    """One legacy IN transfer: ``[status][ack payload 0-32]``; a lone ``00`` means no ack.

    ``rssi_dbm`` is only filled by the CR2 inline mode with RSSI (see ``InlineAckFrame``); the
    legacy encoding has no room for it, so ``encode`` leaves it out and ``decode`` sets None.
    """

    ack: bool
    power_detector: bool = False
    retries: int = 0
    payload: bytes = b""
    rssi_dbm: int | None = None

    @property
    def status(self) -> RadioStatus:
        """The status byte part."""
        return RadioStatus(self.ack, self.power_detector, self.retries)

    def encode(self) -> bytes:
        """Status byte then the ack payload.

        Raises:
            EncodeError: on a payload over 32 bytes, a payload without an ack, or bad retries.
        """
        check_range(len(self.payload), 0, MAX_RADIO_PAYLOAD if self.ack else 0, "ack payload")
        return self.status.encode() + bytes(self.payload)

    @classmethod
    def decode(cls, data: bytes) -> RadioAck:
        """Parse an IN transfer of 1-33 bytes.

        Raises:
            DecodeError: on an empty or over-long transfer, or a payload without the ack bit.
        """
        expect_length_between(data, 1, 1 + MAX_RADIO_PAYLOAD, "radio ack")
        status = RadioStatus.decode(bytes(data[:1]))
        payload = bytes(data[1:])
        if payload and not status.ack:
            raise DecodeError(
                f"radio ack: expected no payload without the ack bit, got {len(payload)}"
            )
        return cls(status.ack, status.power_detector, status.retries, payload)


# -- CR2 inline mode (crtp.md §1.9) ---------------------------------------------------------------

_INLINE_OUT = struct.Struct("<BBB5s")
_INLINE_IN = struct.Struct("<BB")
_RATE_MASK = 0x03
_ACK_ENABLE_BIT = 0x10


@dataclass(frozen=True, slots=True)
class InlineOutFrame:
    """A CR2 inline-mode OUT transfer: ``[len][flags][channel][5-byte address][payload]``.

    ``len`` counts the whole frame including itself; flags bits 0-1 are the data rate and bit 4
    enables the ack. The address travels most significant byte first, as SET_RADIO_ADDRESS.
    """

    channel: int
    datarate: DataRate
    address: int
    payload: bytes
    ack_enabled: bool = True

    def encode(self) -> bytes:
        """The frame bytes.

        Raises:
            EncodeError: on a payload over 32 bytes, a channel over 255 or an address over 40 bits.
        """
        check_range(len(self.payload), 0, MAX_RADIO_PAYLOAD, "inline payload")
        address = encode_address(self.address)
        flags = int(self.datarate) | (_ACK_ENABLE_BIT if self.ack_enabled else 0)
        total = _INLINE_OUT.size + len(self.payload)
        return pack(_INLINE_OUT, total, flags, self.channel, address, what="inline frame") + bytes(
            self.payload
        )

    @classmethod
    def decode(cls, data: bytes) -> InlineOutFrame:
        """Parse one inline OUT frame; reserved flag bits are ignored, as the firmware does.

        Raises:
            DecodeError: on a wrong length byte, a short frame, or data-rate bits 3.
        """
        expect_length_between(
            data, _INLINE_OUT.size, _INLINE_OUT.size + MAX_RADIO_PAYLOAD, "inline frame"
        )
        total, flags, channel, address = _INLINE_OUT.unpack_from(data)
        if total != len(data):
            raise DecodeError(f"inline frame: expected length byte {len(data)}, got {total}")
        datarate = to_enum(DataRate, flags & _RATE_MASK, "inline data rate")
        return cls(
            channel,
            datarate,
            int.from_bytes(address, "big"),
            bytes(data[_INLINE_OUT.size :]),
            bool(flags & _ACK_ENABLE_BIT),
        )


@dataclass(frozen=True, slots=True)
class InlineAckFrame:
    """A CR2 inline-mode IN transfer: ``[len][flags]`` (+ ``[−rssi dBm]`` in mode 2) + payload.

    Flags: bit 0 ack, bit 1 weak signal (RSSI below −64 dBm, the *opposite* sense of the legacy
    power-detector bit), bit 2 invalid settings (250K or channel > 100), bits 4-7 retries.
    """

    ack: bool
    retries: int = 0
    payload: bytes = b""
    weak_signal: bool = False
    invalid_settings: bool = False
    rssi_dbm: int | None = None

    def encode(self) -> bytes:
        """The frame bytes; the RSSI byte is present exactly when ``rssi_dbm`` is not None.

        Raises:
            EncodeError: on a payload over 32 bytes, bad retries, or RSSI outside −255..0 dBm.
        """
        check_range(len(self.payload), 0, MAX_RADIO_PAYLOAD, "inline ack payload")
        check_range(self.retries, 0, MAX_ARC, "inline ack retries")
        rssi = b""
        if self.rssi_dbm is not None:
            check_range(self.rssi_dbm, -255, 0, "inline ack rssi")
            rssi = bytes((-self.rssi_dbm,))
        flags = (
            (self.retries << _RETRY_SHIFT)
            | (_ACK_BIT if self.ack else 0)
            | (_POWER_BIT if self.weak_signal else 0)
            | (_INVALID_BIT if self.invalid_settings else 0)
        )
        total = _INLINE_IN.size + len(rssi) + len(self.payload)
        return _INLINE_IN.pack(total, flags) + rssi + bytes(self.payload)

    @classmethod
    def decode(cls, data: bytes, *, with_rssi: bool = False) -> InlineAckFrame:
        """Parse one inline IN frame; ``with_rssi`` says whether inline mode 2 is on.

        Raises:
            DecodeError: on a wrong length byte or a frame shorter than its header.
        """
        header = _INLINE_IN.size + (1 if with_rssi else 0)
        expect_length_between(data, header, header + MAX_RADIO_PAYLOAD, "inline ack")
        total, flags = _INLINE_IN.unpack_from(data)
        if total != len(data):
            raise DecodeError(f"inline ack: expected length byte {len(data)}, got {total}")
        return cls(
            ack=bool(flags & _ACK_BIT),
            retries=flags >> _RETRY_SHIFT,
            payload=bytes(data[header:]),
            weak_signal=bool(flags & _POWER_BIT),
            invalid_settings=bool(flags & _INVALID_BIT),
            rssi_dbm=-data[2] if with_rssi else None,
        )

    def to_radio_ack(self) -> RadioAck:
        """The same result in the shape the legacy path returns (power detector = strong ack)."""
        return RadioAck(
            self.ack, self.ack and not self.weak_signal, self.retries, self.payload, self.rssi_dbm
        )


# -- Firmware channel scan (crtp.md §1.6) ---------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ScanResult:
    """GET_SCAN_CHANNELS data: up to 63 channel numbers that acked the probe packet.

    Some hosts return a 64-byte buffer for an empty scan (crazyradio-firmware ticket #9), so any
    result longer than 63 bytes decodes as "nothing found".
    """

    channels: tuple[int, ...]

    def encode(self) -> bytes:
        """One byte per channel.

        Raises:
            EncodeError: with more than 63 channels or a channel over 125.
        """
        check_range(len(self.channels), 0, MAX_SCAN_CHANNELS, "scan result size")
        for channel in self.channels:
            check_range(channel, 0, MAX_CHANNEL, "scan result channel")
        return bytes(self.channels)

    @classmethod
    def decode(cls, data: bytes) -> ScanResult:
        """Parse the scan result.

        Raises:
            DecodeError: when a channel number is over 125.
        """
        if len(data) > MAX_SCAN_CHANNELS:
            return cls(())
        bad = [channel for channel in data if channel > MAX_CHANNEL]
        if bad:
            raise DecodeError(f"scan result: expected channels 0..{MAX_CHANNEL}, got {bad[0]}")
        return cls(tuple(data))
