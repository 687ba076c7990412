"""Where blocking dongle calls run: a worker thread per dongle, or inline on a virtual-time loop.

Real runs give every dongle one single-worker ``ThreadPoolExecutor`` (design.md lesson 8): the
event loop never blocks on pyusb and the dongle sees one caller at a time. That is the default.

Lockstep runs on ``swarmctl.runtime.VirtualTimeLoop`` cannot use threads — a thread would let
simulated time race ahead of the loop — so ``InlineExecutor`` runs each blocking call directly
on the loop thread and then lets the loop *sleep, in virtual time,* for as long as the
simulated transfer took. A simulated device charges that time on the clock it was given: every
transfer calls ``clock.sleep_until(end)``. ``LoopClock`` is the
clock for this: its ``now()`` is the loop's ``time()`` plus whatever the *calling task* has
been charged and not yet slept off. The charge is kept in a ``contextvars.ContextVar``, so each
asyncio task — one per dongle — has its own: two dongles run their transfers side by side in
virtual time instead of queueing behind one shared clock (which a single ``ManualClock`` with a
loop floor would do).
"""

from __future__ import annotations

import contextvars
import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeAlias

if TYPE_CHECKING:
    from collections.abc import Callable
    from concurrent.futures import ThreadPoolExecutor

__all__ = ["InlineExecutor", "LoopClock", "RadioExecutor"]

_clock_ids = itertools.count()


class LoopClock:
    """A simulated-hardware clock that follows the event loop's time, charged per task.

    ``now()`` = ``loop_time()`` plus the calling task's outstanding charge; ``sleep_until``
    never blocks, it only records the charge. Give it ``loop.time`` of a ``VirtualTimeLoop`` and
    pass ``clock.now`` as the ``InlineExecutor``'s ``device_time``. Any device model that takes a
    ``now()``/``sleep_until()`` clock can run on it.
    """

    def __init__(self, loop_time: Callable[[], float]) -> None:
        """Follow ``loop_time`` (normally ``asyncio.get_running_loop().time``)."""
        self._loop_time = loop_time
        self._ahead: contextvars.ContextVar[float] = contextvars.ContextVar(
            f"swarmctl-loop-clock-{next(_clock_ids)}", default=float("-inf")
        )

    def now(self) -> float:
        """The loop's time, or later while the calling task still owes simulated time."""
        return max(self._loop_time(), self._ahead.get())

    def sleep_until(self, deadline: float) -> None:
        """Charge the calling task up to ``deadline`` (no blocking: the loop sleeps it off)."""
        ahead = self._ahead
        if deadline > ahead.get() and deadline > self._loop_time():
            ahead.set(deadline)


@dataclass(frozen=True, slots=True)
class InlineExecutor:
    """Run a dongle's blocking calls on the loop thread (lockstep runs), then catch up in time.

    ``device_time`` is the simulated device's clock (``LoopClock.now``); after each call the
    caller sleeps, in loop time, until the loop has reached it. None = do not sleep (useful for
    a ``ManualClock`` that is not tied to the loop).
    """

    device_time: Callable[[], float] | None = None


#: What ``open_radio(..., executor=)`` accepts: None (a worker thread per dongle), a
#: ``ThreadPoolExecutor`` with one worker to adopt (it is shut down with the dongle), or an
#: ``InlineExecutor``.
RadioExecutor: TypeAlias = "ThreadPoolExecutor | InlineExecutor"
