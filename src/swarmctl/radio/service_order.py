"""Which vehicle (or broadcast) a dongle serves next: the scheduler's policy, without the IO.

The order (``swarmctl.radio.scheduler`` explains why): emergency → mocap frames → keep-alive
overdue → (nothing while unicasts are held for the next frame) → setpoint-level work, oldest
waiting first, ties to the vehicle served longest ago → param/log traffic and reply polls in
one rotation, in bursts → idle polls when due. Pure: it reads the links' engines with a ``now``
argument and keeps only the rotation's cursor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.radio.link.config import Priority

if TYPE_CHECKING:
    import asyncio
    from collections.abc import Sequence

    from swarmctl.radio.base import RadioTarget
    from swarmctl.radio.frames import PendingFrame
    from swarmctl.radio.link import VehicleLink

__all__ = ["Broadcast", "ServiceOrder"]

# Plain ints: compared several times per link before every transaction. ``choose`` over 10
# saturated links takes 15 µs with them and 32 µs with ``Priority`` members (best of 60 runs of
# tools/bench/bench_link_pick.py each way), at up to ~1400 transactions/s per dongle.
_EMERGENCY, _SETPOINT, _NORMAL = (
    int(Priority.EMERGENCY),
    int(Priority.SETPOINT),
    int(Priority.NORMAL),
)
_INF = float("inf")


@dataclass(slots=True, eq=False)
class Broadcast:
    """A no-ack packet waiting for the air (``RadioScheduler.broadcast``)."""

    target: RadioTarget
    raw: bytes
    repeat: int
    priority: int
    submitted: float
    done: asyncio.Future[None] | None = None


class ServiceOrder:
    """Picks the next link or broadcast for one dongle (see the module docstring)."""

    def __init__(self, links: Sequence[VehicleLink], burst: int) -> None:
        """Serve ``links``; param/log turns last up to ``burst`` transactions."""
        self._links = list(links)
        self._burst = burst
        self._cursor = 0
        self._last: int | None = None
        self._streak = 0

    def served(self, chosen: VehicleLink | Broadcast | PendingFrame) -> None:
        """Note what went on the air; anything else than the burst's link ends the burst."""
        last = self._last
        if last is not None and self._links[last] is not chosen:
            self._last = None

    def choose(
        self,
        now: float,
        head: Broadcast | None,
        frame: PendingFrame | None = None,
        *,
        hold: bool = False,
    ) -> VehicleLink | Broadcast | PendingFrame | None:
        """The next link, broadcast or frame, or None: idle.

        ``head`` is the oldest waiting broadcast, ``frame`` the oldest mocap frame with packets
        to send; ``hold`` keeps everything but emergencies, frames and overdue keep-alives
        waiting (the next frame is due before a unicast would end).
        """
        if head is not None and head.priority == _EMERGENCY:
            return head
        # One pass for the levels, the first emergency and the most overdue keep-alive: this
        # runs before every transaction, so it avoids the intermediate lists.
        links = self._links
        levels: list[int | None] = []
        emergency: VehicleLink | None = None
        overdue, overdue_at = None, now
        for link in links:
            engine = link.engine
            level = engine.level(now)
            levels.append(level)
            if level == _EMERGENCY and emergency is None:
                emergency = link
            due = engine.keepalive_due()
            if due <= overdue_at:
                overdue, overdue_at = link, due
        if emergency is not None:
            return emergency
        if frame is not None:
            return frame
        if overdue is not None:
            return overdue
        if hold:
            return None
        best: VehicleLink | None = None
        best_rank = (_INF, 0.0)
        if _SETPOINT in levels:
            for link, level in zip(links, levels, strict=True):
                if level == _SETPOINT:
                    rank = link.engine.setpoint_rank()
                    if rank < best_rank:
                        best, best_rank = link, rank
        if head is not None and head.submitted < best_rank[0]:
            return head
        if best is not None:
            return best
        # Param/log traffic and the polls that fetch its replies share one rotation: a vehicle
        # waiting for a reply must not starve behind another one's long queue.
        busy = [
            level == _NORMAL or (link.ready and link.engine.hungry(now))
            for link, level in zip(links, levels, strict=True)
        ]
        if any(busy):
            return self._rotate(busy)
        soonest, soonest_at = None, now
        for link in links:
            due = link.engine.poll_due(now)
            if due <= soonest_at:
                soonest, soonest_at = link, due
        return soonest

    def _rotate(self, eligible: list[bool]) -> VehicleLink | None:
        """Rotate over eligible links, in bursts of up to ``burst`` transactions.

        A burst saves the control transfers of an address/channel switch (≈1 ms each on a PA,
        crtp.md §12) when a vehicle has several packets in a row to exchange (a TOC download);
        setpoints, keep-alives and e-stops still preempt every single transaction.
        """
        count = len(eligible)
        last = self._last
        if last is not None and eligible[last] and self._streak < self._burst:
            self._streak += 1
            return self._links[last]
        for step in range(count):
            index = (self._cursor + step) % count
            if eligible[index]:
                self._cursor = (index + 1) % count
                self._last, self._streak = index, 1
                return self._links[index]
        return None
