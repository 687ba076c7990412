"""Golden tests: our VRPN codec against byte-exact captures of a real vrpn_server session.

``messages.jsonl`` is an independent decoding of the same bytes; we must reproduce it message
for message, and re-encoding every decoded message must give the captured bytes back except
for the payload padding, whose content is undefined (vrpn.md §4).
"""

from __future__ import annotations

from typing import Any

import pytest

from swarmctl.mocap.codec import (
    COOKIE_SIZE,
    HEADER_SIZE,
    AccelerationPayload,
    AccelerationReport,
    Cookie,
    CookieReceived,
    LobRequest,
    Message,
    NameKind,
    NamePayload,
    PeerDescribed,
    Ping,
    Pong,
    PosQuatPayload,
    StreamDecoder,
    SystemType,
    TrackerReport,
    UdpDescribed,
    UdpHostPayload,
    VelocityPayload,
    VelocityReport,
    VrpnEndpoint,
    check_empty,
    decode_datagram,
)
from tests.mocap.vrpn_vectors import SESSIONS, Session, load

SYS_KIND = {
    SystemType.SENDER_DESCRIPTION: "sender_description",
    SystemType.TYPE_DESCRIPTION: "type_description",
    SystemType.UDP_DESCRIPTION: "udp_description",
}


def _bits(values: Any) -> list[str]:
    """Exact float identity, including the sign of zero (the capture has -0.0)."""
    return [float(v).hex() for v in values]


def _masked(data: bytes, payload_length: int) -> bytes:
    """The message bytes with the undefined padding replaced by zeros."""
    end = HEADER_SIZE + payload_length
    return data[:end] + bytes(len(data) - end)


class _Names:
    """The sending side's own sender/type tables, built from its descriptions (vrpn.md §7)."""

    def __init__(self) -> None:
        self.senders: dict[int, str] = {}
        self.types: dict[int, str] = {}


def _check_message(message: Message, record: dict[str, Any], names: _Names) -> None:
    """Compare one decoded message with its messages.jsonl record."""
    assert message.length == record["len_field"]
    assert len(message.payload) == record["payload_len"]
    header = (message.sec, message.usec, message.sender_id, message.type_id, message.sequence)
    assert header == (
        record["sec"],
        record["usec"],
        record["sender"],
        record["type"],
        record["seq"],
    )
    if message.type_id < 0:
        assert SYS_KIND[SystemType(message.type_id)] == record["sys"]
        if message.type_id == SystemType.UDP_DESCRIPTION:
            udp = UdpHostPayload.decode(message.payload)
            assert (udp.host, message.sender_id) == (record["host"], record["port"])
            assert udp.encode() == message.payload
            return
        description = NamePayload.decode(message.payload)
        assert description.name == record["name"]
        assert description.encode() == message.payload
        table = names.senders if message.type_id == SystemType.SENDER_DESCRIPTION else names.types
        table[message.sender_id] = description.name
        return
    assert names.senders[message.sender_id] == record["sender_name"]
    type_name = names.types[message.type_id]
    assert type_name == record["type_name"]
    if type_name == "vrpn_Tracker Pos_Quat":
        pose = PosQuatPayload.decode(message.payload)
        assert pose.sensor == record["sensor"]
        assert _bits(pose.pos) == _bits(record["pos"])
        assert _bits(pose.quat) == _bits(record["quat_xyzw"])
        assert pose.encode() == message.payload  # also proves filler == sensor
        assert record["pad"] == record["sensor"]
    elif type_name in ("vrpn_Tracker Velocity", "vrpn_Tracker Acceleration"):
        cls = VelocityPayload if type_name.endswith("Velocity") else AccelerationPayload
        moving = cls.decode(message.payload)
        vector = moving.velocity if isinstance(moving, VelocityPayload) else moving.acceleration
        assert moving.sensor == record["sensor"]
        assert _bits(vector) == _bits(record["vec"])
        assert _bits(moving.quat) == _bits(record["quat_xyzw"])
        assert _bits([moving.dt]) == _bits([record["dt"]])
        assert moving.encode() == message.payload
    else:
        assert type_name in ("vrpn_Base ping_message", "vrpn_Base pong_message")
        check_empty(message.payload, type_name)


def _check_stream(data: bytes, records: list[dict[str, Any]]) -> int:
    """Decode a whole TCP capture and compare it record by record; return the message count."""
    decoder = StreamDecoder()
    messages = decoder.feed(data)
    assert decoder.cookie == Cookie()
    assert decoder.buffered == 0
    assert len(messages) == len(records)
    names = _Names()
    offset = COOKIE_SIZE
    for message, record in zip(messages, records, strict=True):
        assert record["offset"] == offset
        captured = data[offset : offset + message.wire_size]
        assert _masked(message.encode(), len(message.payload)) == _masked(
            captured, len(message.payload)
        )
        assert Message.decode(captured) == message
        _check_message(message, record, names)
        offset += message.wire_size
    assert offset == len(data)
    return len(messages)


@pytest.mark.parametrize("name", SESSIONS)
@pytest.mark.parametrize("direction", ["s2c", "c2s"])
def test_tcp_capture_reproduces_messages_jsonl(name: str, direction: str) -> None:
    session = load(name)
    data = session.tcp_s2c if direction == "s2c" else session.tcp_c2s
    count = _check_stream(data, session.records_for("tcp", direction))
    assert count > 30


@pytest.mark.parametrize("name", SESSIONS)
@pytest.mark.parametrize("direction", ["s2c", "c2s"])
def test_cookies_match_capture(name: str, direction: str) -> None:
    session = load(name)
    data = session.tcp_s2c if direction == "s2c" else session.tcp_c2s
    raw = bytes.fromhex(session.cookie_record(direction)["raw_hex"])
    assert data[:COOKIE_SIZE] == raw
    assert Cookie.decode(raw) == Cookie(7, 38, 0)
    assert Cookie().encode() == raw


def test_udp_datagrams_of_session_a_reproduce_messages_jsonl() -> None:
    session = load("sessionA_udp_lob")
    records = session.records_for("udp", "s2c")
    # UDP reports are named through the server's TCP descriptions.
    names = _Names()
    tcp_records = session.records_for("tcp", "s2c")
    for message, record in zip(StreamDecoder().feed(session.tcp_s2c), tcp_records, strict=True):
        _check_message(message, record, names)
    position = 0
    sizes = []
    for file_offset, datagram in session.udp_s2c:
        offset = file_offset
        messages = decode_datagram(datagram)
        sizes.append(len(datagram))
        for message in messages:
            record = records[position]
            assert record["offset"] == offset
            captured = datagram[offset - file_offset : offset - file_offset + message.wire_size]
            assert _masked(message.encode(), len(message.payload)) == _masked(
                captured, len(message.payload)
            )
            _check_message(message, record, names)
            offset += message.wire_size
            position += 1
        assert offset - file_offset == len(datagram)
    assert position == len(records) == 1794
    assert sizes.count(1400) > 50
    assert sizes.count(280) > 50


def test_lob_request_of_session_a() -> None:
    session = load("sessionA_udp_lob")
    lob = LobRequest.decode(session.udp_c2s)
    assert lob == LobRequest("127.0.0.1", 36007)
    assert lob.encode() == session.udp_c2s


def _client_events(session: Session, *, tcp_only: bool) -> list[Any]:
    client = VrpnEndpoint(tcp_only=tcp_only)
    events = client.receive_data(session.tcp_s2c)
    for _offset, datagram in session.udp_s2c:
        events += client.receive_datagram(datagram)
    stats = client.statistics()
    assert stats.dropped_unknown_type == stats.dropped_unknown_sender == 0
    assert stats.malformed_messages == stats.rejected_datagrams == 0
    return events


@pytest.mark.parametrize("name", SESSIONS)
def test_client_endpoint_turns_capture_into_events(name: str) -> None:
    session = load(name)
    lob_mode = name.startswith("sessionA")
    events = _client_events(session, tcp_only=not lob_mode)
    assert isinstance(events[0], CookieReceived)
    assert events[0].cookie.same_minor
    user = [r for r in session.records if r["dir"] == "s2c" and "type_name" in r]
    reports = [
        e
        for e in events
        if isinstance(e, (TrackerReport, VelocityReport, AccelerationReport, Pong))
    ]
    # Capture order interleaves TCP and UDP by time; compare per kind instead.
    for kind, type_name in (
        (TrackerReport, "vrpn_Tracker Pos_Quat"),
        (VelocityReport, "vrpn_Tracker Velocity"),
        (AccelerationReport, "vrpn_Tracker Acceleration"),
        (Pong, "vrpn_Base pong_message"),
    ):
        got = [e for e in reports if isinstance(e, kind)]
        want = [r for r in user if r["type_name"] == type_name]
        assert len(got) == len(want) > 0
        for event, record in zip(got, want, strict=True):
            assert (event.device, event.sec, event.usec) == (
                record["sender_name"],
                record["sec"],
                record["usec"],
            )
            if isinstance(event, TrackerReport):
                assert event.sensor == record["sensor"]
                assert _bits(event.pos + event.quat) == _bits(record["pos"] + record["quat_xyzw"])
    described = [e for e in events if isinstance(e, PeerDescribed)]
    assert PeerDescribed(NameKind.SENDER, 1, "Tracker0") in described
    assert PeerDescribed(NameKind.TYPE, 4, "vrpn_Tracker Pos_Quat") in described
    udp = [e for e in events if isinstance(e, UdpDescribed)]
    assert udp == ([UdpDescribed("127.0.0.1", 39269)] if lob_mode else [])


@pytest.mark.parametrize("name", SESSIONS)
def test_server_endpoint_sees_the_clients_pings(name: str) -> None:
    session = load(name)
    lob_mode = name.startswith("sessionA")
    server = VrpnEndpoint(tcp_only=not lob_mode)
    events = server.receive_data(session.tcp_c2s)
    pings = [e for e in events if isinstance(e, Ping)]
    assert [p.device for p in pings] == ["Tracker0"] * 5
    assert server.peer_udp_address == (("127.0.0.1", 47283) if lob_mode else None)
    assert server.remote_types[16] == "vrpn_Base ping_message"
    assert server.remote_senders[1] == "Tracker0"


def _messages_after_cookie(data: bytes) -> list[Message]:
    return StreamDecoder().feed(data)


@pytest.mark.parametrize("direction", ["s2c", "c2s"])
def test_our_setup_dump_matches_the_real_one(direction: str) -> None:
    """Registering the same names in the same order gives the captured descriptions back."""
    session = load("sessionB_tcp_only")
    captured = _messages_after_cookie(getattr(session, f"tcp_{direction}"))
    descriptions = [m for m in captured if m.type_id in (-1, -2)]
    endpoint = VrpnEndpoint(tcp_only=True)
    for message in descriptions:
        name = NamePayload.decode(message.payload).name
        if message.type_id == SystemType.SENDER_DESCRIPTION:
            assert endpoint.register_sender(name) == message.sender_id
        else:
            assert endpoint.register_type(name) == message.sender_id
    endpoint.receive_data(Cookie().encode())
    assert endpoint.data_to_send() == Cookie().encode()
    endpoint.send_setup(1797059513.228235)
    ours = _messages_after_cookie(Cookie().encode() + endpoint.data_to_send())
    # The real client announces Tracker0 and the tracker types individually after its
    # constructor connected (vrpn.md §5); sort both by (type, id) to compare the tables.
    key = [(m.type_id, m.sender_id, m.payload) for m in ours]
    assert sorted(key) == sorted((m.type_id, m.sender_id, m.payload) for m in descriptions)
    if direction == "s2c":  # the server dumps all senders, then all types, numbered 0..
        assert [(m.type_id, m.sender_id, m.sequence, m.payload) for m in ours] == [
            (m.type_id, m.sender_id, m.sequence, m.payload) for m in descriptions
        ]
