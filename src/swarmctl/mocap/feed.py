"""Frames for ``async for frame in mocap.frames()``: one per read, merged when the reader lags.

The seed's ground station drained a VRPN buffer one old sample at a time, so a slow loop flew
on ever older poses (seed.md). Here each consumer has one pending dict of *newest* poses: a
read that lands before the consumer took the previous one is merged into it (newer pose wins,
``reads`` counts the merge), so a frame is never older than the newest read and nothing
queues up. Superseded poses are counted as ``skipped`` by the
:class:`~swarmctl.mocap.bodies.BodyStore`, which this feed tells what each consumer took.
"""

from __future__ import annotations

import asyncio
import weakref
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Mapping

    from swarmctl.mocap.bodies import BodyPose, BodyStore

__all__ = ["FrameFeed", "FrameStream", "MocapFrame"]


@dataclass(frozen=True, slots=True)
class MocapFrame:
    """The bodies updated since the consumer's previous frame, each with its newest pose.

    Attributes:
        poses: body name → newest pose.
        received_at: loop time of the newest read merged into this frame.
        reads: how many reads (TCP segments or datagrams carrying reports) were merged; more
            than one means the consumer was slower than the stream.
    """

    poses: Mapping[str, BodyPose]
    received_at: float
    reads: int


class _Pending:
    """One consumer's poses not taken yet, merged newest-wins."""

    __slots__ = ("__weakref__", "poses", "reads", "received_at", "wakeup")

    def __init__(self) -> None:
        self.poses: dict[str, BodyPose] = {}
        self.reads = 0
        self.received_at = 0.0
        self.wakeup = asyncio.Event()


class FrameStream:
    """One consumer's async iterator of frames; ends when the feed closes.

    Cancelling a wait loses nothing: the pending poses stay for the next call. A stream that
    is dropped without :meth:`aclose` holds at most one pose per body and is garbage collected.
    """

    def __init__(self, feed: FrameFeed) -> None:
        self._feed = feed
        self._pending = _Pending()
        feed._consumers.add(self._pending)

    def __aiter__(self) -> FrameStream:
        return self

    async def __anext__(self) -> MocapFrame:
        pending = self._pending
        while not pending.poses:
            if self._feed.closed:
                raise StopAsyncIteration
            pending.wakeup.clear()
            await pending.wakeup.wait()
        frame = MocapFrame(MappingProxyType(pending.poses), pending.received_at, pending.reads)
        pending.poses = {}
        pending.reads = 0
        self._feed._store.mark_read(frame.poses)
        return frame

    async def aclose(self) -> None:
        """Stop receiving frames."""
        self._feed._consumers.discard(self._pending)


class FrameFeed:
    """Hands every read's updates to every :class:`FrameStream` (the client owns one)."""

    def __init__(self, store: BodyStore) -> None:
        self._store = store
        self._consumers: weakref.WeakSet[_Pending] = weakref.WeakSet()
        self.closed = False

    def stream(self) -> FrameStream:
        """A new consumer, receiving reads from now on."""
        return FrameStream(self)

    def publish(self, updates: dict[str, BodyPose], now: float) -> None:
        """Merge one read's updated poses into every consumer's pending frame and wake it."""
        if not updates:
            return
        for pending in self._consumers:
            pending.poses.update(updates)
            pending.reads += 1
            pending.received_at = now
            pending.wakeup.set()

    def close(self) -> None:
        """End every stream (after it has handed out what is pending)."""
        self.closed = True
        for pending in self._consumers:
            pending.wakeup.set()
