"""Operator commands (from keys, scripts or gestures) and the pure key → command parser.

The UI never calls the station: it turns key presses into these frozen commands and puts them
on a queue (design.md lesson 13). ``vehicle=None`` means "all vehicles" (or "the selected
vehicle" once the station has resolved the selection).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "KEY_HELP",
    "NUDGE_STEP_M",
    "Command",
    "EmergencyStop",
    "GoTo",
    "Land",
    "Nudge",
    "Quit",
    "Select",
    "SelectStep",
    "StartTrajectory",
    "Takeoff",
    "ToggleFollow",
    "parse_key",
]

#: Setpoint change per arrow / PageUp / PageDown press.
NUDGE_STEP_M = 0.1


@dataclass(frozen=True, slots=True)
class Takeoff:
    """Take off to the configured height over the current position (or the start spot)."""

    vehicle: str | None = None


@dataclass(frozen=True, slots=True)
class Land:
    """Descend at the landing speed, cut the motors near the floor, then ground."""

    vehicle: str | None = None


@dataclass(frozen=True, slots=True)
class GoTo:
    """Fly to a position (metres, world frame) at no more than the configured speed."""

    x: float
    y: float
    z: float
    vehicle: str | None = None
    yaw_deg: float | None = None


@dataclass(frozen=True, slots=True)
class Nudge:
    """Move the setpoint by a small offset (arrow keys)."""

    dx: float = 0.0
    dy: float = 0.0
    dz: float = 0.0
    vehicle: str | None = None


@dataclass(frozen=True, slots=True)
class EmergencyStop:
    """Motors off at once; the vehicle stays locked until reset."""

    vehicle: str | None = None


@dataclass(frozen=True, slots=True)
class ToggleFollow:
    """Switch follow-the-leader (the seed's hand mode) on or off."""


@dataclass(frozen=True, slots=True)
class Select:
    """Select vehicle number ``index`` (1-based as on the keyboard); None selects all."""

    index: int | None


@dataclass(frozen=True, slots=True)
class SelectStep:
    """Select the next (``step`` 1) or previous (-1) vehicle in config order, wrapping around.

    The number keys reach only vehicles 1-9; Tab and Shift-Tab reach every vehicle of a large
    swarm. From "all", the next is the first vehicle and the previous the last.
    """

    step: int


@dataclass(frozen=True, slots=True)
class Quit:
    """First press: land everything, then exit. ``immediate``: stop the motors now and exit."""

    immediate: bool = False


@dataclass(frozen=True, slots=True)
class StartTrajectory:
    """Upload a trajectory (Crazyswarm2-style CSV, docs/trajectories.md) and fly it.

    ``csv_text`` is the file's text and ``source`` its name (for messages and the log): the
    station parses it and, in onboard mode, uploads it to each vehicle's trajectory memory
    before the start. ``relative``: from where each vehicle hovers; ``reversed``: backwards;
    ``time_scale``: that many times slower.
    """

    csv_text: str
    source: str
    vehicle: str | None = None
    relative: bool = True
    reversed: bool = False
    time_scale: float = 1.0


Command = (
    Takeoff
    | Land
    | GoTo
    | Nudge
    | EmergencyStop
    | ToggleFollow
    | Select
    | SelectStep
    | Quit
    | StartTrajectory
)

#: The key map shown in the UI footer and in the user guide.
KEY_HELP: tuple[tuple[str, str], ...] = (
    ("t", "take off"),
    ("l", "land"),
    ("space", "emergency stop all"),
    ("1-9", "select vehicle"),
    ("Tab S-Tab", "next / previous vehicle"),
    ("a", "all vehicles"),
    ("arrows PgUp PgDn", "nudge setpoint"),
    ("f", "follow on/off"),
    ("q", "quit (land, then exit; again: stop now)"),
)

_NUDGES = {
    "up": Nudge(dx=NUDGE_STEP_M),
    "down": Nudge(dx=-NUDGE_STEP_M),
    "left": Nudge(dy=NUDGE_STEP_M),
    "right": Nudge(dy=-NUDGE_STEP_M),
    "pageup": Nudge(dz=NUDGE_STEP_M),
    "pagedown": Nudge(dz=-NUDGE_STEP_M),
}


def parse_key(key: str) -> Command | None:
    """Map one key name (``"t"``, ``"space"``, ``"up"``, ``"3"`` …) to a command, or None.

    Commands that act on "the selection" carry ``vehicle=None``; the station applies its
    current selection. ``q`` always parses as a graceful quit; the station upgrades a second
    quit to an immediate one.
    """
    key = key.lower()
    simple: dict[str, Command] = {
        "t": Takeoff(),
        "l": Land(),
        "space": EmergencyStop(),
        " ": EmergencyStop(),
        "f": ToggleFollow(),
        "a": Select(None),
        "tab": SelectStep(1),
        "s-tab": SelectStep(-1),
        "q": Quit(),
    }
    if key in simple:
        return simple[key]
    if key in _NUDGES:
        return _NUDGES[key]
    if len(key) == 1 and "1" <= key <= "9":
        return Select(int(key))
    return None
