"""The simulated firmware's commander: RPYT (port 3) and generic setpoints (port 7).

This is where the wire rules live (crtp.md §4.1-§4.2, sim.md §2.1); :class:`SimSwarm` only
ever sees setpoints in the firmware's internal convention (``sim.onboard``):

- RPYT: the wire pitch already is the legacy pitch (cflib sent −pitch); the yaw rate is
  negated ("legacy rate input is inverted"); thrust below 1000 becomes 0, above 60000 is capped;
  **thrust lock**: thrust stays 0 until one RPYT packet with thrust exactly 0 arrives, and the
  lock closes again while the commander priority is DISABLE (only before the first setpoint
  after boot). With ``flightmode.posSet`` a non-zero-thrust RPYT is a position setpoint
  (x = −pitch, y = roll, z = thrust/1000, absolute yaw), as crtp_commander_rpyt.c does.
- generic: stop; velocity world (legacy type 1 negates the yaw rate, type 8 does not); hover
  (5 negates, 10 does not); position (yaw in degrees); full state → a position setpoint with the
  quaternion's heading, its velocity, acceleration and yaw rate (which ``ctrltarget`` logs and
  only the Mellinger controller flies: the PID controller reads neither velocity nor
  acceleration in absolute mode); manual (type
  11, thrust raw, no lock); CPPM emulation in self-level mode (±50°, ±400 °/s, thrust over
  1000-2000 µs). Z-distance, alt-hold and the rate-mode variants have no onboard mode in the
  simulator: they are counted as unsupported and do not refresh the watchdog.
- notify-setpoint-stop (port 7 ch 1) relaxes the priority to the high-level commander's.

Every accepted setpoint refreshes the supervisor's watchdog (that bookkeeping is the swarm's).
Non-finite floats are refused as malformed so a fuzzed packet cannot poison the physics. Pure.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from swarmctl.protocol import (
    CppmSetpoint,
    FullStateSetpoint,
    HoverSetpoint,
    ManualSetpoint,
    NotifySetpointStop,
    PositionSetpoint,
    Rpyt,
    StopSetpoint,
    VelocityWorldSetpoint,
    decode_generic_setpoint,
)
from swarmctl.sim.firmware.stats import IgnoreReason, Outcome
from swarmctl.sim.onboard import wire_rpyt_to_internal

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.protocol import GenericSetpoint, ParamValue
    from swarmctl.sim.swarm import SimSwarm

__all__ = [
    "PRIORITY_CRTP",
    "PRIORITY_DISABLE",
    "PRIORITY_HIGH_LEVEL",
    "Commander",
    "heading_deg",
]

#: Commander priorities (FW commander.h, crtp.md §4.2): a setpoint is accepted only when its
#: priority is at least the current one.
PRIORITY_DISABLE = 0
PRIORITY_HIGH_LEVEL = 1
PRIORITY_CRTP = 2

_UINT16_MAX = 65535.0
# CPPM emulation scaling defaults (FW crtp_commander_generic.c ``cppm.*`` params).
_CPPM_MAX_ANGLE_DEG = 50.0
_CPPM_MAX_YAW_RATE_DPS = 400.0
_CPPM_MID, _CPPM_HALF_RANGE = 1500.0, 500.0
_CPPM_THRUST_LOW, _CPPM_THRUST_RANGE = 1000.0, 1000.0


def heading_deg(qx: float, qy: float, qz: float, qw: float) -> float:
    """Heading (yaw, degrees, counter-clockwise from x) of an (x, y, z, w) quaternion."""
    return math.degrees(math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)))


def _finite(*values: float) -> bool:
    # ``map`` rather than a generator expression: every setpoint packet asks.
    return all(map(math.isfinite, values))


class Commander:
    """Ports 3 and 7 of one simulated firmware (see the module docstring).

    Args:
        swarm: the physics.
        index: this vehicle's lane.
        param: reads a parameter by ``group.name`` (the flight-mode switches).
    """

    def __init__(self, swarm: SimSwarm, index: int, param: Callable[[str], ParamValue]) -> None:
        self._swarm = swarm
        self._index = index
        self._param = param
        self.thrust_locked = True
        self.priority = PRIORITY_DISABLE

    def reset(self) -> None:
        """Boot: thrust locked, no setpoint yet."""
        self.thrust_locked = True
        self.priority = PRIORITY_DISABLE

    def accept(self, priority: int) -> bool:
        """Take a setpoint of ``priority`` if it is at least the current one (commander.c)."""
        if priority < self.priority:
            return False
        self.priority = priority
        return True

    def relax(self) -> None:
        """Notify-setpoint-stop: hand control back to the high-level commander (§4.2)."""
        self.priority = min(self.priority, PRIORITY_HIGH_LEVEL)

    # --------------------------------------------------------------------- RPYT

    def rpyt(self, data: bytes, now: float) -> Outcome:
        """A legacy RPYT setpoint, port 3 ch 0 (crtp.md §4.1).

        Raises:
            DecodeError: when the payload is not 14 bytes.
        """
        setpoint = Rpyt.decode(data)
        if not _finite(setpoint.roll, setpoint.pitch, setpoint.yawrate):
            return Outcome.ignore(IgnoreReason.MALFORMED)
        if self.priority == PRIORITY_DISABLE:
            self.thrust_locked = True
        if setpoint.thrust == 0:
            self.thrust_locked = False
        self.accept(PRIORITY_CRTP)
        i, swarm = self._index, self._swarm
        if self._param("flightmode.posSet") and setpoint.thrust != 0:
            z = setpoint.thrust / 1000.0
            swarm.set_position_setpoint(i, -setpoint.pitch, setpoint.roll, z, setpoint.yawrate, now)
            return Outcome()
        roll, pitch, yawrate, thrust = wire_rpyt_to_internal(
            setpoint.roll, setpoint.pitch, setpoint.yawrate, setpoint.thrust
        )
        if self.thrust_locked:
            thrust = 0.0
        swarm.set_attitude_setpoint(i, roll, pitch, yawrate, thrust, now)
        return Outcome()

    # ------------------------------------------------------------------ generic

    def generic(self, data: bytes, now: float) -> Outcome:
        """A generic setpoint, port 7 ch 0 (crtp.md §4.2).

        Raises:
            DecodeError: for an unknown type or a body of the wrong length.
        """
        setpoint = decode_generic_setpoint(data)
        apply = self._applier(setpoint)
        if apply is None:
            return Outcome.ignore(IgnoreReason.UNSUPPORTED)
        if isinstance(apply, IgnoreReason):
            return Outcome.ignore(apply)
        if not self.accept(PRIORITY_CRTP):
            return Outcome.ignore(IgnoreReason.LOCKED_OUT)
        apply(now)
        return Outcome()

    def notify_stop(self, data: bytes) -> Outcome:
        """Port 7 ch 1 meta-command ``00 u32`` (crtp.md §4.2).

        Raises:
            DecodeError: for another meta command or length.
        """
        NotifySetpointStop.decode(data)
        self.relax()
        return Outcome()

    def _applier(self, sp: GenericSetpoint) -> Callable[[float], None] | IgnoreReason | None:
        """A function that applies ``sp`` at a time, a refusal, or None (not modelled)."""
        i, swarm = self._index, self._swarm
        if isinstance(sp, StopSetpoint):
            return lambda now: swarm.set_stop(i, now)
        if isinstance(sp, VelocityWorldSetpoint):
            if not _finite(sp.vx, sp.vy, sp.vz, sp.yawrate):
                return IgnoreReason.MALFORMED
            yawrate = -sp.yawrate if sp.legacy else sp.yawrate
            return lambda now: swarm.set_velocity_setpoint(i, sp.vx, sp.vy, sp.vz, yawrate, now)
        if isinstance(sp, HoverSetpoint):
            if not _finite(sp.vx, sp.vy, sp.yawrate, sp.z):
                return IgnoreReason.MALFORMED
            yawrate = -sp.yawrate if sp.legacy else sp.yawrate
            return lambda now: swarm.set_hover_setpoint(i, sp.vx, sp.vy, yawrate, sp.z, now)
        if isinstance(sp, PositionSetpoint):
            if not _finite(sp.x, sp.y, sp.z, sp.yaw):
                return IgnoreReason.MALFORMED
            return lambda now: swarm.set_position_setpoint(i, sp.x, sp.y, sp.z, sp.yaw, now)
        if isinstance(sp, FullStateSetpoint):
            x, y, z = sp.position
            yaw = heading_deg(*sp.orientation)
            velocity, acceleration = sp.velocity, sp.acceleration
            yawrate = math.degrees(sp.angular_rate[2])
            return lambda now: swarm.set_position_setpoint(
                i, x, y, z, yaw, now, velocity, acceleration, yawrate
            )
        if isinstance(sp, ManualSetpoint):
            if sp.rate:
                return None
            if not _finite(sp.roll, sp.pitch, sp.yawrate):
                return IgnoreReason.MALFORMED
            return lambda now: swarm.set_attitude_setpoint(
                i, sp.roll, sp.pitch, sp.yawrate, float(sp.thrust), now
            )
        if isinstance(sp, CppmSetpoint):
            return self._cppm(sp)
        return None  # z-distance and alt-hold: no onboard mode for them in the simulator

    def _cppm(self, sp: CppmSetpoint) -> Callable[[float], None] | None:
        """Self-levelling CPPM emulation; aux channel 0 below 1500 selects rate mode."""
        if sp.aux and sp.aux[0] < _CPPM_MID:
            return None

        def unit(channel: int) -> float:
            return (channel - _CPPM_MID) / _CPPM_HALF_RANGE

        roll = -unit(sp.roll) * _CPPM_MAX_ANGLE_DEG
        pitch = -unit(sp.pitch) * _CPPM_MAX_ANGLE_DEG
        yawrate = -unit(sp.yaw) * _CPPM_MAX_YAW_RATE_DPS
        share = (sp.thrust - _CPPM_THRUST_LOW) / _CPPM_THRUST_RANGE
        thrust = max(share * _UINT16_MAX, 0.0)
        i, swarm = self._index, self._swarm
        return lambda now: swarm.set_attitude_setpoint(i, roll, pitch, yawrate, thrust, now)
