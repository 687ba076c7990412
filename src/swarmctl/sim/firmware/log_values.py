"""The values behind the firmware-side log variables: what the services, not the physics, know.

``SimSwarm.log_value`` answers the variables of the state matrix (estimate, controller,
motors, sensors). The rest belongs to a service of this firmware and is read here:

- ``radio``: packets received (unicast, broadcast), the link test and the RSSI;
- ``locSrv``: the last pose received; ``supervisor.info`` and the deprecated ``sys`` flags
  from the supervisor; ``sys.testLogParam`` mirrors ``system.testLogParam`` as system.c does;
- ``kalman``: the state (position, body-frame velocity, attitude quaternion; the attitude
  error ``stateD*`` is folded into the attitude after every step, so it reads 0) and the
  covariance model of ``firmware.kalman``;
- ``baro``: the barometer (``firmware.sensors``); ``ring``: the LED-ring parameters;
- ``extrx``: no external receiver is attached, so the decoded channels are 0, as on a
  Crazyflie without one; ``memTst.errCntW``: the memory tester's write errors;
- deck variables (``motion``, ``range``) from the fitted deck.

Pure: ``now`` comes from the caller.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.protocol import SupervisorFlag

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.sim.firmware.kalman import KalmanCovariance
    from swarmctl.sim.firmware.localization import Localization
    from swarmctl.sim.firmware.supervisor import Supervisor
    from swarmctl.sim.swarm import SimSwarm

__all__ = ["FirmwareLogSources", "read_firmware_log"]

_SYS_FLAGS = {
    "canfly": SupervisorFlag.CAN_FLY,
    "isFlying": SupervisorFlag.IS_FLYING,
    "isTumbled": SupervisorFlag.IS_TUMBLED,
}


@dataclass(frozen=True, slots=True)
class FirmwareLogSources:
    """Where one firmware's service-side log values come from."""

    swarm: SimSwarm
    index: int
    param: Callable[[str], float]
    localization: Localization
    supervisor: Supervisor
    kalman: KalmanCovariance
    radio: Callable[[str], float]
    """``radio.<item>`` of the link (counters, RSSI, connected)."""
    sensor: Callable[[str, float], float | None]
    """Sensor and deck variables (``baro``, ``motion``, ``range``, ``memTst``) at ``now``."""


def _kalman(sources: FirmwareLogSources, item: str, now: float) -> float:
    if item.startswith("var"):
        return sources.kalman.variance(item, now)
    value = sources.swarm.log_value
    i = sources.index
    if item.startswith("stateD"):
        return 0.0
    if item in ("stateX", "stateY", "stateZ"):
        return value(i, f"stateEstimate.{item[-1].lower()}")
    if item.startswith("q"):
        return value(i, "stateEstimate.q" + "wxyz"[int(item[1])])
    # statePX/PY/PZ: the velocity in the body frame of the estimate.
    roll, pitch, yaw = (
        math.radians(value(i, f"stateEstimate.{n}")) for n in ("roll", "pitch", "yaw")
    )
    pitch = -pitch  # stateEstimate.pitch is legacy (nose up +)
    vx, vy, vz = (value(i, f"stateEstimate.v{a}") for a in "xyz")
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    body = {
        "PX": cp * cy * vx + cp * sy * vy - sp * vz,
        "PY": (sr * sp * cy - cr * sy) * vx + (sr * sp * sy + cr * cy) * vy + sr * cp * vz,
        "PZ": (cr * sp * cy + sr * sy) * vx + (cr * sp * sy - sr * cy) * vy + cr * cp * vz,
    }
    return body[item[-2:]]


def read_firmware_log(sources: FirmwareLogSources, name: str, now: float) -> float:
    """The value of log variable ``name`` at ``now``."""
    group, _, item = name.partition(".")
    if group == "radio":
        return sources.radio(item)
    if group == "locSrv":
        loc = sources.localization
        pose = dict(zip(("x", "y", "z"), loc.position, strict=True))
        pose |= dict(zip(("qx", "qy", "qz", "qw"), loc.quaternion, strict=True))
        return pose[item]
    if name == "supervisor.info":
        return float(sources.supervisor.bitfield())
    if group == "sys":
        if item == "testLogParam":
            return sources.param("system.testLogParam")
        return float(bool(sources.supervisor.bitfield() & _SYS_FLAGS[item]))
    if group == "kalman":
        return _kalman(sources, item, now)
    if group == "ring":
        return sources.param(name)
    if group == "extrx":
        return 0.0
    sensed = sources.sensor(name, now)
    if sensed is not None:
        return sensed
    return sources.swarm.log_value(sources.index, name)
