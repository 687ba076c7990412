"""Log block control records, port 5 ch 1: create, append, start, stop, delete, reset (§7).

Every request is answered with ``[cmd, block id, errno]`` (``LogControlReply``). A block is
created with entries ``[u8 storage<<4 | fetch][u16 var id]``, nine to a packet; cflib then starts
it with a period in 10 ms units (command 03), while command 08 takes milliseconds (crtp.md §7).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, Self

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol._wire import expect_byte, expect_length, pack, to_enum, unpack
from swarmctl.protocol.log._data import LogBlockEntry
from swarmctl.protocol.ports import MAX_DATA, Errno, LogChannel, LogControlCommand, Port

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

__all__ = [
    "ENTRIES_PER_PACKET",
    "AppendBlock",
    "CreateBlock",
    "DeleteBlock",
    "LogControlReply",
    "LogControlRequest",
    "ResetLog",
    "StartBlock",
    "StartBlockV2",
    "StopBlock",
    "block_packets",
    "decode_log_control_request",
]

#: Block entries that fit one create/append packet: (30 - command - block id) / 3 (crtp.md §7).
ENTRIES_PER_PACKET = (MAX_DATA - 2) // 3

_ENTRY_SIZE = 3
# Requests with only a block id, and the control reply [cmd, block, errno].
_BLOCK_ONLY = struct.Struct("<BB")
_CONTROL_REPLY = struct.Struct("<BBB")
# START_BLOCK: cmd, block, u8 period in 10 ms units; START_BLOCK_V2: cmd, block, u16 ms.
_START = struct.Struct("<BBB")
_START_V2 = struct.Struct("<BBH")


def _encode_entries(
    command: LogControlCommand, block_id: int, entries: Sequence[LogBlockEntry], what: str
) -> bytes:
    if len(entries) > ENTRIES_PER_PACKET:
        raise EncodeError(
            f"{what}: expected at most {ENTRIES_PER_PACKET} entries per packet, got {len(entries)}"
        )
    head = pack(_BLOCK_ONLY, command, block_id, what=what)
    return head + b"".join(entry.encode() for entry in entries)


def _decode_entries(
    data: bytes, command: LogControlCommand, what: str
) -> tuple[int, tuple[LogBlockEntry, ...]]:
    expect_byte(data, 0, command, what)
    if len(data) < 2 or (len(data) - 2) % _ENTRY_SIZE or len(data) > MAX_DATA:
        raise DecodeError(
            f"{what}: expected 2 + 3×n bytes (n ≤ {ENTRIES_PER_PACKET}), got {len(data)}"
        )
    body = data[2:]
    entries = tuple(
        LogBlockEntry.decode(body[i : i + _ENTRY_SIZE]) for i in range(0, len(body), _ENTRY_SIZE)
    )
    return data[1], entries


@dataclass(frozen=True, slots=True)
class _BlockEntries:
    """CREATE_BLOCK_V2 and APPEND_BLOCK_V2 share one layout: command, block id, ≤9 entries."""

    PORT: ClassVar[Port] = Port.LOG
    CHANNEL: ClassVar[int] = LogChannel.CONTROL
    COMMAND: ClassVar[LogControlCommand]
    WHAT: ClassVar[str]

    block_id: int
    entries: tuple[LogBlockEntry, ...]

    def encode(self) -> bytes:
        """Command, block id, entries.

        Raises:
            EncodeError: for more than 9 entries or an out-of-range id.
        """
        return _encode_entries(self.COMMAND, self.block_id, self.entries, f"{self.WHAT} block")

    @classmethod
    def decode(cls, data: bytes) -> Self:
        """Parse the request.

        Raises:
            DecodeError: for a wrong command, a partial entry or an unknown type code.
        """
        block_id, entries = _decode_entries(data, cls.COMMAND, cls.WHAT)
        return cls(block_id, entries)


@dataclass(frozen=True, slots=True)
class CreateBlock(_BlockEntries):
    """``06 block entries…``: CREATE_BLOCK_V2 with up to 9 entries (crtp.md §7)."""

    COMMAND: ClassVar[LogControlCommand] = LogControlCommand.CREATE_BLOCK_V2
    WHAT: ClassVar[str] = "create"


@dataclass(frozen=True, slots=True)
class AppendBlock(_BlockEntries):
    """``07 block entries…``: APPEND_BLOCK_V2, more entries for an existing block (§7)."""

    COMMAND: ClassVar[LogControlCommand] = LogControlCommand.APPEND_BLOCK_V2
    WHAT: ClassVar[str] = "append"


def block_packets(
    block_id: int, entries: Iterable[LogBlockEntry]
) -> list[CreateBlock | AppendBlock]:
    """One ``CreateBlock`` and as many ``AppendBlock`` as needed for any number of entries.

    The block's total size limit (26 bytes of values) is separate: check it with
    ``LogBlockLayout`` first.
    """
    listed = tuple(entries)
    step = ENTRIES_PER_PACKET
    chunks = [listed[i : i + step] for i in range(0, len(listed), step)] or [()]
    first, *rest = chunks
    return [CreateBlock(block_id, first), *(AppendBlock(block_id, chunk) for chunk in rest)]


def _block_only(command: LogControlCommand, block_id: int, what: str) -> bytes:
    return pack(_BLOCK_ONLY, command, block_id, what=what)


def _decode_block_only(data: bytes, command: LogControlCommand, what: str) -> int:
    expect_byte(data, 0, command, what)
    _, block_id = unpack(_BLOCK_ONLY, data, what)
    result: int = block_id
    return result


@dataclass(frozen=True, slots=True)
class DeleteBlock:
    """``02 block``: delete a block (crtp.md §7)."""

    PORT: ClassVar[Port] = Port.LOG
    CHANNEL: ClassVar[int] = LogChannel.CONTROL

    block_id: int

    def encode(self) -> bytes:
        """Command and block id.

        Raises:
            EncodeError: when the id is not a u8.
        """
        return _block_only(LogControlCommand.DELETE_BLOCK, self.block_id, "delete block")

    @classmethod
    def decode(cls, data: bytes) -> DeleteBlock:
        """Parse the 2-byte request.

        Raises:
            DecodeError: for another length or command.
        """
        return cls(_decode_block_only(data, LogControlCommand.DELETE_BLOCK, "delete block"))


@dataclass(frozen=True, slots=True)
class StopBlock:
    """``04 block``: stop sending a block (crtp.md §7)."""

    PORT: ClassVar[Port] = Port.LOG
    CHANNEL: ClassVar[int] = LogChannel.CONTROL

    block_id: int

    def encode(self) -> bytes:
        """Command and block id.

        Raises:
            EncodeError: when the id is not a u8.
        """
        return _block_only(LogControlCommand.STOP_BLOCK, self.block_id, "stop block")

    @classmethod
    def decode(cls, data: bytes) -> StopBlock:
        """Parse the 2-byte request.

        Raises:
            DecodeError: for another length or command.
        """
        return cls(_decode_block_only(data, LogControlCommand.STOP_BLOCK, "stop block"))


@dataclass(frozen=True, slots=True)
class StartBlock:
    """``03 block period``: start with a period in **10 ms units**, 0 = send once (§7).

    This is what cflib sends (periods 1-254, i.e. 10-2540 ms).
    """

    PORT: ClassVar[Port] = Port.LOG
    CHANNEL: ClassVar[int] = LogChannel.CONTROL

    block_id: int
    period_10ms: int

    @classmethod
    def from_period_ms(cls, block_id: int, period_ms: int) -> StartBlock:
        """Round a millisecond period down to 10 ms units, as cflib does."""
        return cls(block_id, period_ms // 10)

    @property
    def period_ms(self) -> int:
        """The period in milliseconds."""
        return self.period_10ms * 10

    def encode(self) -> bytes:
        """Command, block id, period.

        Raises:
            EncodeError: when the id or period is not a u8.
        """
        command = LogControlCommand.START_BLOCK
        return pack(_START, command, self.block_id, self.period_10ms, what="start block")

    @classmethod
    def decode(cls, data: bytes) -> StartBlock:
        """Parse the 3-byte request.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, LogControlCommand.START_BLOCK, "start block")
        _, block_id, period = unpack(_START, data, "start block")
        return cls(block_id, period)


@dataclass(frozen=True, slots=True)
class StartBlockV2:
    """``08 block u16 period_ms``: START_BLOCK_V2 with millisecond resolution (§7)."""

    PORT: ClassVar[Port] = Port.LOG
    CHANNEL: ClassVar[int] = LogChannel.CONTROL

    block_id: int
    period_ms: int

    def encode(self) -> bytes:
        """Command, block id, period.

        Raises:
            EncodeError: when the id is not a u8 or the period not a u16.
        """
        command = LogControlCommand.START_BLOCK_V2
        return pack(_START_V2, command, self.block_id, self.period_ms, what="start block v2")

    @classmethod
    def decode(cls, data: bytes) -> StartBlockV2:
        """Parse the 4-byte request.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, LogControlCommand.START_BLOCK_V2, "start block v2")
        _, block_id, period = unpack(_START_V2, data, "start block v2")
        return cls(block_id, period)


@dataclass(frozen=True, slots=True)
class ResetLog:
    """``05``: delete every block; cflib sends it before fetching the TOC (crtp.md §7)."""

    PORT: ClassVar[Port] = Port.LOG
    CHANNEL: ClassVar[int] = LogChannel.CONTROL

    def encode(self) -> bytes:
        """The command byte."""
        return bytes((LogControlCommand.RESET,))

    @classmethod
    def decode(cls, data: bytes) -> ResetLog:
        """Parse ``05``.

        Raises:
            DecodeError: for anything else.
        """
        expect_length(data, 1, "log reset")
        expect_byte(data, 0, LogControlCommand.RESET, "log reset")
        return cls()


LogControlRequest = (
    CreateBlock | AppendBlock | DeleteBlock | StartBlock | StopBlock | ResetLog | StartBlockV2
)

_CONTROL_DECODERS: dict[LogControlCommand, type[LogControlRequest]] = {
    LogControlCommand.DELETE_BLOCK: DeleteBlock,
    LogControlCommand.START_BLOCK: StartBlock,
    LogControlCommand.STOP_BLOCK: StopBlock,
    LogControlCommand.RESET: ResetLog,
    LogControlCommand.CREATE_BLOCK_V2: CreateBlock,
    LogControlCommand.APPEND_BLOCK_V2: AppendBlock,
    LogControlCommand.START_BLOCK_V2: StartBlockV2,
}


def decode_log_control_request(data: bytes) -> LogControlRequest:
    """Decode a ch 1 request by its command byte (the vehicle role).

    Raises:
        DecodeError: for an empty payload, an unknown command or a malformed body.
    """
    if not data:
        raise DecodeError("log control request: expected a command byte, got 0 bytes")
    command = to_enum(LogControlCommand, data[0], "log control command")
    return _CONTROL_DECODERS[command].decode(data)


@dataclass(frozen=True, slots=True)
class LogControlReply:
    """``[cmd, block id, errno]``: the answer to every control request (crtp.md §7).

    ``errno`` is 0 or one of ``Errno.EEXIST``, ``ENOMEM``, ``ENOENT``, ``E2BIG``, ``ENOEXEC``;
    it stays a plain int so an unexpected code still decodes.
    """

    PORT: ClassVar[Port] = Port.LOG
    CHANNEL: ClassVar[int] = LogChannel.CONTROL

    command: LogControlCommand
    block_id: int
    errno: int = Errno.OK

    def encode(self) -> bytes:
        """The 3-byte reply.

        Raises:
            EncodeError: when the block id or errno is not a u8.
        """
        return pack(
            _CONTROL_REPLY, self.command, self.block_id, self.errno, what="log control reply"
        )

    @classmethod
    def decode(cls, data: bytes) -> LogControlReply:
        """Parse the 3-byte reply.

        Raises:
            DecodeError: for another length or an unknown command.
        """
        command, block_id, errno = unpack(_CONTROL_REPLY, data, "log control reply")
        return cls(
            to_enum(LogControlCommand, command, "log control reply command"), block_id, errno
        )
