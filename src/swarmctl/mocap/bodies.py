"""Per-body pose bookkeeping: newest sample, rate, age, staleness and skipped samples (pure).

The seed thesis's ground station read VRPN through a buffer that a slow control loop drained
one old sample at a time, so under load it flew on poses that were ever further in the past
(seed.md). Here every body keeps only its **newest** pose. A sample replaced before anyone read
it is not queued but *counted* (``skipped``), so a slow consumer shows up in the statistics
instead of in the flight. Time is an argument (``now``/``received_at``, the event loop's
monotonic seconds, design.md lesson 4): VRPN has no idle timeout, so staleness is ours to
judge (vrpn.md §11, §14).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.errors import ConfigError

if TYPE_CHECKING:
    from collections.abc import Iterable

    from swarmctl.mocap.codec import Quat
    from swarmctl.model import Vec3

__all__ = ["BodyPose", "BodyStatistics", "BodyStore"]

#: Width of the sliding window the live rate is measured over.
RATE_WINDOW_S = 1.0
#: Arrival times kept per body for the live rate (enough for 1 s of a 1 kHz system).
ARRIVALS_KEPT = 1024


@dataclass(frozen=True, slots=True)
class BodyPose:
    """The newest pose of one rigid body, in the world frame (z up, yaw CCW about z).

    Attributes:
        name: the body name (the VRPN tracker, or ``Tracker0:2`` in sensors mode).
        position: metres.
        quaternion: (x, y, z, w).
        yaw_rad: heading from ``quaternion``, in (−π, π] (as
            :func:`~swarmctl.mocap.frames.yaw_from_quaternion`).
        timestamp: the server's header time of the report, Unix seconds (vrpn.md §9).
        received_at: when it arrived, on the event loop's monotonic clock.
        sequence: how many samples of this body arrived so far (1 for the first); a jump of
            more than one between two reads means samples were skipped.
    """

    name: str
    position: Vec3
    quaternion: Quat
    yaw_rad: float
    timestamp: float
    received_at: float
    sequence: int


@dataclass(frozen=True, slots=True)
class BodyStatistics:
    """What the operator sees about one body at one instant.

    Attributes:
        name: the body name.
        frames: samples received.
        rate_hz: arrival rate over the last second (0 with fewer than two samples in it).
        mean_rate_hz: arrival rate from the first sample to the last.
        age_ms: time since the newest sample, or None if none arrived yet.
        skipped: samples replaced by a newer one before anyone read them.
        stale: no sample for longer than the store's ``stale_after_s`` (or never one).
        max_gap_ms: the longest wait between two samples, the current wait included.
        pose: the newest pose, or None.
    """

    name: str
    frames: int
    rate_hz: float
    mean_rate_hz: float
    age_ms: float | None
    skipped: int
    stale: bool
    max_gap_ms: float
    pose: BodyPose | None


class _Track:
    """Everything the store keeps about one body."""

    __slots__ = ("arrivals", "first_at", "frames", "max_gap_s", "pose", "skipped")

    def __init__(self) -> None:
        self.pose: BodyPose | None = None
        self.frames = 0
        self.skipped = 0
        self.first_at = 0.0
        self.max_gap_s = 0.0
        self.arrivals: deque[float] = deque(maxlen=ARRIVALS_KEPT)


class BodyStore:
    """The newest pose of every body plus its statistics, driven by explicit times.

    Args:
        stale_after_s: a body with no sample for longer than this is stale.
        expected: bodies to list (as stale, never seen) before their first sample.

    Raises:
        ConfigError: ``stale_after_s`` is not positive.
    """

    def __init__(self, *, stale_after_s: float, expected: Iterable[str] = ()) -> None:
        if stale_after_s <= 0:
            raise ConfigError(f"stale_after_s: expected > 0, got {stale_after_s}")
        self.stale_after_s = stale_after_s
        self._tracks: dict[str, _Track] = {name: _Track() for name in expected}
        self._unread: set[str] = set()

    @property
    def names(self) -> tuple[str, ...]:
        """Every body known so far (expected ones first, then in order of first sample)."""
        return tuple(self._tracks)

    def update(
        self, name: str, position: Vec3, quaternion: Quat, timestamp: float, received_at: float
    ) -> BodyPose:
        """Store a new world-frame sample of ``name`` and return it as a :class:`BodyPose`.

        The previous pose is replaced whether or not it was read; if it was not, the body's
        ``skipped`` count goes up (newest sample wins, nothing is queued).
        """
        track = self._tracks.get(name)
        if track is None:
            track = self._tracks[name] = _Track()
        previous = track.pose
        unread = self._unread
        if previous is None:
            track.first_at = received_at
        else:
            gap = received_at - previous.received_at
            if gap > track.max_gap_s:
                track.max_gap_s = gap
            if name in unread:
                track.skipped += 1
        frames = track.frames = track.frames + 1
        x, y, z, w = quaternion  # yaw inline: this runs for every report (bench_vrpn_client)
        yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
        pose = BodyPose(name, position, quaternion, yaw, timestamp, received_at, frames)
        track.pose = pose
        track.arrivals.append(received_at)  # bounded deque; the window is cut when read
        unread.add(name)
        return pose

    def peek(self, name: str) -> BodyPose | None:
        """The newest pose of ``name`` without marking it read (for views and statistics)."""
        track = self._tracks.get(name)
        return None if track is None else track.pose

    def latest(self, name: str) -> BodyPose | None:
        """The newest pose of ``name``, marking it read; None before its first sample."""
        self._unread.discard(name)
        return self.peek(name)

    def mark_read(self, names: Iterable[str]) -> None:
        """Mark the current poses of ``names`` as read (a consumer took them)."""
        self._unread.difference_update(names)

    def is_stale(self, name: str, now: float) -> bool:
        """True when ``name`` has had no sample for longer than ``stale_after_s`` (or none)."""
        pose = self.peek(name)
        return pose is None or now - pose.received_at > self.stale_after_s

    def next_deadline(self, now: float) -> float | None:
        """When the next fresh body turns stale, or None if every body already is."""
        deadlines = [
            track.pose.received_at + self.stale_after_s
            for track in self._tracks.values()
            if track.pose is not None and now - track.pose.received_at <= self.stale_after_s
        ]
        return min(deadlines, default=None)

    def statistics(self, name: str, now: float) -> BodyStatistics:
        """The statistics of one body at ``now``.

        Raises:
            KeyError: ``name`` was neither expected nor ever seen.
        """
        track = self._tracks[name]
        pose = track.pose
        stale = self.is_stale(name, now)
        if pose is None:
            return BodyStatistics(name, 0, 0.0, 0.0, None, 0, True, 0.0, None)
        arrivals = track.arrivals
        horizon = now - RATE_WINDOW_S
        recent = [t for t in arrivals if t > horizon]
        rate = 0.0
        if len(recent) >= 2:
            # While stale, measure up to now so the rate decays instead of freezing.
            end = now if stale else recent[-1]
            if end > recent[0]:
                rate = (len(recent) - 1) / (end - recent[0])
        span = pose.received_at - track.first_at
        mean_rate = (track.frames - 1) / span if track.frames >= 2 and span > 0 else 0.0
        gap = max(track.max_gap_s, now - pose.received_at)
        return BodyStatistics(
            name=name,
            frames=track.frames,
            rate_hz=rate,
            mean_rate_hz=mean_rate,
            age_ms=(now - pose.received_at) * 1000.0,
            skipped=track.skipped,
            stale=stale,
            max_gap_ms=gap * 1000.0,
            pose=pose,
        )

    def snapshot(self, now: float) -> tuple[BodyStatistics, ...]:
        """The statistics of every known body at ``now``, in :attr:`names` order."""
        return tuple(self.statistics(name, now) for name in self._tracks)
