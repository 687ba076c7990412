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


class WallClock:
    """Real time since construction; ``sleep_until`` blocks the calling thread.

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

    def now(self) -> float:
        """Seconds since the clock was made."""
        return self._monotonic() - self._epoch

    def sleep_until(self, deadline: float) -> None:
        """Block until ``deadline``; a deadline in the past returns at once."""
        remaining = deadline - self.now()
        if remaining > 0:
            self._sleep(remaining)
