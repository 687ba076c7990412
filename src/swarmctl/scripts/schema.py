"""Frozen, validated scripted flights: timed steps and the expectations checked afterwards.

``swarmctl.scripts.loader`` builds these from YAML (docs/scripts.md); the runner plays the
steps against a station and ``swarmctl.scripts.expectations`` judges the log. Times (``at``)
are seconds of station time since the simulated world opened (in lockstep runs, from 0).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Mapping

    from swarmctl.commands import Command
    from swarmctl.config.schema import FaultConfig
    from swarmctl.model import Vec3
    from swarmctl.scripts.randomize import FaultGenerator

__all__ = [
    "EXPECTATION_KINDS",
    "CommandStep",
    "Expectation",
    "FaultStep",
    "HandWaypoint",
    "MocapFaultStep",
    "Script",
    "Step",
]


@dataclass(frozen=True, slots=True)
class CommandStep:
    """Give the station an operator command (``takeoff``, ``land``, ``goto``, ``key`` …)."""

    at: float
    command: Command
    index: int = 0
    """Position in the script's ``steps`` list (for messages)."""
    follow: bool | None = None
    """For ``follow: on|off``: the wanted follow mode (the runner toggles only when it differs)."""


@dataclass(frozen=True, slots=True)
class FaultStep:
    """A simulator fault at a fixed time, merged into ``sim.faults`` before the world is built."""

    at: float
    fault: FaultConfig
    index: int = 0
    """Position in the script's ``steps`` list (for messages)."""


@dataclass(frozen=True, slots=True)
class MocapFaultStep:
    """A mocap fault the runner sets off live on the simulated VRPN server.

    ``body`` None means the whole server stops (``server_stop``); otherwise that body is
    occluded (``mocap_dropout``).
    """

    at: float
    duration_s: float
    body: str | None
    index: int = 0
    """Position in the script's ``steps`` list (for messages)."""


Step = CommandStep | FaultStep | MocapFaultStep


@dataclass(frozen=True, slots=True)
class HandWaypoint:
    """Where the gesture body is at time ``at`` (positions and tilts interpolate linearly).

    ``tilt_toward_deg`` leans the hand's up axis toward the operator (−x), ``tilt_side_deg``
    toward +y; the gesture detector reads exactly these two angles (flight/gestures.py).
    """

    at: float
    position: Vec3
    tilt_toward_deg: float = 0.0
    tilt_side_deg: float = 0.0


#: Expectation kinds and what their ``value`` means (docs/scripts.md lists the options).
EXPECTATION_KINDS: Mapping[str, str] = MappingProxyType(
    {
        "rise_time_below": "seconds, worst axis of the step that starts after `after`",
        "settling_time_below": "seconds, worst axis, band `band_m` (default 0.05 m)",
        "overshoot_below": "metres, worst axis of that step",
        "max_tracking_error_below": "metres, in HOVER/GOTO/FOLLOW between `from` and `until`",
        "all_landed": "every named vehicle ends GROUNDED",
        "final_state": "every named vehicle ends in state `value`",
        "no_crash": "no named vehicle ever enters EMERGENCY",
        "state_change": "a change into state `value` between `from` and `until`",
        "no_stale_data": "mocap age while tracking stays below `value` ms",
        "stopped_before_exit": "the safety stop reached every named vehicle and the motors are off",
        "stop_confirmed": "a stop the vehicle acked (a takeover or the safety stop) in the window",
        "on_floor": "airborne (mocap z above 0.1 m) at `from`, on the floor from `until` on",
        "tracking_error_p95_below": "metres, 95th percentile in HOVER/GOTO/FOLLOW in the window",
    }
)


@dataclass(frozen=True, slots=True)
class Expectation:
    """One check over the flight's log, for ``vehicles`` (empty: every vehicle)."""

    kind: str
    value: float | str | bool
    vehicles: tuple[str, ...] = ()
    after: float = 0.0
    """``rise/settling/overshoot``: judge the first step that starts at or after this time."""
    window: tuple[float, float] | None = None
    """(from, until) in script time, for tracking error and state changes."""
    band_m: float = 0.05
    index: int = 0
    """Position in the script's ``expect`` list (for messages)."""

    def describe(self) -> str:
        """A short human description: kind, value, vehicles."""
        who = ",".join(self.vehicles) or "all"
        text = f"{self.kind} {self.value}" if not isinstance(self.value, bool) else self.kind
        if self.window is not None:
            text += f" in [{self.window[0]:g}, {self.window[1]:g}] s"
        elif self.after:
            text += f" after {self.after:g} s"
        return f"{text} ({who})"


def _no_lines() -> Mapping[str, int]:
    return MappingProxyType({})


@dataclass(frozen=True, slots=True)
class Script:
    """A whole scripted flight."""

    path: str
    config: str | None
    """The configuration file, resolved relative to the script; None: give it on the CLI."""
    duration_s: float
    seed: int | None
    steps: tuple[Step, ...]
    hand: tuple[HandWaypoint, ...] = ()
    expectations: tuple[Expectation, ...] = ()
    randomize: tuple[FaultGenerator, ...] = ()
    """Faults drawn anew for every run of a campaign (scripts/randomize.py)."""
    lines: Mapping[str, int] = field(default_factory=_no_lines, compare=False, repr=False)
    """Key path → line in the file (``steps[2]`` → 9), for the messages of ``bind_script``."""
