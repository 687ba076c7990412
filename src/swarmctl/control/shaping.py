"""Setpoint shaping: the take-off ramp, the landing descent and speed-limited moves.

Each shape is a frozen value that answers "where should the setpoint be at ``now``?" from its
start time, so nothing has to be integrated tick by tick and a late tick cannot make a shape run
slow. The PIDs differentiate the error (seed.md "PID form"), so a setpoint that jumps kicks the
D term; these shapes keep the setpoint continuous, and the take-off ramp also keeps its slope
continuous (it starts and ends at rest).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from swarmctl.model import Vec3

__all__ = ["LandingDescent", "StraightMove", "TakeoffRamp", "rate_limit"]


def _minimum_jerk(fraction: float) -> float:
    """The minimum-jerk blend 10s³ − 15s⁴ + 6s⁵ on [0, 1]: zero velocity and acceleration at both
    ends, so the ramp neither jolts the vehicle off the floor nor overshoots into the hover."""
    s = min(max(fraction, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


@dataclass(frozen=True, slots=True)
class TakeoffRamp:
    """A smooth climb from the current height to the target height over ``duration_s``."""

    start_z: float
    target_z: float
    t0: float
    duration_s: float

    @property
    def end_t(self) -> float:
        """When the ramp reaches the target."""
        return self.t0 + max(self.duration_s, 0.0)

    def height(self, now: float) -> float:
        """The height setpoint at ``now`` (the start before ``t0``, the target after the end)."""
        if self.duration_s <= 0.0:
            return self.target_z
        blend = _minimum_jerk((now - self.t0) / self.duration_s)
        return self.start_z + (self.target_z - self.start_z) * blend

    def done(self, now: float) -> bool:
        """True once the ramp has reached its target."""
        return now >= self.end_t


@dataclass(frozen=True, slots=True)
class LandingDescent:
    """A descent at constant speed from ``start_z`` that stops at ``floor_z``.

    The floor is usually 0 (the vehicle's markers sit a few centimetres above it, so the measured
    height crosses the cut-off before the setpoint bottoms out).
    """

    start_z: float
    t0: float
    speed_mps: float
    floor_z: float = 0.0

    @property
    def floor_t(self) -> float:
        """When the setpoint reaches the floor."""
        if self.speed_mps <= 0.0:
            return math.inf
        return self.t0 + max(self.start_z - self.floor_z, 0.0) / self.speed_mps

    def height(self, now: float) -> float:
        """The height setpoint at ``now``."""
        elapsed = max(now - self.t0, 0.0)
        return max(self.start_z - self.speed_mps * elapsed, min(self.floor_z, self.start_z))


@dataclass(frozen=True, slots=True)
class StraightMove:
    """A straight-line move from ``start`` to ``target`` at ``speed_mps`` (a goto)."""

    start: Vec3
    target: Vec3
    t0: float
    speed_mps: float

    @property
    def distance_m(self) -> float:
        """Length of the move."""
        return math.dist(self.start, self.target)

    @property
    def end_t(self) -> float:
        """When the setpoint reaches the target."""
        if self.distance_m == 0.0:
            return self.t0
        if self.speed_mps <= 0.0:
            return math.inf
        return self.t0 + self.distance_m / self.speed_mps

    def position(self, now: float) -> Vec3:
        """The setpoint at ``now``: ``speed·(now − t0)`` along the line, never past the target."""
        distance = self.distance_m
        if distance == 0.0 or now >= self.end_t:
            return self.target
        fraction = min(max(self.speed_mps * (now - self.t0) / distance, 0.0), 1.0)
        sx, sy, sz = self.start
        tx, ty, tz = self.target
        return (sx + (tx - sx) * fraction, sy + (ty - sy) * fraction, sz + (tz - sz) * fraction)

    def done(self, now: float) -> bool:
        """True once the setpoint has reached the target."""
        return now >= self.end_t


def rate_limit(current: Vec3, desired: Vec3, max_step_m: float) -> Vec3:
    """Move ``current`` toward ``desired`` by at most ``max_step_m`` (straight line).

    Used where the target itself moves (follow-the-leader): the step is ``speed × dt`` of the
    tick, so a jump of the leader — or a glitch of its rigid body — cannot fling the swarm.
    """
    distance = math.dist(current, desired)
    if distance <= max_step_m or distance == 0.0:
        return desired
    if max_step_m <= 0.0:
        return current
    fraction = max_step_m / distance
    return (
        current[0] + (desired[0] - current[0]) * fraction,
        current[1] + (desired[1] - current[1]) * fraction,
        current[2] + (desired[2] - current[2]) * fraction,
    )
