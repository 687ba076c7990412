"""VrpnEndpoint: two endpoints talking to each other in both modes, name resolution rules,
malformed input, state errors and fuzzing (vrpn.md §2, §5–§8, §11)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, ProtocolError
from swarmctl.mocap.codec import (
    CONNECTION_EVENT_TYPES,
    CONTROL_SENDER,
    AccelerationReport,
    Cookie,
    CookieReceived,
    EndpointState,
    LogNamesPayload,
    LogRequested,
    MalformedMessage,
    Message,
    MessageEncoder,
    NameKind,
    NamePayload,
    PeerDescribed,
    Ping,
    Pong,
    StreamDecoder,
    TextReceived,
    TextSeverity,
    TrackerReport,
    UdpDescribed,
    UdpHostPayload,
    UserMessage,
    VelocityReport,
    VrpnEndpoint,
)
from tests.mocap.vrpn_vectors import load

NOW = 1797059513.25
IDENTITY = (0.0, 0.0, 0.0, 1.0)


def _pair(*, tcp_only: bool = True) -> tuple[VrpnEndpoint, VrpnEndpoint]:
    """A client and a server that have exchanged cookies."""
    client = VrpnEndpoint(tcp_only=tcp_only)
    server = VrpnEndpoint(tcp_only=tcp_only)
    assert client.receive_data(server.data_to_send()) == [CookieReceived(Cookie())]
    assert server.receive_data(client.data_to_send()) == [CookieReceived(Cookie())]
    return client, server


def _pump(source: VrpnEndpoint, sink: VrpnEndpoint) -> list[object]:
    events: list[object] = list(sink.receive_data(source.data_to_send()))
    for datagram in source.datagrams_to_send():
        events += sink.receive_datagram(datagram)
    return events


def _raw_connected(tcp_only: bool = True) -> VrpnEndpoint:
    endpoint = VrpnEndpoint(tcp_only=tcp_only)
    endpoint.receive_data(Cookie().encode())
    return endpoint


def _describe(encoder: MessageEncoder, kind: int, remote_id: int, name: str) -> bytes:
    return encoder.encode(0, 0, remote_id, kind, NamePayload(name).encode())


def test_tcp_only_session_end_to_end() -> None:
    client, server = _pair()
    server.register_sender("Tracker0")
    server.send_setup(NOW)
    client.send_setup(NOW)
    client.send_ping("Tracker0", NOW)
    server_events = _pump(client, server)
    assert Ping("Tracker0", 1797059513, 250000) in server_events
    assert PeerDescribed(NameKind.SENDER, 1, "Tracker0") in server_events
    server.send_pong("Tracker0", NOW + 0.001)
    server.send_tracker_report("Tracker0", 2, (1.0, -2.0, 0.25), (0.0, 0.0, 0.6, 0.8), NOW)
    server.send_velocity("Tracker0", 2, (0.1, 0.2, 0.3), IDENTITY, 0.5, NOW)
    server.send_acceleration("Tracker0", 2, (0.0, 0.0, -9.81), IDENTITY, 1.0, NOW)
    server.send_text("Tracker0", "hello", NOW, severity=TextSeverity.WARNING, level=2)
    server.send_message("Tracker0", "vrpn_Tracker Workspace", bytes(48), NOW)
    assert server.datagrams_to_send() == []  # tcp:// sends everything by TCP
    events = _pump(server, client)
    user = [e for e in events if not isinstance(e, PeerDescribed)]
    assert user == [
        Pong("Tracker0", 1797059513, 251000),
        TrackerReport("Tracker0", 2, (1.0, -2.0, 0.25), (0.0, 0.0, 0.6, 0.8), 1797059513, 250000),
        VelocityReport("Tracker0", 2, (0.1, 0.2, 0.3), IDENTITY, 0.5, 1797059513, 250000),
        AccelerationReport("Tracker0", 2, (0.0, 0.0, -9.81), IDENTITY, 1.0, 1797059513, 250000),
        TextReceived("Tracker0", TextSeverity.WARNING, 2, "hello", 1797059513, 250000),
        UserMessage("Tracker0", "vrpn_Tracker Workspace", bytes(48), 1797059513, 250000),
    ]
    assert user[0].timestamp == pytest.approx(NOW + 0.001)
    assert user[1].timestamp == pytest.approx(NOW)
    assert client.remote_senders == {0: CONTROL_SENDER, 1: "Tracker0"}
    stats = server.statistics()
    assert stats.udp_messages_sent == 0
    assert stats.tcp_messages_sent > 6


def test_lob_mode_reports_switch_to_udp_after_the_udp_description() -> None:
    client, server = _pair(tcp_only=False)
    server.send_setup(NOW, udp_address=("127.0.0.1", 39269))
    server.send_tracker_report("Tracker0", 0, (0.0, 0.0, 0.0), IDENTITY, NOW)
    # The client has not described a UDP port yet: the report goes by TCP (vrpn.md §8).
    assert server.datagrams_to_send() == []
    events = _pump(server, client)
    assert UdpDescribed("127.0.0.1", 39269) in events
    assert client.peer_udp_address == ("127.0.0.1", 39269)
    assert next(e for e in events if isinstance(e, TrackerReport)).sensor == 0
    client.send_setup(NOW, udp_address=("127.0.0.1", 47283))
    assert UdpDescribed("127.0.0.1", 47283) in _pump(client, server)
    for sensor in range(6):
        server.send_tracker_report("Tracker0", sensor, (0.0, 0.0, 0.0), IDENTITY, NOW)
        server.send_velocity("Tracker0", sensor, (0.0, 0.0, 0.0), IDENTITY, 0.9, NOW)
        server.send_acceleration("Tracker0", sensor, (0.0, 0.0, 0.0), IDENTITY, 1.0, NOW)
    tcp = server.data_to_send()
    datagrams = server.datagrams_to_send()
    assert [len(d) for d in datagrams] == [1400, 280]
    # The UDP counter starts at 0 of its own (vrpn.md §4); descriptions went by TCP first.
    first = [m for d in datagrams for m in StreamDecoder(expect_cookie=False).feed(d)]
    assert [m.sequence for m in first] == list(range(18))
    events = client.receive_data(tcp)
    for datagram in datagrams:
        events += client.receive_datagram(datagram)
    assert [e.sensor for e in events if isinstance(e, TrackerReport)] == list(range(6))
    assert server.statistics().udp_messages_sent == 18


def test_big_unreliable_messages_fall_back_to_tcp() -> None:
    client, server = _pair(tcp_only=False)
    client.send_setup(NOW, udp_address=("127.0.0.1", 5000))
    _pump(client, server)
    server.send_message("Big", "custom", bytes(2000), NOW, reliable=False)
    assert server.datagrams_to_send() == []
    events = _pump(server, client)
    assert UserMessage("Big", "custom", bytes(2000), 1797059513, 250000) in events


def test_tcp_only_endpoint_ignores_udp_descriptions() -> None:
    endpoint = _raw_connected()
    encoder = MessageEncoder()
    events = endpoint.receive_data(
        encoder.encode(0, 0, 4000, -3, UdpHostPayload("10.0.0.1").encode())
    )
    assert events == []
    assert endpoint.peer_udp_address is None
    assert endpoint.statistics().ignored_system_messages == 1


def test_setup_dump_order_and_ids_like_the_real_library() -> None:
    client, server = _pair()
    server.register_sender("Tracker0")
    server.register_sender("Tracker1")
    assert server.register_type("vrpn_Tracker Pos_Quat") == 4
    assert server.register_sender("Tracker0") == 1
    server.send_setup(NOW)
    described = [e for e in _pump(server, client) if isinstance(e, PeerDescribed)]
    assert described == [
        PeerDescribed(NameKind.SENDER, 0, CONTROL_SENDER),
        PeerDescribed(NameKind.SENDER, 1, "Tracker0"),
        PeerDescribed(NameKind.SENDER, 2, "Tracker1"),
        *[PeerDescribed(NameKind.TYPE, i, n) for i, n in enumerate(CONNECTION_EVENT_TYPES)],
        PeerDescribed(NameKind.TYPE, 4, "vrpn_Tracker Pos_Quat"),
    ]
    # A name first used later is described once, just before its first message.
    server.send_tracker_report("Tracker2", 0, (0.0, 0.0, 0.0), IDENTITY, NOW)
    server.send_tracker_report("Tracker2", 1, (0.0, 0.0, 0.0), IDENTITY, NOW)
    events = _pump(server, client)
    assert events[0] == PeerDescribed(NameKind.SENDER, 3, "Tracker2")
    assert [type(e) for e in events[1:]] == [TrackerReport, TrackerReport]
    assert server.local_senders == (CONTROL_SENDER, "Tracker0", "Tracker1", "Tracker2")
    assert server.local_types[:4] == CONNECTION_EVENT_TYPES


def test_first_send_performs_the_setup_itself() -> None:
    client, server = _pair()
    client.send_ping("Tracker0", NOW)
    messages = StreamDecoder(expect_cookie=False).feed(client.data_to_send())
    assert [(m.type_id, m.sender_id) for m in messages[:6]] == [
        (-1, 0),
        (-2, 0),
        (-2, 1),
        (-2, 2),
        (-2, 3),
        (-1, 1),
    ]
    assert [m.sequence for m in messages] == list(range(len(messages)))
    assert Ping("Tracker0", 1797059513, 250000) in server.receive_data(
        Message(0, 0, 0, 0, 0, b"").encode()  # an undescribed message first: dropped, not an error
        + b"".join(m.encode() for m in messages)
    )
    with pytest.raises(ProtocolError, match="once"):
        client.send_setup(NOW)


@pytest.mark.parametrize("tcp_only", [True, False])
def test_a_batch_of_tracker_reports_is_the_same_bytes_as_one_call_each(tcp_only: bool) -> None:
    reports = [
        ("Tracker0", 0, (1.0, -2.0, 0.25), (0.0, 0.0, 0.6, 0.8)),
        ("Tracker1", 3, (0.5, 0.5, 1.5), IDENTITY),
        ("Tracker0", 1, (-0.1, 0.0, 0.0), (0.5, 0.5, 0.5, 0.5)),
    ]
    servers = []
    for _ in range(2):
        client, server = _pair(tcp_only=tcp_only)
        if not tcp_only:  # lob mode with a known peer port: reports travel by UDP
            client.send_setup(NOW, udp_address=("127.0.0.1", 47283))
            _pump(client, server)
            assert server.peer_udp_address == ("127.0.0.1", 47283)
        servers.append(server)
    one_by_one, batched = servers
    for stamp in (NOW, NOW + 0.01):  # the first call also sends the setup dump
        for device, sensor, pos, quat in reports:
            one_by_one.send_tracker_report(device, sensor, pos, quat, stamp)
        batched.send_tracker_reports(reports, stamp)
    assert batched.data_to_send() == one_by_one.data_to_send()
    datagrams = batched.datagrams_to_send()
    assert datagrams == one_by_one.datagrams_to_send()
    assert bool(datagrams) is not tcp_only
    assert batched.statistics() == one_by_one.statistics()


def test_a_batch_of_tracker_reports_refuses_what_one_report_refuses() -> None:
    with pytest.raises(ProtocolError):
        VrpnEndpoint().send_tracker_reports([("Tracker0", 0, (0.0,) * 3, IDENTITY)], NOW)
    _client, server = _pair()
    with pytest.raises(ProtocolError, match="Pos_Quat"):
        server.send_tracker_reports([("Tracker0", 2**31, (0.0,) * 3, IDENTITY)], NOW)


def test_reports_without_descriptions_are_dropped_and_counted() -> None:
    endpoint = _raw_connected()
    encoder = MessageEncoder()
    report = encoder.encode(0, 0, 1, 4, bytes(64))
    assert endpoint.receive_data(report) == []
    endpoint.receive_data(_describe(encoder, -2, 4, "vrpn_Tracker Pos_Quat"))
    assert endpoint.receive_data(report) == []  # type known, sender not yet
    endpoint.receive_data(_describe(encoder, -1, 1, "Tracker7"))
    (event,) = endpoint.receive_data(report)
    assert isinstance(event, TrackerReport)
    assert event.device == "Tracker7"
    stats = endpoint.statistics()
    assert (stats.dropped_unknown_type, stats.dropped_unknown_sender) == (1, 1)
    assert stats.messages_received == 5


def test_wrong_payload_sizes_are_skipped_not_fatal() -> None:
    endpoint = _raw_connected()
    encoder = MessageEncoder()
    setup = _describe(encoder, -1, 0, "Tracker0")
    for remote_id, name in enumerate(
        ["vrpn_Tracker Pos_Quat", "vrpn_Tracker Velocity", "vrpn_Base ping_message"]
    ):
        setup += _describe(encoder, -2, remote_id, name)
    endpoint.receive_data(setup)
    events = endpoint.receive_data(
        encoder.encode(0, 0, 0, 0, bytes(56))
        + encoder.encode(0, 0, 0, 1, bytes(64))
        + encoder.encode(0, 0, 0, 2, b"x")
        + encoder.encode(5, 6, 0, 0, bytes(64))
    )
    assert [type(e) for e in events] == [MalformedMessage] * 3 + [TrackerReport]
    assert events[0] == MalformedMessage(
        "Tracker0", "vrpn_Tracker Pos_Quat", "Pos_Quat payload: expected 64 bytes, got 56"
    )
    assert endpoint.state is EndpointState.CONNECTED
    assert endpoint.statistics().malformed_messages == 3


def test_other_system_messages() -> None:
    endpoint = _raw_connected()
    encoder = MessageEncoder()
    events = endpoint.receive_data(
        encoder.encode(0, 0, 3, -4, LogNamesPayload("in.log", "out.log").encode())
        + encoder.encode(0, 0, 0, -5, b"")
        + encoder.encode(0, 0, 0, -77, b"whatever")
    )
    assert events == [LogRequested(3, "in.log", "out.log")]
    assert endpoint.statistics().ignored_system_messages == 2


def test_redescribed_type_ids_take_the_new_name() -> None:
    endpoint = _raw_connected()
    encoder = MessageEncoder()
    endpoint.receive_data(_describe(encoder, -1, 0, "T") + _describe(encoder, -2, 0, "custom"))
    endpoint.receive_data(_describe(encoder, -2, 0, "vrpn_Base pong_message"))
    assert endpoint.receive_data(encoder.encode(1, 2, 0, 0, b"")) == [Pong("T", 1, 2)]


@pytest.mark.parametrize(
    "message",
    [
        Message(0, 0, 0, -1, 0, b"\0\0\0\x0aTracker0\0"),  # wrong length word
        Message(0, 0, -1, -1, 0, NamePayload("x").encode()),  # negative id
        Message(0, 0, 2000, -2, 0, NamePayload("x").encode()),  # beyond 2000 names
        Message(0, 0, 0, -3, 0, b"127.0.0.1\0"),  # port 0
        Message(0, 0, 0, -5, 0, b"x"),
    ],
)
def test_corrupt_system_messages_break_the_tcp_connection(message: Message) -> None:
    client, server = _pair(tcp_only=False)
    client.send_setup(NOW)
    with pytest.raises(DecodeError):
        server.receive_data(message.encode())
    assert server.state is EndpointState.BROKEN
    assert server.data_to_send() == b""  # unsent output is discarded (vrpn.md §11)
    with pytest.raises(DecodeError, match="broken"):
        server.receive_data(b"")
    assert server.receive_datagram(Message(0, 0, 0, 0, 0, b"").encode()) == []
    with pytest.raises(ProtocolError, match="connected"):
        server.send_pong("Tracker0", NOW)


def test_corrupt_datagrams_never_break_the_connection() -> None:
    endpoint = _raw_connected(tcp_only=False)
    (rejected,) = endpoint.receive_datagram(b"\0\0\0\x10junk")
    assert isinstance(rejected, MalformedMessage)
    assert rejected.device is None
    (bad_system,) = endpoint.receive_datagram(Message(0, 0, 0, -1, 0, b"\0\0\0\0").encode())
    assert isinstance(bad_system, MalformedMessage)
    assert endpoint.state is EndpointState.CONNECTED
    stats = endpoint.statistics()
    assert (stats.rejected_datagrams, stats.malformed_messages) == (1, 1)


def test_peer_cookie_checks() -> None:
    endpoint = VrpnEndpoint()
    assert endpoint.state is EndpointState.AWAITING_COOKIE
    (event,) = endpoint.receive_data(b"vrpn: ver. 07.30  0" + bytes(5))
    assert isinstance(event, CookieReceived)
    assert not event.cookie.same_minor
    assert endpoint.peer_cookie == Cookie(minor=30)
    rejected = VrpnEndpoint()
    with pytest.raises(DecodeError, match="major"):
        rejected.receive_data(b"vrpn: ver. 06.38  0" + bytes(5))
    assert rejected.state is EndpointState.BROKEN


def test_sending_is_refused_before_the_peer_cookie() -> None:
    endpoint = VrpnEndpoint(tcp_only=True)
    assert endpoint.data_to_send() == Cookie().encode()
    with pytest.raises(ProtocolError, match="awaiting cookie"):
        endpoint.send_ping("Tracker0", NOW)
    with pytest.raises(ProtocolError, match="awaiting cookie"):
        endpoint.send_setup(NOW)
    endpoint.receive_data(Cookie().encode())
    with pytest.raises(ProtocolError, match="TCP-only"):
        endpoint.send_setup(NOW, udp_address=("127.0.0.1", 5000))
    lob = _raw_connected(tcp_only=False)
    with pytest.raises(ProtocolError, match="port"):
        lob.send_setup(NOW, udp_address=("127.0.0.1", 0))


def test_bad_local_names_are_refused() -> None:
    endpoint = VrpnEndpoint()
    with pytest.raises(ProtocolError, match="95 bytes"):
        endpoint.register_sender("x" * 96)
    with pytest.raises(ProtocolError, match="NUL"):
        endpoint.register_type("a\0b")
    for i in range(2000 - len(CONNECTION_EVENT_TYPES)):
        endpoint.register_type(f"t{i}")
    with pytest.raises(ProtocolError, match="at most 2000"):
        endpoint.register_type("one too many")


def test_a_new_endpoint_per_connection_starts_with_empty_tables() -> None:
    session = load("sessionB_tcp_only")
    first = VrpnEndpoint()
    first.receive_data(session.tcp_s2c[:2000])
    assert first.remote_types
    second = VrpnEndpoint()
    assert dict(second.remote_types) == {}
    assert dict(second.remote_senders) == {}


@settings(max_examples=150, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 255)), min_size=1, max_size=6),
    st.integers(1, 700),
)
def test_mutated_stream_into_endpoint_raises_only_decode_error(
    mutations: list[tuple[int, int]], chunk: int
) -> None:
    data = bytearray(load("sessionB_tcp_only").tcp_s2c[:4000])
    for position, value in mutations:
        data[position % len(data)] = value
    endpoint = VrpnEndpoint()
    try:
        for i in range(0, len(data), chunk):
            endpoint.receive_data(bytes(data[i : i + chunk]))
    except DecodeError:
        assert endpoint.state is EndpointState.BROKEN


@settings(max_examples=150, deadline=None)
@given(st.binary(max_size=400))
def test_random_datagrams_into_endpoint_never_raise(data: bytes) -> None:
    endpoint = _raw_connected(tcp_only=False)
    endpoint.receive_datagram(data)
    assert endpoint.state is EndpointState.CONNECTED
