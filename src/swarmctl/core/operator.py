"""The operator's commands → flight events, with the selection and the two-step quit.

Pure: ``Operator.apply(command, leader)`` (``leader`` is the leader body's position, for the
follow toggle) returns a ``Decision`` — events for some vehicles or for all, notes for the
operator — and keeps the quit mode; the swarm core carries the decision out. Keys act on the
selected vehicle, or on all of them when none is selected (``a``). ``q`` lands everything that
flies and exits once all are on the floor; a second ``q`` stops the motors at once (the seed's
zero-setpoint quit). During a quit's landing only landing, stopping, selecting and quitting act:
a take-off, goto, nudge or follow — from a key, a script or a gesture (``allows``) — is refused.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from swarmctl.commands import (
    Command,
    EmergencyStop,
    GoTo,
    Land,
    Nudge,
    Quit,
    Select,
    SelectStep,
    StartTrajectory,
    Takeoff,
    ToggleFollow,
)
from swarmctl.errors import ConfigError
from swarmctl.flight.states import (
    EmergencyStopRequested,
    FlightEvent,
    FollowOff,
    FollowOn,
    GoToRequested,
    LandRequested,
    NudgeRequested,
    TakeoffRequested,
    TrajectoryRequested,
)
from swarmctl.flight.trajectory import parse_trajectory_csv

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.model import Vec3

__all__ = ["Decision", "Operator", "QuitMode"]

#: What still acts once a quit has begun: landing, stopping and selecting.
_WHILE_QUITTING = (Land, EmergencyStop, Quit, Select, SelectStep)
#: Swarm-wide flight events (a gesture's) refused once a quit has begun: each would fly a
#: landing vehicle up again or away.
_MOVES = (TakeoffRequested, GoToRequested, NudgeRequested, FollowOn, TrajectoryRequested)


class QuitMode(enum.Enum):
    """How far the operator has asked the station to go towards exiting."""

    RUNNING = "running"
    LANDING = "landing"
    """Land everything, then exit."""
    NOW = "now"
    """Stop the motors now and exit."""


@dataclass(frozen=True, slots=True)
class Decision:
    """What one command asks for."""

    events: tuple[tuple[int, FlightEvent], ...] = ()
    """(vehicle index, event) pairs; applied one by one, rejections become alerts."""
    broadcast: FlightEvent | None = None
    """An event for every vehicle that can take it (swarm-wide keys and gestures)."""
    notes: tuple[str, ...] = field(default_factory=tuple)
    """Messages for the operator (info level)."""


class Operator:
    """Selection, follow and quit state; turns commands into decisions."""

    def __init__(self, names: Sequence[str]) -> None:
        self.names = tuple(names)
        self.selected: int | None = None
        self.follow = False
        self.quit = QuitMode.RUNNING

    @property
    def selected_name(self) -> str | None:
        """The selected vehicle's name, or None when keys act on all."""
        return None if self.selected is None else self.names[self.selected]

    def _targets(self, vehicle: str | None) -> tuple[int, ...] | None:
        """Indices a command acts on; None means "all" (a broadcast)."""
        if vehicle is not None:
            return (self.names.index(vehicle),) if vehicle in self.names else ()
        if self.selected is not None:
            return (self.selected,)
        return None

    def _decide(self, vehicle: str | None, event: FlightEvent) -> Decision:
        targets = self._targets(vehicle)
        if targets is None:
            return Decision(broadcast=event)
        if not targets:
            return Decision(notes=(f"no vehicle called {vehicle!r}",))
        return Decision(events=tuple((i, event) for i in targets))

    def apply(self, command: Command, leader: Vec3 | None) -> Decision:
        """Decide what ``command`` does now; ``leader`` is the leader body's position."""
        if self.quit is not QuitMode.RUNNING and not isinstance(command, _WHILE_QUITTING):
            # A take-off (or a move) during a quit's landing would fly a vehicle up again.
            return Decision(notes=(f"quitting: {type(command).__name__} refused",))
        if isinstance(command, Takeoff):
            return self._decide(command.vehicle, TakeoffRequested())
        if isinstance(command, Land):
            return self._decide(command.vehicle, LandRequested())
        if isinstance(command, GoTo):
            target = (command.x, command.y, command.z)
            return self._decide(command.vehicle, GoToRequested(target, command.yaw_deg))
        if isinstance(command, Nudge):
            return self._decide(command.vehicle, NudgeRequested(command.dx, command.dy, command.dz))
        if isinstance(command, EmergencyStop):
            return self._decide(command.vehicle, EmergencyStopRequested())
        if isinstance(command, Select):
            return self._select(command.index)
        if isinstance(command, SelectStep):
            return self._select(self._stepped(command.step) + 1)
        if isinstance(command, ToggleFollow):
            return self._toggle_follow(leader)
        if isinstance(command, StartTrajectory):
            return self._trajectory(command)
        return self._quit(command)

    def allows(self, event: FlightEvent) -> bool:
        """Whether a swarm-wide ``event`` that no command asked for (a gesture) may act now.

        Once a quit has begun, a take-off, goto, nudge or follow is refused: it would fly a
        landing vehicle up again. Landing and the emergency stop always act.
        """
        return self.quit is QuitMode.RUNNING or not isinstance(event, _MOVES)

    def _select(self, index: int | None) -> Decision:
        if index is None:
            self.selected = None
            return Decision(notes=("keys act on all vehicles",))
        if not 1 <= index <= len(self.names):
            return Decision(notes=(f"there is no vehicle {index}",))
        self.selected = index - 1
        return Decision(notes=(f"keys act on {self.names[self.selected]}",))

    def _stepped(self, step: int) -> int:
        """The index ``step`` places from the selection (from "all": the first or the last)."""
        count = len(self.names)
        if self.selected is None:
            return 0 if step > 0 else count - 1
        return (self.selected + step) % count

    def _toggle_follow(self, leader: Vec3 | None) -> Decision:
        if self.follow:
            self.follow = False
            return Decision(broadcast=FollowOff(), notes=("follow off",))
        if leader is None:
            return Decision(notes=("follow needs the leader body in view",))
        self.follow = True
        return Decision(broadcast=FollowOn(leader), notes=("follow on",))

    def _trajectory(self, command: StartTrajectory) -> Decision:
        try:
            trajectory = parse_trajectory_csv(command.csv_text, command.source)
        except ConfigError as exc:
            return Decision(notes=(f"trajectory refused: {exc}",))
        if not command.time_scale > 0.0:
            return Decision(notes=(f"trajectory refused: time scale {command.time_scale:g}",))
        event = TrajectoryRequested(
            trajectory, command.relative, command.reversed, command.time_scale, command.source
        )
        return self._decide(command.vehicle, event)

    def _quit(self, command: Quit) -> Decision:
        if command.immediate or self.quit is not QuitMode.RUNNING:
            self.quit = QuitMode.NOW
            return Decision(notes=("quit: stopping the motors now",))
        self.quit = QuitMode.LANDING
        return Decision(
            broadcast=LandRequested(),
            notes=("quit: landing everything; quit again (q, or the signal again) to stop now",),
        )
