"""Flight states, the events that move a vehicle between them, and what the machine asks for.

The vocabulary of ``flight.machine`` (design.md lesson 5): ``FlightState`` is an ``Enum`` (the
seed's flight states were an enum too, so two can never be active at once — thesis §4.3.2),
events are frozen dataclasses grouped by where they come from, and the machine answers with
frozen actions and a per-tick setpoint *kind* instead of doing anything itself.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeAlias

from swarmctl.model import Alert

if TYPE_CHECKING:
    from swarmctl.flight.trajectory import Trajectory
    from swarmctl.model import Vec3

__all__ = [
    "Action",
    "Alert",
    "Arrived",
    "EmergencyStopRequested",
    "FlightEvent",
    "FlightState",
    "FollowOff",
    "FollowOn",
    "GeofenceBreach",
    "GoToRequested",
    "LandRequested",
    "Landed",
    "LevelDescendSetpoint",
    "LinkDropped",
    "LowBattery",
    "MocapFresh",
    "MocapLost",
    "MocapResumed",
    "MocapStale",
    "NudgeRequested",
    "OffSetpoint",
    "PoseSample",
    "PositionLoopSetpoint",
    "Reset",
    "SendStop",
    "Setpoint",
    "StateChanged",
    "TakeoffDone",
    "TakeoffRequested",
    "TrackingErrorTooLarge",
    "TrajectoryDone",
    "TrajectoryRequested",
]


class FlightState(enum.Enum):
    """Where one vehicle is in its flight (seed.md "flight states", plus the failsafes)."""

    GROUNDED = "grounded"
    """On the floor; zero setpoints are sent (they also clear the firmware's thrust lock)."""
    TAKEOFF = "takeoff"
    """Climbing along the take-off ramp over the spot it took off from."""
    HOVER = "hover"
    """Holding a position setpoint."""
    GOTO = "goto"
    """Flying a speed-limited straight line to a target."""
    FOLLOW = "follow"
    """Holding a fixed offset from the leader body (the seed's hand mode)."""
    TRAJECTORY = "trajectory"
    """Flying an uploaded trajectory (onboard: the vehicle's own planner flies it)."""
    LANDING = "landing"
    """Descending at the landing speed; the motors are cut below the cut-off height."""
    FAILSAFE = "failsafe"
    """Mocap is stale: level attitude, thrust a little under hover, descending blind."""
    EMERGENCY = "emergency"
    """Motors off and locked until an explicit Reset."""


@dataclass(frozen=True, slots=True)
class PoseSample:
    """The newest mocap pose of one vehicle and the (monotonic) time it was received."""

    position: Vec3
    yaw_rad: float
    t_s: float


class FlightEvent:
    """Base of every event a ``FlightMachine`` accepts (subclasses are frozen dataclasses)."""

    __slots__ = ()


# --- from keys, scripts and gestures ------------------------------------------------------


@dataclass(frozen=True, slots=True)
class TakeoffRequested(FlightEvent):
    """Climb over the current spot to ``height_m`` (None: the configured take-off height)."""

    height_m: float | None = None


@dataclass(frozen=True, slots=True)
class LandRequested(FlightEvent):
    """Descend where the vehicle is, at the landing speed, then cut the motors."""


@dataclass(frozen=True, slots=True)
class GoToRequested(FlightEvent):
    """Fly to ``target`` (world frame, metres) no faster than the goto speed."""

    target: Vec3
    yaw_deg: float | None = None
    """Yaw to hold on arrival (CCW positive, like the mocap); None keeps the current one."""


@dataclass(frozen=True, slots=True)
class NudgeRequested(FlightEvent):
    """Shift the current setpoint (hover target, goto target or follow offset) by an offset."""

    dx: float = 0.0
    dy: float = 0.0
    dz: float = 0.0


@dataclass(frozen=True, slots=True)
class FollowOn(FlightEvent):
    """Start following the leader, keeping today's offset from it (``leader`` = its position)."""

    leader: Vec3


@dataclass(frozen=True, slots=True)
class FollowOff(FlightEvent):
    """Stop following and hover where the setpoint is now."""


@dataclass(frozen=True, slots=True)
class TrajectoryRequested(FlightEvent):
    """Fly ``trajectory`` from now: ``relative`` to where the vehicle hovers (else as given),
    ``reversed``, ``time_scale`` times slower (crtp.md §6 start_trajectory)."""

    trajectory: Trajectory
    relative: bool = True
    reversed: bool = False
    time_scale: float = 1.0
    name: str = "trajectory"
    """What the log calls it (the file it came from)."""


@dataclass(frozen=True, slots=True)
class EmergencyStopRequested(FlightEvent):
    """Motors off at once; locked until Reset."""


@dataclass(frozen=True, slots=True)
class Reset(FlightEvent):
    """Release an emergency lock (the vehicle is on the floor and someone looked at it)."""


# --- from progress (the machine raises these itself in ``update``) -------------------------


@dataclass(frozen=True, slots=True)
class TakeoffDone(FlightEvent):
    """The take-off ramp has reached its target height."""


@dataclass(frozen=True, slots=True)
class Landed(FlightEvent):
    """The vehicle is below the cut-off height while landing."""


@dataclass(frozen=True, slots=True)
class TrajectoryDone(FlightEvent):
    """The trajectory has reached its end."""


@dataclass(frozen=True, slots=True)
class Arrived(FlightEvent):
    """A goto has reached its target."""


# --- from guards (``flight.guards``) --------------------------------------------------------


@dataclass(frozen=True, slots=True)
class MocapStale(FlightEvent):
    """The newest pose is older than ``mocap_hold_after_s``."""

    age_s: float = 0.0


@dataclass(frozen=True, slots=True)
class MocapFresh(FlightEvent):
    """Poses are arriving again."""


@dataclass(frozen=True, slots=True)
class MocapResumed(FlightEvent):
    """Poses are fresh again while a vehicle that was flying (not landing) is in FAILSAFE.

    The machine raises it in place of ``MocapFresh`` so that one table entry can send the
    vehicle back to where it was: a short mocap gap must not end a flight.
    """

    target: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class MocapLost(FlightEvent):
    """The newest pose is older than ``mocap_land_after_s``: flying blind any longer is unsafe."""

    age_s: float = 0.0


@dataclass(frozen=True, slots=True)
class LinkDropped(FlightEvent):
    """The radio link stopped acknowledging (``link_lost_after`` packets in a row)."""

    misses: int = 0


@dataclass(frozen=True, slots=True)
class GeofenceBreach(FlightEvent):
    """The vehicle is outside the geofence box."""

    position: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class LowBattery(FlightEvent):
    """The battery stayed under ``low_battery_v`` for the debounce time."""

    voltage_v: float = 0.0


@dataclass(frozen=True, slots=True)
class TrackingErrorTooLarge(FlightEvent):
    """The vehicle stayed farther than ``max_tracking_error_m`` from its setpoint."""

    error_m: float = 0.0


# --- what the machine asks for --------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SendStop:
    """Send a zero setpoint now, outside the tick (the seed's rule: never leave a vehicle
    executing its last command for the 2 s until its own watchdog — seed.md "Main loop")."""

    reason: str


@dataclass(frozen=True, slots=True)
class StateChanged:
    """A transition happened (for the log and the UI)."""

    old: FlightState
    new: FlightState
    cause: str
    """The event class name that caused it."""


Action: TypeAlias = SendStop | StateChanged | Alert


@dataclass(frozen=True, slots=True)
class OffSetpoint:
    """Motors off: send roll = pitch = yawrate = thrust = 0."""


@dataclass(frozen=True, slots=True)
class PositionLoopSetpoint:
    """Fly the ground position loop toward ``target`` holding ``yaw_deg`` (CCW positive)."""

    target: Vec3
    yaw_deg: float


@dataclass(frozen=True, slots=True)
class LevelDescendSetpoint:
    """No position loop: level attitude, zero yaw rate and this fixed thrust."""

    thrust: int


Setpoint: TypeAlias = OffSetpoint | PositionLoopSetpoint | LevelDescendSetpoint
