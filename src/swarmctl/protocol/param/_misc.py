"""Param misc channel records, port 2 ch 3: set by name, value updates, persistence (§8).

Set-by-name request and reply share command ``00`` and differ only in what follows the names,
so the two dispatchers are split by direction: ``decode_param_misc_request`` for the vehicle
role and ``decode_param_misc_reply`` for the host role.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import ClassVar

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol._wire import (
    check_payload,
    encode_cstrings,
    expect_byte,
    expect_length,
    pack,
    split_cstrings,
    to_enum,
)
from swarmctl.protocol.param._values import ParamType, ParamValue
from swarmctl.protocol.ports import ParamChannel, ParamMiscCommand, Port

__all__ = [
    "ID_COMMANDS",
    "ParamMiscReply",
    "ParamMiscRequest",
    "SetByNameReply",
    "SetByNameRequest",
    "ValueUpdated",
    "decode_param_misc_reply",
    "decode_param_misc_request",
]

# Misc request with an id: u8 command, u16 id (crtp.md §8).
_MISC_ID_REQUEST = struct.Struct("<BH")
# Misc reply with an id: u8 command, u16 id, u8 status; a value may follow (crtp.md §8).
_MISC_ID_REPLY_HEAD = struct.Struct("<BHB")
# Value-updated notification head: u8 01, u16 id; the value follows (crtp.md §8).
_VALUE_UPDATED_HEAD = struct.Struct("<BH")


@dataclass(frozen=True, slots=True)
class SetByNameRequest:
    """Misc ``00 group\\0 name\\0 type value``: set a param without the TOC (crtp.md §8)."""

    PORT: ClassVar[Port] = Port.PARAM
    CHANNEL: ClassVar[int] = ParamChannel.MISC

    group: str
    name: str
    param_type: ParamType
    value: bytes

    @classmethod
    def of(cls, complete_name: str, param_type: ParamType, value: ParamValue) -> SetByNameRequest:
        """Build from ``group.name`` and a typed value.

        Raises:
            EncodeError: when the name has no dot or the value does not fit the type.
        """
        group, dot, name = complete_name.partition(".")
        if not dot:
            raise EncodeError(f"param name {complete_name!r}: expected group.name")
        return cls(group, name, param_type, param_type.pack(value))

    def encode(self) -> bytes:
        """Command, names, type code, value.

        Raises:
            EncodeError: when the value size differs from the type or the payload exceeds 30.
        """
        if len(self.value) != self.param_type.size:
            raise EncodeError(
                f"set by name: expected a {self.param_type.size}-byte {self.param_type.name} "
                f"value, got {len(self.value)} bytes"
            )
        names = encode_cstrings(self.group, self.name, what="set by name")
        body = names + bytes((int(self.param_type),)) + bytes(self.value)
        return check_payload(bytes((ParamMiscCommand.SET_BY_NAME,)) + body, "set by name")

    @classmethod
    def decode(cls, data: bytes) -> SetByNameRequest:
        """Parse the request.

        Raises:
            DecodeError: for a wrong command, missing names, an unknown type or a value whose
                size does not match the type.
        """
        expect_byte(data, 0, ParamMiscCommand.SET_BY_NAME, "set by name")
        (group, name), rest = split_cstrings(data[1:], 2, "set by name")
        if not rest:
            raise DecodeError("set by name: expected a type byte after the names, got nothing")
        param_type = to_enum(ParamType, rest[0], "set by name type")
        expect_length(rest[1:], param_type.size, f"set by name {param_type.name} value")
        return cls(group, name, param_type, bytes(rest[1:]))


@dataclass(frozen=True, slots=True)
class SetByNameReply:
    """Misc ``00 group\\0 name\\0 errno``: 0, ENOENT, EINVAL (type), EACCES (read-only), §8."""

    PORT: ClassVar[Port] = Port.PARAM
    CHANNEL: ClassVar[int] = ParamChannel.MISC

    group: str
    name: str
    errno: int

    def encode(self) -> bytes:
        """Command, names, errno.

        Raises:
            EncodeError: when errno is not a u8 or the payload exceeds 30 bytes.
        """
        if not 0 <= self.errno <= 0xFF:
            raise EncodeError(f"set by name reply: expected errno 0..255, got {self.errno}")
        names = encode_cstrings(self.group, self.name, what="set by name reply")
        raw = bytes((ParamMiscCommand.SET_BY_NAME,)) + names + bytes((self.errno,))
        return check_payload(raw, "set by name reply")

    @classmethod
    def decode(cls, data: bytes) -> SetByNameReply:
        """Parse the reply.

        Raises:
            DecodeError: for a wrong command, missing names or not exactly one errno byte.
        """
        expect_byte(data, 0, ParamMiscCommand.SET_BY_NAME, "set by name reply")
        (group, name), rest = split_cstrings(data[1:], 2, "set by name reply")
        expect_length(rest, 1, "set by name reply errno")
        return cls(group, name, rest[0])


@dataclass(frozen=True, slots=True)
class ValueUpdated:
    """Misc ``01 u16 id value``: sent unprompted by the Crazyflie when a param changes (§8)."""

    PORT: ClassVar[Port] = Port.PARAM
    CHANNEL: ClassVar[int] = ParamChannel.MISC

    ident: int
    value: bytes

    def encode(self) -> bytes:
        """Command, id, value.

        Raises:
            EncodeError: when the id is not a u16 or the payload exceeds 30 bytes.
        """
        head = pack(
            _VALUE_UPDATED_HEAD, ParamMiscCommand.VALUE_UPDATED, self.ident, what="value updated"
        )
        return check_payload(head + bytes(self.value), "value updated")

    @classmethod
    def decode(cls, data: bytes) -> ValueUpdated:
        """Parse the notification; everything after the id is the value.

        Raises:
            DecodeError: for a wrong command or a payload shorter than 4 or over 30 bytes.
        """
        expect_byte(data, 0, ParamMiscCommand.VALUE_UPDATED, "value updated")
        if not 4 <= len(data) <= 30:
            raise DecodeError(f"value updated: expected 4..30 bytes, got {len(data)}")
        _, ident = _VALUE_UPDATED_HEAD.unpack(data[: _VALUE_UPDATED_HEAD.size])
        return cls(ident, bytes(data[_VALUE_UPDATED_HEAD.size :]))


#: Misc commands of the form ``cmd u16 id`` → ``cmd u16 id status [value]`` (crtp.md §8).
ID_COMMANDS = frozenset(
    {
        ParamMiscCommand.PERSISTENT_STORE,
        ParamMiscCommand.PERSISTENT_GET_STATE,
        ParamMiscCommand.PERSISTENT_CLEAR,
        ParamMiscCommand.GET_EXTENDED_TYPE_V2,
        ParamMiscCommand.GET_DEFAULT_VALUE_V2,
    }
)


def _id_command(value: int, what: str) -> ParamMiscCommand:
    command = to_enum(ParamMiscCommand, value, what)
    if command not in ID_COMMANDS:
        raise DecodeError(f"{what}: expected one of 3, 4, 5, 7, 8, got {int(command)}")
    return command


@dataclass(frozen=True, slots=True)
class ParamMiscRequest:
    """Misc ``cmd u16 id`` for persistent store/get-state/clear, extended type, default (§8)."""

    PORT: ClassVar[Port] = Port.PARAM
    CHANNEL: ClassVar[int] = ParamChannel.MISC

    command: ParamMiscCommand
    ident: int

    def __post_init__(self) -> None:
        if self.command not in ID_COMMANDS:
            raise EncodeError(f"param misc request: {self.command!r} is not an id command")

    def encode(self) -> bytes:
        """Command and id.

        Raises:
            EncodeError: when the id is not a u16.
        """
        return pack(_MISC_ID_REQUEST, self.command, self.ident, what="param misc request")

    @classmethod
    def decode(cls, data: bytes) -> ParamMiscRequest:
        """Parse the 3-byte request.

        Raises:
            DecodeError: for another length or a command without an id form.
        """
        expect_length(data, _MISC_ID_REQUEST.size, "param misc request")
        command, ident = _MISC_ID_REQUEST.unpack(data)
        return cls(_id_command(command, "param misc request"), ident)


@dataclass(frozen=True, slots=True)
class ParamMiscReply:
    """Misc ``cmd u16 id status [value]``, the answer to a ``ParamMiscRequest`` (crtp.md §8).

    ``status`` is 0 on success (then ``value`` holds the extended type byte, default value or
    persistent state), an errno otherwise. For get-state the status byte is ``is_stored``
    (0/1) and the value holds the default and, when stored, the stored value.
    """

    PORT: ClassVar[Port] = Port.PARAM
    CHANNEL: ClassVar[int] = ParamChannel.MISC

    command: ParamMiscCommand
    ident: int
    status: int
    value: bytes = b""

    def __post_init__(self) -> None:
        if self.command not in ID_COMMANDS:
            raise EncodeError(f"param misc reply: {self.command!r} is not an id command")

    def encode(self) -> bytes:
        """Command, id, status, value.

        Raises:
            EncodeError: when a field is out of range or the payload exceeds 30 bytes.
        """
        head = pack(
            _MISC_ID_REPLY_HEAD, self.command, self.ident, self.status, what="param misc reply"
        )
        return check_payload(head + bytes(self.value), "param misc reply")

    @classmethod
    def decode(cls, data: bytes) -> ParamMiscReply:
        """Parse a reply of at least 4 bytes.

        Raises:
            DecodeError: for a short or long payload or a command without an id form.
        """
        if not _MISC_ID_REPLY_HEAD.size <= len(data) <= 30:
            raise DecodeError(f"param misc reply: expected 4..30 bytes, got {len(data)}")
        command, ident, status = _MISC_ID_REPLY_HEAD.unpack(data[: _MISC_ID_REPLY_HEAD.size])
        rest = bytes(data[_MISC_ID_REPLY_HEAD.size :])
        return cls(_id_command(command, "param misc reply"), ident, status, rest)


def decode_param_misc_request(data: bytes) -> SetByNameRequest | ParamMiscRequest:
    """Decode a host → vehicle misc payload (the vehicle role).

    Raises:
        DecodeError: for an empty payload, an unknown command or a malformed body.
    """
    if not data:
        raise DecodeError("param misc request: expected a command byte, got 0 bytes")
    if data[0] == ParamMiscCommand.SET_BY_NAME:
        return SetByNameRequest.decode(data)
    return ParamMiscRequest.decode(data)


def decode_param_misc_reply(data: bytes) -> SetByNameReply | ValueUpdated | ParamMiscReply:
    """Decode a vehicle → host misc payload (the host role).

    Raises:
        DecodeError: for an empty payload, an unknown command or a malformed body.
    """
    if not data:
        raise DecodeError("param misc reply: expected a command byte, got 0 bytes")
    if data[0] == ParamMiscCommand.SET_BY_NAME:
        return SetByNameReply.decode(data)
    if data[0] == ParamMiscCommand.VALUE_UPDATED:
        return ValueUpdated.decode(data)
    return ParamMiscReply.decode(data)
