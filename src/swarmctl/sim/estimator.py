"""The firmware's state estimate as lane code: attitude samples and the extpos tracker.

The default estimator of the real Crazyflie (complementary filter, Kalman with extpos) is not
re-implemented. Instead (sim.md §5 option a) the attitude estimate is the true attitude sampled
at 250 Hz plus optional noise, in the firmware's conventions: roll right-handed, pitch legacy
(negated), yaw relative to the power-on heading. Position and velocity come from extpos samples
through an α-β tracker [inference] standing in for the Kalman filter. Until a first extpos
sample arrives, z and vz come from the barometer and the accelerometer as the complementary
estimator's altitude estimator does (position_estimator_altitude.c): noisy, drifting with the
barometer, and offset by the lab's pressure altitude. Pure: no time, no IO.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from swarmctl.sim import kernel_params as kp
from swarmctl.sim.dynamics import RAD2DEG
from swarmctl.sim.jit import Lanes, jitable, select
from swarmctl.sim.onboard import clamp, wrap180
from swarmctl.sim.state import (
    ALT_VEL,
    ATT_SIGMA,
    AX,
    AY,
    AZ,
    BARO_ASL,
    BARO_DRIFT,
    EST_PITCH,
    EST_ROLL,
    EST_VX,
    EST_VY,
    EST_VZ,
    EST_X,
    EST_Y,
    EST_YAW,
    EST_Z,
    EXT_PENDING,
    EXT_PREV_TIME,
    EXT_TIME,
    EXT_X,
    EXT_Y,
    EXT_Z,
    HAS_POSITION,
    PZ,
    QW,
    QX,
    QY,
    QZ,
    YAW_ORIGIN,
)

if TYPE_CHECKING:
    from swarmctl.sim.state import FloatArray

__all__ = [
    "estimate_altitude",
    "estimate_attitude",
    "estimate_position",
    "integrate_vertical_speed",
]


@jitable
def estimate_attitude(p: FloatArray, s: FloatArray, noise: FloatArray, j: int, ix: Lanes) -> None:
    """Sample the true attitude into the firmware's estimate (sim.md §5 option a).

    Roll is right-handed, pitch legacy (negated), yaw relative to YAW_ORIGIN (the power-on
    heading), all in degrees plus optional Gaussian noise (σ in row ATT_SIGMA).
    """
    qx, qy, qz, qw = s[QX, ix], s[QY, ix], s[QZ, ix], s[QW, ix]
    roll = np.arctan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy))
    pitch = np.arcsin(clamp(2.0 * (qw * qy - qz * qx), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    row = j % noise.shape[0]
    sigma = s[ATT_SIGMA, ix]
    s[EST_ROLL, ix] = roll * RAD2DEG + sigma * noise[row, ix, 0]
    s[EST_PITCH, ix] = -pitch * RAD2DEG + sigma * noise[row, ix, 1]
    s[EST_YAW, ix] = wrap180(yaw * RAD2DEG - s[YAW_ORIGIN, ix] + sigma * noise[row, ix, 2])


@jitable
def _track_axis(
    p: FloatArray,
    s: FloatArray,
    ix: Lanes,
    est: int,
    vel: int,
    ext: int,
    first: Lanes,
    update: Lanes,
    gain: Lanes,
    known: Lanes,
    acceleration: Lanes,
) -> None:
    residual = s[ext, ix] - s[est, ix]
    x = select(
        first, s[ext, ix], select(update, s[est, ix] + p[kp.EXT_ALPHA, ix] * residual, s[est, ix])
    )
    v = select(first, 0.0, select(update, s[vel, ix] + gain * residual, s[vel, ix]))
    dt = p[kp.DT, ix]
    v = select(known, v + acceleration * dt, v)
    s[vel, ix] = v
    s[est, ix] = select(known, x + v * dt, x)


@jitable
def _world_acceleration(p: FloatArray, s: FloatArray, ix: Lanes) -> tuple[Lanes, Lanes, Lanes]:
    """The filtered accelerometer (body, g) rotated to the world, gravity removed (m/s²)."""
    qx, qy, qz, qw = s[QX, ix], s[QY, ix], s[QZ, ix], s[QW, ix]
    bx, by, bz = s[AX, ix], s[AY, ix], s[AZ, ix]
    g = p[kp.GRAVITY, ix]
    ax = (1.0 - 2.0 * (qy * qy + qz * qz)) * bx + 2.0 * (qx * qy - qz * qw) * by
    ax = ax + 2.0 * (qx * qz + qy * qw) * bz
    ay = 2.0 * (qx * qy + qz * qw) * bx + (1.0 - 2.0 * (qx * qx + qz * qz)) * by
    ay = ay + 2.0 * (qy * qz - qx * qw) * bz
    az = 2.0 * (qx * qz - qy * qw) * bx + 2.0 * (qy * qz + qx * qw) * by
    az = az + (1.0 - 2.0 * (qx * qx + qy * qy)) * bz
    return ax * g, ay * g, (az - 1.0) * g


@jitable
def estimate_position(p: FloatArray, s: FloatArray, ix: Lanes) -> None:
    """Fold a pending extpos sample into the position/velocity estimate, then predict one tick.

    An α-β tracker stands in for the Kalman filter [inference]: the first sample snaps the
    estimate, later ones correct it by α·r and the velocity by β·r/T (T = sample interval).
    The prediction integrates the accelerometer (rotated to the world, gravity removed) as the
    Kalman filter's does, so without samples the estimate dead-reckons on the IMU instead of
    coasting at its last velocity.
    """
    pending, known = s[EXT_PENDING, ix] != 0.0, s[HAS_POSITION, ix] != 0.0
    first = pending & np.logical_not(known)
    update = pending & known
    gain = p[kp.EXT_BETA, ix] / clamp(s[EXT_TIME, ix] - s[EXT_PREV_TIME, ix], 1e-3, 0.1)
    known = known | pending
    ax, ay, az = _world_acceleration(p, s, ix)
    _track_axis(p, s, ix, EST_X, EST_VX, EXT_X, first, update, gain, known, ax)
    _track_axis(p, s, ix, EST_Y, EST_VY, EXT_Y, first, update, gain, known, ay)
    _track_axis(p, s, ix, EST_Z, EST_VZ, EXT_Z, first, update, gain, known, az)
    s[EXT_PREV_TIME, ix] = select(pending, s[EXT_TIME, ix], s[EXT_PREV_TIME, ix])
    s[EXT_PENDING, ix] = 0.0
    s[HAS_POSITION, ix] = select(known, 1.0, 0.0)


@jitable
def _deadband(x: Lanes, band: Lanes) -> Lanes:
    return select(np.abs(x) < band, 0.0, select(x > 0.0, x - band, x + band))


@jitable
def integrate_vertical_speed(p: FloatArray, s: FloatArray, ix: Lanes) -> None:
    """250 Hz: the vertical acceleration (world, g, gravity removed, deadbanded) integrated
    into a decaying vertical speed (positionUpdateVelocity)."""
    qx, qy, qz, qw = s[QX, ix], s[QY, ix], s[QZ, ix], s[QW, ix]
    acc_z = (
        2.0 * (qx * qz - qy * qw) * s[AX, ix]
        + 2.0 * (qy * qz + qx * qw) * s[AY, ix]
        + (1.0 - 2.0 * (qx * qx + qy * qy)) * s[AZ, ix]
        - 1.0
    )
    gained = s[ALT_VEL, ix] + _deadband(acc_z, p[kp.ALT_DEADBAND, ix]) * p[kp.EST_DT, ix] * 9.81
    s[ALT_VEL, ix] = gained * p[kp.ALT_VZ_ALPHA, ix]


@jitable
def estimate_altitude(p: FloatArray, s: FloatArray, noise: FloatArray, j: int, ix: Lanes) -> None:
    """100 Hz: sample the barometer, then (lanes without extpos) blend it into z.

    The barometer reads the floor's pressure altitude + the true height + a random-walk drift
    + white noise (``noise[…, 9:11]``). The estimate is z = α·z + (1 − α)·asl + f·v·dt and vz
    its difference quotient, as positionEstimate does without a range sensor.
    """
    row = j % noise.shape[0]
    drift = s[BARO_DRIFT, ix] + p[kp.BARO_DRIFT_STEP, ix] * noise[row, ix, 9]
    s[BARO_DRIFT, ix] = drift
    asl = p[kp.BARO_GROUND, ix] + s[PZ, ix] + drift + p[kp.BARO_NOISE, ix] * noise[row, ix, 10]
    s[BARO_ASL, ix] = asl
    dt = p[kp.POS_DT, ix]
    alpha = p[kp.ALT_ALPHA, ix]
    previous = s[EST_Z, ix]
    z = alpha * previous + (1.0 - alpha) * asl + p[kp.ALT_VEL_FACTOR, ix] * s[ALT_VEL, ix] * dt
    use = s[HAS_POSITION, ix] == 0.0
    s[EST_Z, ix] = select(use, z, previous)
    s[EST_VZ, ix] = select(use, (z - previous) / dt, s[EST_VZ, ix])
