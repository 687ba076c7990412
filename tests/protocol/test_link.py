"""Link service, platform version/command and console records (crtp.md §9, §3)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol import (
    ConsoleText,
    DeviceTypeReply,
    FirmwareVersionReply,
    LinkEcho,
    PlatformCommand,
    PlatformMessage,
    ProtocolVersionReply,
    SourceReply,
    SourceRequest,
    VersionCommand,
    VersionRequest,
    decode_version_reply,
)
from tests.protocol.strategies import i32

latin1 = st.text(alphabet=st.characters(min_codepoint=0, max_codepoint=255), max_size=29)


def test_source_reply_golden() -> None:
    # "Bitcraze Crazyflie" is 18 ASCII bytes, zero-filled to 30 (crtp.md §9).
    raw = SourceReply().encode()
    assert raw == b"Bitcraze Crazyflie" + bytes(12)
    assert len(raw) == 30
    assert SourceReply.decode(raw).is_crazyflie
    assert not SourceReply("Some Other Device").is_crazyflie
    with pytest.raises(DecodeError, match="expected 30 bytes, got 32"):
        SourceReply.decode(b"Bitcraze Crazyflie" + bytes(14))
    with pytest.raises(EncodeError):
        SourceReply("x" * 31)
    with pytest.raises(EncodeError, match="NUL"):
        SourceReply("abc\0")


def test_source_request_and_echo_golden() -> None:
    assert SourceRequest().encode() == b"\x00"  # what cflib sends, header 0xFD
    assert LinkEcho(b"\x00\x01\x02").encode() == b"\x00\x01\x02"


def test_version_goldens() -> None:
    assert VersionRequest(VersionCommand.GET_PROTOCOL_VERSION).encode() == b"\x00"
    # 00 then int32 12 little-endian: 0C 00 00 00 (5 bytes; cflib reads data[1]).
    assert ProtocolVersionReply(12).encode() == b"\x00\x0c\x00\x00\x00"
    assert FirmwareVersionReply("2022.01 +42").encode() == b"\x012022.01 +42"
    assert DeviceTypeReply("CF21").encode() == b"\x02CF21"
    assert decode_version_reply(b"\x00\x0c\x00\x00\x00") == ProtocolVersionReply(12)
    assert decode_version_reply(b"\x02CF2.1") == DeviceTypeReply("CF2.1")
    with pytest.raises(DecodeError, match="expected 5 bytes, got 2"):
        ProtocolVersionReply.decode(b"\x00\x0c")


def test_platform_command_golden() -> None:
    # cflib send_user_notification(True): 03 01 on port 13 ch 0.
    message = PlatformMessage(PlatformCommand.USER_NOTIFICATION, b"\x01")
    assert message.encode() == b"\x03\x01"
    assert PlatformMessage.decode(b"\x01\x01\x01") == PlatformMessage(
        PlatformCommand.REQUEST_ARMING, b"\x01\x01"
    )


def test_console_golden() -> None:
    assert ConsoleText(b"hello\n").encode() == b"hello\n"
    with pytest.raises(EncodeError):
        ConsoleText(bytes(31)).encode()


@given(st.binary(max_size=30))
def test_echo_source_console_round_trip(data: bytes) -> None:
    assert LinkEcho.decode(LinkEcho(data).encode()) == LinkEcho(data)
    assert SourceRequest.decode(SourceRequest(data).encode()) == SourceRequest(data)
    assert ConsoleText.decode(ConsoleText(data).encode()) == ConsoleText(data)


@given(st.text(alphabet=st.characters(min_codepoint=0, max_codepoint=255), max_size=30))
def test_source_reply_round_trip(text: str) -> None:
    text = text.rstrip("\0")
    reply = SourceReply(text)
    assert SourceReply.decode(reply.encode()) == reply


@given(st.sampled_from(list(VersionCommand)))
def test_version_request_round_trip(command: VersionCommand) -> None:
    assert VersionRequest.decode(VersionRequest(command).encode()) == VersionRequest(command)


@given(i32, latin1)
def test_version_replies_round_trip(version: int, text: str) -> None:
    for reply in (ProtocolVersionReply(version), FirmwareVersionReply(text), DeviceTypeReply(text)):
        assert decode_version_reply(reply.encode()) == reply
        assert type(reply).decode(reply.encode()) == reply


@given(st.sampled_from(list(PlatformCommand)), st.binary(max_size=29))
def test_platform_message_round_trip(command: PlatformCommand, arguments: bytes) -> None:
    message = PlatformMessage(command, arguments)
    assert PlatformMessage.decode(message.encode()) == message
