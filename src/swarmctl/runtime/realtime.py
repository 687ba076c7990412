"""A real-time event loop whose clock starts at zero when the run starts.

Every time in a run — the CSV's ``t_s``, the ``at_s`` of simulated faults, the VRPN server's
ticks, the simulated fleet's physics — is read from the event loop. Rebasing the loop's
monotonic clock to the start of the run makes those times mean "seconds since start" in real
runs exactly as they do in lockstep runs (whose virtual clock also starts at zero).
"""

from __future__ import annotations

import asyncio
import time
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from collections.abc import Coroutine

__all__ = ["RealTimeLoop", "run_realtime"]

T = TypeVar("T")


class RealTimeLoop(asyncio.SelectorEventLoop):
    """A normal selector event loop; ``time()`` counts from the loop's creation."""

    def __init__(self) -> None:
        self._t0 = time.monotonic()
        super().__init__()

    def time(self) -> float:
        """Seconds since the loop was created (monotonic)."""
        return time.monotonic() - self._t0


def run_realtime(main: Coroutine[Any, Any, T], *, debug: bool = False) -> T:
    """Run a coroutine on a fresh ``RealTimeLoop`` (like ``asyncio.run``)."""
    with asyncio.Runner(loop_factory=RealTimeLoop, debug=debug) as runner:
        return runner.run(main)
