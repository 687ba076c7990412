"""Log subsystem types and data, port 5 ch 2: what a log block carries (crtp.md §7).

A log block is an ordered list of variables the Crazyflie samples and sends at a fixed period
as ``[u8 block][u24 ms timestamp][values]``. ``LogBlockLayout`` is the ordered list of fetch
types both sides need to pack and unpack those values, and it enforces the 26-byte limit the
firmware answers with E2BIG. Block control (create, start, stop…) lives in ``log._control``.
"""

from __future__ import annotations

import enum
import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol._wire import check_range, expect_length, pack, to_enum, unpack
from swarmctl.protocol.ports import LOG_MAX_VALUES, MAX_DATA, Errno, LogChannel, Port

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

__all__ = [
    "LOG_TIMESTAMP_MODULO",
    "LogBlockEntry",
    "LogBlockLayout",
    "LogData",
    "LogType",
    "LogValue",
    "layout_errno",
]

LogValue = int | float

#: The data timestamp is a u24 of milliseconds: it wraps every 2^24 ms ≈ 4.66 h (crtp.md §7).
LOG_TIMESTAMP_MODULO = 1 << 24

# One block entry: u8 storage<<4 | fetch, u16 variable id (crtp.md §7).
_ENTRY = struct.Struct("<BH")
# Data head: u8 block id, then a u24 timestamp that struct cannot express (bytes 1-3).
_DATA_HEAD_SIZE = 4


class LogType(enum.IntEnum):
    """Log variable type codes, the low nibble of the TOC type byte (FW log.h), crtp.md §7."""

    UINT8 = 1
    UINT16 = 2
    UINT32 = 3
    INT8 = 4
    INT16 = 5
    INT32 = 6
    FLOAT = 7
    FP16 = 8

    @property
    def layout(self) -> struct.Struct:
        """The ``struct`` layout of one value (FP16 is IEEE half, ``'<e'``)."""
        return _VALUE_LAYOUTS[self]

    @property
    def size(self) -> int:
        """Bytes on the wire."""
        return self.layout.size

    @property
    def is_float(self) -> bool:
        """True for float and FP16."""
        return self in (LogType.FLOAT, LogType.FP16)

    def pack(self, value: LogValue) -> bytes:
        """Encode one value.

        Raises:
            EncodeError: when the value does not fit this type.
        """
        if not self.is_float and not isinstance(value, int):
            raise EncodeError(f"log {self.name}: expected an int, got {value!r}")
        return pack(self.layout, value, what=f"log {self.name} value")

    def unpack(self, data: bytes) -> LogValue:
        """Decode one value.

        Raises:
            DecodeError: when ``data`` is not exactly ``size`` bytes.
        """
        (raw,) = unpack(self.layout, data, f"log {self.name} value")
        value: LogValue = raw
        return value


_VALUE_LAYOUTS: dict[LogType, struct.Struct] = {
    LogType.UINT8: struct.Struct("<B"),
    LogType.UINT16: struct.Struct("<H"),
    LogType.UINT32: struct.Struct("<I"),
    LogType.INT8: struct.Struct("<b"),
    LogType.INT16: struct.Struct("<h"),
    LogType.INT32: struct.Struct("<i"),
    LogType.FLOAT: struct.Struct("<f"),
    LogType.FP16: struct.Struct("<e"),
}


@dataclass(frozen=True, slots=True)
class LogBlockEntry:
    """One variable of a block: TOC id, type stored on board, type sent ("fetch as"), §7.

    The firmware converts on the fly (e.g. float stored, FP16 fetched); cflib puts the same
    code in both nibbles. Raw-memory entries (id 0xFFFF plus an address) are not supported:
    cflib and the firmware disagree on their layout (crtp.md §7).
    """

    var_id: int
    storage: LogType
    fetch: LogType

    @classmethod
    def of(cls, var_id: int, log_type: LogType) -> LogBlockEntry:
        """An entry fetched in its stored type, as cflib builds them."""
        return cls(var_id, log_type, log_type)

    def encode(self) -> bytes:
        """The 3-byte entry.

        Raises:
            EncodeError: when the id is not a u16.
        """
        type_byte = (int(self.storage) << 4) | int(self.fetch)
        return pack(_ENTRY, type_byte, self.var_id, what="log block entry")

    @classmethod
    def decode(cls, data: bytes) -> LogBlockEntry:
        """Parse one 3-byte entry.

        Raises:
            DecodeError: for another length or an unknown type code in either nibble.
        """
        type_byte, var_id = unpack(_ENTRY, data, "log block entry")
        storage = to_enum(LogType, type_byte >> 4, "log entry storage type")
        fetch = to_enum(LogType, type_byte & 0x0F, "log entry fetch type")
        return cls(var_id, storage, fetch)


@dataclass(frozen=True, slots=True)
class LogData:
    """Ch 2 ``[u8 block][u24 timestamp ms][values]``, values at most 26 bytes (crtp.md §7)."""

    PORT: ClassVar[Port] = Port.LOG
    CHANNEL: ClassVar[int] = LogChannel.DATA

    block_id: int
    timestamp_ms: int
    values: bytes

    def encode(self) -> bytes:
        """Block id, 3-byte little-endian timestamp, values.

        Raises:
            EncodeError: when the id is not a u8, the timestamp not a u24 or values exceed 26.
        """
        check_range(self.block_id, 0, 0xFF, "log data block id")
        check_range(self.timestamp_ms, 0, LOG_TIMESTAMP_MODULO - 1, "log data timestamp")
        check_range(len(self.values), 0, LOG_MAX_VALUES, "log data value bytes")
        stamp = self.timestamp_ms.to_bytes(3, "little")
        return bytes((self.block_id,)) + stamp + bytes(self.values)

    @classmethod
    def decode(cls, data: bytes) -> LogData:
        """Parse a data packet.

        Raises:
            DecodeError: when shorter than the 4-byte head or longer than 30 bytes.
        """
        if not _DATA_HEAD_SIZE <= len(data) <= MAX_DATA:
            raise DecodeError(f"log data: expected 4..30 bytes, got {len(data)}")
        timestamp = int.from_bytes(data[1:_DATA_HEAD_SIZE], "little")
        return cls(data[0], timestamp, bytes(data[_DATA_HEAD_SIZE:]))


def layout_errno(types: Iterable[LogType]) -> Errno:
    """``Errno.E2BIG`` when values of these types exceed 26 bytes, else ``Errno.OK`` (§7).

    This is the check the firmware answers create/append with; a simulator replies with it.
    """
    size = sum(log_type.size for log_type in types)
    return Errno.E2BIG if size > LOG_MAX_VALUES else Errno.OK


@dataclass(frozen=True, slots=True)
class LogBlockLayout:
    """The ordered fetch types of one block: packs and unpacks its data values (crtp.md §7).

    Raises:
        EncodeError: from the constructor when the values would exceed 26 bytes (E2BIG).
    """

    types: tuple[LogType, ...]

    def __post_init__(self) -> None:
        if layout_errno(self.types) is Errno.E2BIG:
            raise EncodeError(
                f"log block layout: values take {self.size} bytes, the limit is "
                f"{LOG_MAX_VALUES} (E2BIG)"
            )

    @classmethod
    def from_entries(cls, entries: Iterable[LogBlockEntry]) -> LogBlockLayout:
        """The layout of a block built from these entries (their fetch types).

        Raises:
            EncodeError: when the block would exceed 26 bytes (E2BIG).
        """
        return cls(tuple(entry.fetch for entry in entries))

    @property
    def size(self) -> int:
        """Bytes the values take in a data packet."""
        return sum(log_type.size for log_type in self.types)

    def encode_values(self, values: Sequence[LogValue]) -> bytes:
        """Pack one sample of every variable, in order.

        Raises:
            EncodeError: for the wrong number of values or a value that does not fit.
        """
        if len(values) != len(self.types):
            raise EncodeError(f"log block: expected {len(self.types)} values, got {len(values)}")
        return b"".join(t.pack(v) for t, v in zip(self.types, values, strict=True))

    def decode_values(self, data: bytes) -> tuple[LogValue, ...]:
        """Unpack one sample.

        Raises:
            DecodeError: when ``data`` is not exactly ``size`` bytes.
        """
        expect_length(data, self.size, "log block values")
        values: list[LogValue] = []
        offset = 0
        for log_type in self.types:
            values.append(log_type.unpack(data[offset : offset + log_type.size]))
            offset += log_type.size
        return tuple(values)

    def data_packet(self, block_id: int, timestamp_ms: int, values: Sequence[LogValue]) -> LogData:
        """A ``LogData`` record for one sample; the timestamp wraps at 2^24 ms.

        Raises:
            EncodeError: for the wrong number of values or a value that does not fit.
        """
        return LogData(block_id, timestamp_ms % LOG_TIMESTAMP_MODULO, self.encode_values(values))
