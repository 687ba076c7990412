"""Recording the VRPN stream and replaying it: the captured real sessions and our own
recordings, through our client, our replay server and libmotioncapture."""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import math
import time
from typing import TYPE_CHECKING, Any

import pytest

from swarmctl.config.schema import MocapConfig
from swarmctl.errors import MocapError
from swarmctl.mocap.client import open_vrpn
from swarmctl.mocap.codec import PosQuatPayload
from swarmctl.mocap.frames import yaw_quaternion
from swarmctl.mocap.recording_file import RecordingWriter, read_recording
from swarmctl.mocap.replay import parse_recording
from swarmctl.runtime import run_lockstep
from swarmctl.sim.vrpn_replay import open_replay_vrpn_server
from swarmctl.sim.vrpn_server import open_sim_vrpn_server
from tests.mocap.recordings import session_recording
from tests.mocap.vrpn_vectors import SESSIONS, load

if TYPE_CHECKING:
    from collections.abc import Iterable
    from pathlib import Path

    from swarmctl.mocap.replay import ReplayScript

POSES = {
    "cf1": ((-0.5, -0.5, 0.0), yaw_quaternion(math.radians(0.0))),
    "hand": ((0.0, -1.5, 1.0), yaw_quaternion(math.radians(-45.0))),
}


def _static(_now: float) -> Iterable[tuple[str, Any, Any]]:
    return [(name, pos, quat) for name, (pos, quat) in POSES.items()]


async def _record_static_bodies(
    path: Path, frames: int, *, frame_bound_s: float | None = 10.0
) -> RecordingWriter:
    """Record ``frames`` frames of :data:`POSES` from a simulated server through our client.

    ``frame_bound_s`` bounds the wait for each frame (None: no bound, for virtual time).
    """
    async with open_sim_vrpn_server(_static, rate_hz=100.0) as server:
        config = MocapConfig(f"tcp://{server.address}", server.host, server.port, tcp_only=True)
        writer = RecordingWriter(path)
        async with open_vrpn(config, tap=writer) as client:
            stream = client.frames()
            for _ in range(frames):
                async with asyncio.timeout(frame_bound_s):
                    await anext(stream)
        writer.close()
    return writer


def _captured_user_messages(name: str) -> list[tuple[str, str, dict[str, Any]]]:
    """(sender, type, record) of every server message messages.jsonl lists, pongs left out."""
    return [
        (r["sender_name"], r["type_name"], r)
        for r in load(name).records
        if r["dir"] == "s2c"
        and r.get("type_name") not in (None, "vrpn_Base pong_message")
        and r.get("sys") is None
    ]


@pytest.mark.parametrize("name", SESSIONS)
def test_a_recorded_session_holds_every_server_message_in_order(name: str) -> None:
    script = parse_recording(session_recording(name))
    replayed = [m for frame in script.frames for m in frame.messages]
    captured = _captured_user_messages(name)
    assert [(m.device, m.type_name) for m in replayed] == [(s, t) for s, t, _ in captured]
    for message, (_, type_name, record) in zip(replayed, captured, strict=True):
        if type_name == "vrpn_Tracker Pos_Quat":
            report = PosQuatPayload.decode(message.payload)
            assert list(report.pos) == record["pos"]
            assert list(report.quat) == record["quat_xyzw"]
    assert script.paced_by == "receive"
    assert script.unresolved == 0
    # frames are the captured packets that carried user messages, at their capture times
    assert script.frames[0].at_s == 0.0
    assert 1.0 < script.duration_s < 2.5


async def test_a_recording_through_our_client_replays_the_bodies(tmp_path: Path) -> None:
    path = tmp_path / "bodies.vrpn"
    writer = await _record_static_bodies(path, 20)
    assert writer.error is None
    assert path.stat().st_size == writer.bytes_written
    script = read_recording(path)
    assert set(script.devices) == set(POSES)
    assert script.paced_by == "receive"
    assert len(script.frames) >= 20
    for frame in script.frames:
        for message in frame.messages:
            report = PosQuatPayload.decode(message.payload)
            assert report.pos == pytest.approx(POSES[message.device][0], abs=1e-9)
    with pytest.raises(MocapError, match="the file exists; not overwriting it"):
        RecordingWriter(path)


def test_reading_something_that_is_not_a_recording_names_the_file(tmp_path: Path) -> None:
    path = tmp_path / "x.vrpn"
    path.write_bytes(b"hello, this is no VRPN log file")
    with pytest.raises(MocapError, match=r"x\.vrpn: VRPN log cookie"):
        read_recording(path)
    with pytest.raises(MocapError, match="cannot read it"):
        read_recording(tmp_path / "missing.vrpn")


async def _replay_to_our_client(
    script: ReplayScript, server_form: str, *, speed: float = 1.0
) -> tuple[dict[str, list[Any]], float, Any]:
    """Every pose our client reads from a replay of ``script``, and the replay's length."""
    async with open_replay_vrpn_server(script, spin_s=0.0, speed=speed) as server:
        address = server_form.format(address=server.address)
        config = MocapConfig(
            address,
            server.host,
            server.port,
            tcp_only=address.startswith("tcp://"),
            body_mode="sensors",
        )
        got: dict[str, list[Any]] = {}
        async with open_vrpn(config) as mocap:
            stream = mocap.frames()
            while not server.finished.is_set():
                try:
                    async with asyncio.timeout(1.0):
                        frame = await anext(stream)
                except TimeoutError:
                    continue
                for name, pose in frame.poses.items():
                    got.setdefault(name, []).append(pose)
            with contextlib.suppress(TimeoutError):  # the last frame's read, if not yet taken
                async with asyncio.timeout(0.2):
                    frame = await anext(stream)
                for name, pose in frame.poses.items():
                    got.setdefault(name, []).append(pose)
        assert server.started_at is not None
        assert server.finished_at is not None
        return got, server.finished_at - server.started_at, server.replay_statistics()


@pytest.mark.parametrize(
    ("name", "form"),
    [("sessionB_tcp_only", "tcp://{address}"), ("sessionA_udp_lob", "{address}")],
    ids=["tcp", "lob"],
)
def test_our_client_reads_a_replayed_real_session_report_for_report(name: str, form: str) -> None:
    script = parse_recording(session_recording(name))
    got, _length, progress = run_lockstep(_replay_to_our_client(script, form))
    expected: dict[str, list[tuple[Any, Any]]] = {}
    for sender, type_name, record in _captured_user_messages(name):
        if type_name == "vrpn_Tracker Pos_Quat":
            expected.setdefault(f"{sender}:{record['sensor']}", []).append(
                (tuple(record["pos"]), tuple(record["quat_xyzw"]))
            )
    assert progress.frames_sent == len(script.frames)
    assert sorted(got) == sorted(expected)
    for body, reports in expected.items():
        poses = got[body]
        assert [(p.position, p.quaternion) for p in poses] == reports
        stamps = [p.timestamp for p in poses]
        assert all(b > a for a, b in itertools.pairwise(stamps))


def test_a_faster_replay_takes_proportionally_less_virtual_time() -> None:
    script = parse_recording(session_recording("sessionB_tcp_only"))
    _, normal, _ = run_lockstep(_replay_to_our_client(script, "tcp://{address}"))
    _, fast, _ = run_lockstep(_replay_to_our_client(script, "tcp://{address}", speed=2.0))
    assert normal == pytest.approx(script.duration_s, abs=0.01)
    assert fast == pytest.approx(script.duration_s / 2, abs=0.01)


def _read_with_motioncapture(hostname: str, bodies: set[str], deadline_s: float) -> set[str]:
    motioncapture = pytest.importorskip("motioncapture")
    mocap = motioncapture.connect("vrpn", {"hostname": hostname})
    seen: set[str] = set()
    end = time.monotonic() + deadline_s
    try:
        while time.monotonic() < end and seen != bodies:
            mocap.waitForNextFrame()
            seen |= set(mocap.rigidBodies)
    finally:
        del mocap
    return seen


async def test_libmotioncapture_reads_a_replayed_recording(tmp_path: Path) -> None:
    pytest.importorskip("motioncapture")
    path = tmp_path / "bodies.vrpn"
    await _record_static_bodies(path, 30)
    script = read_recording(path)
    async with open_replay_vrpn_server(script, loop=True) as replay:
        seen = await asyncio.to_thread(
            _read_with_motioncapture, f"tcp://{replay.address}", set(POSES), 15.0
        )
        sent = replay.replay_statistics().frames_sent
    assert seen == set(POSES)
    assert sent > 0


def test_the_real_vrpn_library_replays_our_recording_as_a_file_connection(
    tmp_path: Path,
) -> None:
    """libmotioncapture's VRPN (the real library) opens ``file:`` names as a
    ``vrpn_File_Connection``: our recording is a VRPN log file it can play."""
    motioncapture = pytest.importorskip("motioncapture")

    path = tmp_path / "bodies.vrpn"
    run_lockstep(_record_static_bodies(path, 50, frame_bound_s=None))
    mocap = motioncapture.connect("vrpn", {"hostname": f"file:{path}"})
    seen: dict[str, tuple[float, ...]] = {}
    end = time.monotonic() + 15.0
    try:
        while time.monotonic() < end and set(seen) != set(POSES):
            mocap.waitForNextFrame()
            for name, body in mocap.rigidBodies.items():
                seen[name] = tuple(float(v) for v in body.position)
    finally:
        del mocap
    assert set(seen) == set(POSES)
    for name, (position, _quaternion) in POSES.items():
        assert seen[name] == pytest.approx(position, abs=1e-6)  # it stores float32


def test_a_looping_replay_starts_again_with_later_header_times() -> None:
    script = parse_recording(session_recording("sessionB_tcp_only"))

    async def main() -> tuple[list[float], Any]:
        async with open_replay_vrpn_server(script, loop=True, spin_s=0.0) as server:
            config = MocapConfig(f"tcp://{server.address}", server.host, server.port, tcp_only=True)
            stamps: list[float] = []
            async with open_vrpn(config, bodies=["Tracker1"]) as mocap:
                stream = mocap.frames()
                while server.replay_statistics().passes < 2:
                    async with asyncio.timeout(5.0):
                        frame = await anext(stream)
                    stamps += [pose.timestamp for pose in frame.poses.values()]
            return stamps, server.replay_statistics()

    stamps, progress = run_lockstep(main())
    assert progress.passes == 2
    assert progress.frames_sent >= 2 * len(script.frames)
    assert not progress.finished
    assert all(b > a for a, b in itertools.pairwise(stamps))  # never back in time
    span = stamps[-1] - stamps[0]
    assert span == pytest.approx(2 * script.duration_s + script.period_s, abs=0.05)


def test_a_recording_across_a_reconnect_resolves_each_connection_by_its_own_descriptions() -> None:
    from swarmctl.mocap.stream_log import StreamLogger
    from tests.mocap.recordings import server_reads

    reads = [r for r in server_reads("sessionB_tcp_only") if r[1] == "tcp"]
    logger = StreamLogger()
    out = bytearray(logger.preamble(reads[0][0]))
    for attempt in range(2):  # the same session twice, as after a reconnect
        logger.connection_opened()
        for at, _proto, data in reads:
            out += logger.tcp(data, at + 10.0 * attempt)
    script = parse_recording(bytes(out))
    once = parse_recording(session_recording("sessionB_tcp_only"))
    assert script.messages == 2 * once.messages
    assert script.devices == once.devices
    assert script.unresolved == 0
    first, second = script.frames[: len(once.frames)], script.frames[len(once.frames) :]
    assert [m for f in first for m in f.messages] == [m for f in once.frames for m in f.messages]
    assert [(m.device, m.type_name, m.payload) for f in second for m in f.messages] == [
        (m.device, m.type_name, m.payload) for f in once.frames for m in f.messages
    ]
    assert second[0].at_s == pytest.approx(10.0, abs=1e-6)
