"""Link service (port 15), platform service (port 13) and console (port 0) records.

These are the first packets of every connection: cflib asks the link source channel whether the
peer is a Crazyflie, then asks the platform version channel for the protocol version, which
gates every later feature (crtp.md §9).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import ClassVar

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol._wire import (
    check_payload,
    expect_byte,
    expect_length,
    pack,
    to_enum,
    unpack,
)
from swarmctl.protocol.ports import (
    MAX_DATA,
    SOURCE_REPLY_SIZE,
    LinkChannel,
    PlatformChannel,
    PlatformCommand,
    Port,
    VersionCommand,
)

__all__ = [
    "CRAZYFLIE_SOURCE_TEXT",
    "ConsoleText",
    "DeviceTypeReply",
    "FirmwareVersionReply",
    "LinkEcho",
    "PlatformMessage",
    "ProtocolVersionReply",
    "SourceReply",
    "SourceRequest",
    "VersionReply",
    "VersionRequest",
    "decode_version_reply",
]

#: Start of the link-source reply that tells cflib the peer is a Crazyflie (crtp.md §9).
CRAZYFLIE_SOURCE_TEXT = "Bitcraze Crazyflie"

# Port 13 ch 1 protocol-version reply: u8 command 00, int32 version (crtp.md §9).
_PROTOCOL_VERSION = struct.Struct("<Bi")


def _encode_text(text: str, limit: int, what: str) -> bytes:
    try:
        raw = text.encode("latin-1")
    except UnicodeEncodeError as exc:
        raise EncodeError(f"{what}: {text!r} is not Latin-1") from exc
    return check_payload(raw, what, limit)


@dataclass(frozen=True, slots=True)
class ConsoleText:
    """Console output from the Crazyflie, port 0 ch 0: 0-30 bytes of text (crtp.md §3)."""

    PORT: ClassVar[Port] = Port.CONSOLE
    CHANNEL: ClassVar[int] = 0

    text: bytes

    def encode(self) -> bytes:
        """The raw text bytes.

        Raises:
            EncodeError: when longer than 30 bytes.
        """
        return check_payload(bytes(self.text), "console text")

    @classmethod
    def decode(cls, data: bytes) -> ConsoleText:
        """Any payload of up to 30 bytes is console text.

        Raises:
            DecodeError: when longer than 30 bytes.
        """
        if len(data) > MAX_DATA:
            raise DecodeError(f"console text: expected at most {MAX_DATA} bytes, got {len(data)}")
        return cls(bytes(data))


@dataclass(frozen=True, slots=True)
class LinkEcho:
    """Link echo, port 15 ch 0: the Crazyflie sends the packet back unchanged (crtp.md §9).

    cflib's latency probe sends ``00`` + f64 time (crtp.md §7); any payload works.
    """

    PORT: ClassVar[Port] = Port.LINK
    CHANNEL: ClassVar[int] = LinkChannel.ECHO

    data: bytes

    def encode(self) -> bytes:
        """The payload itself.

        Raises:
            EncodeError: when longer than 30 bytes.
        """
        return check_payload(bytes(self.data), "link echo")

    @classmethod
    def decode(cls, data: bytes) -> LinkEcho:
        """Any payload of up to 30 bytes.

        Raises:
            DecodeError: when longer than 30 bytes.
        """
        if len(data) > MAX_DATA:
            raise DecodeError(f"link echo: expected at most {MAX_DATA} bytes, got {len(data)}")
        return cls(bytes(data))


@dataclass(frozen=True, slots=True)
class SourceRequest:
    """Link source request, port 15 ch 1; cflib sends ``00`` (header 0xFD), crtp.md §9."""

    PORT: ClassVar[Port] = Port.LINK
    CHANNEL: ClassVar[int] = LinkChannel.SOURCE

    data: bytes = b"\x00"

    def encode(self) -> bytes:
        """The request payload (its content is ignored by the firmware).

        Raises:
            EncodeError: when longer than 30 bytes.
        """
        return check_payload(bytes(self.data), "link source request")

    @classmethod
    def decode(cls, data: bytes) -> SourceRequest:
        """Any payload of up to 30 bytes.

        Raises:
            DecodeError: when longer than 30 bytes.
        """
        if len(data) > MAX_DATA:
            raise DecodeError(f"source request: expected at most {MAX_DATA} bytes, got {len(data)}")
        return cls(bytes(data))


@dataclass(frozen=True, slots=True)
class SourceReply:
    """Link source reply: exactly 30 bytes, text then zero fill (crtp.md §9; the docs say 32).

    Raises:
        EncodeError: from the constructor when the text is too long or ends in NUL.
    """

    PORT: ClassVar[Port] = Port.LINK
    CHANNEL: ClassVar[int] = LinkChannel.SOURCE

    text: str = CRAZYFLIE_SOURCE_TEXT

    def __post_init__(self) -> None:
        _encode_text(self.text, SOURCE_REPLY_SIZE, "source reply text")
        if self.text.endswith("\0"):
            raise EncodeError("source reply text: must not end in NUL (it is the zero fill)")

    @property
    def is_crazyflie(self) -> bool:
        """True when the text starts with "Bitcraze Crazyflie", cflib's test (crtp.md §9)."""
        return self.text.startswith(CRAZYFLIE_SOURCE_TEXT)

    def encode(self) -> bytes:
        """The text zero-filled to 30 bytes."""
        raw = _encode_text(self.text, SOURCE_REPLY_SIZE, "source reply text")
        return raw.ljust(SOURCE_REPLY_SIZE, b"\0")

    @classmethod
    def decode(cls, data: bytes) -> SourceReply:
        """Read the 30-byte reply; trailing zero bytes are the fill.

        Raises:
            DecodeError: when the reply is not 30 bytes.
        """
        expect_length(data, SOURCE_REPLY_SIZE, "source reply")
        return cls(bytes(data).rstrip(b"\0").decode("latin-1"))


@dataclass(frozen=True, slots=True)
class VersionRequest:
    """Platform version query, port 13 ch 1: one command byte (crtp.md §9)."""

    PORT: ClassVar[Port] = Port.PLATFORM
    CHANNEL: ClassVar[int] = PlatformChannel.VERSION

    command: VersionCommand

    def encode(self) -> bytes:
        """The command byte."""
        return bytes((int(self.command),))

    @classmethod
    def decode(cls, data: bytes) -> VersionRequest:
        """Parse the one-byte query.

        Raises:
            DecodeError: for another length or an unknown command.
        """
        expect_length(data, 1, "version request")
        return cls(to_enum(VersionCommand, data[0], "version request command"))


@dataclass(frozen=True, slots=True)
class ProtocolVersionReply:
    """``00`` + int32 protocol version, 5 bytes (crtp.md §9; the docs show 1 byte)."""

    PORT: ClassVar[Port] = Port.PLATFORM
    CHANNEL: ClassVar[int] = PlatformChannel.VERSION

    version: int

    def encode(self) -> bytes:
        """Command byte and little-endian int32.

        Raises:
            EncodeError: when the version does not fit an int32.
        """
        return pack(
            _PROTOCOL_VERSION,
            VersionCommand.GET_PROTOCOL_VERSION,
            self.version,
            what="protocol version reply",
        )

    @classmethod
    def decode(cls, data: bytes) -> ProtocolVersionReply:
        """Parse the 5-byte reply.

        Raises:
            DecodeError: for another length or command byte.
        """
        expect_byte(data, 0, VersionCommand.GET_PROTOCOL_VERSION, "protocol version reply")
        _, version = unpack(_PROTOCOL_VERSION, data, "protocol version reply")
        return cls(version)


@dataclass(frozen=True, slots=True)
class FirmwareVersionReply:
    """``01`` + firmware version text (git tag), at most 29 bytes, no NUL (crtp.md §9)."""

    PORT: ClassVar[Port] = Port.PLATFORM
    CHANNEL: ClassVar[int] = PlatformChannel.VERSION

    version: str

    def encode(self) -> bytes:
        """Command byte and the text.

        Raises:
            EncodeError: when the text is not Latin-1 or longer than 29 bytes.
        """
        text = _encode_text(self.version, MAX_DATA - 1, "firmware version")
        return bytes((VersionCommand.GET_FIRMWARE_VERSION,)) + text

    @classmethod
    def decode(cls, data: bytes) -> FirmwareVersionReply:
        """Parse the reply; everything after the command byte is the text.

        Raises:
            DecodeError: for a wrong command byte or a payload over 30 bytes.
        """
        expect_byte(data, 0, VersionCommand.GET_FIRMWARE_VERSION, "firmware version reply")
        if len(data) > MAX_DATA:
            raise DecodeError(
                f"firmware version reply: expected ≤{MAX_DATA} bytes, got {len(data)}"
            )
        return cls(bytes(data[1:]).decode("latin-1"))


@dataclass(frozen=True, slots=True)
class DeviceTypeReply:
    """``02`` + device type name ("CF20", "CF2.1", "C21B", ...), crtp.md §9."""

    PORT: ClassVar[Port] = Port.PLATFORM
    CHANNEL: ClassVar[int] = PlatformChannel.VERSION

    name: str

    def encode(self) -> bytes:
        """Command byte and the name.

        Raises:
            EncodeError: when the name is not Latin-1 or longer than 29 bytes.
        """
        text = _encode_text(self.name, MAX_DATA - 1, "device type")
        return bytes((VersionCommand.GET_DEVICE_TYPE,)) + text

    @classmethod
    def decode(cls, data: bytes) -> DeviceTypeReply:
        """Parse the reply; everything after the command byte is the name.

        Raises:
            DecodeError: for a wrong command byte or a payload over 30 bytes.
        """
        expect_byte(data, 0, VersionCommand.GET_DEVICE_TYPE, "device type reply")
        if len(data) > MAX_DATA:
            raise DecodeError(f"device type reply: expected ≤{MAX_DATA} bytes, got {len(data)}")
        return cls(bytes(data[1:]).decode("latin-1"))


VersionReply = ProtocolVersionReply | FirmwareVersionReply | DeviceTypeReply


def decode_version_reply(data: bytes) -> VersionReply:
    """Decode any port 13 ch 1 reply by its command byte.

    Raises:
        DecodeError: for an empty payload, an unknown command or a malformed reply.
    """
    if not data:
        raise DecodeError("version reply: expected a command byte, got 0 bytes")
    command = to_enum(VersionCommand, data[0], "version reply command")
    if command is VersionCommand.GET_PROTOCOL_VERSION:
        return ProtocolVersionReply.decode(data)
    if command is VersionCommand.GET_FIRMWARE_VERSION:
        return FirmwareVersionReply.decode(data)
    return DeviceTypeReply.decode(data)


@dataclass(frozen=True, slots=True)
class PlatformMessage:
    """Platform command, port 13 ch 0: ``[command][arguments]``; the reply is the same shape.

    The firmware echoes every command with its result (crtp.md §9): ``00 <enable>`` continuous
    wave (USB only, it jams the channel), ``01 <arm>``/``02`` deprecated arm/recover (reply
    ``cmd, success, state``), ``03 <0|1>`` user notification.
    """

    PORT: ClassVar[Port] = Port.PLATFORM
    CHANNEL: ClassVar[int] = PlatformChannel.COMMAND

    command: PlatformCommand
    arguments: bytes = b""

    def encode(self) -> bytes:
        """Command byte and arguments.

        Raises:
            EncodeError: when the arguments exceed 29 bytes.
        """
        return bytes((int(self.command),)) + check_payload(
            bytes(self.arguments), "platform command arguments", MAX_DATA - 1
        )

    @classmethod
    def decode(cls, data: bytes) -> PlatformMessage:
        """Parse a command or its echo.

        Raises:
            DecodeError: for an empty payload, an unknown command or over 30 bytes.
        """
        if not data:
            raise DecodeError("platform command: expected a command byte, got 0 bytes")
        if len(data) > MAX_DATA:
            raise DecodeError(f"platform command: expected ≤{MAX_DATA} bytes, got {len(data)}")
        return cls(to_enum(PlatformCommand, data[0], "platform command"), bytes(data[1:]))
