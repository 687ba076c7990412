"""VRPN records: golden bytes, rejection of bad input with expected-vs-actual messages, and
hypothesis round trips for every record (design.md lesson 3)."""

from __future__ import annotations

import contextlib
import struct

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, ProtocolError
from swarmctl.mocap.codec import (
    AccelerationPayload,
    Cookie,
    LobRequest,
    LogNamesPayload,
    Message,
    NamePayload,
    PosQuatPayload,
    TextPayload,
    TextSeverity,
    UdpHostPayload,
    VelocityPayload,
    check_empty,
    padded_size,
    split_timestamp,
)

I32 = st.integers(-(2**31), 2**31 - 1)
U32 = st.integers(0, 2**32 - 1)
FLOAT = st.floats(allow_nan=False)
VEC3 = st.tuples(FLOAT, FLOAT, FLOAT)
QUAT = st.tuples(FLOAT, FLOAT, FLOAT, FLOAT)
NO_NUL = st.characters(codec="utf-8", exclude_characters="\0")


def _text(max_bytes: int, *, min_size: int = 0) -> st.SearchStrategy[str]:
    return st.text(NO_NUL, min_size=min_size, max_size=max_bytes).filter(
        lambda s: len(s.encode()) <= max_bytes
    )


# -- golden bytes (vrpn.md §3, §6, §9) ------------------------------------------------------


def test_cookie_golden_bytes() -> None:
    golden = bytes.fromhex("7672706e3a207665722e2030372e33382020300000000000")
    assert Cookie().encode() == golden
    assert Cookie.decode(golden) == Cookie(7, 38, 0)
    assert Cookie.decode(golden).version == "07.38"


@pytest.mark.parametrize("minor", ["30", "99", "00"])
def test_cookie_with_another_minor_is_accepted_and_reported(minor: str) -> None:
    cookie = Cookie.decode(f"vrpn: ver. 07.{minor}  0".encode() + bytes(5))
    assert cookie.minor == int(minor)
    assert cookie.same_minor is (minor == "38")


@pytest.mark.parametrize(
    ("raw", "fragment"),
    [
        (b"vrpn: ver. 06.38  0" + bytes(5), "major 07"),
        (b"vrpn: ver. 08.38  0" + bytes(5), "major 07"),
        (b"vrpn: ver. 07.38  4" + bytes(5), "log mode"),
        (b"vrpn: ver. 07.38   " + bytes(5), "log mode"),
        (b"vrpn: ver. 07.3x  0" + bytes(5), "minor"),
        (b"VRPN: ver. 07.38  0" + bytes(5), "magic"),
        (b"vrpn: ver. 07.38  0" + bytes(4), "24 bytes"),
        (b"", "24 bytes"),
    ],
)
def test_bad_cookies_are_rejected(raw: bytes, fragment: str) -> None:
    with pytest.raises(DecodeError, match=fragment):
        Cookie.decode(raw)


@pytest.mark.parametrize("log_mode", [1, 2, 3])
def test_cookie_log_modes(log_mode: int) -> None:
    cookie = Cookie(log_mode=log_mode)
    assert Cookie.decode(cookie.encode()).log_mode == log_mode


def test_cookie_refuses_to_encode_impossible_values() -> None:
    with pytest.raises(ProtocolError, match="log mode"):
        Cookie(log_mode=4).encode()
    with pytest.raises(ProtocolError, match="version"):
        Cookie(minor=100).encode()


def test_sender_description_golden_bytes() -> None:
    # vrpn.md §6: 00 00 00 0d + "VRPN Control\0", length 41, 48 bytes on the wire.
    payload = NamePayload("VRPN Control").encode()
    assert payload == bytes.fromhex("0000000d") + b"VRPN Control\0"
    message = Message(1797059513, 228235, 0, -1, 0, payload)
    assert message.length == 41
    assert message.wire_size == len(message.encode()) == 48
    assert message.encode()[-7:] == bytes(7)


def test_message_header_golden_bytes() -> None:
    message = Message(0x01020304, 5, -1, -2, 0xFFFFFFFE, b"\xaa")
    assert message.encode() == (
        bytes.fromhex("000000190102030400000005fffffffffffffffefffffffe") + b"\xaa" + bytes(7)
    )


def test_pos_quat_golden_bytes() -> None:
    payload = PosQuatPayload(3, (1.0, -2.0, 0.5), (0.0, 0.0, 0.0, 1.0)).encode()
    assert payload == struct.pack(">ii7d", 3, 3, 1.0, -2.0, 0.5, 0.0, 0.0, 0.0, 1.0)
    assert len(payload) == 64


def test_velocity_and_acceleration_golden_bytes() -> None:
    v = VelocityPayload(1, (1.0, 2.0, 3.0), (0.0, 0.0, 1.0, 0.0), 0.9).encode()
    a = AccelerationPayload(1, (1.0, 2.0, 3.0), (0.0, 0.0, 1.0, 0.0), 0.9).encode()
    assert v == a == struct.pack(">ii8d", 1, 1, 1.0, 2.0, 3.0, 0.0, 0.0, 1.0, 0.0, 0.9)
    assert len(v) == 72


def test_text_golden_bytes() -> None:
    payload = TextPayload(TextSeverity.WARNING, 7, "No response from server").encode()
    assert len(payload) == 1032
    assert payload[:8] == bytes.fromhex("0000000100000007")
    assert payload[8:32] == b"No response from server\0"
    # Bytes after the NUL are undefined: decoding ignores them.
    dirty = payload[:32] + b"\xff" * 1000
    assert TextPayload.decode(dirty).text == "No response from server"


def test_udp_host_and_lob_golden_bytes() -> None:
    assert UdpHostPayload("127.0.0.1").encode() == b"127.0.0.1\0"
    assert LobRequest("127.0.0.1", 36007).encode() == b"127.0.0.1 36007\0"


def test_log_description_layout() -> None:
    payload = LogNamesPayload("in.vrpn", "").encode()
    assert payload == struct.pack(">ii", 7, 0) + b"in.vrpn\0\0"
    assert LogNamesPayload.decode(payload) == LogNamesPayload("in.vrpn", "")


def test_padded_size_and_timestamp_split() -> None:
    assert [padded_size(n) for n in (0, 1, 7, 8, 9, 64, 72)] == [0, 8, 8, 8, 16, 64, 72]
    assert split_timestamp(1797059510.392860) == (1797059510, 392860)
    assert split_timestamp(12.9999996) == (13, 0)


# -- rejection -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("decoder", "payload", "fragment"),
    [
        (PosQuatPayload.decode, bytes(63), "expected 64 bytes, got 63"),
        (PosQuatPayload.decode, bytes(72), "expected 64 bytes, got 72"),
        (VelocityPayload.decode, bytes(64), "expected 72 bytes, got 64"),
        (AccelerationPayload.decode, bytes(0), "expected 72 bytes, got 0"),
        (TextPayload.decode, bytes(1031), "expected 1032 bytes"),
        (TextPayload.decode, struct.pack(">II", 3, 0) + bytes(1024), "severity"),
        (TextPayload.decode, struct.pack(">II", 0, 0) + b"x" * 1024, "NUL"),
        (NamePayload.decode, b"\0\0\0\x05abc\0", "expected 4"),
        (NamePayload.decode, b"\0\0\0\x04abcd", "NUL terminator"),
        (NamePayload.decode, b"\0\0\0\x04a\0c\0", "one NUL"),
        (NamePayload.decode, b"\0\0\0\x01", "at least 5"),
        (NamePayload.decode, b"\0\0\0\x61" + b"a" * 96 + b"\0", "at most 100"),
        (NamePayload.decode, b"\0\0\0\x03\xff\xfe\0", "UTF-8"),
        (UdpHostPayload.decode, b"127.0.0.1", "NUL terminator"),
        (UdpHostPayload.decode, b"\0", "empty"),
        (LogNamesPayload.decode, struct.pack(">ii", -1, 0) + b"\0\0", "lengths"),
        (LogNamesPayload.decode, struct.pack(">ii", 1, 0) + b"a\0", "lengths"),
        (LogNamesPayload.decode, b"\0" * 5, "at least 10"),
        (LobRequest.decode, b"127.0.0.1 36007", "NUL-terminated"),
        (LobRequest.decode, b"127.0.0.1 80\0", "port"),
        (LobRequest.decode, b"my-host 4000\0", "host"),
        (LobRequest.decode, b"127.0.0.1\0", "'<host> <port>'"),
        (Message.decode, bytes(23), "at least 24"),
        (Message.decode, struct.pack(">IiiiiI", 23, 0, 0, 0, 0, 0), ">= 24"),
        (Message.decode, struct.pack(">IiiiiI", 25, 0, 0, 0, 0, 0) + b"x", "expected 32"),
    ],
)
def test_decoders_reject_bad_payloads(decoder, payload: bytes, fragment: str) -> None:
    with pytest.raises(DecodeError, match=fragment):
        decoder(payload)


def test_empty_payload_check() -> None:
    check_empty(b"", "ping")
    with pytest.raises(DecodeError, match="ping payload: expected 0 bytes, got 3"):
        check_empty(b"abc", "ping")


@pytest.mark.parametrize(
    "record",
    [
        NamePayload("a\0b"),
        NamePayload("x" * 96),
        UdpHostPayload(""),
        TextPayload(TextSeverity.NORMAL, 0, "x" * 1024),
        TextPayload(TextSeverity.NORMAL, -1, "x"),
        PosQuatPayload(2**31, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)),
        VelocityPayload(2**31, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), 1.0),
        LobRequest("localhost", 1000),
        Message(2**31, 0, 0, 0, 0, b""),
    ],
)
def test_encoders_refuse_values_that_do_not_fit(record) -> None:
    with pytest.raises(ProtocolError):
        record.encode()


# -- hypothesis round trips ------------------------------------------------------------------


@given(st.integers(0, 99), st.integers(0, 3))
def test_cookie_round_trip(minor: int, log_mode: int) -> None:
    cookie = Cookie(minor=minor, log_mode=log_mode)
    assert Cookie.decode(cookie.encode()) == cookie


@given(I32, I32, I32, I32, U32, st.binary(max_size=300))
def test_message_round_trip(
    sec: int, usec: int, sender: int, type_id: int, seq: int, payload: bytes
) -> None:
    message = Message(sec, usec, sender, type_id, seq, payload)
    encoded = message.encode()
    assert len(encoded) % 8 == 0
    assert Message.decode(encoded) == message


@given(_text(95))
def test_name_round_trip(name: str) -> None:
    assert NamePayload.decode(NamePayload(name).encode()) == NamePayload(name)


@given(_text(200, min_size=1))
def test_udp_host_round_trip(host: str) -> None:
    assert UdpHostPayload.decode(UdpHostPayload(host).encode()) == UdpHostPayload(host)


@given(_text(60), _text(60))
def test_log_names_round_trip(incoming: str, outgoing: str) -> None:
    record = LogNamesPayload(incoming, outgoing)
    assert LogNamesPayload.decode(record.encode()) == record


@given(st.text(st.sampled_from("abcXYZ019."), min_size=1, max_size=40), st.integers(1024, 65535))
def test_lob_round_trip(host: str, port: int) -> None:
    assert LobRequest.decode(LobRequest(host, port).encode()) == LobRequest(host, port)


@given(I32, VEC3, QUAT)
def test_pos_quat_round_trip(sensor: int, pos, quat) -> None:
    record = PosQuatPayload(sensor, pos, quat)
    assert PosQuatPayload.decode(record.encode()) == record


@given(I32, st.tuples(*[st.floats()] * 3), st.tuples(*[st.floats()] * 4))
def test_pos_quat_bytes_round_trip_with_nan(sensor: int, pos, quat) -> None:
    encoded = PosQuatPayload(sensor, pos, quat).encode()
    assert PosQuatPayload.decode(encoded).encode() == encoded


@given(I32, VEC3, QUAT, FLOAT)
def test_velocity_and_acceleration_round_trip(sensor: int, vector, quat, dt: float) -> None:
    velocity = VelocityPayload(sensor, vector, quat, dt)
    acceleration = AccelerationPayload(sensor, vector, quat, dt)
    assert VelocityPayload.decode(velocity.encode()) == velocity
    assert AccelerationPayload.decode(acceleration.encode()) == acceleration


@given(st.sampled_from(TextSeverity), U32, _text(1023))
def test_text_round_trip(severity: TextSeverity, level: int, text: str) -> None:
    record = TextPayload(severity, level, text)
    assert TextPayload.decode(record.encode()) == record


@given(st.binary(max_size=1100))
def test_payload_decoders_raise_only_decode_error(data: bytes) -> None:
    for decoder in (
        Cookie.decode,
        Message.decode,
        LobRequest.decode,
        NamePayload.decode,
        UdpHostPayload.decode,
        LogNamesPayload.decode,
        PosQuatPayload.decode,
        VelocityPayload.decode,
        AccelerationPayload.decode,
        TextPayload.decode,
    ):
        with contextlib.suppress(DecodeError):
            decoder(data)
