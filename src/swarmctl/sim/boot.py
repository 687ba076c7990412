"""Putting simulated vehicles somewhere and booting their firmware (NumPy, outside the kernel).

These run once per event (construction, reboot, a vehicle moved by hand), so they are plain
NumPy over a set of lanes rather than kernel code. Pure: no time, no IO.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from swarmctl.sim import kernel_params as kp
from swarmctl.sim import state as st
from swarmctl.sim.onboard import MODE_NONE
from swarmctl.sim.supervisor import PRE_FLIGHT_CHECKS_NOT_PASSED

if TYPE_CHECKING:
    import numpy.typing as npt

    from swarmctl.sim.state import FloatArray

__all__ = ["NEVER", "heading_deg", "power_on", "prime_sensors", "settle_contact", "wrap180_deg"]

#: "Never": a time long before any simulation starts (timers that never ran).
NEVER = -1e9


def heading_deg(q: FloatArray) -> float:
    """True heading (deg, counter-clockwise from world x) of an (x, y, z, w) quaternion."""
    qx, qy, qz, qw = (float(v) for v in q)
    return math.degrees(math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)))


def wrap180_deg(angle: float) -> float:
    """Wrap degrees into [−180, 180)."""
    return angle - 360.0 * math.floor((angle + 180.0) / 360.0)


def settle_contact(s: FloatArray, p: FloatArray, lanes: npt.NDArray[np.intp]) -> None:
    """Contact flag and resting specific force for vehicles just placed somewhere.

    On the floor the accelerometer feels the floor pushing with g along world up; in the air
    (not yet flying) it feels nothing (sim.md §3).
    """
    g = p[kp.GRAVITY, lanes]
    on_floor = s[st.PZ, lanes] <= 0.0
    s[st.IN_CONTACT, lanes] = on_floor
    qx, qy, qz, qw = (s[row, lanes] for row in (st.QX, st.QY, st.QZ, st.QW))
    # World "up" seen from the body is the third row of R (body → world).
    s[st.SFX, lanes] = np.where(on_floor, 2.0 * (qx * qz - qy * qw) * g, 0.0)
    s[st.SFY, lanes] = np.where(on_floor, 2.0 * (qy * qz + qx * qw) * g, 0.0)
    s[st.SFZ, lanes] = np.where(on_floor, (1.0 - 2.0 * (qx * qx + qy * qy)) * g, 0.0)


def prime_sensors(s: FloatArray, p: FloatArray, lanes: npt.NDArray[np.intp]) -> None:
    """Start the IMU filters at steady state on the current readings (no boot transient)."""
    gyro_feedback = p[kp.GYRO_A1, lanes] + p[kp.GYRO_A2, lanes]
    acc_feedback = p[kp.ACC_A1, lanes] + p[kp.ACC_A2, lanes]
    g = p[kp.GRAVITY, lanes]
    channels = (
        (np.degrees(s[st.WX, lanes]), st.GX, st.GX1, st.GX2, gyro_feedback),
        (np.degrees(s[st.WY, lanes]), st.GY, st.GY1, st.GY2, gyro_feedback),
        (np.degrees(s[st.WZ, lanes]), st.GZ, st.GZ1, st.GZ2, gyro_feedback),
        (s[st.SFX, lanes] / g, st.AX, st.AX1, st.AX2, acc_feedback),
        (s[st.SFY, lanes] / g, st.AY, st.AY1, st.AY2, acc_feedback),
        (s[st.SFZ, lanes] / g, st.AZ, st.AZ1, st.AZ2, acc_feedback),
    )
    for reading, out, d1, d2, feedback in channels:
        # A biquad at rest on input x holds x / (1 + a1 + a2) in both delay elements.
        s[out, lanes] = reading
        s[d1, lanes] = s[d2, lanes] = reading / (1.0 + feedback)


def power_on(s: FloatArray, p: FloatArray, lanes: npt.NDArray[np.intp]) -> None:
    """Firmware boot for ``lanes``: everything but the body, battery charge and faults.

    The yaw estimate reads 0 at the current heading; the attitude estimate is valid at once
    (the firmware's settles within about a second of lying still).
    """
    rows_cleared = (st.ESTIMATE_ROWS, st.CONTROL_ROWS, st.SETPOINT_ROWS, st.SUPERVISOR_ROWS)
    for rows in (*rows_cleared, st.LOGGED_ROWS, st.MELLINGER_ROWS):
        s[rows, lanes] = 0.0
    s[st.SP_MODE, lanes] = MODE_NONE
    s[st.ALT_VEL, lanes] = 0.0
    s[st.EST_Z, lanes] = s[st.BARO_ASL, lanes]  # the altitude estimate starts at the barometer
    s[st.RESET, lanes] = 1.0
    s[st.SUP_STATE, lanes] = PRE_FLIGHT_CHECKS_NOT_PASSED
    s[st.TILT_SINCE, lanes] = s[st.DOWN_SINCE, lanes] = -1.0
    for row in (st.SP_TIME, st.LAST_MOTOR_TIME, st.LANDED_SINCE, st.ESTOP_LAST, st.EXT_TIME):
        s[row, lanes] = NEVER
    s[st.EXT_PREV_TIME, lanes] = NEVER
    for lane in lanes:
        s[st.YAW_ORIGIN, lane] = heading_deg(s[st.QX : st.QW + 1, lane])
    qx, qy, qz, qw = (s[row, lanes] for row in (st.QX, st.QY, st.QZ, st.QW))
    s[st.EST_ROLL, lanes] = np.degrees(
        np.arctan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    )
    s[st.EST_PITCH, lanes] = -np.degrees(np.arcsin(np.clip(2 * (qw * qy - qz * qx), -1.0, 1.0)))
    prime_sensors(s, p, lanes)
    s[st.VBAT_FILT, lanes] = s[st.VBAT, lanes]
    s[st.LOW_SINCE, lanes] = s[st.CRITICAL_SINCE, lanes] = -1.0
    s[st.PM_STATE, lanes] = 0.0
