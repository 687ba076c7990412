"""The seed's gesture mode: a tracked hand (a leader rigid body) commands the whole swarm.

Gestures (seed.md "Results to reproduce", thesis §5.1), with ``GestureConfig`` thresholds:

- hand above ``takeoff_above_m`` → every vehicle takes off and hovers over its start spot;
- hand below ``land_below_m`` → every vehicle lands;
- hand tilted ≥ ``tilt_threshold_deg`` **toward the operator** → follow-the-leader;
- hand tilted ≥ ``tilt_threshold_deg`` **left or right** → emergency stop of every vehicle.

Frame: the operator stands on the **−x side of the flight area, facing +x** (the vehicles fly in
front of them). "Toward the operator" means the back of the hand — the hand body's +z axis —
leans toward −x: a pitch about the world y axis. Left/right means it leans toward ±y: a roll
about the world x axis. Tilts are measured on the hand's up axis in world coordinates, so the
hand's heading does not matter, and each tilt is the elevation of that axis toward −x (or ±y),
so a hand tilted fully toward the operator does not also read as tilted sideways.

When several gestures hold at once the safest wins: emergency stop, then land, then follow,
then take-off. A gesture counts only after it has held for ``hold_ticks`` consecutive poses
(debounce), and fires once (edge-triggered): it fires again only after the hand has been seen
making a different gesture, or none, for ``hold_ticks`` poses.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.flight.states import (
    EmergencyStopRequested,
    FlightEvent,
    FollowOn,
    LandRequested,
    TakeoffRequested,
)

if TYPE_CHECKING:
    from swarmctl.config.schema import GestureConfig
    from swarmctl.model import Vec3

__all__ = [
    "GESTURE_HOLD_TICKS",
    "Gesture",
    "GestureDetector",
    "HandPose",
    "classify_gesture",
    "gesture_event",
    "hand_tilt_deg",
]

#: Consecutive poses a gesture must hold: 5 at 100 Hz = 50 ms, enough to ignore a hand that
#: sweeps through a threshold, short enough to feel immediate (an emergency stop most of all).
GESTURE_HOLD_TICKS = 5

Quaternion = tuple[float, float, float, float]


class Gesture(enum.Enum):
    """A swarm-wide command recognised from the hand."""

    TAKEOFF = "takeoff"
    LAND = "land"
    FOLLOW = "follow"
    EMERGENCY_STOP = "emergency_stop"


@dataclass(frozen=True, slots=True)
class HandPose:
    """The leader body's pose: position (m, world) and orientation quaternion (x, y, z, w).

    The quaternion order is VRPN's (vrpn.md, ``vrpn_Tracker Pos_Quat``); it rotates hand-body
    coordinates into world coordinates, and need not be normalised.
    """

    position: Vec3
    quaternion: Quaternion


def hand_tilt_deg(quaternion: Quaternion) -> tuple[float, float] | None:
    """The hand's tilt toward the operator and sideways, in degrees (None for a zero quaternion).

    Returns:
        ``(toward, sideways)``: ``toward`` is positive when the hand's up axis leans toward −x
        (the operator), ``sideways`` positive when it leans toward +y (the operator's left).
    """
    x, y, z, w = quaternion
    norm2 = x * x + y * y + z * z + w * w
    if norm2 <= 1e-12 or not math.isfinite(norm2):
        return None
    scale = 2.0 / norm2
    # Third column of the rotation matrix: where the hand's +z axis points in the world.
    up_x = scale * (x * z + w * y)
    up_y = scale * (y * z - w * x)
    up_z = 1.0 - scale * (x * x + y * y)
    toward = math.degrees(math.atan2(-up_x, math.hypot(up_y, up_z)))
    sideways = math.degrees(math.atan2(up_y, math.hypot(up_x, up_z)))
    return toward, sideways


def classify_gesture(config: GestureConfig, pose: HandPose) -> Gesture | None:
    """The gesture one hand pose shows (before debouncing), by safety priority."""
    tilt = hand_tilt_deg(pose.quaternion)
    if tilt is None:
        return None
    toward, sideways = tilt
    height = pose.position[2]
    if abs(sideways) >= config.tilt_threshold_deg:
        return Gesture.EMERGENCY_STOP
    if height < config.land_below_m:
        return Gesture.LAND
    if toward >= config.tilt_threshold_deg:
        return Gesture.FOLLOW
    if height > config.takeoff_above_m:
        return Gesture.TAKEOFF
    return None


def gesture_event(gesture: Gesture, leader: Vec3) -> FlightEvent:
    """The flight event a gesture sends to every vehicle (``leader`` = the hand's position)."""
    if gesture is Gesture.TAKEOFF:
        return TakeoffRequested()
    if gesture is Gesture.LAND:
        return LandRequested()
    if gesture is Gesture.FOLLOW:
        return FollowOn(leader)
    return EmergencyStopRequested()


class GestureDetector:
    """Debounced, edge-triggered gesture recognition over a stream of hand poses.

    Args:
        config: the thresholds (``FlightConfig.gesture``).
        hold_ticks: consecutive poses a gesture must show before it fires (at least 1).
    """

    def __init__(self, config: GestureConfig, hold_ticks: int = GESTURE_HOLD_TICKS) -> None:
        if hold_ticks < 1:
            raise ValueError(f"hold_ticks must be at least 1, got {hold_ticks}")
        self.config = config
        self.hold_ticks = hold_ticks
        self._candidate: Gesture | None = None
        self._count = 0
        self._latched: Gesture | None = None

    @property
    def active(self) -> Gesture | None:
        """The gesture that fired last and is still being held (None when released)."""
        return self._latched

    def update(self, pose: HandPose | None) -> Gesture | None:
        """Feed the hand's newest pose (None: not tracked); return a gesture when one fires.

        A missing pose says nothing about the hand, so it restarts the debounce count but does
        not release the held gesture (a hand lost while raised does not take off twice).
        """
        if pose is None:
            self._count = 0
            return None
        seen = classify_gesture(self.config, pose)
        if seen is self._candidate:
            self._count += 1
        else:
            self._candidate = seen
            self._count = 1
        if self._count < self.hold_ticks or seen is self._latched:
            return None
        self._latched = seen
        return seen
