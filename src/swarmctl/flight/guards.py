"""Safety checks that turn a vehicle's inputs into guard events, with explicit ``now``.

The guards only *report*; the transitions table decides what a report means in each state (a
stale mocap is harmless on the floor, a reason to descend blind in the air). So every guard is
level-triggered — it reports for as long as its condition holds — and the machine hands each
report to the table, which ignores it where the state has no entry for it.

What each guard does in each state, and why, is in ``docs/flight-states.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from swarmctl.flight.states import (
    FlightEvent,
    GeofenceBreach,
    LinkDropped,
    LowBattery,
    MocapFresh,
    MocapLost,
    MocapStale,
    TrackingErrorTooLarge,
)

if TYPE_CHECKING:
    from swarmctl.config.schema import Box, FlightConfig
    from swarmctl.flight.states import PoseSample
    from swarmctl.model import Vec3

__all__ = [
    "BATTERY_HOLD_S",
    "GEOFENCE_HOLD_S",
    "TRACKING_HOLD_S",
    "Debounce",
    "GuardSet",
    "link_lost",
    "mocap_age_s",
    "outside_geofence",
    "tracking_error_m",
]

#: The firmware calls a battery low after 5 s below the threshold (sim.md §1.6); we do the same,
#: so the sag of a hard climb does not land the swarm.
BATTERY_HOLD_S = 5.0

#: A tracking error must last this long: one swapped-marker frame should not kill a vehicle, but
#: a vehicle that really does not follow (wrong rigid body, dead motor) is stopped within 0.2 s.
TRACKING_HOLD_S = 0.2

#: A geofence breach must last this long (three samples at 100 Hz) before it counts, for the same
#: reason; at 1 m/s the vehicle moves 3 cm past the fence in that time.
GEOFENCE_HOLD_S = 0.02

#: Tick times are sums of floats; 0.21 − 0.01 must count as the 0.2 s it means.
_TIME_EPSILON_S = 1e-9

_FRESH = MocapFresh()


@dataclass
class Debounce:
    """True once a condition has held without a break for ``hold_s`` seconds (0: at once)."""

    hold_s: float
    _since: float | None = field(default=None, repr=False)

    def update(self, now: float, condition: bool) -> bool:
        """Feed the condition as seen at ``now``; a false sample restarts the wait."""
        if not condition:
            self._since = None
            return False
        if self._since is None:
            self._since = now
        return now - self._since >= self.hold_s - _TIME_EPSILON_S

    def clear(self) -> None:
        """Forget the condition (as if the last sample had been false)."""
        self._since = None


def mocap_age_s(now: float, pose: PoseSample | None) -> float:
    """Seconds since the newest pose was received (infinite when there never was one)."""
    return math.inf if pose is None else now - pose.t_s


def link_lost(consecutive_misses: int, link_lost_after: int) -> bool:
    """True when ``link_lost_after`` or more packets in a row went unacknowledged."""
    return consecutive_misses >= link_lost_after


def outside_geofence(fence: Box, position: Vec3) -> bool:
    """True when the position lies outside the geofence box (its faces count as inside).

    Same rule as ``Box.contains``, unrolled because it runs for every vehicle every tick.
    """
    (x0, y0, z0), (x1, y1, z1) = fence.min, fence.max
    x, y, z = position
    return not (x0 <= x <= x1 and y0 <= y <= y1 and z0 <= z <= z1)


def tracking_error_m(setpoint: Vec3, position: Vec3) -> float:
    """Straight-line distance between the setpoint and the measured position, metres."""
    return math.dist(setpoint, position)


@dataclass
class GuardSet:
    """All guards of one vehicle, evaluated in priority order once per tick."""

    flight: FlightConfig
    battery: Debounce = field(default_factory=lambda: Debounce(BATTERY_HOLD_S))
    tracking: Debounce = field(default_factory=lambda: Debounce(TRACKING_HOLD_S))
    geofence: Debounce = field(default_factory=lambda: Debounce(GEOFENCE_HOLD_S))

    def evaluate(
        self,
        now: float,
        pose: PoseSample | None,
        setpoint: Vec3 | None,
        consecutive_misses: int = 0,
        vbat_v: float | None = None,
    ) -> list[FlightEvent]:
        """Every guard report for this tick, the most urgent first.

        Args:
            now: the tick time.
            pose: the newest pose of the vehicle (None if it never had one).
            setpoint: the position setpoint being flown, or None when there is none (then the
                tracking guard is not consulted and forgets its wait).
            consecutive_misses: unacknowledged packets in a row on the vehicle's link.
            vbat_v: the newest battery voltage, or None if not known yet.

        Returns:
            Reports in priority order: link, geofence, tracking, mocap fresh — or mocap stale
            then mocap lost —, battery. The machine applies, in that order, those its state
            accepts (so a pose that is suddenly very old goes to FAILSAFE and on to EMERGENCY
            in the same tick).
        """
        # link_lost, mocap_age_s, outside_geofence and tracking_error_m inlined: this runs for
        # every vehicle every tick, and a Python call costs about as much as its arithmetic.
        flight = self.flight
        events: list[FlightEvent] = []
        if consecutive_misses >= flight.link_lost_after:
            events.append(LinkDropped(consecutive_misses))
        age = math.inf if pose is None else now - pose.t_s
        if age <= flight.mocap_hold_after_s and pose is not None:
            position = pose.position
            (x0, y0, z0), (x1, y1, z1) = flight.geofence.min, flight.geofence.max
            x, y, z = position
            outside = not (x0 <= x <= x1 and y0 <= y <= y1 and z0 <= z <= z1)
            if self.geofence.update(now, outside):
                events.append(GeofenceBreach(position))
            if setpoint is None:
                self.tracking.clear()
            else:
                error = math.dist(setpoint, position)
                if self.tracking.update(now, error > flight.max_tracking_error_m):
                    events.append(TrackingErrorTooLarge(error))
            events.append(_FRESH)
        else:
            # Without a fresh pose neither position check can be judged; start them over.
            self.geofence.clear()
            self.tracking.clear()
            events.append(MocapStale(age))
            if age > flight.mocap_land_after_s:
                events.append(MocapLost(age))
        low = vbat_v is not None and vbat_v < flight.low_battery_v
        if self.battery.update(now, low):
            events.append(LowBattery(vbat_v if vbat_v is not None else 0.0))
        return events
