"""The simulator's state: one (FIELDS, N) float64 matrix, a row per quantity, a column per vehicle.

The kernel reads ``s[PZ, ix]`` whether ``ix`` is one vehicle (compiled) or all of them (NumPy).
One matrix rather than a tuple of arrays because numba reference-counts every array argument
on every call: with ~130 separate arrays that bookkeeping cost more than the physics. Flags
are stored as 0.0/1.0, modes and state codes as small whole numbers (exact in float64).

Conventions (docs/sim.md "Frames and signs"): world x, y, z with z up (the mocap frame); body x
forward, y left, z up; quaternions body → world as (x, y, z, w); body rates in rad/s. Firmware
quantities (estimate, setpoints, PID state) use the firmware's units and the legacy pitch sign
(positive pitch = nose up), as sim.md §2.1 and §2.3 describe.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = [
    "BATTERY_ROWS",
    "CONTROL_ROWS",
    "ESTIMATE_ROWS",
    "FIELDS",
    "LOGGED_ROWS",
    "MELLINGER_ROWS",
    "SETPOINT_ROWS",
    "SUPERVISOR_ROWS",
    "FloatArray",
    "Schedule",
    "Tables",
    "allocate",
]

FloatArray = npt.NDArray[np.float64]

# --- rigid body and actuators -------------------------------------------------------------
(PX, PY, PZ, VX, VY, VZ) = range(0, 6)  # world position (m), velocity (m/s)
(QX, QY, QZ, QW, WX, WY, WZ) = range(6, 13)  # attitude body → world; body rates (rad/s)
(F1, F2, F3, F4) = range(13, 17)  # motor forces (N)
(SFX, SFY, SFZ, IN_CONTACT) = range(17, 21)  # specific force, body (m/s²); on the floor flag
# --- IMU: filtered gyro (deg/s) and accelerometer (g), then the biquad delay elements -----
(GX, GY, GZ, AX, AY, AZ) = range(21, 27)
(GX1, GX2, GY1, GY2, GZ1, GZ2, AX1, AX2, AY1, AY2, AZ1, AZ2) = range(27, 39)
# --- firmware state estimate (degrees, legacy pitch; metres) and the pending extpos -------
(EST_ROLL, EST_PITCH, EST_YAW, YAW_ORIGIN) = range(39, 43)  # origin: heading that reads 0
(EST_X, EST_Y, EST_Z, EST_VX, EST_VY, EST_VZ, HAS_POSITION) = range(43, 50)
(EXT_X, EXT_Y, EXT_Z, EXT_TIME, EXT_PREV_TIME, EXT_PENDING) = range(50, 56)
# --- controller: each PID has its integral (row) and previous measurement (row + 1) -------
(ATT_ROLL, ATT_PITCH, ATT_YAW) = range(56, 62, 2)
(RATE_ROLL, RATE_PITCH, RATE_YAW) = range(62, 68, 2)
(POS_X, POS_Y, POS_Z) = range(68, 74, 2)
(VEL_X, VEL_Y, VEL_Z) = range(74, 80, 2)
(YAW_DESIRED, RATE_SP_ROLL, RATE_SP_PITCH, RATE_SP_YAW) = range(80, 84)
(OUT_ROLL, OUT_PITCH, OUT_YAW, THRUST) = range(84, 88)  # rate-loop int16 outputs; thrust
(PC_ROLL, PC_PITCH, PC_THRUST) = range(88, 91)  # position-controller outputs
(M1, M2, M3, M4, RESET) = range(91, 96)  # motor commands after the cap; PID reset request
# --- the last setpoint, in the firmware's internal convention ----------------------------
(SP_MODE, SP_ROLL, SP_PITCH, SP_YAWRATE, SP_THRUST) = range(96, 101)
(SP_X, SP_Y, SP_Z, SP_YAW, SP_VX, SP_VY, SP_VZ, SP_TIME) = range(101, 109)
# --- supervisor (sim.md §3); timers hold a start time, -1 when not running ---------------
(SUP_STATE, TUMBLED, TILT_SINCE, DOWN_SINCE) = range(109, 113)
(LAST_MOTOR_TIME, LANDED_SINCE, ESTOP_ARMED, ESTOP_LAST) = range(113, 117)
# --- battery (sim.md §1.6) -------------------------------------------------------------
(SOC, VBAT, VBAT_FILT, CURRENT, LOW_SINCE, CRITICAL_SINCE, PM_STATE) = range(117, 124)
# --- injected faults and noise levels --------------------------------------------------
(OK1, OK2, OK3, OK4) = range(124, 128)  # 1 = motor works, 0 = failed
(WIND_X, WIND_Y, WIND_Z, ATT_SIGMA, GYRO_SIGMA) = range(128, 133)  # N (world); σ deg, deg/s
# --- what the controllers log (pid_attitude, pid_rate, posCtl, controller, motor.mNreq) ----
#: P, I, D terms of the 12 PIDs, in the order of their state rows (ATT_ROLL … VEL_Z): the PID
#: whose integral is row r keeps its terms at TERMS + 3·(r − ATT_ROLL)/2 (P), +1 (I), +2 (D).
TERMS = 133
(TGT_X, TGT_Y, TGT_Z, TGT_VX, TGT_VY, TGT_VZ) = range(169, 175)  # position-PID desired, body
(BODY_X, BODY_Y, BODY_VX, BODY_VY) = range(175, 179)  # estimate in the heading frame
(ATT_SP_ROLL, ATT_SP_PITCH) = range(179, 181)  # the attitude loop's desired roll, pitch (deg)
(REQ1, REQ2, REQ3, REQ4) = range(181, 185)  # motor commands before the cap (motor.mNreq)
ACC_SIGMA = 185  # σ of the accelerometer noise (g)
# --- barometer: reported altitude and its drift (m); the altitude estimator's vertical speed
(BARO_ASL, BARO_DRIFT, ALT_VEL) = range(186, 189)
# --- the Mellinger controller (controller_mellinger.c): on/off (1 = flying it), the
# setpoint's acceleration (world, m/s²), position and attitude integrals, previous body rates
(MEL_ON, SP_AX, SP_AY, SP_AZ) = range(189, 193)
(MEL_IX, MEL_IY, MEL_IZ, MEL_IMX, MEL_IMY, MEL_IMZ, MEL_PREV_WR, MEL_PREV_WP) = range(193, 201)
# what its ``ctrlMel`` log group reports: desired z axis, commands, body rates (rad/s), acc.z
(MEL_ZDX, MEL_ZDY, MEL_ZDZ, MEL_CMD_THRUST, MEL_CMD_ROLL, MEL_CMD_PITCH) = range(201, 207)
(MEL_CMD_YAW, MEL_R_ROLL, MEL_R_PITCH, MEL_R_YAW, MEL_ACCELZ) = range(207, 212)

#: Number of rows.
FIELDS = 212

#: Row ranges the firmware reboot clears (everything but body, IMU, battery charge, faults).
ESTIMATE_ROWS = slice(EST_ROLL, EXT_PENDING + 1)
CONTROL_ROWS = slice(ATT_ROLL, RESET + 1)
SETPOINT_ROWS = slice(SP_MODE, SP_TIME + 1)
SUPERVISOR_ROWS = slice(SUP_STATE, ESTOP_LAST + 1)
BATTERY_ROWS = slice(SOC, PM_STATE + 1)
LOGGED_ROWS = slice(TERMS, REQ4 + 1)
#: The Mellinger rows, which a reboot clears too (the PID controller is active again).
MELLINGER_ROWS = slice(MEL_ON, MEL_ACCELZ + 1)


class Tables(NamedTuple):
    """Lookup tables the kernel interpolates (the battery's Voc(SoC) curve)."""

    voc_soc: FloatArray
    voc_volts: FloatArray


class Schedule(NamedTuple):
    """Physics ticks per firmware loop period (sim.md §5: attitude k % 2, estimator k % 4 …)."""

    attitude_every: int
    estimator_every: int
    position_every: int
    supervisor_every: int


def allocate(n: int) -> FloatArray:
    """Zero-filled state for ``n`` vehicles (callers then set poses and boot the firmware)."""
    return np.zeros((FIELDS, n), dtype=np.float64)
