"""A virtual-time asyncio event loop: the same code, as fast as the CPU allows.

Lockstep runs (``swarmctl fly --sim --lockstep``, regression flights in CI) must exercise the
real station code — its TaskGroup, its timers, its loopback VRPN socket — but without waiting
for the wall clock. ``VirtualTimeLoop`` keeps a simulated ``time()``. Whenever the loop would
block waiting for the next timer, it first polls real IO without waiting; if nothing is ready it
jumps its clock to that timer instead of sleeping. Real IO on loopback (the simulated VRPN
server and our client) is delivered by the kernel as soon as it is sent, so it is always seen by
the poll that follows.

Work handed to threads would make virtual time race ahead of the thread, so lockstep runs keep
the simulated dongle's blocking calls inline (see ``swarmctl.radio`` executors). When nothing at
all is scheduled, the loop blocks on real IO exactly like a normal loop (a thread may still
wake it through the loop's self-pipe).

``advance_to(deadline)`` is the shortcut for code that would otherwise ``sleep`` until
``deadline`` (the inline dongle catching up with its simulated transfer time): when no callback
is ready, no real IO is waiting and no timer falls before the deadline, that sleep could only
end in a clock jump, so the clock jumps at once and the caller goes on without the two loop
iterations, the timer and the IO poll a sleep costs. Anything that could run first makes it
decline, and the caller then sleeps as before.
"""

from __future__ import annotations

import asyncio
import heapq
import math
import selectors
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from collections.abc import Callable, Coroutine, Mapping

    from _typeshed import FileDescriptorLike

__all__ = ["VirtualTimeLoop", "run_lockstep"]

T = TypeVar("T")


class _VirtualTimeSelector(selectors.BaseSelector):
    """A selector that turns "wait up to t seconds" into "advance the virtual clock by t"."""

    def __init__(self, advance: Callable[[float], None]) -> None:
        self._real = selectors.DefaultSelector()
        self._advance = advance

    def register(
        self, fileobj: FileDescriptorLike, events: int, data: Any = None
    ) -> selectors.SelectorKey:
        return self._real.register(fileobj, events, data)

    def unregister(self, fileobj: FileDescriptorLike) -> selectors.SelectorKey:
        return self._real.unregister(fileobj)

    def modify(
        self, fileobj: FileDescriptorLike, events: int, data: Any = None
    ) -> selectors.SelectorKey:
        return self._real.modify(fileobj, events, data)

    def select(self, timeout: float | None = None) -> list[tuple[selectors.SelectorKey, int]]:
        ready = self._real.select(0)
        if ready:
            return ready
        if timeout is None:
            # Nothing is scheduled: only real IO (or a thread) can wake us, so wait for it.
            return self._real.select(None)
        # Advance even for a zero timeout: asyncio fires timers up to its clock resolution
        # early, and code that then finds "not yet" and waits a few ulps again must see the
        # clock move, or the loop spins on the same instant forever.
        self._advance(max(timeout, 0.0))
        return []

    def io_pending(self) -> bool:
        """Whether real IO is ready now (the events stay queued: asyncio's epoll is level)."""
        return bool(self._real.select(0))

    def close(self) -> None:
        self._real.close()

    def get_map(self) -> Mapping[FileDescriptorLike, selectors.SelectorKey]:
        return self._real.get_map()


class VirtualTimeLoop(asyncio.SelectorEventLoop):
    """An event loop whose ``time()`` is simulated and jumps to the next timer when idle."""

    def __init__(self, start: float = 0.0) -> None:
        self._virtual_now = float(start)
        self.idle_jumps = 0
        """How many times the clock jumped instead of sleeping (a measure of lockstep work)."""
        self.shortcuts = 0
        """How many sleeps ``advance_to`` replaced by an immediate jump."""
        self._virtual_selector = _VirtualTimeSelector(self._jump)
        super().__init__(selector=self._virtual_selector)

    def _jump(self, dt: float) -> None:
        # Always move forward by at least one representable step: a timer a few ulps ahead
        # would otherwise be "due" for asyncio but never reached by the clock (a busy loop).
        now = self._virtual_now
        self._virtual_now = max(now + dt, math.nextafter(now, math.inf))
        self.idle_jumps += 1

    def time(self) -> float:
        """The virtual monotonic time in seconds."""
        return self._virtual_now

    def advance_to(self, deadline: float) -> bool:
        """Jump the clock to ``deadline`` now if a sleep until then could do nothing else.

        That holds when no callback is ready, the loop is not stopping, no timer is due before
        ``deadline`` (or within the loop's clock resolution after it, as asyncio would fire it
        in the same iteration) and no real IO is waiting. Returns False, changing nothing,
        otherwise — the caller then sleeps as usual. A deadline in the past is True at once.
        """
        if deadline <= self._virtual_now:
            return True
        base: Any = self  # asyncio's own queues: private, untyped, stable across 3.11-3.13
        if base._ready or base._stopping:
            return False
        scheduled = base._scheduled
        while scheduled and scheduled[0]._cancelled:
            # What ``_run_once`` does with cancelled heads (and its count of them).
            heapq.heappop(scheduled)._scheduled = False
            base._timer_cancelled_count -= 1
        if scheduled and scheduled[0]._when < deadline + 2 * base._clock_resolution:
            return False
        if self._virtual_selector.io_pending():
            return False
        self._virtual_now = deadline
        self.shortcuts += 1
        return True


def run_lockstep(main: Coroutine[Any, Any, T], *, start: float = 0.0, debug: bool = False) -> T:
    """Run a coroutine to completion on a fresh ``VirtualTimeLoop`` (like ``asyncio.run``)."""
    with asyncio.Runner(loop_factory=lambda: VirtualTimeLoop(start), debug=debug) as runner:
        return runner.run(main)
