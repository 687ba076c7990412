"""One clock for a swarm of simulated firmwares: advance the physics, fire every timer in order.

Firmware timers (log blocks, the high-level planner's 100 Hz tick, a delayed echo, a scheduled
fault) must fire at *their* time, with the physics standing exactly there: a log block sampled
10 ms late reports the state 10 ms late. The vehicles share one :class:`SimSwarm`, so no vehicle
may advance it on its own — it would step past another vehicle's pending timer. A
:class:`FirmwareTimeline` owns the advancing instead: ``advance(now)`` repeatedly picks the
earliest deadline of any attached :class:`TimedService`, integrates the swarm up to it, lets
the service act, and finally integrates up to ``now``. Nothing happens between calls, so a
timeline driven only by radio packets evaluates lazily and still gets every timer right.

Pure: time is the ``now`` argument (design.md lesson 4); callers serialise access.
"""

from __future__ import annotations

import heapq
from typing import TYPE_CHECKING, Protocol

from swarmctl.errors import SwarmctlError

if TYPE_CHECKING:
    from swarmctl.sim.swarm import SimSwarm

__all__ = ["FirmwareTimeline", "TimedService"]

#: Deadlines closer than this count as equal (sub-microsecond float noise of ms arithmetic).
_EPSILON = 1e-9
#: A service that keeps asking for the same instant is broken; stop instead of spinning.
_MAX_FIRINGS_PER_INSTANT = 1000


class TimedService(Protocol):
    """Something with timers: a simulated firmware, or the fleet's fault schedule."""

    def next_deadline(self) -> float | None:
        """The earliest time this service wants to act, or None when it has no timer."""
        ...

    def on_deadline(self, t: float) -> None:
        """Act on every timer due at or before ``t``; the swarm stands at ``t``."""
        ...


class FirmwareTimeline:
    """Advances one :class:`SimSwarm` and fires the timers of every attached service in order.

    Args:
        swarm: the shared physics.
    """

    def __init__(self, swarm: SimSwarm) -> None:
        self._swarm = swarm
        self._services: list[TimedService] = []
        self._now = swarm.t

    @property
    def swarm(self) -> SimSwarm:
        """The physics this timeline advances."""
        return self._swarm

    @property
    def now(self) -> float:
        """The latest time the timeline was advanced to."""
        return self._now

    def attach(self, service: TimedService) -> None:
        """Let ``service``'s timers fire from now on."""
        self._services.append(service)

    def advance(self, now: float) -> None:
        """Fire every timer due up to ``now`` at its own time, then integrate up to ``now``.

        A ``now`` earlier than the last one is a no-op: simulated time never runs backwards
        (two dongles may report arrivals a few microseconds out of order).

        Raises:
            SwarmctlError: a service keeps its deadline at an instant it has already handled.
        """
        if now <= self._now:
            return
        heap: list[tuple[float, int]] = []
        for index, service in enumerate(self._services):
            deadline = service.next_deadline()
            if deadline is not None and deadline <= now:
                heap.append((deadline, index))
        heapq.heapify(heap)
        firings = 0
        last_instant = -1.0
        while heap:
            deadline, index = heapq.heappop(heap)
            service = self._services[index]
            current = service.next_deadline()
            if current is None or current > now:
                continue  # the service changed its mind since it was queued
            if current > deadline + _EPSILON:
                heapq.heappush(heap, (current, index))
                continue
            instant = max(current, self._now)
            firings = firings + 1 if instant <= last_instant + _EPSILON else 0
            if firings > _MAX_FIRINGS_PER_INSTANT:
                raise SwarmctlError(f"sim: a firmware timer keeps firing at t={instant:.6f} s")
            last_instant = instant
            self._swarm.advance(instant)
            self._now = instant
            service.on_deadline(instant)
            following = service.next_deadline()
            if following is not None and following <= now:
                heapq.heappush(heap, (following, index))
        self._swarm.advance(now)
        self._now = now
