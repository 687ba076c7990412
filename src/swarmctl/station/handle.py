"""``StationHandle``: what a flight script (or a test's driver) gets of a running station.

A script gives commands through the same core as the keys do (design.md lesson 13: the core
cannot tell a script from an operator), waits until every vehicle is ready, and writes notes
on the flight's timeline. It never sees the station object, its radios or its core.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.commands import Command
    from swarmctl.core.events import ScriptStep
    from swarmctl.model import SwarmSnapshot
    from swarmctl.radio.link.stats import LinkStatistics

__all__ = ["StationHandle"]


class StationHandle:
    """The command queues, readiness, notes and snapshots of one running station."""

    def __init__(
        self,
        commands: asyncio.Queue[Command],
        steps: asyncio.Queue[ScriptStep],
        ready: asyncio.Event,
        done: asyncio.Event,
        note: Callable[[str], None],
        snapshot: Callable[[], SwarmSnapshot | None],
        link_statistics: Callable[[], dict[str, LinkStatistics]],
    ) -> None:
        self.commands = commands
        """Operator commands, exactly as keys give them."""
        self._steps = steps
        self._ready = ready
        self._done = done
        self._note = note
        self.snapshot = snapshot
        """The newest snapshot (None until the first one)."""
        self.link_statistics = link_statistics
        """Each vehicle's link statistics now, by name."""

    async def give(self, step: ScriptStep) -> None:
        """Queue one scripted step for the core."""
        await self._steps.put(step)

    async def wait_ready(self, timeout_s: float) -> float:
        """Wait until every vehicle is ready to fly, at most ``timeout_s``; return the wait."""
        loop = asyncio.get_running_loop()
        started = loop.time()
        try:
            async with asyncio.timeout(timeout_s):
                await self._ready.wait()
        except TimeoutError:
            pass
        return loop.time() - started

    def note(self, text: str) -> None:
        """Put a note on the flight's timeline."""
        self._note(text)

    def finish(self) -> None:
        """End the flight now, as a second ``q`` would (the safety stop follows)."""
        self._done.set()
