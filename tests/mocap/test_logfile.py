"""VRPN log-file records and their decoder: golden bytes, hypothesis round trips, split feeds
(design.md lesson 3), and a log laid out as VRPN's own writer lays it out."""

from __future__ import annotations

import struct

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, ProtocolError
from swarmctl.mocap.codec import NamePayload, PosQuatPayload
from swarmctl.mocap.codec._logfile import (
    RECORDER_ID,
    LogDecoder,
    LogEntry,
    ReceiveMark,
    Transport,
    log_preamble,
)
from swarmctl.mocap.replay import parse_recording
from tests.mocap.recordings import session_recording

I32 = st.integers(-(2**31), 2**31 - 1)

#: A log as vrpn_Log writes one (vrpn_Connection.C, saveLogSoFar): the cookie of a 07.35
#: library, then type, sender, sec, usec, length, 0 and the unpadded payload, big-endian.
VRPN_COOKIE = b"vrpn: ver. 07.35  0" + bytes(5)
SENDER_ENTRY = bytes.fromhex(
    "ffffffff"
    "00000000"
    "6b1d8d70"
    "00000005"
    "0000000d"  # type -1, id 0, 1797098864 s, 5 µs
    "00000000"
    "00000009"
    "547261636b65723000"  # unused; length word 9, "Tracker0\0"
)


def _entry(type_id: int, sender: int, sec: int, usec: int, payload: bytes) -> bytes:
    return struct.pack(">iiiiii", type_id, sender, sec, usec, len(payload), 0) + payload


def _vrpn_written_log() -> bytes:
    pos_quat = PosQuatPayload(0, (1.0, 2.0, 3.0), (0.0, 0.0, 0.0, 1.0)).encode()
    return (
        VRPN_COOKIE
        + SENDER_ENTRY
        + _entry(-2, 0, 1797098864, 5, NamePayload("vrpn_Tracker Pos_Quat").encode())
        + _entry(0, 0, 1797098864, 10_000, pos_quat)
        + _entry(0, 0, 1797098864, 20_000, pos_quat)
        + _entry(0, 0, 1797098864, 20_000, pos_quat)
        + _entry(0, 0, 1797098864, 35_000, pos_quat)
    )


def test_log_entry_golden_bytes() -> None:
    entry = LogEntry(-1, 0, 1797098864, 5, NamePayload("Tracker0").encode())
    assert entry.encode() == SENDER_ENTRY
    assert LogEntry.decode(SENDER_ENTRY) == entry
    assert entry.size == 24 + 13  # no padding in a log file, unlike on the wire


def test_receive_mark_golden_bytes() -> None:
    mark = ReceiveMark(1.5, 2, Transport.UDP)
    assert mark.encode() == bytes.fromhex("3ff80000000000000000000200000001")
    assert ReceiveMark.decode(mark.encode()) == mark
    entry = mark.entry(7, 8)
    assert (entry.type_id, entry.sender_id) == (RECORDER_ID, RECORDER_ID) == (1999, 1999)


def test_preamble_is_our_cookie_and_the_recorder_descriptions() -> None:
    data = log_preamble(10, 20)
    decoder = LogDecoder()
    entries = decoder.feed(data)
    assert data[:24] == bytes.fromhex("7672706e3a207665722e2030372e33382020300000000000")
    assert [(e.type_id, e.sender_id) for e in entries] == [(-1, 1999), (-2, 1999)]
    assert [NamePayload.decode(e.payload).name for e in entries] == [
        "swarmctl recorder",
        "swarmctl received",
    ]
    assert decoder.buffered == 0


def test_a_log_as_vrpn_writes_it_is_paced_by_header_time() -> None:
    script = parse_recording(_vrpn_written_log())
    assert script.paced_by == "header"
    assert script.devices == ("Tracker0",)
    assert [f.at_s for f in script.frames] == pytest.approx([0.0, 0.01, 0.025])
    assert [len(f.messages) for f in script.frames] == [1, 2, 1]  # one frame per header time


@given(
    type_id=I32,
    sender=I32,
    sec=I32,
    usec=I32,
    payload=st.binary(max_size=300),
)
def test_log_entry_round_trip(
    type_id: int, sender: int, sec: int, usec: int, payload: bytes
) -> None:
    if type_id in (-1, -2):
        payload = payload[:100]
    entry = LogEntry(type_id, sender, sec, usec, payload)
    assert LogEntry.decode(entry.encode()) == entry


@given(
    received_at=st.floats(allow_nan=False),
    connection=st.integers(0, 2**32 - 1),
    transport=st.sampled_from(Transport),
)
def test_receive_mark_round_trip(received_at: float, connection: int, transport: Transport) -> None:
    mark = ReceiveMark(received_at, connection, transport)
    assert ReceiveMark.decode(mark.encode()) == mark


@given(cuts=st.lists(st.integers(0, 300_000), max_size=40))
def test_any_split_of_a_recording_gives_the_same_entries(cuts: list[int]) -> None:
    data = session_recording("sessionA_udp_lob")
    whole = LogDecoder()
    expected = whole.feed(data)
    decoder = LogDecoder()
    got = []
    previous = 0
    for cut in [*sorted(c for c in cuts if c < len(data)), len(data)]:
        got += decoder.feed(data[previous:cut])
        previous = cut
    assert got == expected
    assert decoder.buffered == 0


def test_byte_by_byte_feed_of_a_vrpn_log() -> None:
    data = _vrpn_written_log()
    decoder = LogDecoder()
    got = [entry for i in range(len(data)) for entry in decoder.feed(data[i : i + 1])]
    assert got == LogDecoder().feed(data)
    assert len(got) == 6


def test_a_recording_cut_mid_entry_ends_at_its_last_whole_entry() -> None:
    data = session_recording("sessionB_tcp_only")
    whole = parse_recording(data)
    cut = parse_recording(data[: len(data) - 50])  # the last payload is cut short
    assert cut.truncated_bytes > 0
    assert cut.messages == whole.messages - 1


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b"not a vrpn file at all!!", "expected 'vrpn: ver. NN.NN'"),
        (b"vrpn: ver. 08.00  0" + bytes(5), "expected major version 04..07, got 08"),
        (VRPN_COOKIE + _entry(0, 0, 0, 0, b"")[:16] + struct.pack(">ii", -5, 0), "got -5"),
        (VRPN_COOKIE + struct.pack(">iiiiii", -1, 0, 0, 0, 101, 0), "at most 100 bytes, got 101"),
        (VRPN_COOKIE + struct.pack(">iiiiii", 0, 0, 0, 0, 1 << 21, 0), "got 2097152"),
    ],
    ids=["cookie", "major", "negative", "description", "huge"],
)
def test_bad_logs_are_refused_with_expected_and_actual(data: bytes, message: str) -> None:
    decoder = LogDecoder()
    with pytest.raises(DecodeError, match=message):
        decoder.feed(data)
    with pytest.raises(DecodeError, match="broken by an earlier error"):
        decoder.feed(b"")


def test_entries_that_cannot_be_written_raise_protocol_error() -> None:
    with pytest.raises(ProtocolError, match="32-bit"):
        LogEntry(0, 0, 2**31, 0, b"").encode()
    with pytest.raises(ProtocolError, match="at most"):
        LogEntry(0, 0, 0, 0, bytes((1 << 20) + 1)).encode()
    with pytest.raises(DecodeError, match="expected 16 bytes"):
        ReceiveMark.decode(b"\0" * 8)
    with pytest.raises(DecodeError, match="transport"):
        ReceiveMark.decode(struct.pack(">dII", 0.0, 1, 7))


def test_the_stream_logger_leaves_out_what_it_cannot_frame() -> None:
    from swarmctl.mocap.stream_log import StreamLogger

    logger = StreamLogger()
    assert logger.tcp(b"vrpn: ver. 07.38  0" + bytes(5), 1.0) == b""  # before any connection
    logger.connection_opened()
    assert logger.tcp(b"vrpn: ver. 07.38  0" + bytes(5), 1.0) == b""  # a cookie, no message
    assert logger.datagram(b"\x00" * 30, 1.0) == b""  # not whole messages
    assert logger.tcp(struct.pack(">IiiiiI", 3, 0, 0, 0, 0, 0), 1.0) == b""  # length < 24
    assert logger.tcp(bytes(24), 1.0) == b""  # the stream stays broken until a reconnect
    assert (logger.skipped_reads, logger.reads) == (2, 0)
    logger.connection_opened()
    records = logger.tcp(
        b"vrpn: ver. 07.38  0" + bytes(5) + bytes.fromhex("00" * 3 + "18" + "00" * 20), 2.0
    )
    entries = LogDecoder().feed(log_preamble(0, 0) + records)
    mark = ReceiveMark.decode(entries[2].payload)
    assert (mark.connection, mark.transport, mark.received_at) == (2, Transport.TCP, 2.0)
    assert entries[3] == LogEntry(0, 0, 0, 0, b"")
