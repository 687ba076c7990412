"""Interoperability with real VRPN peers.

* A real third-party client against our simulated server: ``motioncapture`` (libmotioncapture,
  the C++ library Crazyswarm uses, linked against the real VRPN library) reads every body's
  position and orientation, in both the classic ``host:port`` (UDP lob) and the ``tcp://``
  form. It paces itself at 100 Hz and blocks, so it runs in a worker thread with a deadline
  while our server runs on the test's event loop (real time, bounded by that deadline).
* Our client against a replay of the captured real ``vrpn_server`` stream (session B,
  ``tcp://``): a tiny loopback server reads our cookie and then plays ``tcp_s2c.bin`` back
  segment by segment with the captured timing, in virtual time; the client must decode what
  ``messages.jsonl`` says, report for report.
"""

from __future__ import annotations

import asyncio
import json
import math
import time
from typing import TYPE_CHECKING, Any, Literal

import pytest

from swarmctl.config.schema import MocapConfig
from swarmctl.mocap.client import open_vrpn
from swarmctl.mocap.frames import yaw_quaternion
from swarmctl.runtime import run_lockstep
from swarmctl.sim.vrpn_server import open_sim_vrpn_server
from tests.mocap.vrpn_vectors import VECTORS, load

if TYPE_CHECKING:
    from collections.abc import Iterable

motioncapture = pytest.importorskip("motioncapture")

POSES = {
    "cf1": ((-0.5, -0.5, 0.0), yaw_quaternion(math.radians(0.0))),
    "cf2": ((0.5, -0.5, 0.25), yaw_quaternion(math.radians(90.0))),
    "hand": ((0.0, -1.5, 1.0), yaw_quaternion(math.radians(-45.0))),
}


def _static(_now: float) -> Iterable[tuple[str, Any, Any]]:
    return [(name, pos, quat) for name, (pos, quat) in POSES.items()]


def _read_with_motioncapture(hostname: str, deadline_s: float) -> dict[str, Any]:
    """Poll libmotioncapture until every body is known with a pose, or the deadline passes."""
    mocap = motioncapture.connect("vrpn", {"hostname": hostname})
    seen: dict[str, Any] = {}
    end = time.monotonic() + deadline_s
    try:
        while time.monotonic() < end and set(seen) != set(POSES):
            mocap.waitForNextFrame()  # empty frames while names are unknown
            for name, body in mocap.rigidBodies.items():
                rotation = body.rotation
                seen[name] = (
                    tuple(float(v) for v in body.position),
                    (rotation.x, rotation.y, rotation.z, rotation.w),
                )
    finally:
        del mocap  # closes the connection before our server goes away
    return seen


@pytest.mark.parametrize("form", ["{address}", "tcp://{address}"], ids=["lob", "tcp"])
async def test_libmotioncapture_reads_every_body_from_our_server(form: str) -> None:
    async with open_sim_vrpn_server(_static) as server:
        hostname = form.format(address=server.address)
        seen = await asyncio.to_thread(_read_with_motioncapture, hostname, 15.0)
        statistics = server.statistics()
    assert set(seen) == set(POSES)
    for name, (position, quaternion) in POSES.items():
        got_position, got_quaternion = seen[name]
        assert got_position == pytest.approx(position, abs=1e-6)  # it stores float32
        assert got_quaternion == pytest.approx(quaternion, abs=1e-6)
    assert statistics.connections >= 1
    assert statistics.pings_answered >= 1  # the real client pings as each tracker (§10)
    if not form.startswith("tcp://"):
        assert statistics.lobs_received >= 1


def _expected_reports() -> dict[str, list[tuple[tuple[float, ...], tuple[float, ...], float]]]:
    """Body ``Tracker0:2`` → [(position, quaternion, header time)] from messages.jsonl."""
    expected: dict[str, list[tuple[tuple[float, ...], tuple[float, ...], float]]] = {}
    for record in load("sessionB_tcp_only").records_for("tcp", "s2c"):
        if record.get("type_name") == "vrpn_Tracker Pos_Quat":
            name = f"{record['sender_name']}:{record['sensor']}"
            stamp = record["sec"] + record["usec"] * 1e-6
            expected.setdefault(name, []).append(
                (tuple(record["pos"]), tuple(record["quat_xyzw"]), stamp)
            )
    return expected


async def _replay_session_b(
    segments: list[tuple[float, bytes]], done: asyncio.Event
) -> asyncio.Server:
    """Serve the captured server stream to whoever connects; ``done`` is set once it is out."""

    async def play(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        await reader.readexactly(24)  # the client's cookie, as the real server waits for it
        previous = segments[0][0]
        for at, data in segments:
            await asyncio.sleep(at - previous)
            previous = at
            writer.write(data)
        done.set()
        await reader.read()  # until the client hangs up
        writer.close()

    return await asyncio.start_server(play, "127.0.0.1", 0)


def _segments() -> list[tuple[float, bytes]]:
    folder = VECTORS / "sessionB_tcp_only"
    index = json.loads((folder / "index.json").read_text())
    stream = (folder / "tcp_s2c.bin").read_bytes()
    return [
        (r["t"], stream[r["offset"] : r["offset"] + r["length"]])
        for r in index["records"]
        if r["proto"] == "tcp" and r["dir"] == "s2c"
    ]


@pytest.mark.parametrize("body_mode", ["sensors", "trackers"])
def test_our_client_decodes_a_replay_of_the_real_server(
    body_mode: Literal["sensors", "trackers"],
) -> None:
    expected = _expected_reports()
    if body_mode == "trackers":  # one body per tracker, from its sensor 0
        expected = {name[:-2]: reports for name, reports in expected.items() if name[-2:] == ":0"}

    async def main() -> tuple[dict[str, list[Any]], Any, list[Any]]:
        done = asyncio.Event()
        listener = await _replay_session_b(_segments(), done)
        port = int(listener.sockets[0].getsockname()[1])
        config = MocapConfig(
            f"tcp://127.0.0.1:{port}", "127.0.0.1", port, tcp_only=True, body_mode=body_mode
        )
        got: dict[str, list[Any]] = {}
        async with open_vrpn(config) as mocap:
            stream = mocap.frames()
            while not done.is_set():
                async with asyncio.timeout(1.0):
                    frame = await anext(stream)
                for name, pose in frame.poses.items():
                    got.setdefault(name, []).append(pose)
            await asyncio.sleep(0.05)
            statistics, snapshot = mocap.statistics(), mocap.snapshot()
        listener.close()
        await listener.wait_closed()
        return got, statistics, list(snapshot)

    got, statistics, snapshot = run_lockstep(main())
    assert sorted(got) == sorted(expected)
    if body_mode == "sensors":
        assert sorted(got) == [f"Tracker0:{i}" for i in range(4)] + ["Tracker1:0", "Tracker1:1"]
    for name, reports in expected.items():
        poses = got[name]
        assert [p.position for p in poses] == [tuple(r[0]) for r in reports]
        assert [p.quaternion for p in poses] == [r[1] for r in reports]  # same doubles
        assert [p.timestamp for p in poses] == pytest.approx([r[2] for r in reports], abs=1e-6)
        assert [p.sequence for p in poses] == list(range(1, len(reports) + 1))
    assert statistics.reports == sum(len(r) for r in expected.values())
    assert statistics.malformed == 0
    # Tracker0 spins about +z at 0.5 rev/s (vectors README): its yaw moves, Tracker1 stays put.
    by_name = {s.name: s for s in snapshot}
    spinning = by_name["Tracker0:0" if body_mode == "sensors" else "Tracker0"]
    assert spinning.pose is not None
    assert spinning.rate_hz == pytest.approx(100.0, rel=0.25)
    yaws = [p.yaw_rad for p in got[spinning.name]]
    assert len({round(y, 3) for y in yaws}) > len(yaws) // 2
