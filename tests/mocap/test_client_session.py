"""ClientSession, sans-IO: a codec endpoint in the server role talks to it through bytes.

Body naming and filtering, the axis map, UDP reports believed only from the server's address,
ping after the first report and the round trip (vrpn.md §7–§10)."""

from __future__ import annotations

import math

import pytest

from swarmctl.errors import DecodeError
from swarmctl.mocap.bodies import BodyStore
from swarmctl.mocap.codec import (
    PING_TYPE,
    POS_QUAT_TYPE,
    Ping,
    VrpnEndpoint,
)
from swarmctl.mocap.frames import IDENTITY_QUAT, AxisMap
from swarmctl.mocap.session import BodyNaming, ClientSession

EPOCH = 1_797_000_000.0
SERVER = "10.0.0.5"
S45 = math.sqrt(0.5)


def _connect(
    naming: BodyNaming | None = None,
    *,
    axes: AxisMap | None = None,
    udp: tuple[str, int] | None = None,
) -> tuple[ClientSession, VrpnEndpoint, BodyStore]:
    store = BodyStore(stale_after_s=0.1)
    session = ClientSession(
        store=store,
        naming=naming or BodyNaming(),
        axes=axes or AxisMap.identity(),
        epoch_offset=EPOCH,
        udp_address=udp,
        server_host=SERVER,
    )
    server = VrpnEndpoint(tcp_only=udp is None)
    for name in ("cf1", "cf2", "Tracker0"):
        server.register_sender(name)
    server.register_type(POS_QUAT_TYPE)
    assert session.receive_tcp(server.data_to_send(), 0.0) == {}
    assert session.connected
    server.receive_data(session.data_to_send())  # our cookie and setup
    server.send_setup(EPOCH)
    return session, server, store


def _report(
    server: VrpnEndpoint, device: str, sensor: int, pos: tuple[float, float, float]
) -> None:
    server.send_tracker_report(device, sensor, pos, IDENTITY_QUAT, EPOCH + 1.0)


def test_trackers_mode_names_bodies_after_trackers_from_sensor_zero() -> None:
    session, server, store = _connect()
    _report(server, "cf1", 0, (1.0, 2.0, 3.0))
    _report(server, "cf2", 0, (4.0, 5.0, 6.0))
    _report(server, "cf2", 1, (9.0, 9.0, 9.0))  # not a Motive rigid body: ignored
    updated = session.receive_tcp(server.data_to_send(), 1.5)
    assert set(updated) == {"cf1", "cf2"}
    assert updated["cf2"].position == (4.0, 5.0, 6.0)
    assert updated["cf1"].timestamp == pytest.approx(EPOCH + 1.0)
    assert updated["cf1"].received_at == 1.5
    assert store.peek("cf2") is updated["cf2"]
    assert (session.counters.reports, session.counters.ignored_reports) == (2, 1)


def test_sensors_mode_reads_one_tracker() -> None:
    session, server, _ = _connect(BodyNaming.build("sensors", "Tracker0", None))
    _report(server, "Tracker0", 2, (1.0, 0.0, 0.0))
    _report(server, "cf1", 0, (2.0, 0.0, 0.0))
    assert set(session.receive_tcp(server.data_to_send(), 1.0)) == {"Tracker0:2"}


def test_sensors_mode_without_a_tracker_reads_them_all() -> None:
    session, server, _ = _connect(BodyNaming.build("sensors", None, None))
    _report(server, "Tracker0", 1, (1.0, 0.0, 0.0))
    _report(server, "cf1", 0, (2.0, 0.0, 0.0))
    assert set(session.receive_tcp(server.data_to_send(), 1.0)) == {"Tracker0:1", "cf1:0"}


def test_bodies_we_did_not_ask_for_are_ignored() -> None:
    session, server, store = _connect(BodyNaming.build("trackers", None, ["cf2"]))
    _report(server, "cf1", 0, (1.0, 0.0, 0.0))
    _report(server, "cf2", 0, (2.0, 0.0, 0.0))
    assert set(session.receive_tcp(server.data_to_send(), 1.0)) == {"cf2"}
    assert store.peek("cf1") is None
    assert session.counters.ignored_reports == 1


def test_reports_are_mapped_into_the_world_frame() -> None:
    session, server, _ = _connect(axes=AxisMap.from_axes(("x", "-z", "y")))
    # Motive y-up: world (1, 2, 3), yawed +90° about the up axis (mocap +y).
    server.send_tracker_report("cf1", 0, (1.0, 3.0, -2.0), (0.0, S45, 0.0, S45), EPOCH)
    pose = session.receive_tcp(server.data_to_send(), 1.0)["cf1"]
    assert pose.position == (1.0, 2.0, 3.0)
    assert math.degrees(pose.yaw_rad) == pytest.approx(90.0)


def test_newest_pose_of_a_read_wins_and_the_older_is_skipped() -> None:
    session, server, store = _connect()
    for x in (1.0, 2.0, 3.0):
        _report(server, "cf1", 0, (x, 0.0, 0.0))
    updated = session.receive_tcp(server.data_to_send(), 1.0)
    assert updated["cf1"].position == (3.0, 0.0, 0.0)
    assert updated["cf1"].sequence == 3
    assert store.statistics("cf1", 1.0).skipped == 2


def test_lob_mode_describes_our_udp_port_and_believes_only_the_server() -> None:
    session, server, store = _connect(udp=("10.0.0.9", 40000))
    assert server.peer_udp_address == ("10.0.0.9", 40000)
    session.receive_tcp(server.data_to_send(), 0.5)  # the server's descriptions
    _report(server, "cf1", 0, (1.0, 0.0, 0.0))
    (datagram,) = server.datagrams_to_send()  # reports go by UDP now (vrpn.md §8)
    assert server.data_to_send() == b""
    assert session.receive_datagram(datagram, "10.0.0.66", 1.0) == {}
    assert session.counters.foreign_datagrams == 1
    assert store.peek("cf1") is None
    assert set(session.receive_datagram(datagram, SERVER, 1.0)) == {"cf1"}


def test_junk_datagrams_from_the_server_are_counted_not_fatal() -> None:
    session, _, _ = _connect(udp=("10.0.0.9", 40000))
    assert session.receive_datagram(b"\x00" * 13, SERVER, 1.0) == {}
    assert session.counters.malformed == 1


def test_ping_after_the_first_report_then_rtt_from_the_pong() -> None:
    session, server, _ = _connect()
    assert session.next_deadline() is None
    session.poll(0.5)
    assert session.counters.pings_sent == 0  # no device known yet to ping as
    _report(server, "cf1", 0, (1.0, 0.0, 0.0))
    session.receive_tcp(server.data_to_send(), 1.0)
    events = server.receive_data(session.data_to_send())
    pings = [e for e in events if isinstance(e, Ping)]
    assert [p.device for p in pings] == ["cf1"]
    assert server.remote_types[max(server.remote_types)] == PING_TYPE
    server.send_pong("cf1", EPOCH + 1.0)
    session.receive_tcp(server.data_to_send(), 1.004)
    assert session.rtt_s == pytest.approx(0.004)
    assert session.counters.pongs == 1
    assert session.next_deadline() == pytest.approx(2.0)
    session.poll(1.5)
    session.poll(2.0)
    assert session.counters.pings_sent == 2


def test_a_corrupt_stream_raises_decode_error() -> None:
    session, _, _ = _connect()
    with pytest.raises(DecodeError):
        session.receive_tcp(b"\x00\x00\x00\x05" + b"\x00" * 20, 1.0)


def test_the_session_only_counts_position_reports() -> None:
    session, server, _ = _connect()
    server.send_velocity("cf1", 0, (1.0, 0.0, 0.0), IDENTITY_QUAT, 0.01, EPOCH)
    server.send_message("cf1", POS_QUAT_TYPE, b"\x00" * 10, EPOCH, reliable=True)  # wrong size
    assert session.receive_tcp(server.data_to_send(), 1.0) == {}
    assert session.counters.reports == 0
    assert session.counters.malformed == 1
