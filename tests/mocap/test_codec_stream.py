"""VRPN framing: split-feed invariance, size limits, fuzzing, sequence numbers and batching."""

from __future__ import annotations

import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, ProtocolError
from swarmctl.mocap.codec import (
    COOKIE_SIZE,
    TCP_MAX_PAYLOAD,
    Cookie,
    DatagramPacker,
    Message,
    MessageEncoder,
    StreamDecoder,
    decode_datagram,
)
from tests.mocap.vrpn_vectors import SESSIONS, load

HEADER = struct.Struct(">IiiiiI")
STREAMS = [(name, d) for name in SESSIONS for d in ("s2c", "c2s")]


def _stream(name: str, direction: str) -> bytes:
    session = load(name)
    return session.tcp_s2c if direction == "s2c" else session.tcp_c2s


def _feed_in_chunks(data: bytes, sizes: list[int]) -> tuple[list[Message], StreamDecoder]:
    decoder = StreamDecoder()
    messages: list[Message] = []
    offset = 0
    index = 0
    while offset < len(data):
        size = sizes[index % len(sizes)] if sizes else len(data)
        messages += decoder.feed(data[offset : offset + size])
        offset += size
        index += 1
    return messages, decoder


# -- split feed ------------------------------------------------------------------------------


@pytest.mark.parametrize(("name", "direction"), STREAMS)
def test_byte_by_byte_gives_the_same_messages(name: str, direction: str) -> None:
    data = _stream(name, direction)
    whole = StreamDecoder().feed(data)
    decoder = StreamDecoder()
    pieces: list[Message] = []
    for i in range(len(data)):
        pieces += decoder.feed(data[i : i + 1])
    assert pieces == whole
    assert decoder.cookie == Cookie()
    assert decoder.buffered == 0


@settings(max_examples=60, deadline=None)
@given(
    st.sampled_from(STREAMS),
    st.lists(st.integers(1, 4096), min_size=1, max_size=30),
)
def test_any_chunking_gives_the_same_messages(stream: tuple[str, str], sizes: list[int]) -> None:
    data = _stream(*stream)
    pieces, decoder = _feed_in_chunks(data, sizes)
    assert pieces == StreamDecoder().feed(data)
    assert decoder.buffered == 0


def test_empty_feeds_are_harmless() -> None:
    decoder = StreamDecoder()
    assert decoder.feed(b"") == []
    data = _stream("sessionA_udp_lob", "s2c")
    assert decoder.feed(bytearray(data[:30])) == []
    assert decoder.feed(b"") == []
    assert decoder.buffered == 6
    assert len(decoder.feed(memoryview(data)[30:])) == 35


def test_stream_without_cookie() -> None:
    data = _stream("sessionB_tcp_only", "c2s")
    decoder = StreamDecoder(expect_cookie=False)
    assert decoder.feed(data[COOKIE_SIZE:]) == StreamDecoder().feed(data)
    assert decoder.cookie is None


# -- limits: never hang, never allocate without bound ----------------------------------------


def _header(length: int, type_id: int = 3) -> bytes:
    return HEADER.pack(length, 0, 0, 0, type_id, 0)


def test_largest_allowed_message_is_buffered_then_decoded() -> None:
    decoder = StreamDecoder(expect_cookie=False)
    message = Message(1, 2, 3, 4, 5, b"\x01" * TCP_MAX_PAYLOAD)
    encoded = message.encode()
    assert decoder.feed(encoded[:-1]) == []
    assert decoder.buffered == len(encoded) - 1
    assert decoder.feed(encoded[-1:]) == [message]


@pytest.mark.parametrize(
    ("header", "fragment"),
    [
        (_header(24 + TCP_MAX_PAYLOAD + 1), "at most 64000"),
        (_header(0xFFFFFFFF), "at most 64000"),
        (_header(23), ">= 24"),
        (_header(0), ">= 24"),
        (_header(24 + 101, type_id=-1), "description payload"),
        (_header(24 + 101, type_id=-2), "description payload"),
    ],
)
def test_oversized_or_impossible_headers_break_the_stream_at_once(
    header: bytes, fragment: str
) -> None:
    for split in (0, 10, 23):
        decoder = StreamDecoder(expect_cookie=False)
        assert decoder.feed(header[:split]) == []
        with pytest.raises(DecodeError, match=fragment):
            decoder.feed(header[split:])
        assert decoder.broken
        assert decoder.buffered == 0
        with pytest.raises(DecodeError, match="broken"):
            decoder.feed(Message(0, 0, 0, 0, 0, b"").encode())


def test_long_non_description_system_message_is_allowed() -> None:
    message = Message(0, 0, 0, -7, 0, bytes(500))
    assert StreamDecoder(expect_cookie=False).feed(message.encode()) == [message]


def test_smaller_custom_limit() -> None:
    decoder = StreamDecoder(expect_cookie=False, max_payload=60)
    small = Message(0, 0, 0, 0, 0, bytes(56))
    assert decoder.feed(small.encode()) == [small]
    with pytest.raises(DecodeError, match="at most 60"):
        decoder.feed(Message(0, 0, 0, 0, 0, bytes(57)).encode())


def test_bad_cookie_breaks_the_stream() -> None:
    decoder = StreamDecoder()
    bad = b"vrpn: ver. 06.38  0" + bytes(5)
    for byte in bad[:-1]:
        assert decoder.feed(bytes([byte])) == []
    with pytest.raises(DecodeError, match="major"):
        decoder.feed(bad[-1:])
    assert decoder.broken
    with pytest.raises(DecodeError):
        decoder.feed(Cookie().encode())


# -- fuzzing: only DecodeError, and a broken stream stays broken -----------------------------


def _feed_everything(decoder: StreamDecoder, chunks: list[bytes]) -> None:
    for chunk in chunks:
        try:
            decoder.feed(chunk)
        except DecodeError:
            assert decoder.broken
            with pytest.raises(DecodeError):
                decoder.feed(b"\0" * 24)
            return
    assert not decoder.broken
    assert decoder.buffered < 24 + TCP_MAX_PAYLOAD


@settings(max_examples=200, deadline=None)
@given(st.booleans(), st.lists(st.binary(max_size=200), max_size=10))
def test_random_bytes_into_feed(expect_cookie: bool, chunks: list[bytes]) -> None:
    _feed_everything(StreamDecoder(expect_cookie=expect_cookie), chunks)


@settings(max_examples=200, deadline=None)
@given(
    st.sampled_from(STREAMS),
    st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 255)), min_size=1, max_size=8),
    st.integers(1, 500),
)
def test_mutated_captures_into_feed(
    stream: tuple[str, str], mutations: list[tuple[int, int]], chunk: int
) -> None:
    data = bytearray(_stream(*stream)[:3000])
    for position, value in mutations:
        data[position % len(data)] = value
    chunks = [bytes(data[i : i + chunk]) for i in range(0, len(data), chunk)]
    _feed_everything(StreamDecoder(), chunks)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=600))
def test_random_datagrams_raise_only_decode_error(data: bytes) -> None:
    try:
        messages = decode_datagram(data)
    except DecodeError:
        return
    assert sum(m.wire_size for m in messages) == len(data)


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 198), st.integers(0, 1399), st.integers(0, 255))
def test_mutated_datagrams(index: int, position: int, value: int) -> None:
    _offset, datagram = load("sessionA_udp_lob").udp_s2c[index]
    mutated = bytearray(datagram)
    mutated[position % len(mutated)] = value
    try:
        messages = decode_datagram(bytes(mutated))
    except DecodeError:
        return
    assert sum(m.wire_size for m in messages) == len(mutated)


@pytest.mark.parametrize(
    ("datagram", "fragment"),
    [
        (Message(0, 0, 0, 0, 0, bytes(64)).encode()[:-1], "expected 88 bytes"),
        (Message(0, 0, 0, 0, 0, bytes(3)).encode()[:-5], "expected 32 bytes"),
        (Message(0, 0, 0, 0, 0, b"").encode() + bytes(10), "24-byte header"),
        (_header(20), ">= 24"),
    ],
)
def test_truncated_datagrams_are_rejected_whole(datagram: bytes, fragment: str) -> None:
    with pytest.raises(DecodeError, match=fragment):
        decode_datagram(datagram)


def test_empty_datagram_holds_no_messages() -> None:
    assert decode_datagram(b"") == []


# -- encoder and datagram packer -------------------------------------------------------------


def test_encoder_numbers_messages_and_pads_with_zeros() -> None:
    encoder = MessageEncoder()
    first = encoder.encode(10, 20, 1, 4, b"abc")
    second = encoder.encode(10, 21, 1, 4, b"")
    assert Message.decode(first) == Message(10, 20, 1, 4, 0, b"abc")
    assert first[27:] == bytes(5)
    assert Message.decode(second).sequence == 1
    assert encoder.next_sequence == 2


def test_encoder_sequence_wraps_and_survives_errors() -> None:
    encoder = MessageEncoder(first_sequence=2**32 - 1)
    assert Message.decode(encoder.encode(0, 0, 0, 0, b"")).sequence == 2**32 - 1
    with pytest.raises(ProtocolError, match="32-bit"):
        encoder.encode(2**31, 0, 0, 0, b"")
    assert encoder.next_sequence == 0


def test_encoder_reproduces_captured_bytes() -> None:
    data = _stream("sessionB_tcp_only", "s2c")
    messages = StreamDecoder().feed(data)
    encoder = MessageEncoder()
    out = b"".join(
        encoder.encode(m.sec, m.usec, m.sender_id, m.type_id, m.payload) for m in messages
    )
    # The real server's counter runs over the whole TCP stream too (vrpn.md §4).
    assert StreamDecoder(expect_cookie=False).feed(out) == messages


def test_packer_batches_like_the_real_server() -> None:
    """One 100 Hz tick of 6 sensors × (88 + 96 + 96) bytes → 1400 + 280 bytes (vrpn.md §8)."""
    packer = DatagramPacker()
    for _sensor in range(6):
        for size in (64, 72, 72):
            packer.add(Message(0, 0, 1, 4, 0, bytes(size)).encode())
    assert [len(d) for d in packer.drain()] == [1400, 280]
    assert packer.drain() == []


def test_packer_refuses_oversized_messages() -> None:
    packer = DatagramPacker()
    big = Message(0, 0, 0, 0, 0, bytes(1449)).encode()
    assert not packer.fits(len(big))
    with pytest.raises(ProtocolError, match="at most 1472"):
        packer.add(big)
    exact = Message(0, 0, 0, 0, 0, bytes(1448)).encode()
    packer.add(exact)
    assert [len(d) for d in packer.drain()] == [1472]
