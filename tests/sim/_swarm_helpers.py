"""Shared helpers for the simulator tests (not collected: the name starts with an underscore)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from swarmctl.sim.params import VehicleParams
from swarmctl.sim.swarm import SimSwarm

if TYPE_CHECKING:
    from collections.abc import Callable

PARAMS = VehicleParams().quiet()  # the exact-zero world: no sensor noise
#: The integer RPYT thrust closest to the hover command of the default model (sim.md §1.8).
HOVER = round(PARAMS.hover_command)
STEP = 0.01  # the ground station's 100 Hz


def true_euler_deg(quaternions: np.ndarray) -> np.ndarray:
    """(N, 3) right-handed roll, pitch, yaw (deg) of (N, 4) xyzw quaternions."""
    qx, qy, qz, qw = np.asarray(quaternions, dtype=float).T
    roll = np.arctan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    pitch = np.arcsin(np.clip(2 * (qw * qy - qz * qx), -1.0, 1.0))
    yaw = np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    angles: np.ndarray = np.degrees(np.column_stack((roll, pitch, yaw)))
    return angles


def quaternion_from_rpy_deg(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """xyzw quaternion of right-handed ZYX Euler angles in degrees."""
    r, p, y = np.radians([roll, pitch, yaw]) / 2.0
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ]
    )


def hovering(
    z: float = 2.0,
    n: int = 1,
    params: VehicleParams = PARAMS,
    yaws_deg: list[float] | None = None,
) -> SimSwarm:
    """A swarm of ``n`` vehicles spawned in steady hover at height ``z``, 1 m apart in x."""
    starts = np.column_stack((np.arange(n, dtype=float), np.zeros(n), np.full(n, z)))
    swarm = SimSwarm(params, starts, yaws_deg)
    for i in range(n):
        swarm.spawn_hovering(i)
    return swarm


def fly(
    swarm: SimSwarm,
    until: float,
    command: Callable[[SimSwarm, float], None] | None = None,
    record: Callable[[SimSwarm], Any] | None = None,
) -> list[Any]:
    """Step the swarm at 100 Hz until ``until``: advance, then ``command(swarm, now)``.

    Returns what ``record(swarm)`` gave after every step (empty without ``record``).
    """
    samples: list[Any] = []
    k = round(swarm.t / STEP)
    while k * STEP <= until + 1e-9:
        now = k * STEP
        swarm.advance(now)
        if command is not None:
            command(swarm, now)
        if record is not None:
            samples.append(record(swarm))
        k += 1
    return samples


def extpos(swarm: SimSwarm, i: int, now: float) -> None:
    """Send vehicle i its own true position as an extpos sample (perfect mocap)."""
    x, y, z = (float(v) for v in swarm.position[i])
    swarm.external_position(i, x, y, z, now)


def attitude(
    roll: float = 0.0, pitch: float = 0.0, yawrate: float = 0.0, thrust: float = HOVER
) -> Callable[[SimSwarm, float], None]:
    """A ``command`` for :func:`fly` that streams one RPYT setpoint to every vehicle."""

    def send(swarm: SimSwarm, now: float) -> None:
        for i in range(swarm.n):
            swarm.set_attitude_setpoint(i, roll, pitch, yawrate, thrust, now)

    return send
