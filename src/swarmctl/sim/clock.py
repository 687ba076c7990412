"""Clocks for simulated hardware: how long a simulated USB transfer "takes".

A simulated transfer computes when it ends and calls ``clock.sleep_until(end)``. With a
``WallClock`` the calling thread really waits, so ``--sim`` runs feel like hardware; with a
``ManualClock`` the call returns at once and simulated time jumps forward instead, so tests run
as fast as the CPU allows and are deterministic (design.md lesson 4). The interface is two
methods on purpose: a lockstep runtime only has to supply ``now`` and ``sleep_until``.
"""

from __future__ import annotations

import threading
import time
from typing import TYPE_CHECKING, Protocol

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = ["ManualClock", "SimClock", "WallClock"]


class SimClock(Protocol):
    """The time source of simulated hardware, in seconds on a monotonic scale."""

    def now(self) -> float:
        """The current time."""
        ...

    def sleep_until(self, deadline: float) -> None:
        """Return once ``now() >= deadline`` (immediately if it already is)."""
        ...


class ManualClock:
    """Virtual time: ``sleep_until`` advances the clock instead of waiting.

    ``floor`` optionally ties the clock to another time source that only moves forward (for
    example the virtual asyncio loop's ``time``): ``now`` is never behind it. Safe to share
    between the threads of several simulated dongles.
    """

    def __init__(self, start: float = 0.0, *, floor: Callable[[], float] | None = None) -> None:
        self._now = float(start)
        self._floor = floor
        self._lock = threading.Lock()

    def now(self) -> float:
        """The current virtual time."""
        with self._lock:
            if self._floor is not None:
                self._now = max(self._now, self._floor())
            return self._now

    def sleep_until(self, deadline: float) -> None:
        """Jump to ``deadline`` when it lies ahead; never go backwards."""
        with self._lock:
            self._now = max(self._now, deadline)

    def advance(self, seconds: float) -> None:
        """Move time forward by ``seconds`` (a test or a lockstep driver stepping the world).

        Raises:
            ValueError: for a negative step (time never runs backwards).
        """
        if seconds < 0:
            raise ValueError(f"cannot advance a clock by {seconds} s")
        with self._lock:
            self._now += seconds


#: Longest wake-up lateness ``WallClock`` learns to sleep short by (larger is the host, not
#: the timer: a busy machine descheduling the thread is real delay and stays in the timing).
_MAX_LEAD_S = 0.3e-3
#: Lateness below this is rounding, not a timer (and keeps an exact clock exact).
_MIN_LEAD_S = 1e-6
#: Yields at most spent waiting out the lead (each is a system call of a few µs).
_MAX_YIELDS = 10_000
#: Weight of the newest wake-up in the running lateness estimate.
_LEAD_GAIN = 0.2


class WallClock:
    """Real time since construction; ``sleep_until`` blocks the calling thread.

    An OS sleep wakes late: on Linux about 50-100 µs after the time asked for (timer slack and
    the scheduler). A simulated transaction is two or three such sleeps of 0.2-1 ms, so waking
    late every time would make the dongle 5-15 % slower than its timing model. The clock
    therefore learns how late its sleeps wake (a running estimate, at most ``_MAX_LEAD_S``),
    sleeps that much short, and yields in a short loop until the deadline: transfers end at
    their modelled time, never before it.

    ``monotonic`` and ``sleep`` are injectable so the clock itself can be tested without
    sleeping.
    """

    def __init__(
        self,
        *,
        monotonic: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
        epoch: float | None = None,
    ) -> None:
        self._monotonic = monotonic
        self._sleep = sleep
        # ``epoch=0`` with ``monotonic=loop.time`` makes this clock read the event loop's own
        # time, so the simulated dongles, the fleet and the VRPN server share one time base.
        self._epoch = monotonic() if epoch is None else epoch
        self._lead = 0.0
        """Learnt wake-up lateness (s). Shared by the threads of all dongles: a lost update
        between two of them only delays the estimate by one sleep."""

    @property
    def lead_s(self) -> float:
        """How much shorter than asked the clock now sleeps (its wake-up lateness estimate)."""
        return self._lead

    def now(self) -> float:
        """Seconds since the clock was made."""
        return self._monotonic() - self._epoch

    def sleep_until(self, deadline: float) -> None:
        """Block until ``deadline``; a deadline in the past returns at once."""
        remaining = deadline - self.now()
        if remaining <= 0:
            return
        lead = self._lead
        asked = remaining - lead
        if asked > 0:
            before = self.now()
            self._sleep(asked)
            late = self.now() - (before + asked)
            learnt = min(lead + _LEAD_GAIN * (late - lead), _MAX_LEAD_S)
            self._lead = learnt if learnt >= _MIN_LEAD_S else 0.0
        if lead > 0.0:
            # The last few µs: yield (releasing the GIL) until the deadline. Bounded, so an
            # injected clock that does not move while yielding cannot hang here.
            for _ in range(_MAX_YIELDS):
                if self.now() >= deadline:
                    break
                self._sleep(0)
