"""Mocap frames waiting for the air: the newest per pipe, their drops, their age on the wire.

In onboard mode the station hands the scheduler one frame per mocap frame and dongle: the
packed positions or poses (crtp.md §5) that go to the broadcast address of one channel and
rate (``RadioScheduler.broadcast_frame``). A frame is worth something only until the next one
arrives, so:

* one frame per (channel, rate) is kept; a newer one discards whatever of the older one is still
  unsent, and the older one counts as *dropped* — frames never queue up behind each other;
* on a Crazyradio PA two consecutive packets of equal size share one bulk OUT, which the dongle
  sends as two halves (crtp.md §1.3; ``budget.out_transfers``, the same grouping the budget
  counts); in CR2 inline mode each OUT carries one packet;
* the *age on the wire* of a frame is ``now − stamp`` when the transfer with its last packet
  has been handed to the dongle (its air time follows within ≈0.3 ms, by the timing model);
* ``hold_until`` keeps unicast traffic from starting when it would still be on the dongle as the
  next frame is due: the frame period is learnt from the stamps, and a unicast's length from the
  longest of the last few (switches included, at most half a period). Frames then find the
  dongle free.

Pure bookkeeping over ``now`` arguments; the scheduler does the IO.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.radio.base import RadioTarget
from swarmctl.radio.broadcast_budget import out_transfers

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.model import DataRate

__all__ = ["FrameQueue", "FrameStatistics", "PendingFrame"]

#: Ages kept for the percentiles (a bounded sample: the newest ones).
AGE_SAMPLE_SIZE = 2048
#: Unicast transactions whose longest duration predicts the next one's.
_UNICAST_SAMPLE_SIZE = 16
#: A frame later than this share of the period past its expected time no longer holds unicasts.
_LATE_SHARE = 0.25
#: The longest unicast a hold makes room for, as a share of the frame period.
_LONGEST_HOLD_SHARE = 0.5
#: Stamp gaps longer than this are a pause in the stream, not its period.
_LONGEST_PERIOD_S = 1.0


@dataclass(slots=True, eq=False)
class PendingFrame:
    """The unsent rest of one frame on one pipe."""

    target: RadioTarget
    transfers: deque[bytes]
    """Bulk OUT payloads not yet handed to the dongle, in order."""
    stamp: float
    dropped: bool = False
    """Superseded (or a transfer failed) with packets unsent: it no longer counts as sent."""


@dataclass(frozen=True, slots=True)
class FrameStatistics:
    """Frames broadcast and dropped, and the age of the pose on the wire (seconds)."""

    frames_broadcast: int
    frames_dropped: int
    frame_age_p50_s: float | None
    frame_age_p99_s: float | None
    frame_age_max_s: float | None


class FrameQueue:
    """The newest frame per pipe and the statistics (see the module docstring)."""

    def __init__(self, *, inline: bool) -> None:
        """``inline``: the dongle carries one packet per OUT (CR2 inline mode)."""
        self._inline = inline
        self._pending: dict[tuple[int, DataRate], PendingFrame] = {}
        self._last_stamp: dict[tuple[int, DataRate], float] = {}
        self._period: dict[tuple[int, DataRate], float] = {}
        self._unicasts: deque[float] = deque(maxlen=_UNICAST_SAMPLE_SIZE)
        self._ages: deque[float] = deque(maxlen=AGE_SAMPLE_SIZE)
        self._max_age: float | None = None
        self.broadcast = 0
        self.dropped = 0

    def submit(
        self, channel: int, datarate: DataRate, packets: Sequence[bytes], stamp: float
    ) -> None:
        """Take a frame's encoded packets; an unsent older frame on the pipe is dropped."""
        key = (channel, datarate)
        older = self._pending.pop(key, None)
        if older is not None:
            older.dropped = True
            self.dropped += 1
        last = self._last_stamp.get(key)
        if last is not None and 0.0 < stamp - last <= _LONGEST_PERIOD_S:
            self._period[key] = stamp - last
        self._last_stamp[key] = stamp
        if not packets:
            return
        groups = out_transfers([len(raw) for raw in packets], inline=self._inline)
        transfers: deque[bytes] = deque()
        index = 0
        for group in groups:
            transfers.append(b"".join(packets[index : index + len(group)]))
            index += len(group)
        target = RadioTarget.broadcast(channel, datarate)
        self._pending[key] = PendingFrame(target, transfers, stamp)

    def head(self) -> PendingFrame | None:
        """The oldest frame with packets still to send, or None."""
        pending = self._pending
        if not pending:
            return None
        if len(pending) == 1:
            return next(iter(pending.values()))
        return min(pending.values(), key=lambda frame: frame.stamp)

    def take(self, frame: PendingFrame) -> bytes:
        """The frame's next transfer, now on its way (a frame whose last one is on its way
        is no longer pending: a newer frame then replaces nothing)."""
        raw = frame.transfers.popleft()
        if not frame.transfers:
            self._forget(frame)
        return raw

    def sent(self, frame: PendingFrame, now: float) -> None:
        """The transfer ``take`` gave is on the dongle; after the last one the frame is sent."""
        if frame.dropped or frame.transfers:
            return
        self.broadcast += 1
        age = now - frame.stamp
        self._ages.append(age)
        if self._max_age is None or age > self._max_age:
            self._max_age = age

    def failed(self, frame: PendingFrame) -> None:
        """A transfer of the frame failed: the rest is not worth sending, it is dropped."""
        self._forget(frame)
        if not frame.dropped:
            frame.dropped = True
            self.dropped += 1

    def _forget(self, frame: PendingFrame) -> None:
        key = (frame.target.channel, frame.target.datarate)
        if self._pending.get(key) is frame:
            del self._pending[key]

    def clear(self) -> None:
        """Forget every pending frame (the scheduler ended)."""
        self._pending.clear()

    # -- keeping the dongle free for the next frame ------------------------------------------

    def note_unicast(self, duration_s: float) -> None:
        """A unicast transaction took ``duration_s`` (switches and drain included)."""
        self._unicasts.append(duration_s)

    def hold_until(self, now: float) -> float | None:
        """Until when a unicast must wait so that it cannot delay the next frame, or None."""
        if not self._period or not self._unicasts:
            return None
        longest = max(self._unicasts)
        held: float | None = None
        for key, period in self._period.items():
            # A unicast longer than half a period (a lost packet's retries, a drain after it)
            # is not what the next one will take: holding for it would starve every unicast.
            needed = min(longest, _LONGEST_HOLD_SHARE * period)
            expected = self._last_stamp[key] + period
            if expected - needed < now < expected + _LATE_SHARE * period:
                until = expected + _LATE_SHARE * period
                held = until if held is None else min(held, until)
        return held

    def statistics(self) -> FrameStatistics:
        """The counters and the age percentiles over the newest ``AGE_SAMPLE_SIZE`` frames."""
        ages = sorted(self._ages)
        return FrameStatistics(
            frames_broadcast=self.broadcast,
            frames_dropped=self.dropped,
            frame_age_p50_s=_percentile(ages, 0.50),
            frame_age_p99_s=_percentile(ages, 0.99),
            frame_age_max_s=self._max_age,
        )


def _percentile(ordered: Sequence[float], share: float) -> float | None:
    """Nearest-rank percentile of sorted values (None when there are none)."""
    if not ordered:
        return None
    rank = max(1, -(-len(ordered) * share // 1))
    return ordered[int(rank) - 1]
