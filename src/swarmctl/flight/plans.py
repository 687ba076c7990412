"""What the position setpoint of each flight state is, as frozen "plans" evaluated at ``now``.

A plan is the per-state data a transition leaves behind — a hover target, a take-off ramp, a
goto line, a follow offset. ``FlightMachine`` swaps plans on transitions; the plans themselves
hold no clock and are never mutated (follow-the-leader returns a new plan each tick).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeAlias

from swarmctl.control.shaping import LandingDescent, StraightMove, TakeoffRamp, rate_limit

if TYPE_CHECKING:
    from swarmctl.config.schema import Box
    from swarmctl.flight.trajectory import Playback
    from swarmctl.model import Vec3

__all__ = [
    "GEOFENCE_MARGIN_M",
    "DescentPlan",
    "FollowPlan",
    "HoldPlan",
    "MovePlan",
    "NoPlan",
    "Plan",
    "RampPlan",
    "TrajectoryPlan",
    "clamp_into",
    "nudged",
]

#: Setpoints stay this far inside the geofence, so the overshoot of a move that ends on the
#: fence (≈28 % of a step with the seed's gains, sim.md §4) does not trip the breach guard.
GEOFENCE_MARGIN_M = 0.2


def clamp_into(fence: Box, point: Vec3, margin_m: float = GEOFENCE_MARGIN_M) -> Vec3:
    """The nearest point to ``point`` that is at least ``margin_m`` inside the box.

    On an axis where the box is narrower than twice the margin, the box's middle is used.
    """
    clamped = []
    for lo, value, hi in zip(fence.min, point, fence.max, strict=True):
        low, high = lo + margin_m, hi - margin_m
        if low > high:
            clamped.append((lo + hi) / 2.0)
        else:
            clamped.append(min(max(value, low), high))
    return (clamped[0], clamped[1], clamped[2])


@dataclass(frozen=True, slots=True)
class NoPlan:
    """No position setpoint (on the floor, locked, or flying blind)."""

    def target_at(self, now: float) -> Vec3 | None:
        """Always None: there is nothing to track."""
        return None


@dataclass(frozen=True, slots=True)
class HoldPlan:
    """Hold one position (HOVER)."""

    target: Vec3

    def target_at(self, now: float) -> Vec3:
        """The held position."""
        return self.target


@dataclass(frozen=True, slots=True)
class RampPlan:
    """Climb over a fixed spot along a take-off ramp (TAKEOFF)."""

    x: float
    y: float
    ramp: TakeoffRamp

    def target_at(self, now: float) -> Vec3:
        """The spot at the ramp's height for ``now``."""
        return (self.x, self.y, self.ramp.height(now))


@dataclass(frozen=True, slots=True)
class DescentPlan:
    """Descend over a fixed spot at the landing speed (LANDING)."""

    x: float
    y: float
    descent: LandingDescent

    def target_at(self, now: float) -> Vec3:
        """The spot at the descent's height for ``now``."""
        return (self.x, self.y, self.descent.height(now))


@dataclass(frozen=True, slots=True)
class MovePlan:
    """Fly a speed-limited straight line (GOTO)."""

    move: StraightMove

    def target_at(self, now: float) -> Vec3:
        """The point of the line for ``now``."""
        return self.move.position(now)


@dataclass(frozen=True, slots=True)
class TrajectoryPlan:
    """Fly one run of a trajectory (TRAJECTORY); ``name`` is what the log calls it."""

    run: Playback
    relative: bool
    name: str

    def target_at(self, now: float) -> Vec3:
        """The trajectory's position for ``now`` (at rest at its end after it)."""
        return self.run.setpoint(now)[0]


@dataclass(frozen=True, slots=True)
class FollowPlan:
    """Keep ``offset`` from the leader; ``current`` is the setpoint as of ``t_s`` (FOLLOW)."""

    offset: Vec3
    current: Vec3
    t_s: float

    def target_at(self, now: float) -> Vec3:
        """The current (already rate-limited) follow setpoint."""
        return self.current

    def advanced(
        self, now: float, leader: Vec3 | None, max_speed_mps: float, fence: Box
    ) -> FollowPlan:
        """The plan one tick later: moved toward ``leader + offset`` at most at the max speed.

        Without a leader pose (the hand is not tracked) the setpoint stays where it is. The
        wanted point is kept inside the geofence, so the hand can lead the formation up to the
        fence but not through it.
        """
        if leader is None:
            return FollowPlan(self.offset, self.current, now)
        dx, dy, dz = self.offset
        wanted = clamp_into(fence, (leader[0] + dx, leader[1] + dy, leader[2] + dz))
        step = max_speed_mps * max(now - self.t_s, 0.0)
        return FollowPlan(self.offset, rate_limit(self.current, wanted, step), now)


Plan: TypeAlias = (
    NoPlan | HoldPlan | RampPlan | DescentPlan | MovePlan | FollowPlan | TrajectoryPlan
)


def nudged(plan: Plan, here: Vec3, shift: Vec3, now: float, fence: Box, speed_mps: float) -> Plan:
    """``plan`` shifted by a nudge: the follow offset, the goto target or the hover target.

    ``here`` is the plan's setpoint at ``now``; a nudged goto continues from there toward its
    shifted target. Shifted targets are kept inside the geofence.
    """
    dx, dy, dz = shift
    if isinstance(plan, FollowPlan):
        ox, oy, oz = plan.offset
        return FollowPlan((ox + dx, oy + dy, oz + dz), plan.current, plan.t_s)
    bx, by, bz = plan.move.target if isinstance(plan, MovePlan) else here
    moved = clamp_into(fence, (bx + dx, by + dy, bz + dz))
    if isinstance(plan, MovePlan):
        return MovePlan(StraightMove(here, moved, now, speed_mps))
    return HoldPlan(moved)
