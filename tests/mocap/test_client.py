"""Our VRPN client against our simulated server, over loopback, in virtual time (lockstep).

Both connection styles (tcp:// and the classic UDP lob), rate, reconnect after a server
restart, dropouts, newest-wins with a slow consumer, foreign UDP, unknown devices, sensors
mode, y-up mapping, errors and structured concurrency (vrpn.md §2, §8, §11)."""

from __future__ import annotations

import asyncio
import math

import pytest

from swarmctl.config.schema import MocapConfig
from swarmctl.errors import MocapUnreachable
from swarmctl.mocap.client import open_vrpn
from swarmctl.mocap.codec import POS_QUAT_TYPE, Cookie, Message, PosQuatPayload, VrpnEndpoint
from swarmctl.mocap.frames import IDENTITY_QUAT
from swarmctl.runtime import run_lockstep
from swarmctl.sim.vrpn_server import SimVrpnServer, open_sim_vrpn_server
from tests.mocap.vrpn_loopback import BODIES, config_for, moving_poses, run_for

STYLES = pytest.mark.parametrize("tcp", [True, False], ids=["tcp", "lob"])
Y_UP = ("x", "-z", "y")


@STYLES
def test_every_body_arrives_at_the_configured_rate(tcp: bool) -> None:
    async def main() -> None:
        async with (
            open_sim_vrpn_server(moving_poses, epoch_offset=0.0) as server,
            open_vrpn(config_for(server, tcp=tcp)) as mocap,
        ):
            await run_for(3.0)
            stats = {s.name: s for s in mocap.snapshot()}
            assert set(stats) == set(BODIES)
            for i, name in enumerate(BODIES):
                body = stats[name]
                assert body.rate_hz == pytest.approx(100.0, rel=0.02)
                assert body.frames == pytest.approx(300, abs=3)
                assert not body.stale
                assert body.pose is not None
                # The pose is the source's at the header time (epoch offset 0 = loop time).
                assert body.pose.position == pytest.approx((i, body.pose.timestamp, 1 + i / 10))
                assert math.degrees(body.pose.yaw_rad) == pytest.approx(30.0 * i)
            client = mocap.statistics()
            assert client.connected
            assert client.connections == 1
            assert client.rtt_ms is not None
            assert client.foreign_datagrams == 0
            assert (client.lobs_sent > 0) is not tcp
            assert server.statistics().clients == 1

    run_lockstep(main())


@STYLES
def test_reconnects_by_itself_after_a_server_restart(tcp: bool) -> None:
    async def main() -> None:
        loop = asyncio.get_running_loop()
        async with (
            open_sim_vrpn_server(moving_poses) as server,
            open_vrpn(config_for(server, tcp=tcp)) as mocap,
        ):
            await run_for(0.5)
            stopped_at = loop.time()
            server.stop_for(1.0)
            await run_for(0.3)
            assert not mocap.connected
            assert all(body.stale for body in mocap.snapshot())  # honest while away
            async with asyncio.timeout(3.0):
                async for frame in mocap.frames():
                    if frame.received_at > stopped_at + 1.0:
                        break
            back_after = loop.time() - stopped_at
            assert 1.0 <= back_after < 3.0
            assert mocap.statistics().connected
            assert mocap.statistics().connections == 2
            await run_for(0.5)
            assert not any(body.stale for body in mocap.snapshot())

    run_lockstep(main())


def test_a_dropout_makes_one_body_stale_then_fresh_again() -> None:
    async def main() -> None:
        async with (
            open_sim_vrpn_server(moving_poses) as server,
            open_vrpn(config_for(server, tcp=True), stale_after_s=0.1) as mocap,
        ):
            await run_for(0.5)
            server.dropout("cf2", server.now + 0.1, 0.5)
            await run_for(0.4)
            stale = {s.name: s.stale for s in mocap.snapshot()}
            assert stale == {"cf1": False, "cf2": True, "cf3": False, "cf4": False}
            await run_for(0.4)
            cf2 = next(s for s in mocap.snapshot() if s.name == "cf2")
            assert not cf2.stale
            assert cf2.max_gap_ms == pytest.approx(500.0, abs=15.0)

    run_lockstep(main())


def test_a_slow_consumer_gets_the_newest_poses_not_a_backlog() -> None:
    async def main() -> None:
        loop = asyncio.get_running_loop()
        async with (
            open_sim_vrpn_server(moving_poses) as server,
            open_vrpn(config_for(server, tcp=True)) as mocap,
        ):
            frames = 0
            start = loop.time()
            async for frame in mocap.frames():
                frames += 1
                # Whatever we get is the newest there is, just received: no old frames queued.
                assert frame.poses["cf1"].sequence == mocap.snapshot()[0].frames
                assert loop.time() - frame.received_at < 0.011
                if frames > 1:
                    assert frame.reads >= 9  # ~10 ticks merged into one frame
                await asyncio.sleep(0.1)  # a consumer ten times slower than the stream
                if loop.time() - start > 2.0:
                    break
            assert frames == pytest.approx(20, abs=2)
            cf1 = mocap.snapshot()[0]
            assert cf1.frames == pytest.approx(200, abs=3)
            assert cf1.skipped == pytest.approx(cf1.frames - frames, abs=2)

    run_lockstep(main())


def test_udp_reports_from_a_foreign_address_are_ignored() -> None:
    def fake_report(position: tuple[float, float, float]) -> bytes:
        # The server's ids: senders "VRPN Control", cf1..cf4; types 0-3, then Pos_Quat.
        ids = VrpnEndpoint(tcp_only=False)
        sender, *_ = [ids.register_sender(name) for name in BODIES]  # cf1
        kind = ids.register_type(POS_QUAT_TYPE)
        payload = PosQuatPayload(0, position, IDENTITY_QUAT).encode()
        return Message(1, 0, sender, kind, 0, payload).encode()

    async def send_from(host: str, target: tuple[str, int], datagram: bytes) -> None:
        loop = asyncio.get_running_loop()
        transport, _ = await loop.create_datagram_endpoint(
            asyncio.DatagramProtocol, local_addr=(host, 0), remote_addr=target
        )
        transport.sendto(datagram)
        for _ in range(3):
            await asyncio.sleep(0)  # let the client's socket be polled, no virtual time passes
        transport.close()

    async def main() -> None:
        async with (
            open_sim_vrpn_server(moving_poses) as server,
            open_vrpn(config_for(server, tcp=False)) as mocap,
        ):
            await run_for(0.2)
            (target,) = server.peer_udp_addresses()
            await send_from("127.0.0.2", target, fake_report((9.0, 9.0, 9.0)))
            pose = mocap.latest("cf1")
            assert pose is not None
            assert pose.position != (9.0, 9.0, 9.0)
            assert mocap.statistics().foreign_datagrams == 1
            # The same bytes from the server's own address are believed: the ids were right.
            await send_from("127.0.0.1", target, fake_report((9.0, 9.0, 9.0)))
            pose = mocap.latest("cf1")
            assert pose is not None
            assert pose.position == (9.0, 9.0, 9.0)

    run_lockstep(main())


def test_devices_we_did_not_ask_for_are_ignored() -> None:
    async def main() -> None:
        async with (
            open_sim_vrpn_server(moving_poses) as server,
            open_vrpn(config_for(server, tcp=True), bodies=["cf3", "ghost"]) as mocap,
        ):
            await run_for(0.5)
            assert [s.name for s in mocap.snapshot()] == ["cf3", "ghost"]
            ghost = mocap.snapshot()[1]
            assert (ghost.frames, ghost.stale) == (0, True)
            assert mocap.latest("cf1") is None
            stats = mocap.statistics()
            assert stats.ignored_reports == pytest.approx(3 * stats.reports, abs=4)

    run_lockstep(main())


def test_sensors_mode_names_bodies_tracker_colon_sensor() -> None:
    def sensors(now: float) -> list[tuple[str, tuple[float, float, float], tuple[float, ...]]]:
        return [
            ("Tracker0:0", (0.0, 0.0, 1.0), IDENTITY_QUAT),
            ("Tracker0:2", (2.0, 0.0, 1.0), IDENTITY_QUAT),
            ("Other:0", (5.0, 0.0, 1.0), IDENTITY_QUAT),
        ]

    async def main() -> None:
        async with open_sim_vrpn_server(sensors, body_mode="sensors") as server:  # type: ignore[arg-type]
            config = config_for(server, tcp=True, body_mode="sensors", tracker="Tracker0")
            async with open_vrpn(config) as mocap:
                await run_for(0.3)
                assert sorted(s.name for s in mocap.snapshot()) == ["Tracker0:0", "Tracker0:2"]
                pose = mocap.latest("Tracker0:2")
                assert pose is not None
                assert pose.position == (2.0, 0.0, 1.0)

    run_lockstep(main())


def test_a_y_up_server_is_mapped_back_to_z_up() -> None:
    async def main() -> None:
        async with open_sim_vrpn_server(moving_poses, axes=Y_UP, epoch_offset=0.0) as server:
            mapped = config_for(server, tcp=True, up_axis="y", axes=Y_UP)
            raw = config_for(server, tcp=True)
            async with open_vrpn(mapped) as world, open_vrpn(raw) as mocap_frame:
                await run_for(0.3)
                good, seen = world.latest("cf2"), mocap_frame.latest("cf2")
                assert good is not None
                assert seen is not None
                assert good.position == pytest.approx((1.0, good.timestamp, 1.1))  # y = time
                assert math.degrees(good.yaw_rad) == pytest.approx(30.0)
                # Unmapped, the y-up stream puts the height on y and world y on -z.
                assert seen.position == pytest.approx((1.0, 1.1, -seen.timestamp))
                assert math.degrees(seen.yaw_rad) != pytest.approx(30.0)

    run_lockstep(main())


@STYLES
def test_an_unreachable_server_fails_fast_with_one_line(tcp: bool) -> None:
    async def main() -> None:
        loop = asyncio.get_running_loop()
        config = MocapConfig(
            server=("tcp://" if tcp else "") + "127.0.0.1:1",
            host="127.0.0.1",
            port=1,
            tcp_only=tcp,
        )
        start = loop.time()
        with pytest.raises(MocapUnreachable) as caught:
            async with open_vrpn(config, connect_timeout_s=2.5):
                pytest.fail("connected to nothing")
        assert loop.time() - start == pytest.approx(2.5, abs=0.01)
        message = str(caught.value)
        assert "\n" not in message
        if tcp:
            assert message == "mocap server tcp://127.0.0.1:1: connection refused"
        else:
            assert message.startswith("mocap server 127.0.0.1:1: UDP port unreachable")
        assert asyncio.all_tasks() == {asyncio.current_task()}

    run_lockstep(main())


def test_errors_in_the_body_pass_through_and_no_task_is_left() -> None:
    async def fail_inside(server: SimVrpnServer) -> None:
        async with open_vrpn(config_for(server, tcp=False)):
            await run_for(0.2)
            raise KeyError("boom")

    async def main() -> None:
        async with open_sim_vrpn_server(moving_poses) as server:
            before = asyncio.all_tasks()
            with pytest.raises(KeyError, match="boom"):  # not an ExceptionGroup
                await fail_inside(server)
            assert asyncio.all_tasks() == before

    run_lockstep(main())


def test_cancelling_a_reader_cleans_up_and_frames_end_on_close() -> None:
    async def reader(config: MocapConfig, seen: list[int]) -> None:
        async with open_vrpn(config) as mocap:
            async for frame in mocap.frames():
                seen.append(len(frame.poses))  # noqa: PERF401  (one by one: we get cancelled)

    async def main() -> None:
        async with open_sim_vrpn_server(moving_poses) as server:
            before = asyncio.all_tasks()
            seen: list[int] = []
            task = asyncio.ensure_future(reader(config_for(server, tcp=True), seen))
            await run_for(0.5)
            task.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task
            assert len(seen) == pytest.approx(50, abs=2)
            assert asyncio.all_tasks() == before
            await run_for(0.1)
            assert server.statistics().clients == 0

            async with open_vrpn(config_for(server, tcp=True)) as mocap:
                stream = mocap.frames()
                await run_for(0.1)
            frames = [frame async for frame in stream]  # what was pending, then the end
            assert len(frames) <= 1

    run_lockstep(main())


def test_a_silent_connection_is_dropped_and_redialled() -> None:
    async def main() -> None:
        accepted: list[float] = []
        loop = asyncio.get_running_loop()

        async def mute(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
            accepted.append(loop.time())
            writer.write(Cookie().encode())  # a peer that says hello and then nothing
            await reader.read()  # until the client hangs up
            writer.close()

        listener = await asyncio.start_server(mute, "127.0.0.1", 0)
        port = listener.sockets[0].getsockname()[1]
        config = MocapConfig(f"tcp://127.0.0.1:{port}", "127.0.0.1", port, tcp_only=True)
        async with open_vrpn(config, silence_timeout_s=1.0, draw=lambda: 0.0) as mocap:
            await run_for(2.5)
            stats = mocap.statistics()
        listener.close()
        await listener.wait_closed()
        assert stats.connections == 3
        assert stats.last_error == "no data for 1 s"
        # Dropped after 1 s of silence, redialled after the first backoff pause (0.1 s).
        assert accepted[1] - accepted[0] == pytest.approx(1.1, abs=0.01)

    run_lockstep(main())
