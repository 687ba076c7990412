"""The scripted gesture body: a piecewise-linear path of position and tilt over time (pure).

The seed's gesture demo (§5.1) is driven by a tracked hand; a scripted flight moves a simulated
one instead. The simulated VRPN server serves this pose for the gesture body in place of the
static ``sim.bodies`` entry (sim/world.py ``extra_poses``). Tilts are built so that
``flight.gestures.hand_tilt_deg`` reads them back: a tilt toward the operator turns the hand's
up axis toward −x (a rotation about world y), a sideways tilt turns it toward +y (about x).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.model import Vec3
    from swarmctl.scripts.schema import HandWaypoint

__all__ = ["HandTrajectory", "tilt_quaternion"]

Quat = tuple[float, float, float, float]


def tilt_quaternion(toward_deg: float, side_deg: float) -> Quat:
    """Orientation (x, y, z, w) whose up axis leans ``toward_deg`` to −x and ``side_deg`` to +y.

    Rotation about world y by −toward, then about world x by −side (q = q_x · q_y).
    """
    half_y = math.radians(-toward_deg) / 2.0
    half_x = math.radians(-side_deg) / 2.0
    ax, aw = math.sin(half_x), math.cos(half_x)
    by, bw = math.sin(half_y), math.cos(half_y)
    # (ax, 0, 0, aw) ⊗ (0, by, 0, bw)
    return (ax * bw, aw * by, ax * by, aw * bw)


@dataclass(frozen=True, slots=True)
class HandTrajectory:
    """Where the gesture body is at script time ``t``: ``rest`` before the first waypoint."""

    body: str
    rest: Vec3
    waypoints: Sequence[HandWaypoint]

    def at(self, t: float) -> tuple[Vec3, float, float]:
        """Position and (toward, side) tilt at ``t``, interpolated linearly between waypoints."""
        points = self.waypoints
        if not points or t < points[0].at:
            return self.rest, 0.0, 0.0
        index = bisect.bisect_right([p.at for p in points], t)
        if index >= len(points):
            last = points[-1]
            return last.position, last.tilt_toward_deg, last.tilt_side_deg
        before, after = points[index - 1], points[index]
        span = after.at - before.at
        f = 0.0 if span <= 0 else (t - before.at) / span
        position = tuple(
            a + f * (b - a) for a, b in zip(before.position, after.position, strict=True)
        )
        toward = before.tilt_toward_deg + f * (after.tilt_toward_deg - before.tilt_toward_deg)
        side = before.tilt_side_deg + f * (after.tilt_side_deg - before.tilt_side_deg)
        return (position[0], position[1], position[2]), toward, side

    def pose(self, t: float) -> tuple[str, Vec3, Quat]:
        """The VRPN pose source entry (body, position, quaternion) at script time ``t``."""
        position, toward, side = self.at(t)
        return self.body, position, tilt_quaternion(toward, side)
