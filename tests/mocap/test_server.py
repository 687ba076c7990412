"""The simulated VRPN server seen by a bare codec client over loopback, in virtual time.

What ``vrpn_server`` does on the wire (vrpn.md §2, §5, §8–§11): both connection styles on one
port, one tracker per body with sensor 0, reports to a client that only sent its cookie, pongs,
lob checks; and the faults: dropouts, stops, noise, jitter, latency; plus the helpers that
turn a configuration into poses and faults."""

from __future__ import annotations

import asyncio
import itertools
import statistics as stats
from pathlib import Path

import pytest

from swarmctl.config import loads
from swarmctl.errors import MocapError
from swarmctl.mocap.codec import (
    CookieReceived,
    LobRequest,
    NameKind,
    PeerDescribed,
    Pong,
    TrackerReport,
    VelocityReport,
    VrpnEndpoint,
)
from swarmctl.mocap.frames import IDENTITY_QUAT
from swarmctl.runtime import run_lockstep
from swarmctl.sim.vrpn_reports import (
    Dropout,
    ServerStop,
    VrpnFaults,
    faults_from_config,
    split_body_name,
    static_pose_source,
)
from swarmctl.sim.vrpn_server import open_sim_vrpn_server
from tests.mocap.vrpn_loopback import BODIES, moving_poses, run_for

FOUR = Path(__file__).resolve().parents[2] / "configs" / "four.yaml"


class RawClient:
    """A bare tcp:// client: our codec endpoint over one TCP connection, nothing else."""

    def __init__(
        self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter, *, tcp_only: bool = True
    ) -> None:
        self.reader, self.writer = reader, writer
        self.endpoint = VrpnEndpoint(tcp_only=tcp_only)
        self.events: list[object] = []
        self.received_at: list[float] = []
        writer.write(self.endpoint.data_to_send())  # only our cookie

    @classmethod
    async def connect(cls, port: int) -> RawClient:
        reader, writer = await asyncio.open_connection("127.0.0.1", port)
        return cls(reader, writer)

    async def read_for(self, seconds: float) -> bool:
        """Collect events for ``seconds``; False if the server closed the connection."""
        loop = asyncio.get_running_loop()
        end = loop.time() + seconds
        while (left := end - loop.time()) > 0:
            try:
                async with asyncio.timeout(left):
                    data = await self.reader.read(65536)
            except TimeoutError:
                return True
            if not data:
                return False
            for event in self.endpoint.receive_data(data):
                self.events.append(event)
                self.received_at.append(loop.time())
        return True

    def send(self) -> None:
        self.writer.write(self.endpoint.data_to_send())

    def reports(self, device: str | None = None) -> list[TrackerReport]:
        return [
            e
            for e in self.events
            if isinstance(e, TrackerReport) and (device is None or e.device == device)
        ]

    def close(self) -> None:
        self.writer.close()


def test_a_tcp_client_that_only_sends_its_cookie_gets_one_tracker_per_body() -> None:
    async def main() -> None:
        async with open_sim_vrpn_server(moving_poses, epoch_offset=1000.0) as server:
            client = await RawClient.connect(server.port)
            assert await client.read_for(0.5)
            assert isinstance(client.events[0], CookieReceived)
            senders = [
                e.name
                for e in client.events
                if isinstance(e, PeerDescribed) and e.kind is NameKind.SENDER
            ]
            assert senders == ["VRPN Control", *BODIES]
            for name in BODIES:
                reports = client.reports(name)
                assert len(reports) == pytest.approx(50, abs=1)
                assert {r.sensor for r in reports} == {0}
                stamps = [r.timestamp for r in reports]
                gaps = [b - a for a, b in itertools.pairwise(stamps)]
                assert gaps == pytest.approx([0.01] * len(gaps), abs=2e-6)
                assert stamps[0] == pytest.approx(1000.0 + reports[0].pos[1], abs=2e-6)
            assert server.statistics().reports_sent == len(client.reports())
            assert server.statistics().clients == 1
            client.close()

    run_lockstep(main())


def test_pings_from_the_servers_devices_get_pongs() -> None:
    async def main() -> None:
        async with open_sim_vrpn_server(moving_poses) as server:
            client = await RawClient.connect(server.port)
            await client.read_for(0.05)
            client.endpoint.send_ping("cf2", 1.0)
            client.endpoint.send_ping("nobody", 1.0)  # not a device of this server: no pong
            client.send()
            await client.read_for(0.05)
            assert [e.device for e in client.events if isinstance(e, Pong)] == ["cf2"]
            assert server.statistics().pings_answered == 1
            client.close()

    run_lockstep(main())


def test_a_lob_makes_the_server_connect_back_and_report_over_udp() -> None:
    async def main() -> None:
        loop = asyncio.get_running_loop()
        accepted: asyncio.Queue[tuple[asyncio.StreamReader, asyncio.StreamWriter]]
        accepted = asyncio.Queue()

        async def on_connect(r: asyncio.StreamReader, w: asyncio.StreamWriter) -> None:
            await accepted.put((r, w))

        datagrams: list[tuple[bytes, str]] = []

        class Receiver(asyncio.DatagramProtocol):
            def datagram_received(self, data: bytes, addr: tuple[str | bytes | int, ...]) -> None:
                datagrams.append((data, str(addr[0])))

        async with open_sim_vrpn_server(moving_poses) as server:
            listener = await asyncio.start_server(on_connect, "127.0.0.1", 0)
            tcp_port = listener.sockets[0].getsockname()[1]
            udp, _ = await loop.create_datagram_endpoint(Receiver, local_addr=("127.0.0.1", 0))
            udp_port = udp.get_extra_info("sockname")[1]
            lob, _ = await loop.create_datagram_endpoint(
                asyncio.DatagramProtocol, remote_addr=("127.0.0.1", server.port)
            )
            lob.sendto(LobRequest("127.0.0.1", tcp_port).encode())
            async with asyncio.timeout(1.0):
                reader, writer = await accepted.get()
            client = RawClient(reader, writer, tcp_only=False)
            await client.read_for(0.01)
            assert isinstance(client.events[0], CookieReceived)
            client.endpoint.send_setup(1.0, udp_address=("127.0.0.1", udp_port))
            client.send()
            await client.read_for(0.3)
            tcp_reports = len(client.reports())
            for data, host in datagrams:
                assert host == "127.0.0.1"
                client.events += client.endpoint.receive_datagram(data)
            assert len(client.reports("cf1")) == pytest.approx(30, abs=2)
            assert tcp_reports <= 2 * len(BODIES)  # only before our UDP description landed
            assert server.statistics().lobs_received == 1
            assert server.peer_udp_addresses() == (("127.0.0.1", udp_port),)
            for transport in (udp, lob):
                transport.close()
            client.close()
            listener.close()

    run_lockstep(main())


@pytest.mark.parametrize(
    "datagram",
    [b"garbage", b"127.0.0.1 80\0", b"bad-host 5000\0", b"127.0.0.1 5000"],
    ids=["garbage", "low-port", "dash-host", "no-nul"],
)
def test_bad_lobs_are_rejected(datagram: bytes) -> None:
    async def main() -> None:
        loop = asyncio.get_running_loop()
        async with open_sim_vrpn_server(moving_poses) as server:
            lob, _ = await loop.create_datagram_endpoint(
                asyncio.DatagramProtocol, remote_addr=("127.0.0.1", server.port)
            )
            lob.sendto(datagram)
            await run_for(0.05)
            lob.close()
            assert server.statistics().lobs_rejected == 1
            assert server.statistics().connections == 0

    run_lockstep(main())


def test_a_lob_to_nowhere_counts_a_failed_connect_back() -> None:
    async def main() -> None:
        loop = asyncio.get_running_loop()
        async with open_sim_vrpn_server(moving_poses) as server:
            lob, _ = await loop.create_datagram_endpoint(
                asyncio.DatagramProtocol, remote_addr=("127.0.0.1", server.port)
            )
            lob.sendto(LobRequest("127.0.0.1", 1024).encode())  # nothing listens there
            await run_for(0.1)
            lob.close()
            assert server.statistics().connect_back_failures == 1

    run_lockstep(main())


def test_stop_for_drops_everyone_refuses_then_accepts_on_the_same_port() -> None:
    async def main() -> None:
        async with open_sim_vrpn_server(moving_poses) as server:
            port = server.port
            client = await RawClient.connect(port)
            await client.read_for(0.1)
            server.stop_for(1.0)
            assert server.statistics().stopped
            assert not await client.read_for(0.1)  # the server hung up
            client.close()
            with pytest.raises(ConnectionRefusedError):
                await RawClient.connect(port)
            await run_for(1.05)  # the refused connect and the hang-up took no time
            assert not server.statistics().stopped
            again = await RawClient.connect(port)
            assert await again.read_for(0.1)
            assert len(again.reports("cf1")) == pytest.approx(10, abs=1)
            assert server.port == port
            assert server.statistics().connections == 2
            again.close()

    run_lockstep(main())


def test_scheduled_stops_and_dropouts_from_faults() -> None:
    faults = VrpnFaults(stops=(ServerStop(0.5, 0.3),), dropouts=(Dropout("cf3", 0.1, 0.2),))

    async def main() -> None:
        loop = asyncio.get_running_loop()
        async with open_sim_vrpn_server(moving_poses, faults=faults, epoch_offset=0.0) as server:
            start = loop.time() - server.now  # header time = loop time with epoch offset 0
            client = await RawClient.connect(server.port)
            assert not await client.read_for(0.6)  # the scheduled stop at 0.5 s hangs up
            client.close()
            assert server.statistics().stopped
            cf3 = [r.timestamp - start for r in client.reports("cf3")]
            cf1 = [r.timestamp - start for r in client.reports("cf1")]
            assert not [t for t in cf3 if 0.1 <= t < 0.3 - 1e-9]
            assert len(cf1) - len(cf3) == pytest.approx(20, abs=1)
            assert max(cf1) < 0.5
            await run_for(0.35)
            assert not server.statistics().stopped

    run_lockstep(main())


def test_dropout_by_call_silences_one_body() -> None:
    async def main() -> None:
        async with open_sim_vrpn_server(moving_poses, epoch_offset=0.0) as server:
            client = await RawClient.connect(server.port)
            start = server.now
            server.dropout("cf2", start + 0.1, 0.2)
            await client.read_for(0.5)
            base = asyncio.get_running_loop().time() - server.now
            cf2 = [r.timestamp - base for r in client.reports("cf2")]
            cf1 = [r.timestamp - base for r in client.reports("cf1")]
            assert not [t for t in cf2 if start + 0.1 <= t < start + 0.3 - 1e-9]
            assert len(cf1) - len(cf2) == pytest.approx(20, abs=1)
            client.close()

    run_lockstep(main())


def test_noise_jitter_and_latency() -> None:
    def still(now: float) -> list[tuple[str, tuple[float, float, float], tuple[float, ...]]]:
        return [("cf1", (1.0, 2.0, 3.0), IDENTITY_QUAT)]

    faults = VrpnFaults(noise_m=0.01, jitter_s=0.002, latency_s=0.05)

    async def main() -> None:
        async with open_sim_vrpn_server(
            still,  # type: ignore[arg-type]
            faults=faults,
            epoch_offset=0.0,
            seed=7,
        ) as server:
            client = await RawClient.connect(server.port)
            await client.read_for(2.0)
            pairs = [
                (e, t)
                for e, t in zip(client.events, client.received_at, strict=True)
                if isinstance(e, TrackerReport)
            ]
            assert len(pairs) > 150
            xs = [e.pos[0] for e, _ in pairs]
            assert stats.mean(xs) == pytest.approx(1.0, abs=0.003)
            assert stats.stdev(xs) == pytest.approx(0.01, rel=0.2)
            lags = [t - e.timestamp for e, t in pairs]  # arrival − header time
            assert min(lags) >= 0.05 - 0.002 - 1e-6
            assert max(lags) <= 0.05 + 0.002 + 1e-6
            assert stats.stdev(lags) > 0.0005  # the jitter is there
            assert server.statistics().ticks >= len(pairs)
            client.close()

    run_lockstep(main())


def test_a_y_up_server_streams_in_the_y_up_frame_with_velocity() -> None:
    async def main() -> None:
        async with open_sim_vrpn_server(
            moving_poses, axes=("x", "-z", "y"), send_velocity=True, epoch_offset=0.0
        ) as server:
            client = await RawClient.connect(server.port)
            await client.read_for(0.2)
            report = client.reports("cf2")[-1]
            assert report.pos == pytest.approx((1.0, 1.1, -report.timestamp))
            velocities = [e for e in client.events if isinstance(e, VelocityReport)]
            cf2 = [v for v in velocities if v.device == "cf2"]
            assert cf2[-1].velocity == pytest.approx((0.0, 0.0, -1.0))  # world +y at 1 m/s
            assert cf2[-1].dt == pytest.approx(0.01)
            client.close()

    run_lockstep(main())


def test_static_poses_and_faults_come_from_the_config() -> None:
    text = FOUR.read_text().replace(
        "  faults: []",
        "  faults:\n"
        "    - {kind: mocap_dropout, body: cf3, at_s: 8, duration_s: 0.5}\n"
        "    - {kind: mocap_server_stop, at_s: 12, duration_s: 2}",
    )
    config = loads(text, "four.yaml")
    poses = list(static_pose_source(config)(123.0))
    assert [name for name, _, _ in poses] == ["cf1", "cf2", "cf3", "cf4", "hand"]
    assert poses[0][1] == (-0.5, -0.5, 0.0)
    assert poses[4][1] == (0.0, -1.5, 1.0)
    assert poses[4][2] == pytest.approx(IDENTITY_QUAT)
    faults = faults_from_config(config.sim)
    assert faults.dropouts == (Dropout("cf3", 8.0, 0.5),)
    assert faults.stops == (ServerStop(12.0, 2.0),)
    assert faults.noise_m == config.sim.mocap_noise_m
    assert faults.latency_s == config.sim.mocap_latency_s
    assert faults.jitter_s == config.sim.mocap_jitter_s


def test_body_names_split_into_tracker_and_sensor() -> None:
    assert split_body_name("cf1", "trackers") == ("cf1", 0)
    assert split_body_name("Tracker0:2", "trackers") == ("Tracker0:2", 0)
    assert split_body_name("Tracker0:2", "sensors") == ("Tracker0", 2)
    assert split_body_name("odd:name", "sensors") == ("odd:name", 0)


def test_bad_settings_are_mocap_errors() -> None:
    async def main() -> None:
        with pytest.raises(MocapError, match="rate_hz"):
            async with open_sim_vrpn_server(moving_poses, rate_hz=0.0):
                pass
        async with open_sim_vrpn_server(moving_poses) as first:
            with pytest.raises(MocapError, match="cannot listen"):
                async with open_sim_vrpn_server(moving_poses, port=first.port):
                    pass

    run_lockstep(main())
