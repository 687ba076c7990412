"""The firmware's state estimate as lane code: attitude samples and the extpos tracker.

The default estimator of the real Crazyflie (complementary filter, Kalman with extpos) is not
re-implemented. Instead (sim.md §5 option a) the attitude estimate is the true attitude sampled
at 250 Hz plus optional noise, in the firmware's conventions: roll right-handed, pitch legacy
(negated), yaw relative to the power-on heading. Position and velocity come from extpos samples
through an α-β tracker [inference] standing in for the Kalman filter. Pure: no time, no IO.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from swarmctl.sim import kernel_params as kp
from swarmctl.sim.dynamics import RAD2DEG
from swarmctl.sim.jit import Lanes, jitable, select
from swarmctl.sim.onboard import clamp, wrap180
from swarmctl.sim.state import (
    ATT_SIGMA,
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
    QW,
    QX,
    QY,
    QZ,
    YAW_ORIGIN,
)

if TYPE_CHECKING:
    from swarmctl.sim.state import FloatArray

__all__ = ["estimate_attitude", "estimate_position"]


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
) -> None:
    residual = s[ext, ix] - s[est, ix]
    x = select(
        first, s[ext, ix], select(update, s[est, ix] + p[kp.EXT_ALPHA, ix] * residual, s[est, ix])
    )
    v = select(first, 0.0, select(update, s[vel, ix] + gain * residual, s[vel, ix]))
    s[vel, ix] = v
    s[est, ix] = select(known, x + v * p[kp.DT, ix], x)


@jitable
def estimate_position(p: FloatArray, s: FloatArray, ix: Lanes) -> None:
    """Fold a pending extpos sample into the position/velocity estimate, then predict one tick.

    An α-β tracker stands in for the Kalman filter [inference]: the first sample snaps the
    estimate, later ones correct it by α·r and the velocity by β·r/T (T = sample interval).
    """
    pending, known = s[EXT_PENDING, ix] != 0.0, s[HAS_POSITION, ix] != 0.0
    first = pending & np.logical_not(known)
    update = pending & known
    gain = p[kp.EXT_BETA, ix] / clamp(s[EXT_TIME, ix] - s[EXT_PREV_TIME, ix], 1e-3, 0.1)
    known = known | pending
    _track_axis(p, s, ix, EST_X, EST_VX, EXT_X, first, update, gain, known)
    _track_axis(p, s, ix, EST_Y, EST_VY, EXT_Y, first, update, gain, known)
    _track_axis(p, s, ix, EST_Z, EST_VZ, EXT_Z, first, update, gain, known)
    s[EXT_PREV_TIME, ix] = select(pending, s[EXT_TIME, ix], s[EXT_PREV_TIME, ix])
    s[EXT_PENDING, ix] = 0.0
    s[HAS_POSITION, ix] = select(known, 1.0, 0.0)
