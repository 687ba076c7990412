"""The seed's yaw synchronisation between the Crazyflie's reported yaw and the mocap yaw.

The two yaws differ in three ways (seed.md "Mocap findings", thesis §4.7):

- **units** — the vehicle reports degrees, the mocap (VRPN quaternion → yaw) gives radians;
- **polarity** — the firmware reports yaw in its legacy frame with the opposite sign: a turn the
  mocap sees as counter-clockwise (positive) makes the reported yaw *decrease*;
- **origin** — the vehicle counts from its power-on heading, the mocap from the room's x axis.

So ``mocap_deg = offset − reported_deg`` for one constant ``offset`` per flight, measured on the
ground before take-off (≈50° in the thesis' Fig. 4.18). ``offset`` is the mocap yaw minus the
vehicle's yaw with its polarity flipped, which is what ``VehicleSnapshot.yaw_offset_deg`` shows.

In flight the two should keep agreeing within the gyro drift. A rigid body assigned to the wrong
vehicle, or a marker set that flipped, shows up as a disagreement that grows as the vehicles
turn — ``YawDisagreement`` flags it (debounced, so one noisy sample does not).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import overload

import numpy as np
import numpy.typing as npt

__all__ = [
    "YawDisagreement",
    "mocap_to_vehicle_deg",
    "vehicle_to_mocap_rad",
    "wrap_degrees",
    "yaw_disagreement_deg",
    "yaw_offset_deg",
]

FloatArray = npt.NDArray[np.float64]


@overload
def wrap_degrees(angle: float) -> float: ...
@overload
def wrap_degrees(angle: FloatArray) -> FloatArray: ...
def wrap_degrees(angle: float | FloatArray) -> float | FloatArray:
    """Wrap an angle (or array of angles) in degrees into [−180, 180)."""
    if isinstance(angle, np.ndarray):
        return np.asarray((angle + 180.0) % 360.0 - 180.0, dtype=np.float64)
    return (float(angle) + 180.0) % 360.0 - 180.0


def yaw_offset_deg(reported_yaw_deg: float, mocap_yaw_rad: float) -> float:
    """The constant offset from one simultaneous pair of readings (take it on the ground).

    Returns:
        ``wrap(mocap_deg + reported_deg)``: the mocap yaw minus the polarity-flipped reported yaw.
    """
    return wrap_degrees(math.degrees(mocap_yaw_rad) + reported_yaw_deg)


def vehicle_to_mocap_rad(reported_yaw_deg: float, offset_deg: float) -> float:
    """Convert a reported yaw into the mocap's convention (radians, CCW positive, in [−π, π))."""
    return math.radians(wrap_degrees(offset_deg - reported_yaw_deg))


def mocap_to_vehicle_deg(mocap_yaw_rad: float, offset_deg: float) -> float:
    """Convert a mocap yaw into what the vehicle should be reporting (degrees, in [−180, 180))."""
    return wrap_degrees(offset_deg - math.degrees(mocap_yaw_rad))


def yaw_disagreement_deg(reported_yaw_deg: float, mocap_yaw_rad: float, offset_deg: float) -> float:
    """How far the mocap yaw is from the reported yaw under the synced offset, in [−180, 180)."""
    return wrap_degrees(math.degrees(mocap_yaw_rad) - (offset_deg - reported_yaw_deg))


@dataclass
class YawDisagreement:
    """Flags a vehicle whose reported yaw and mocap yaw stop agreeing in flight.

    ``limit_deg`` is the disagreement tolerated (gyro drift is a few degrees per minute);
    ``hold_s`` is how long it must be exceeded without a break before ``update`` says so.
    """

    offset_deg: float
    limit_deg: float = 20.0
    hold_s: float = 0.5
    _since: float | None = None

    def resync(self, offset_deg: float) -> None:
        """Take a new synced offset (on the ground) and forget any disagreement seen so far."""
        self.offset_deg = offset_deg
        self._since = None

    def update(self, now: float, reported_yaw_deg: float, mocap_yaw_rad: float) -> bool:
        """Feed one pair of readings taken at ``now``; True while the disagreement is confirmed."""
        # yaw_disagreement_deg, inlined: this runs for every airborne vehicle every tick.
        offset = self.offset_deg - reported_yaw_deg
        error = abs((math.degrees(mocap_yaw_rad) - offset + 180.0) % 360.0 - 180.0)
        if error <= self.limit_deg:
            self._since = None
            return False
        if self._since is None:
            self._since = now
        return now - self._since >= self.hold_s
