"""Crazyradio USB vendor requests, identity and radio-setting encodings (crtp.md §1.1-§1.4).

What the host puts in a control transfer: request codes, the SETUP packet, the address byte
order, the two forms of the ARD value; and how a dongle says who it is (bcdDevice, product).
"""

from __future__ import annotations

import enum
import struct
from dataclasses import dataclass

from swarmctl.errors import DecodeError
from swarmctl.model import DataRate
from swarmctl.protocol._wire import check_range, expect_length_between, pack

__all__ = [
    "BOOTLOADER_PRODUCT_ID",
    "CR2_MAX_CHANNEL",
    "CRAZYRADIO_PRODUCT_ID",
    "CRAZYRADIO_VENDOR_ID",
    "ENDPOINT_IN",
    "ENDPOINT_OUT",
    "MAX_ARC",
    "MAX_CHANNEL",
    "MAX_RADIO_PAYLOAD",
    "MAX_SCAN_CHANNELS",
    "REQUEST_TYPE_VENDOR_IN",
    "REQUEST_TYPE_VENDOR_OUT",
    "USB_MAX_PACKET",
    "ControlRequest",
    "InlineMode",
    "RadioModel",
    "RadioPower",
    "RadioVersion",
    "VendorRequest",
    "ard_ack_bytes",
    "ard_delay_us",
    "ard_value_for_ack_bytes",
    "ard_value_for_delay_us",
    "decode_address",
    "encode_address",
    "identify_model",
    "pa_ard_delay_for_ack_bytes",
]

# -- Identity and limits (crtp.md §1.1, §1.3, §1.5, §1.6) ------------------------------------------

CRAZYRADIO_VENDOR_ID = 0x1915
CRAZYRADIO_PRODUCT_ID = 0x7777
#: The Nordic bootloader a PA turns into after LAUNCH_BOOTLOADER and a USB reset.
BOOTLOADER_PRODUCT_ID = 0x0101
ENDPOINT_OUT = 0x01
ENDPOINT_IN = 0x81
USB_MAX_PACKET = 64
#: bmRequestType of vendor requests: host→device and device→host (crtp.md §1.2).
REQUEST_TYPE_VENDOR_OUT = 0x40
REQUEST_TYPE_VENDOR_IN = 0xC0
#: Enhanced ShockBurst carries 1-32 payload bytes; acks carry 0-32.
MAX_RADIO_PAYLOAD = 32
MAX_CHANNEL = 125
CR2_MAX_CHANNEL = 100
MAX_ARC = 15
MAX_SCAN_CHANNELS = 63


class VendorRequest(enum.IntEnum):
    """bRequest codes of the Crazyradio vendor requests (crtp.md §1.2)."""

    SET_RADIO_CHANNEL = 0x01
    SET_RADIO_ADDRESS = 0x02
    SET_DATA_RATE = 0x03
    SET_RADIO_POWER = 0x04
    SET_RADIO_ARD = 0x05
    SET_RADIO_ARC = 0x06
    ACK_ENABLE = 0x10
    SET_CONT_CARRIER = 0x20
    #: START_SCAN_CHANNELS with 0x40, GET_SCAN_CHANNELS with 0xC0.
    SCAN_CHANNELS = 0x21
    SET_MODE = 0x22
    SET_INLINE_MODE = 0x23
    SET_RADIO_MODE = 0x24
    SET_SNIFFER_ADDRESS = 0x25
    GET_SNIFFER_DROP_COUNT = 0x26
    #: CR2: packet-loss simulation; PA: first SHOCKBURST register request (crtp.md §13.5).
    SET_PACKET_LOSS_SIMULATION = 0x30
    LAUNCH_BOOTLOADER = 0xFF


class RadioPower(enum.IntEnum):
    """SET_RADIO_POWER codes: −18/−12/−6/0 dBm on the PA (crtp.md §1.2)."""

    MINUS_18_DBM = 0
    MINUS_12_DBM = 1
    MINUS_6_DBM = 2
    ZERO_DBM = 3


class InlineMode(enum.IntEnum):
    """SET_INLINE_MODE values of the Crazyradio 2.0 (crtp.md §1.9)."""

    OFF = 0
    ON = 1
    ON_WITH_RSSI = 2


class RadioModel(enum.Enum):
    """Which dongle: Crazyradio (PA) on an nRF24LU1+, or Crazyradio 2.0 on an nRF52840."""

    PA = "PA"
    CR2 = "CR2"


@dataclass(frozen=True, slots=True, order=True)
class RadioVersion:
    """Firmware version from bcdDevice: the two bytes printed as hex digits, 0x9955 → 99.55."""

    bcd: int

    @property
    def major(self) -> int:
        """The high byte of bcdDevice (0x99 for 99.55, 0x05 for CR2 5.4)."""
        return self.bcd >> 8

    @property
    def minor(self) -> int:
        """The low byte of bcdDevice."""
        return self.bcd & 0xFF

    def __str__(self) -> str:
        # cflib's rule: '{major:x}.{minor:x}' (crtp.md §1.1), so 0x0504 reads "5.4".
        return f"{self.major:x}.{self.minor:x}"


def identify_model(bcd_device: int, product: str | None) -> RadioModel:
    """Tell a Crazyradio PA from a Crazyradio 2.0.

    No firmware says "I am a PA", so: the product string wins when it names the model
    ("Crazyradio 2.0" → CR2, a word "PA" → PA); otherwise the bcdDevice major byte decides —
    0x00 (Crazyradio 0.x firmware) and 0x99 (the PA's 99.55) are PA, any other major (CR2
    firmware 1.x-5.x and later) is CR2 (crtp.md §1.1, §1.7, §1.9).
    """
    if product is not None:
        if "2.0" in product:
            return RadioModel.CR2
        if "PA" in product.split():
            return RadioModel.PA
    major = bcd_device >> 8
    return RadioModel.PA if major in (0x00, 0x99) else RadioModel.CR2


def encode_address(address: int) -> bytes:
    """The 5 SET_RADIO_ADDRESS bytes, most significant first ("E7E7E7E701" → E7 … 01), §1.2.

    Raises:
        EncodeError: when ``address`` does not fit 40 bits.
    """
    check_range(address, 0, (1 << 40) - 1, "radio address")
    return address.to_bytes(5, "big")


def decode_address(data: bytes) -> int:
    """The address a 3-5 byte SET_RADIO_ADDRESS data stage names (the PA accepts 3-5 bytes).

    Raises:
        DecodeError: for any other length.
    """
    expect_length_between(data, 3, 5, "radio address")
    return int.from_bytes(data, "big")


# -- ARD encodings (crtp.md §1.4) -----------------------------------------------------------------

_ARD_STEP_US = 250
_ARD_BYTES_FLAG = 0x80
#: PA firmware ``ardStep``: the largest ack payload that fits each 250 µs step, by data rate.
#: The 1M and 2M rows disagree with the datasheet (crtp.md §13.4); the PA uses these.
_PA_ARD_ACK_LIMITS: dict[DataRate, tuple[int, ...]] = {
    DataRate.RATE_250K: (0, 0, 8, 16, 24, 32),
    DataRate.RATE_1M: (15, 32),
    DataRate.RATE_2M: (5, 32),
}


def ard_value_for_delay_us(delay_us: float) -> int:
    """SET_RADIO_ARD wValue for a delay: ``us/250 − 1`` rounded down, clamped to 0..15."""
    return max(0, min(0x0F, int(delay_us / _ARD_STEP_US - 1)))


def ard_value_for_ack_bytes(ack_bytes: int) -> int:
    """SET_RADIO_ARD wValue ``0x80 | n``: let the dongle size the delay for an n-byte ack.

    Raises:
        EncodeError: when ``ack_bytes`` is outside 0..32.
    """
    check_range(ack_bytes, 0, MAX_RADIO_PAYLOAD, "ARD ack bytes")
    return _ARD_BYTES_FLAG | ack_bytes


def ard_delay_us(value: int) -> int | None:
    """The delay a time-form wValue selects, ((v & 0x0F) + 1) × 250 µs; None for the byte form."""
    if value & _ARD_BYTES_FLAG:
        return None
    return ((value & 0x0F) + 1) * _ARD_STEP_US


def ard_ack_bytes(value: int) -> int | None:
    """The ack length a byte-form wValue names (``0x80 | n`` → n, capped at 32); None otherwise."""
    if not value & _ARD_BYTES_FLAG:
        return None
    return min(value & 0x7F, MAX_RADIO_PAYLOAD)


def pa_ard_delay_for_ack_bytes(datarate: DataRate, ack_bytes: int) -> int:
    """The delay the PA firmware picks for an n-byte ack: its shortest step that fits n."""
    limits = _PA_ARD_ACK_LIMITS[datarate]
    for step, largest in enumerate(limits):
        if ack_bytes <= largest:
            return (step + 1) * _ARD_STEP_US
    return len(limits) * _ARD_STEP_US


# -- Control requests (crtp.md §1.2) --------------------------------------------------------------

_SETUP = struct.Struct("<BBHHH")
_DIRECTION_IN = 0x80


@dataclass(frozen=True, slots=True)
class ControlRequest:
    """One USB control transfer: the 8-byte SETUP packet plus its OUT data stage.

    For device→host requests (bit 7 of ``request_type``) ``length`` is wLength and ``data`` is
    empty; for host→device requests ``length`` equals ``len(data)``.
    """

    request_type: int
    request: int
    value: int = 0
    index: int = 0
    length: int = 0
    data: bytes = b""

    @property
    def is_in(self) -> bool:
        """True for a device→host request (the host reads ``length`` bytes)."""
        return bool(self.request_type & _DIRECTION_IN)

    @classmethod
    def vendor_out(
        cls, request: int, value: int = 0, index: int = 0, data: bytes = b""
    ) -> ControlRequest:
        """A host→device vendor request (bmRequestType 0x40)."""
        return cls(REQUEST_TYPE_VENDOR_OUT, request, value, index, len(data), bytes(data))

    @classmethod
    def vendor_in(cls, request: int, length: int, value: int = 0, index: int = 0) -> ControlRequest:
        """A device→host vendor request (bmRequestType 0xC0) reading ``length`` bytes."""
        return cls(REQUEST_TYPE_VENDOR_IN, request, value, index, length)

    def encode(self) -> bytes:
        """SETUP packet bytes followed by the OUT data stage.

        Raises:
            EncodeError: when a field does not fit, or ``length`` disagrees with ``data``.
        """
        if not self.is_in:
            check_range(self.length, len(self.data), len(self.data), "control request wLength")
        elif self.data:
            check_range(len(self.data), 0, 0, "IN control request data stage")
        setup = pack(
            _SETUP,
            self.request_type,
            self.request,
            self.value,
            self.index,
            self.length,
            what="control request",
        )
        return setup + self.data

    @classmethod
    def decode(cls, data: bytes) -> ControlRequest:
        """Parse a SETUP packet and, for an OUT request, exactly wLength data bytes.

        Raises:
            DecodeError: when the data stage is missing, too long, or present on an IN request.
        """
        if len(data) < _SETUP.size:
            raise DecodeError(f"control request: expected at least 8 bytes, got {len(data)}")
        request_type, request, value, index, length = _SETUP.unpack_from(data)
        stage = bytes(data[_SETUP.size :])
        expected = 0 if request_type & _DIRECTION_IN else length
        if len(stage) != expected:
            raise DecodeError(f"control request: expected {expected} data bytes, got {len(stage)}")
        return cls(request_type, request, value, index, length, stage)
