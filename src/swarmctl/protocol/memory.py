"""Memory info records, port 4 ch 0: how many memories there are and what each one is.

cflib asks for the memory count on every connect (crtp.md §8, connect order step 4) and then for
the details of each memory, so a simulated Crazyflie must answer at least the count. Reading and
writing memories (ch 1, ch 2) is outside what swarmctl needs.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import ClassVar

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol._wire import expect_byte, expect_length, pack, unpack
from swarmctl.protocol.ports import MAX_DATA, MemoryChannel, MemoryInfoCommand, Port

__all__ = [
    "MEMORY_SERIAL_MIN",
    "MemoryCountReply",
    "MemoryCountRequest",
    "MemoryDetailsReply",
    "MemoryDetailsRequest",
]

#: The firmware pads the serial to at least 8 bytes "for the old library" (FW crtp_mem.c).
MEMORY_SERIAL_MIN = 8

# Count reply: u8 01, u8 number of memories.
_COUNT_REPLY = struct.Struct("<BB")
# Details request: u8 02, u8 memory id.
_DETAILS_REQUEST = struct.Struct("<BB")
# Details reply head: u8 02, u8 id, u8 type, u32 size; the serial (≥8 bytes) follows.
_DETAILS_HEAD = struct.Struct("<BBBI")


@dataclass(frozen=True, slots=True)
class MemoryCountRequest:
    """``01``: how many memories does the vehicle have? (crtp.md §3, §8 connect order)"""

    PORT: ClassVar[Port] = Port.MEMORY
    CHANNEL: ClassVar[int] = MemoryChannel.INFO

    def encode(self) -> bytes:
        """The command byte."""
        return bytes((MemoryInfoCommand.GET_NUMBER_OF_MEMORIES,))

    @classmethod
    def decode(cls, data: bytes) -> MemoryCountRequest:
        """Parse ``01``.

        Raises:
            DecodeError: for anything else.
        """
        expect_length(data, 1, "memory count request")
        expect_byte(data, 0, MemoryInfoCommand.GET_NUMBER_OF_MEMORIES, "memory count request")
        return cls()


@dataclass(frozen=True, slots=True)
class MemoryCountReply:
    """``01 n``: the number of memories; 0 ends cflib's memory discovery at once (§8)."""

    PORT: ClassVar[Port] = Port.MEMORY
    CHANNEL: ClassVar[int] = MemoryChannel.INFO

    count: int

    def encode(self) -> bytes:
        """Command and count.

        Raises:
            EncodeError: when the count is not a u8.
        """
        command = MemoryInfoCommand.GET_NUMBER_OF_MEMORIES
        return pack(_COUNT_REPLY, command, self.count, what="memory count reply")

    @classmethod
    def decode(cls, data: bytes) -> MemoryCountReply:
        """Parse the 2-byte reply.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, MemoryInfoCommand.GET_NUMBER_OF_MEMORIES, "memory count reply")
        _, count = unpack(_COUNT_REPLY, data, "memory count reply")
        return cls(count)


@dataclass(frozen=True, slots=True)
class MemoryDetailsRequest:
    """``02 id``: describe memory ``memory_id`` (FW crtp_mem.c; crtp.md §3)."""

    PORT: ClassVar[Port] = Port.MEMORY
    CHANNEL: ClassVar[int] = MemoryChannel.INFO

    memory_id: int

    def encode(self) -> bytes:
        """Command and id.

        Raises:
            EncodeError: when the id is not a u8.
        """
        command = MemoryInfoCommand.GET_DETAILS
        return pack(_DETAILS_REQUEST, command, self.memory_id, what="memory details request")

    @classmethod
    def decode(cls, data: bytes) -> MemoryDetailsRequest:
        """Parse the 2-byte request.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, MemoryInfoCommand.GET_DETAILS, "memory details request")
        _, memory_id = unpack(_DETAILS_REQUEST, data, "memory details request")
        return cls(memory_id)


@dataclass(frozen=True, slots=True)
class MemoryDetailsReply:
    """``02 id type u32 size serial``: type code, size and serial (≥8 bytes), crtp.md §3."""

    PORT: ClassVar[Port] = Port.MEMORY
    CHANNEL: ClassVar[int] = MemoryChannel.INFO

    memory_id: int
    memory_type: int
    size: int
    serial: bytes = bytes(MEMORY_SERIAL_MIN)

    def encode(self) -> bytes:
        """Head and serial.

        Raises:
            EncodeError: when a field is out of range or the serial is not 8-23 bytes.
        """
        if not MEMORY_SERIAL_MIN <= len(self.serial) <= MAX_DATA - _DETAILS_HEAD.size:
            raise EncodeError(
                f"memory details: expected a {MEMORY_SERIAL_MIN}.."
                f"{MAX_DATA - _DETAILS_HEAD.size}-byte serial, got {len(self.serial)}"
            )
        head = pack(
            _DETAILS_HEAD,
            MemoryInfoCommand.GET_DETAILS,
            self.memory_id,
            self.memory_type,
            self.size,
            what="memory details",
        )
        return head + bytes(self.serial)

    @classmethod
    def decode(cls, data: bytes) -> MemoryDetailsReply:
        """Parse the reply.

        Raises:
            DecodeError: for a wrong command or a length outside 15..30 bytes.
        """
        expect_byte(data, 0, MemoryInfoCommand.GET_DETAILS, "memory details")
        low = _DETAILS_HEAD.size + MEMORY_SERIAL_MIN
        if not low <= len(data) <= MAX_DATA:
            raise DecodeError(f"memory details: expected {low}..{MAX_DATA} bytes, got {len(data)}")
        _, memory_id, memory_type, size = _DETAILS_HEAD.unpack(data[: _DETAILS_HEAD.size])
        return cls(memory_id, memory_type, size, bytes(data[_DETAILS_HEAD.size :]))
