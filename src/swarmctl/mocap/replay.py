"""What a VRPN recording says, as a replayable script of timed frames (pure).

A recording is a VRPN log file (``mocap.codec._logfile``): descriptions, user messages and —
in our own recordings — a receive mark before each read. :func:`parse_recording` resolves
every message's ids to names through the recorded descriptions (a later description of an id
replaces the earlier one, as after a reconnect) and groups the messages into **frames**, the
units a replay sends at once:

* with receive marks, one frame per recorded read, due at its receive time, so a replay
  reproduces the inter-arrival times the recorder saw;
* without them (a log written by VRPN itself), one frame per distinct header time, due at
  that time: the pacing VRPN's own ``file:`` replay uses.

Frame times are seconds since the first frame. Pings, pongs and the marks themselves are not
replayed: a replay server answers live pings itself. :class:`BodyTrack` is one rigid body's
recorded poses, for a simulated body that follows a recording (``sim.bodies[].replay``).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from swarmctl.errors import DecodeError
from swarmctl.mocap.codec import (
    ACCELERATION_TYPE,
    PING_TYPE,
    PONG_TYPE,
    POS_QUAT_TYPE,
    VELOCITY_TYPE,
    NamePayload,
    PosQuatPayload,
    SystemType,
)
from swarmctl.mocap.codec._logfile import RECEIVED_TYPE, LogDecoder, ReceiveMark

if TYPE_CHECKING:
    from collections.abc import Iterable

    from swarmctl.mocap.codec import Quat
    from swarmctl.mocap.codec._logfile import LogEntry
    from swarmctl.mocap.frames import AxisMap
    from swarmctl.model import Vec3

__all__ = [
    "LOW_LATENCY_TYPES",
    "BodyTrack",
    "ReplayFrame",
    "ReplayMessage",
    "ReplayScript",
    "parse_recording",
    "script_from_entries",
]

#: Types a server sends low-latency (by UDP when it can, vrpn.md §8); the rest go reliable.
LOW_LATENCY_TYPES = frozenset({POS_QUAT_TYPE, VELOCITY_TYPE, ACCELERATION_TYPE})
_NOT_REPLAYED = frozenset({PING_TYPE, PONG_TYPE, RECEIVED_TYPE})


@dataclass(frozen=True, slots=True)
class ReplayMessage:
    """One recorded user message, by name; ``header_s`` is its header time minus the first
    frame's (so a replay can restamp it on its own clock, keeping the differences)."""

    device: str
    type_name: str
    payload: bytes
    header_s: float


@dataclass(frozen=True, slots=True)
class ReplayFrame:
    """The messages a replay sends together, ``at_s`` seconds after the first frame."""

    at_s: float
    messages: tuple[ReplayMessage, ...]


@dataclass(frozen=True, slots=True)
class ReplayScript:
    """A parsed recording."""

    frames: tuple[ReplayFrame, ...]
    devices: tuple[str, ...]
    """Sender names of the replayed messages, in order of first appearance."""
    paced_by: Literal["receive", "header"]
    """``receive``: our recording's receive marks; ``header``: VRPN's header times."""
    unresolved: int = 0
    """User messages dropped because their sender or type was never described."""
    truncated_bytes: int = 0
    """Bytes of an unfinished last entry (a recording cut short), ignored."""

    @property
    def duration_s(self) -> float:
        """Time from the first frame to the last."""
        return self.frames[-1].at_s if self.frames else 0.0

    @property
    def period_s(self) -> float:
        """The mean time between frames (the pause a looping replay leaves after the last)."""
        if len(self.frames) < 2:
            return 0.01
        return self.duration_s / (len(self.frames) - 1)

    @property
    def messages(self) -> int:
        """User messages in all frames."""
        return sum(len(frame.messages) for frame in self.frames)


def parse_recording(data: bytes) -> ReplayScript:
    """Parse a whole recording file's bytes.

    Raises:
        DecodeError: not a VRPN log (bad cookie), a corrupt entry header, or no message to
            replay in it.
    """
    decoder = LogDecoder()
    entries = decoder.feed(data)
    if decoder.cookie is None:
        raise DecodeError(f"VRPN log: expected a 24-byte cookie, got {len(data)} bytes")
    return script_from_entries(entries, truncated_bytes=decoder.buffered)


def script_from_entries(entries: Iterable[LogEntry], *, truncated_bytes: int = 0) -> ReplayScript:
    """Resolve names and group the messages of ``entries`` into frames (see the module doc).

    Raises:
        DecodeError: a description does not decode, or nothing is left to replay.
    """
    entries = list(entries)
    senders: dict[int, str] = {}
    types: dict[int, str] = {}
    has_marks = False
    for entry in entries:  # a first pass: are there marks? (their type is described first)
        if entry.type_id == SystemType.TYPE_DESCRIPTION and entry.payload.endswith(b"\0"):
            has_marks = has_marks or NamePayload.decode(entry.payload).name == RECEIVED_TYPE
    groups: list[tuple[float, list[tuple[str, str, bytes, float]]]] = []
    devices: dict[str, None] = {}
    unresolved = 0
    # Header times relative to a whole second of the file, so that differences keep their
    # microseconds (an epoch time as one double only resolves about 0.2 µs).
    base_sec = next((e.sec for e in entries if e.type_id >= 0), 0)
    for entry in entries:
        type_id = entry.type_id
        if type_id < 0:
            if type_id == SystemType.SENDER_DESCRIPTION:
                senders[entry.sender_id] = NamePayload.decode(entry.payload).name
            elif type_id == SystemType.TYPE_DESCRIPTION:
                types[entry.sender_id] = NamePayload.decode(entry.payload).name
            continue
        device, type_name = senders.get(entry.sender_id), types.get(type_id)
        if device is None or type_name is None:
            unresolved += 1
            continue
        stamp = (entry.sec - base_sec) + entry.usec * 1e-6
        if type_name == RECEIVED_TYPE:
            groups.append((ReceiveMark.decode(entry.payload).received_at, []))
            continue
        if type_name in _NOT_REPLAYED:
            continue
        if has_marks:
            if not groups:
                unresolved += 1
                continue
        elif not groups or groups[-1][0] != stamp:
            groups.append((stamp, []))
        groups[-1][1].append((device, type_name, entry.payload, stamp))
        devices.setdefault(device)
    groups = [group for group in groups if group[1]]
    if not groups:
        raise DecodeError("VRPN log: expected tracker messages to replay, found none")
    start_at, start_header = groups[0][0], groups[0][1][0][3]
    frames = tuple(
        ReplayFrame(
            at - start_at,
            tuple(ReplayMessage(d, t, p, stamp - start_header) for d, t, p, stamp in messages),
        )
        for at, messages in groups
    )
    return ReplayScript(
        frames,
        tuple(devices),
        "receive" if has_marks else "header",
        unresolved=unresolved,
        truncated_bytes=truncated_bytes,
    )


@dataclass(frozen=True, slots=True)
class BodyTrack:
    """One rigid body's recorded poses in the world frame: ``pose_at(t)`` holds the newest
    sample at or before ``t`` (seconds since the first frame), as a mocap client would."""

    times: tuple[float, ...]
    positions: tuple[Vec3, ...]
    quaternions: tuple[Quat, ...]

    @classmethod
    def from_script(
        cls, script: ReplayScript, device: str, axes: AxisMap, sensor: int = 0
    ) -> BodyTrack:
        """The Pos_Quat reports of ``device``/``sensor``, mapped to the world frame by ``axes``.

        Raises:
            DecodeError: the recording has no such body (the message names the ones it has).
        """
        times: list[float] = []
        positions: list[Vec3] = []
        quaternions: list[Quat] = []
        for frame in script.frames:
            for message in frame.messages:
                if message.device != device or message.type_name != POS_QUAT_TYPE:
                    continue
                report = PosQuatPayload.decode(message.payload)
                if report.sensor != sensor:
                    continue
                times.append(frame.at_s)
                positions.append(axes.vector(report.pos))
                quaternions.append(axes.quaternion(report.quat))
        if not times:
            known = ", ".join(script.devices) or "none"
            raise DecodeError(f"no Pos_Quat reports of {device!r} sensor {sensor}; bodies: {known}")
        return cls(tuple(times), tuple(positions), tuple(quaternions))

    @property
    def duration_s(self) -> float:
        """Time of the last sample."""
        return self.times[-1]

    def pose_at(self, t: float) -> tuple[Vec3, Quat]:
        """The newest sample at or before ``t``; the first before it starts, the last after."""
        index = max(0, bisect.bisect_right(self.times, t) - 1)
        return self.positions[index], self.quaternions[index]
