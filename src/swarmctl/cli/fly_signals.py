"""How ``swarmctl fly`` ends on a signal: one rule for SIGINT, SIGTERM, SIGHUP and SIGQUIT.

A closed terminal or a dropped SSH session sends SIGHUP, Ctrl-\\ sends SIGQUIT, a service
manager SIGTERM, Ctrl-C SIGINT; in the terminal UI (raw mode) Ctrl-C is a key press, which the
UI hands here as a SIGINT. Every one of them follows ``ExitRule``, the same with or without UI:

- the first lands every airborne vehicle, bounded by ``flight.quit_timeout_s``, then exits;
- the second stops the motors at once; the safety stop that follows always completes;
- later ones are noted and change nothing (nothing may cut the safety stop short).

Before the station flies (connecting), a signal ends the run at once: nothing is airborne.
The exit code is 128 + the first signal's number: 130 (INT), 143 (TERM), 129 (HUP), 131 (QUIT).
"""

from __future__ import annotations

import enum
import signal
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import asyncio

    from swarmctl.station import Station

__all__ = ["EXIT_SIGNALS", "ExitRule", "Reaction", "SignalExits", "signal_exit_code"]

#: The signals that end a flight by the rule above.
EXIT_SIGNALS: tuple[signal.Signals, ...] = (
    signal.SIGINT,
    signal.SIGTERM,
    signal.SIGHUP,
    signal.SIGQUIT,
)


def signal_exit_code(signum: int) -> int:
    """The shell's code for "ended by signal ``signum``": 128 + its number."""
    return 128 + signum


class Reaction(enum.Enum):
    """What one signal asks the station for."""

    LAND = "land every airborne vehicle, then exit"
    STOP_NOW = "stop the motors now"
    NOTHING = "nothing more: the stop is under way"


@dataclass(slots=True)
class ExitRule:
    """The signal rule (module docstring): first lands, second stops, later ones are noted."""

    first: int | None = None
    count: int = 0

    def on_signal(self, signum: int) -> Reaction:
        """Count one signal and say what it asks for."""
        self.count += 1
        if self.first is None:
            self.first = signum
            return Reaction.LAND
        return Reaction.STOP_NOW if self.count == 2 else Reaction.NOTHING

    @property
    def exit_code(self) -> int | None:
        """The exit code the first signal gives the process (None without a signal)."""
        return None if self.first is None else signal_exit_code(self.first)


class SignalExits:
    """The rule wired to the event loop and the station of one ``fly`` run."""

    def __init__(self) -> None:
        self.rule = ExitRule()
        self.station: Station | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._task: asyncio.Task[object] | None = None

    @property
    def exit_code(self) -> int | None:
        """128 + the first signal's number, or None when no signal came."""
        return self.rule.exit_code

    @property
    def first_name(self) -> str | None:
        """``SIGTERM`` …: the first signal's name."""
        first = self.rule.first
        return None if first is None else signal.Signals(first).name

    def install(self, loop: asyncio.AbstractEventLoop, task: asyncio.Task[object]) -> None:
        """Handle every exit signal on ``loop``; before the station flies, cancel ``task``."""
        self._loop, self._task = loop, task
        for signum in EXIT_SIGNALS:
            loop.add_signal_handler(signum, self.handle, int(signum))

    def handle(self, signum: int) -> None:
        """React to one signal (or the UI's Ctrl-C) by the rule."""
        reaction = self.rule.on_signal(signum)
        name = signal.Signals(signum).name
        station = self.station
        if station is not None and station.request_quit(
            immediate=reaction is not Reaction.LAND, reason=name
        ):
            if reaction is Reaction.LAND:
                limit = station.config.flight.quit_timeout_s
                _say(f"{name}: landing every vehicle (at most {limit:g} s), then exit; "
                     "send it again to stop the motors now")  # fmt: skip
            elif reaction is Reaction.STOP_NOW:
                _say(f"{name} again: stopping the motors now")
            else:
                _say(f"{name}: the safety stop is already under way")
            return
        # Not flying yet (loading, connecting): nothing is airborne, end the run now.
        if self._task is not None and reaction is Reaction.LAND:
            self._task.cancel()


def _say(text: str) -> None:
    print(f"swarmctl: {text}", file=sys.stderr, flush=True)
