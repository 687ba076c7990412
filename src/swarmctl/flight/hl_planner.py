"""The Crazyflie's high-level planner as pure code: what the vehicle commands itself at ``now``.

In onboard mode the ground sends take-off, land, go-to and start-trajectory commands and the
vehicle's planner (FW planner.c, crtp_commander_high_level.c) turns each into a segment it
flies. The station replays the same commands through :class:`HlPlanner` to log ``sp_*``, the
setpoint the vehicle's planner is commanding; the simulated firmware (``sim.firmware.hl``)
flies this very class, so the two agree to float precision.

The firmware's segments, reproduced here:

- **take-off / land**: one degree-7 piece (``poly7_no_jerk``: position, velocity and
  acceleration given at both ends, zero jerk at both ends) from rest at the origin to rest at
  ``height`` over the origin's x, y; the yaw turns the shortest way to the goal yaw (the
  origin's own with ``yaw_rad=None``). A landing stops the planner once it is finished: the
  vehicle then wants its motors off.
- **go to**: the same piece from the origin *with its velocity and acceleration* (so a go-to
  during a move is smooth) to rest at the target; ``relative`` adds the origin position and
  yaw.
- **start trajectory**: a :class:`~swarmctl.flight.trajectory.Playback` of an uploaded
  trajectory (relative, reversed, time scale).

:meth:`HlPlanner.apply` replays one port 8 record as the vehicle reads it (through its float32
wire encoding); :meth:`HlPlanner.setpoint` is what the planner commands at ``now``.

The **origin** of a new segment is the planner's current setpoint while it is flying, and the
vehicle's state estimate otherwise (the caller passes it as an :class:`Estimate`). The
firmware takes a take-off's origin from the setpoint of its last 100 Hz tick rather than at
the command's time: at most 10 ms of motion apart, and the same when it is hovering.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.flight.trajectory import (
    GRAVITY,
    Playback,
    PolyPiece,
    Trajectory,
    TrajectoryPoint,
    shortest_angle_rad,
    wrap_pi,
)
from swarmctl.protocol import (
    HlGoTo,
    HlLand,
    HlStartTrajectory,
    HlStop,
    HlTakeoff,
    decode_high_level_command,
)

if TYPE_CHECKING:
    from collections.abc import Mapping

    from swarmctl.model import Vec3
    from swarmctl.protocol import HighLevelMessage

__all__ = [
    "Estimate",
    "HlPlanner",
    "PlannerState",
    "plan_segment",
    "poly7_no_jerk",
    "yaw_rate_about_thrust",
]

_ZERO: Vec3 = (0.0, 0.0, 0.0)


class PlannerState(enum.Enum):
    """The planner's state (FW planner.h): no setpoints, motors off, or flying a segment."""

    DISABLED = "disabled"
    STOPPED = "stopped"
    FLYING = "flying"


@dataclass(frozen=True, slots=True)
class Estimate:
    """What the vehicle believes about itself: the origin of a segment while not flying."""

    position: Vec3
    yaw_rad: float
    velocity: Vec3 = _ZERO


def poly7_no_jerk(
    duration_s: float, x0: float, v0: float, a0: float, x1: float, v1: float, a1: float
) -> tuple[float, ...]:
    """The 8 coefficients (ascending) of the degree-7 piece the firmware plans (pptraj.c).

    Position, velocity and acceleration are met at both ends and the jerk is zero at both;
    a duration of 0 or less is the end state at once.
    """
    if duration_s <= 0.0:
        return (x1, v1, a1 / 2.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    t = duration_s
    dx = x0 - x1
    return (
        x0,
        v0,
        a0 / 2.0,
        0.0,
        -5.0
        * (14.0 * dx + 8.0 * t * v0 + 6.0 * t * v1 + 2.0 * t**2 * a0 - t**2 * a1)
        / (2.0 * t**4),
        (84.0 * dx + 45.0 * t * v0 + 39.0 * t * v1 + 10.0 * t**2 * a0 - 7.0 * t**2 * a1) / t**5,
        -(140.0 * dx + 72.0 * t * v0 + 68.0 * t * v1 + 15.0 * t**2 * a0 - 13.0 * t**2 * a1)
        / (2.0 * t**6),
        2.0 * (10.0 * dx + 5.0 * t * v0 + 5.0 * t * v1 + t**2 * a0 - t**2 * a1) / t**7,
    )


def plan_segment(
    start: TrajectoryPoint, goal: Vec3, goal_yaw_rad: float, duration_s: float
) -> Trajectory:
    """One piece from ``start`` (with its derivatives) to rest at ``goal`` (FW planner.c).

    The yaw starts at the start's yaw wrapped into [-π, π) and turns the shortest way to the
    goal yaw.
    """
    yaw0 = wrap_pi(start.yaw_rad)
    yaw1 = yaw0 + shortest_angle_rad(yaw0, wrap_pi(goal_yaw_rad))
    axes = [
        poly7_no_jerk(duration_s, p0, v0, a0, p1, 0.0, 0.0)
        for p0, v0, a0, p1 in zip(
            start.position, start.velocity, start.acceleration, goal, strict=True
        )
    ]
    yaw = poly7_no_jerk(duration_s, yaw0, start.yaw_rate_rad_s, 0.0, yaw1, 0.0, 0.0)
    return Trajectory((PolyPiece(max(duration_s, 0.0), axes[0], axes[1], axes[2], yaw),))


def yaw_rate_about_thrust(point: TrajectoryPoint) -> float:
    """The yaw rate the firmware hands on: dyaw times the thrust axis' z (FW ``omega.z``).

    A go-to starts from it, and the HL setpoint carries it as its yaw rate (in rad/s).
    """
    ax, ay, az = point.acceleration
    thrust = math.sqrt(ax * ax + ay * ay + (az + GRAVITY) ** 2)
    return point.yaw_rate_rad_s * (az + GRAVITY) / thrust if thrust > 0.0 else 0.0


class HlPlanner:
    """One vehicle's high-level planner (see the module docstring); pure, time is ``now``."""

    def __init__(self) -> None:
        self._state = PlannerState.DISABLED
        self._run: Playback | None = None

    @property
    def state(self) -> PlannerState:
        """Disabled, stopped or flying."""
        return self._state

    @property
    def run(self) -> Playback | None:
        """The segment or trajectory being flown; None unless flying."""
        return self._run

    def reset(self) -> None:
        """Boot: disabled, nothing planned."""
        self._state, self._run = PlannerState.DISABLED, None

    def stop(self) -> None:
        """``stop`` (or a streamed setpoint took over): no segment, motors off."""
        self._state, self._run = PlannerState.STOPPED, None

    def origin(self, now: float, estimate: Estimate) -> TrajectoryPoint:
        """Where a new segment starts: the current setpoint while flying, else the estimate."""
        if self._state is PlannerState.FLYING and self._run is not None:
            return self._run.sample(now)
        return TrajectoryPoint(estimate.position, estimate.velocity, _ZERO, estimate.yaw_rad, 0.0)

    def takeoff(
        self,
        height: float,
        duration_s: float,
        now: float,
        estimate: Estimate,
        yaw_rad: float | None = None,
    ) -> bool:
        """``takeoff_2``: from rest at the origin to rest at ``height``; False if not finite."""
        return self._vertical(height, duration_s, now, estimate, yaw_rad, landing=False)

    def land(
        self,
        height: float,
        duration_s: float,
        now: float,
        estimate: Estimate,
        yaw_rad: float | None = None,
    ) -> bool:
        """``land_2``: as a take-off, then the planner stops; False if not finite."""
        return self._vertical(height, duration_s, now, estimate, yaw_rad, landing=True)

    def go_to(
        self,
        target: Vec3,
        yaw_rad: float,
        duration_s: float,
        now: float,
        estimate: Estimate,
        *,
        relative: bool = False,
    ) -> bool:
        """``go_to_2``: from the origin, moving as it is, to rest at ``target``."""
        if not all(math.isfinite(v) for v in (*target, yaw_rad, duration_s)):
            return False
        start = self.origin(now, estimate)
        if self._state is PlannerState.FLYING:
            start = TrajectoryPoint(
                start.position,
                start.velocity,
                start.acceleration,
                start.yaw_rad,
                yaw_rate_about_thrust(start),
            )
        else:  # the firmware starts from the estimate's position and velocity, at rest otherwise
            start = TrajectoryPoint(start.position, start.velocity, _ZERO, start.yaw_rad, 0.0)
        if relative:
            x, y, z = start.position
            target = (x + target[0], y + target[1], z + target[2])
            yaw_rad += start.yaw_rad
        self._fly(Playback(plan_segment(start, target, yaw_rad, duration_s), now))
        return True

    def start_trajectory(
        self,
        trajectory: Trajectory,
        now: float,
        estimate: Estimate,
        *,
        time_scale: float = 1.0,
        reversed_: bool = False,
        relative_position: bool = False,
        relative_yaw: bool = False,
    ) -> bool:
        """``start_trajectory_2``; False (nothing changes) for a time scale that is not > 0."""
        if not time_scale > 0.0 or not math.isfinite(time_scale):
            return False
        origin = self.origin(now, estimate)
        run = Playback.start(
            trajectory,
            now,
            time_scale=time_scale,
            reversed_=reversed_,
            relative_to=origin.position if relative_position else None,
            relative_yaw_to=origin.yaw_rad if relative_position and relative_yaw else None,
        )
        self._fly(run)
        return True

    def apply(
        self,
        command: HighLevelMessage,
        now: float,
        estimate: Estimate,
        trajectories: Mapping[int, Trajectory] | None = None,
    ) -> bool:
        """Replay one port 8 command as the vehicle reads it; True when it changed the plan.

        The command goes through its wire encoding first, so its values are the float32 ones
        the vehicle got. ``trajectories`` maps the defined ids to what was uploaded (use
        ``TrajectoryUpload.flown``). The group mask is the caller's business: call this only
        for a vehicle the command reaches. ``define_trajectory`` and ``spiral`` (not flown by
        the simulated firmware either) change nothing.

        Raises:
            EncodeError: for a command whose values do not fit the wire.
        """
        wire = decode_high_level_command(command.encode())
        if isinstance(wire, HlStop):
            self.stop()
            return True
        if isinstance(wire, HlTakeoff | HlLand):
            yaw = None if wire.use_current_yaw else wire.yaw
            vertical = self.land if isinstance(wire, HlLand) else self.takeoff
            return vertical(wire.height, wire.duration, now, estimate, yaw)
        if isinstance(wire, HlGoTo):
            target = (wire.x, wire.y, wire.z)
            return self.go_to(
                target, wire.yaw, wire.duration, now, estimate, relative=wire.relative
            )
        if isinstance(wire, HlStartTrajectory):
            trajectory = (trajectories or {}).get(wire.trajectory_id)
            return trajectory is not None and self.start_trajectory(
                trajectory,
                now,
                estimate,
                time_scale=wire.time_scale,
                reversed_=wire.reversed,
                relative_position=wire.relative_position,
                relative_yaw=wire.relative_yaw,
            )
        return False

    def setpoint(self, now: float) -> TrajectoryPoint | None:
        """The setpoint at ``now`` while flying, else None; a finished landing stops here.

        As the firmware's planner tick, the landing's last point is still returned once.
        """
        if self._state is not PlannerState.FLYING or self._run is None:
            return None
        point = self._run.sample(now)
        if self._run.landing and self._run.finished(now):
            self._state, self._run = PlannerState.STOPPED, None
        return point

    def finished(self, now: float) -> bool:
        """True once the segment or trajectory being flown is over (supervisor bit 9)."""
        return self._run is not None and self._run.finished(now)

    def _vertical(
        self,
        height: float,
        duration_s: float,
        now: float,
        estimate: Estimate,
        yaw_rad: float | None,
        *,
        landing: bool,
    ) -> bool:
        if not all(math.isfinite(v) for v in (height, duration_s, yaw_rad or 0.0)):
            return False
        start = self.origin(now, estimate)
        x, y, _ = start.position
        goal_yaw = start.yaw_rad if yaw_rad is None else yaw_rad
        trajectory = plan_segment(start.at_rest(), (x, y, height), goal_yaw, duration_s)
        self._fly(Playback(trajectory, now, landing=landing))
        return True

    def _fly(self, run: Playback) -> None:
        self._state, self._run = PlannerState.FLYING, run
