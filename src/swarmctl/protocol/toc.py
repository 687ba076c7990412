"""Table-of-contents records shared by the log (port 5) and param (port 2) subsystems.

Both TOCs use channel 0 with the V2 commands (crtp.md §7, §8): ``03`` asks for the item count
and a CRC, ``02 u16 id`` asks for one item, which comes back as ``02 u16 id u8 type group\\0
name\\0`` or as the lone byte ``02`` when the id is out of range. The type byte means different
things in the two subsystems (``log.LogType`` / ``params.ParamTypeByte``), so it is kept raw here.

These records carry no fixed port: build packets with ``CrtpPacket(Port.LOG, LogChannel.TOC,
record.encode())`` or the param equivalent.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError
from swarmctl.protocol._wire import (
    check_payload,
    encode_cstrings,
    expect_byte,
    expect_length,
    pack,
    split_cstrings,
    unpack,
)
from swarmctl.protocol.ports import LOG_MAX_BLOCKS, LOG_MAX_OPS, TocCommand

if TYPE_CHECKING:
    from collections.abc import Iterable

__all__ = [
    "LogTocInfo",
    "ParamTocInfo",
    "TocInfoRequest",
    "TocItem",
    "TocItemMissing",
    "TocItemReply",
    "TocItemRequest",
    "decode_toc_item_reply",
    "toc_crc",
]

# Item request: u8 02, u16 id (crtp.md §7).
_ITEM_REQUEST = struct.Struct("<BH")
# Item reply head: u8 02, u16 id, u8 type; the two names follow (crtp.md §7, §8).
_ITEM_HEAD = struct.Struct("<BHB")
# Param TOC info reply: u8 03, u16 count, u32 CRC, 7 bytes (crtp.md §8).
_PARAM_INFO = struct.Struct("<BHI")
# Log TOC info reply: u8 03, u16 count, u32 CRC, u8 max blocks, u8 max ops, 9 bytes (§7).
_LOG_INFO = struct.Struct("<BHIBB")


@dataclass(frozen=True, slots=True)
class TocInfoRequest:
    """``03``: ask for the TOC item count and CRC (GET_INFO_V2), crtp.md §7, §8."""

    def encode(self) -> bytes:
        """The command byte."""
        return bytes((TocCommand.GET_INFO_V2,))

    @classmethod
    def decode(cls, data: bytes) -> TocInfoRequest:
        """Parse ``03``.

        Raises:
            DecodeError: for anything else.
        """
        expect_length(data, 1, "TOC info request")
        expect_byte(data, 0, TocCommand.GET_INFO_V2, "TOC info request")
        return cls()


@dataclass(frozen=True, slots=True)
class TocItemRequest:
    """``02 u16 id``: ask for one TOC item (GET_ITEM_V2), crtp.md §7."""

    ident: int

    def encode(self) -> bytes:
        """Command byte and little-endian id.

        Raises:
            EncodeError: when the id is not a u16.
        """
        return pack(_ITEM_REQUEST, TocCommand.GET_ITEM_V2, self.ident, what="TOC item request")

    @classmethod
    def decode(cls, data: bytes) -> TocItemRequest:
        """Parse the 3-byte request.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, TocCommand.GET_ITEM_V2, "TOC item request")
        _, ident = unpack(_ITEM_REQUEST, data, "TOC item request")
        return cls(ident)


@dataclass(frozen=True, slots=True)
class ParamTocInfo:
    """``03 u16 count u32 crc``: the param TOC summary (crtp.md §8)."""

    count: int
    crc: int

    def encode(self) -> bytes:
        """Pack the 7-byte reply.

        Raises:
            EncodeError: when count is not a u16 or crc not a u32.
        """
        return pack(
            _PARAM_INFO, TocCommand.GET_INFO_V2, self.count, self.crc, what="param TOC info"
        )

    @classmethod
    def decode(cls, data: bytes) -> ParamTocInfo:
        """Parse the 7-byte reply.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, TocCommand.GET_INFO_V2, "param TOC info")
        _, count, crc = unpack(_PARAM_INFO, data, "param TOC info")
        return cls(count, crc)


@dataclass(frozen=True, slots=True)
class LogTocInfo:
    """``03 u16 count u32 crc u8 maxBlocks u8 maxOps``: the log TOC summary (crtp.md §7)."""

    count: int
    crc: int
    max_blocks: int = LOG_MAX_BLOCKS
    max_ops: int = LOG_MAX_OPS

    def encode(self) -> bytes:
        """Pack the 9-byte reply.

        Raises:
            EncodeError: when a field does not fit its wire type.
        """
        return pack(
            _LOG_INFO,
            TocCommand.GET_INFO_V2,
            self.count,
            self.crc,
            self.max_blocks,
            self.max_ops,
            what="log TOC info",
        )

    @classmethod
    def decode(cls, data: bytes) -> LogTocInfo:
        """Parse the 9-byte reply.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, TocCommand.GET_INFO_V2, "log TOC info")
        _, count, crc, max_blocks, max_ops = unpack(_LOG_INFO, data, "log TOC info")
        return cls(count, crc, max_blocks, max_ops)


@dataclass(frozen=True, slots=True)
class TocItem:
    """``02 u16 id u8 type group\\0 name\\0``: one TOC entry (crtp.md §7, §8).

    ``type_byte`` is the raw type byte: a ``LogType`` code for the log TOC, a param type byte
    with flag bits (``ParamTypeByte``) for the param TOC.
    """

    ident: int
    type_byte: int
    group: str
    name: str

    @property
    def complete_name(self) -> str:
        """``group.name``, the spelling cflib and the config files use."""
        return f"{self.group}.{self.name}"

    def encode(self) -> bytes:
        """Head, then the two NUL-terminated names.

        Raises:
            EncodeError: when a field is out of range, a name holds NUL or non-Latin-1
                characters, or the item exceeds 30 bytes.
        """
        head = pack(_ITEM_HEAD, TocCommand.GET_ITEM_V2, self.ident, self.type_byte, what="TOC item")
        names = encode_cstrings(self.group, self.name, what="TOC item name")
        return check_payload(head + names, f"TOC item {self.complete_name}")

    @classmethod
    def decode(cls, data: bytes) -> TocItem:
        """Parse an item reply; exactly two NUL-terminated names must follow the head.

        Raises:
            DecodeError: for a short head, missing terminators or bytes after the name.
        """
        expect_byte(data, 0, TocCommand.GET_ITEM_V2, "TOC item")
        if len(data) < _ITEM_HEAD.size:
            raise DecodeError(
                f"TOC item: expected at least {_ITEM_HEAD.size} bytes, got {len(data)}"
            )
        _, ident, type_byte = _ITEM_HEAD.unpack(data[: _ITEM_HEAD.size])
        (group, name), rest = split_cstrings(data[_ITEM_HEAD.size :], 2, "TOC item names")
        if rest:
            raise DecodeError(f"TOC item: expected nothing after the name, got {len(rest)} bytes")
        return cls(ident, type_byte, group, name)


@dataclass(frozen=True, slots=True)
class TocItemMissing:
    """The lone byte ``02``: the requested id is out of range (crtp.md §7, §8)."""

    def encode(self) -> bytes:
        """The command byte alone."""
        return bytes((TocCommand.GET_ITEM_V2,))

    @classmethod
    def decode(cls, data: bytes) -> TocItemMissing:
        """Parse ``02``.

        Raises:
            DecodeError: for anything else.
        """
        expect_length(data, 1, "TOC item missing")
        expect_byte(data, 0, TocCommand.GET_ITEM_V2, "TOC item missing")
        return cls()


TocItemReply = TocItem | TocItemMissing


def decode_toc_item_reply(data: bytes) -> TocItemReply:
    """Decode an item reply: a full item, or the 1-byte "out of range" answer.

    Raises:
        DecodeError: when it is neither.
    """
    if len(data) == 1:
        return TocItemMissing.decode(data)
    return TocItem.decode(data)


def toc_crc(items: Iterable[TocItem]) -> int:
    """A CRC32 over the encoded items in id order; any change of the TOC changes it.

    cflib caches TOCs by this number (crtp.md §7), so a simulator that changes its TOC must
    report a new CRC. The firmware's own CRC is computed differently; only change detection
    matters to clients.

    Raises:
        EncodeError: when an item cannot be encoded.
    """
    crc = 0
    for item in sorted(items, key=lambda entry: entry.ident):
        crc = zlib.crc32(item.encode(), crc)
    return crc
