"""A VRPN server that replays a recording: ``swarmctl sim vrpn --replay FILE``.

It is the simulated server of ``sim.vrpn_server`` — the same sockets, both connection styles,
pongs from the recorded devices — with its ticks replaced by the frames of a
:class:`~swarmctl.mocap.replay.ReplayScript`: each frame's recorded messages (any user type,
by name) go to every connected client at the frame's time, scaled by ``speed``. Header times
are restamped on the server's clock, keeping the recorded differences, so a client's ages and
rates read as they did live. Tracker reports go low-latency (UDP to a lob-mode client), the
rest reliable, as a real server sends them (vrpn.md §8).

**Clock.** Frames are due on the event loop's clock from the moment the first client's cookie
arrives (so a client that connects late still gets the first frame); under
``swarmctl.runtime.VirtualTimeLoop`` that is virtual time. On the wall clock a plain
``asyncio.sleep`` wakes up to a millisecond late (epoll's timeout resolution), so the loop
sleeps until ``spin_s`` before each frame and yields (``sleep(0)``) the rest of the way; frames
are due at absolute times, so lateness never accumulates. ``spin_s=0`` turns the spinning off
(required under a virtual clock, where only idleness moves time on).

:func:`replayed_bodies` is the other use of a recording: a pose source that makes a simulated
``sim.bodies`` body (a hand) follow its recorded poses, e.g. through the gesture demo.
"""

from __future__ import annotations

import asyncio
import contextlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from swarmctl.errors import ConfigError, DecodeError, MocapError
from swarmctl.mocap.codec import POS_QUAT_TYPE
from swarmctl.mocap.frames import AxisMap
from swarmctl.mocap.recording_file import read_recording
from swarmctl.mocap.replay import LOW_LATENCY_TYPES, BodyTrack
from swarmctl.runtime.service import run_service
from swarmctl.sim.vrpn_reports import VrpnFaults
from swarmctl.sim.vrpn_server import SimVrpnServer

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Iterable

    from swarmctl.config.schema import StationConfig
    from swarmctl.mocap.codec import Quat
    from swarmctl.mocap.replay import ReplayFrame, ReplayScript
    from swarmctl.model import Vec3
    from swarmctl.sim.vrpn_reports import PoseSource

__all__ = [
    "ReplayStatistics",
    "ReplayVrpnServer",
    "open_replay_vrpn_server",
    "replayed_bodies",
    "with_replayed_bodies",
]

#: Default lead of the busy yield before each frame on the wall clock: epoll rounds a sleep's
#: timeout up to the next whole millisecond, and the wake-up itself comes up to another
#: millisecond late on a loaded host. With a 1.2 ms lead the replay missed its 1 ms p99 on an
#: idle machine (1.08-1.25 ms, bench_vrpn_replay.py); with 2 ms it gave 0.37-0.51 ms. Longer
#: spins cost CPU for nothing: the frame is due by then.
SPIN_S = 0.002


@dataclass(frozen=True, slots=True)
class ReplayStatistics:
    """Progress of a replay."""

    frames_sent: int
    passes: int
    """Complete passes through the recording."""
    finished: bool
    """True once a non-looping replay has sent its last frame."""


class ReplayVrpnServer(SimVrpnServer):
    """A running replay server; get one from :func:`open_replay_vrpn_server`."""

    def __init__(
        self,
        script: ReplayScript,
        *,
        host: str,
        port: int,
        speed: float,
        loop: bool,
        spin_s: float,
        epoch_offset: float | None,
    ) -> None:
        if speed <= 0:
            raise MocapError(f"VRPN replay: speed must be > 0, got {speed:g}")
        super().__init__(
            lambda _now: (),
            host=host,
            port=port,
            rate_hz=1.0 / max(script.period_s, 1e-6),
            faults=VrpnFaults(),
            seed=0,
            axes=("x", "y", "z"),
            body_mode="trackers",
            send_velocity=False,
            epoch_offset=epoch_offset,
        )
        self.script = script
        self.speed = speed
        self.looping = loop
        self._spin_s = spin_s
        for device in script.devices:
            self._devices.setdefault(device)
        self._first_client = asyncio.Event()
        self.finished = asyncio.Event()
        """Set when a non-looping replay has sent its last frame."""
        self._frames_sent = 0
        self._passes = 0
        self.started_at: float | None = None
        """Loop time the replay's clock started (the first client's cookie)."""
        self.finished_at: float | None = None
        """Loop time a non-looping replay sent its last frame."""

    def replay_statistics(self) -> ReplayStatistics:
        """Frames sent and passes made so far."""
        return ReplayStatistics(self._frames_sent, self._passes, self.finished.is_set())

    def _client_ready(self) -> None:
        self._first_client.set()

    async def _run_ticks(self) -> None:
        """Send every frame at its time, pass after pass when looping (replaces the ticks)."""
        await self._first_client.wait()
        loop, script, speed = self._loop, self.script, self.speed
        start = self.started_at = loop.time()
        pass_length = script.duration_s + script.period_s
        offset = 0.0  # recording seconds before this pass
        while True:
            for frame in script.frames:
                due = start + (offset + frame.at_s) / speed
                await self._wait_until(due)
                self._send_frame(frame, self._epoch_offset + start, offset)
            self._passes += 1
            if not self.looping:
                self.finished_at = loop.time()
                self.finished.set()
                return
            offset += pass_length

    async def _wait_until(self, due: float) -> None:
        loop = self._loop
        coarse = due - self._spin_s
        if coarse > loop.time():
            await asyncio.sleep(coarse - loop.time())
        if self._spin_s > 0:
            while loop.time() < due:  # noqa: ASYNC110 - a timed spin: there is no event to wait on
                await asyncio.sleep(0)
        elif due > loop.time():
            await asyncio.sleep(due - loop.time())

    def _send_frame(self, frame: ReplayFrame, header_base: float, offset: float) -> None:
        """Queue one frame's messages to every connected client and flush them."""
        self._frames_sent += 1
        self._ticks += 1
        speed = self.speed
        reports = sum(1 for m in frame.messages if m.type_name == POS_QUAT_TYPE)
        for connection in self._connected():
            endpoint = connection.endpoint
            for message in frame.messages:
                endpoint.send_message(
                    message.device,
                    message.type_name,
                    message.payload,
                    header_base + (offset + message.header_s) / speed,
                    reliable=message.type_name not in LOW_LATENCY_TYPES,
                )
            self._reports_sent += reports
            connection.flush()


@contextlib.asynccontextmanager
async def open_replay_vrpn_server(
    script: ReplayScript,
    *,
    host: str = "127.0.0.1",
    port: int = 0,
    speed: float = 1.0,
    loop: bool = False,
    spin_s: float = SPIN_S,
    epoch_offset: float | None = None,
) -> AsyncIterator[ReplayVrpnServer]:
    """Serve ``script`` as a VRPN server until the block exits.

    Args:
        script: the recording (:func:`~swarmctl.mocap.recording_file.read_recording`).
        host: IPv4 address to listen on.
        port: TCP and UDP port; 0 picks a free one.
        speed: replay speed (2 = twice as fast); header times are scaled alike.
        loop: start again after the last frame, one mean frame period later.
        spin_s: how long before each frame to stop sleeping and yield instead (wall-clock
            precision); 0 under a virtual clock.
        epoch_offset: header time = this + loop time (default: wall clock at start).

    Raises:
        MocapError: the port cannot be bound, or ``speed`` is not positive.
    """
    server = ReplayVrpnServer(
        script,
        host=host,
        port=port,
        speed=speed,
        loop=loop,
        spin_s=spin_s,
        epoch_offset=epoch_offset,
    )
    async with run_service(server._serve, name="vrpn replay", stop=server._close):
        yield server


def replayed_bodies(config: StationConfig) -> PoseSource | None:
    """A pose source for the ``sim.bodies`` that follow a recording, or None if none does.

    Each such body plays its recording's poses of the tracker with its own name — or of the
    recording's only tracker — from the moment the source is first asked (the world's start),
    holding the first pose before and the last one after. The recording is taken to be in the
    mocap frame this configuration describes (``mocap.axes``).

    Raises:
        ConfigError: a recording cannot be read or has no such body; one line naming the key.
    """
    axes = AxisMap.from_config(config.mocap)
    base = Path(config.source).parent
    tracks: list[tuple[str, BodyTrack]] = []
    for index, body in enumerate(config.sim.bodies):
        if body.replay is None:
            continue
        where = f"{config.source}: sim.bodies[{index}].replay"
        path = Path(body.replay) if Path(body.replay).is_absolute() else base / body.replay
        try:
            script = read_recording(path)
            device = body.name if len(script.devices) != 1 else script.devices[0]
            tracks.append((body.name, BodyTrack.from_script(script, device, axes)))
        except (MocapError, DecodeError) as exc:
            raise ConfigError(f"{where}: {exc}") from exc
    if not tracks:
        return None
    start: list[float] = []

    def source(now: float) -> Iterable[tuple[str, Vec3, Quat]]:
        if not start:
            start.append(now)
        t = now - start[0]
        return [(name, *track.pose_at(t)) for name, track in tracks]

    return source


def with_replayed_bodies(config: StationConfig, source: PoseSource) -> PoseSource:
    """``source`` with the ``sim.bodies`` that follow a recording moving as recorded.

    A replayed body replaces ``source``'s entry of the same name (a static one, say).

    Raises:
        ConfigError: as :func:`replayed_bodies`.
    """
    replayed = replayed_bodies(config)
    if replayed is None:
        return source

    def overlaid(now: float) -> Iterable[tuple[str, Vec3, Quat]]:
        moving = list(replayed(now))
        names = {body for body, _position, _quat in moving}
        return [pose for pose in source(now) if pose[0] not in names] + moving

    return overlaid
