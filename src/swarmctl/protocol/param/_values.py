"""Param subsystem types, read and write records, port 2 ch 1-2 (V2: u16 ids), crtp.md §8.

Values travel as raw little-endian bytes whose meaning depends on the param's TOC type, so the
records keep them as ``bytes`` and ``ParamType.pack``/``unpack`` convert them. That keeps every
record symmetric without the codec having to know the TOC. The misc channel (set by name,
persistence, extended types) lives in ``param._misc``.
"""

from __future__ import annotations

import enum
import struct
from dataclasses import dataclass
from typing import ClassVar

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol._wire import check_payload, pack, to_enum, unpack
from swarmctl.protocol.ports import Errno, ParamChannel, Port

__all__ = [
    "ParamReadReply",
    "ParamReadRequest",
    "ParamType",
    "ParamTypeByte",
    "ParamValue",
    "ParamWrite",
]

ParamValue = int | float

_ID = struct.Struct("<H")
# Read reply head: u16 id, u8 status (0 = ok, else errno); the value follows (crtp.md §8).
_READ_REPLY_HEAD = struct.Struct("<HB")

_FLAG_FLOAT = 0x04
_FLAG_UNSIGNED = 0x08
_FLAG_EXTENDED = 0x10
_FLAG_CORE = 0x20
_FLAG_READ_ONLY = 0x40
_FLAG_GROUP = 0x80


class ParamType(enum.IntEnum):
    """Param value type codes, the low nibble of the TOC type byte (FW param.h), §8.

    Bits 0-1 encode the size (1, 2, 4, 8 bytes), bit 2 float, bit 3 unsigned.
    """

    I8 = 0x00
    I16 = 0x01
    I32 = 0x02
    I64 = 0x03
    FP16 = 0x05
    FLOAT = 0x06
    DOUBLE = 0x07
    U8 = 0x08
    U16 = 0x09
    U32 = 0x0A
    U64 = 0x0B

    @property
    def size(self) -> int:
        """Bytes on the wire, from bits 0-1."""
        return 1 << (self.value & 0x03)

    @property
    def is_float(self) -> bool:
        """True for FP16, float and double (bit 2)."""
        return bool(self.value & _FLAG_FLOAT)

    @property
    def is_unsigned(self) -> bool:
        """True for the unsigned integer types (bit 3)."""
        return bool(self.value & _FLAG_UNSIGNED)

    @property
    def layout(self) -> struct.Struct:
        """The ``struct`` layout of one value (FP16 as IEEE half ``'<e'``, as cflib 0.1.34)."""
        return _VALUE_LAYOUTS[self]

    def pack(self, value: ParamValue) -> bytes:
        """Encode one value.

        Raises:
            EncodeError: when the value does not fit this type.
        """
        if not self.is_float and not isinstance(value, int):
            raise EncodeError(f"param {self.name}: expected an int, got {value!r}")
        return pack(self.layout, value, what=f"param {self.name} value")

    def unpack(self, data: bytes) -> ParamValue:
        """Decode one value.

        Raises:
            DecodeError: when ``data`` is not exactly ``size`` bytes.
        """
        (raw,) = unpack(self.layout, data, f"param {self.name} value")
        value: ParamValue = raw
        return value


_VALUE_LAYOUTS: dict[ParamType, struct.Struct] = {
    ParamType.I8: struct.Struct("<b"),
    ParamType.I16: struct.Struct("<h"),
    ParamType.I32: struct.Struct("<i"),
    ParamType.I64: struct.Struct("<q"),
    ParamType.FP16: struct.Struct("<e"),
    ParamType.FLOAT: struct.Struct("<f"),
    ParamType.DOUBLE: struct.Struct("<d"),
    ParamType.U8: struct.Struct("<B"),
    ParamType.U16: struct.Struct("<H"),
    ParamType.U32: struct.Struct("<I"),
    ParamType.U64: struct.Struct("<Q"),
}


@dataclass(frozen=True, slots=True)
class ParamTypeByte:
    """The full param TOC type byte: type code plus the extended, core and read-only bits.

    Bit 4 extended (ask with misc ``07``), bit 5 core, bit 6 read-only; bit 7 marks groups
    inside the firmware and is never sent (crtp.md §8).
    """

    param_type: ParamType
    extended: bool = False
    core: bool = False
    read_only: bool = False

    @classmethod
    def from_byte(cls, byte: int) -> ParamTypeByte:
        """Decode a TOC type byte.

        Raises:
            DecodeError: for an unknown type code or the group bit set.
        """
        if not 0 <= byte <= 0xFF:
            raise DecodeError(f"param type byte: expected a u8, got {byte}")
        if byte & _FLAG_GROUP:
            raise DecodeError(f"param type byte: expected bit 7 clear, got {byte:#04x}")
        return cls(
            param_type=to_enum(ParamType, byte & 0x0F, "param type code"),
            extended=bool(byte & _FLAG_EXTENDED),
            core=bool(byte & _FLAG_CORE),
            read_only=bool(byte & _FLAG_READ_ONLY),
        )

    def to_byte(self) -> int:
        """Encode back to the TOC type byte."""
        return (
            int(self.param_type)
            | (_FLAG_EXTENDED if self.extended else 0)
            | (_FLAG_CORE if self.core else 0)
            | (_FLAG_READ_ONLY if self.read_only else 0)
        )


@dataclass(frozen=True, slots=True)
class ParamReadRequest:
    """Ch 1 read request: ``u16 id`` (crtp.md §8)."""

    PORT: ClassVar[Port] = Port.PARAM
    CHANNEL: ClassVar[int] = ParamChannel.READ

    ident: int

    def encode(self) -> bytes:
        """The little-endian id.

        Raises:
            EncodeError: when the id is not a u16.
        """
        return pack(_ID, self.ident, what="param read request")

    @classmethod
    def decode(cls, data: bytes) -> ParamReadRequest:
        """Parse the 2-byte request.

        Raises:
            DecodeError: for any other length.
        """
        (ident,) = unpack(_ID, data, "param read request")
        return cls(ident)


@dataclass(frozen=True, slots=True)
class ParamReadReply:
    """Ch 1 read reply: ``u16 id, u8 status, value``; an unknown id gives ``u16 id 02`` (§8)."""

    PORT: ClassVar[Port] = Port.PARAM
    CHANNEL: ClassVar[int] = ParamChannel.READ

    ident: int
    status: int = Errno.OK
    value: bytes = b""

    @classmethod
    def of(cls, ident: int, param_type: ParamType, value: ParamValue) -> ParamReadReply:
        """A successful reply carrying ``value`` packed as ``param_type``.

        Raises:
            EncodeError: when the value does not fit the type.
        """
        return cls(ident, Errno.OK, param_type.pack(value))

    def typed_value(self, param_type: ParamType) -> ParamValue:
        """The value unpacked as ``param_type``.

        Raises:
            DecodeError: when the reply is an error or the value has the wrong size.
        """
        if self.status != Errno.OK:
            raise DecodeError(f"param read reply: expected status 0, got {self.status}")
        return param_type.unpack(self.value)

    def encode(self) -> bytes:
        """Head and value.

        Raises:
            EncodeError: when a field is out of range or the payload exceeds 30 bytes.
        """
        head = pack(_READ_REPLY_HEAD, self.ident, self.status, what="param read reply")
        return check_payload(head + bytes(self.value), "param read reply")

    @classmethod
    def decode(cls, data: bytes) -> ParamReadReply:
        """Parse a reply; everything after the status byte is the value.

        Raises:
            DecodeError: when shorter than 3 or longer than 30 bytes.
        """
        if not _READ_REPLY_HEAD.size <= len(data) <= 30:
            raise DecodeError(f"param read reply: expected 3..30 bytes, got {len(data)}")
        ident, status = _READ_REPLY_HEAD.unpack(data[: _READ_REPLY_HEAD.size])
        return cls(ident, status, bytes(data[_READ_REPLY_HEAD.size :]))


@dataclass(frozen=True, slots=True)
class ParamWrite:
    """Ch 2 write ``u16 id, value``; the firmware echoes it back as the reply (crtp.md §8).

    An unknown id is answered with ``u16 id 02``, which decodes as a write of the single byte
    ``02``; a write to a read-only param gets no reply at all.
    """

    PORT: ClassVar[Port] = Port.PARAM
    CHANNEL: ClassVar[int] = ParamChannel.WRITE

    ident: int
    value: bytes

    @classmethod
    def of(cls, ident: int, param_type: ParamType, value: ParamValue) -> ParamWrite:
        """A write of ``value`` packed as ``param_type``.

        Raises:
            EncodeError: when the value does not fit the type.
        """
        return cls(ident, param_type.pack(value))

    def encode(self) -> bytes:
        """Id and value.

        Raises:
            EncodeError: when the id is not a u16 or the payload exceeds 30 bytes.
        """
        return check_payload(
            pack(_ID, self.ident, what="param write") + bytes(self.value), "param write"
        )

    @classmethod
    def decode(cls, data: bytes) -> ParamWrite:
        """Parse a write (or its echo); at least the id and one value byte.

        Raises:
            DecodeError: when shorter than 3 or longer than 30 bytes.
        """
        if not 3 <= len(data) <= 30:
            raise DecodeError(f"param write: expected 3..30 bytes, got {len(data)}")
        (ident,) = _ID.unpack(data[:2])
        return cls(ident, bytes(data[2:]))
