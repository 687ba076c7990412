"""The Crazyflie's onboard control chain (firmware HEAD, controller_pid) as lane code.

Inputs are setpoints **already in the firmware's internal convention** (sim.md §2.1): the
firmware-services layer (``sim.firmware``) applies the wire rules first — cflib's −pitch, the
legacy yaw-rate negation, thrust < 1000 → 0, the 60000 cap and the thrust lock. Internally:

==============  ===========================================================================
roll            degrees, right-handed about body x: positive = right side down → accelerates −y
pitch           degrees, **legacy** frame: positive = nose up → accelerates −x
yaw rate, yaw   deg/s and degrees, right-handed about z: positive = counter-clockwise from above
thrust          uint16 counts straight to the mixer (no tilt compensation)
x, y, z, v      metres and m/s in the world (mocap) frame; hover vx, vy in the heading frame
==============  ===========================================================================

:func:`cflib_rpyt_to_wire` and :func:`wire_rpyt_to_internal` turn a cflib
``send_setpoint(roll, pitch, yawrate, thrust)`` call into that convention.

The chain (sim.md §2.1–§2.6; the estimate comes from ``sim.estimator``): attitude PID → rate
PID at 500 Hz (D on the measurement, integral clamp, int16 saturation, rate loop measuring gyro
(x, −y, z)); yaw rate integrated into a yaw-angle setpoint; the position controller at 100 Hz
(position P → velocity PID → roll/pitch ±20°, thrust = 1000·PID + 36000); the legacy quad-X
mixer with the 65535 cap. Pure: no time, no IO.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from swarmctl.sim import kernel_params as kp
from swarmctl.sim.jit import Lanes, any_lane, jitable, select
from swarmctl.sim.params import UINT16_MAX
from swarmctl.sim.pid import clamp, gains, pid, pid_rows, reset_pid, wrap180
from swarmctl.sim.state import (
    ATT_PITCH,
    ATT_ROLL,
    ATT_SP_PITCH,
    ATT_SP_ROLL,
    ATT_YAW,
    BODY_VX,
    BODY_VY,
    BODY_X,
    BODY_Y,
    EST_PITCH,
    EST_ROLL,
    EST_VX,
    EST_VY,
    EST_VZ,
    EST_X,
    EST_Y,
    EST_YAW,
    EST_Z,
    GX,
    GY,
    GZ,
    M1,
    M2,
    M3,
    M4,
    OUT_PITCH,
    OUT_ROLL,
    OUT_YAW,
    PC_PITCH,
    PC_ROLL,
    PC_THRUST,
    POS_X,
    POS_Y,
    POS_Z,
    RATE_PITCH,
    RATE_ROLL,
    RATE_SP_PITCH,
    RATE_SP_ROLL,
    RATE_SP_YAW,
    RATE_YAW,
    REQ1,
    REQ2,
    REQ3,
    REQ4,
    SP_MODE,
    SP_PITCH,
    SP_ROLL,
    SP_THRUST,
    SP_VX,
    SP_VY,
    SP_VZ,
    SP_X,
    SP_Y,
    SP_YAW,
    SP_YAWRATE,
    SP_Z,
    SUP_STATE,
    TGT_VX,
    TGT_VY,
    TGT_VZ,
    TGT_X,
    TGT_Y,
    TGT_Z,
    THRUST,
    VEL_X,
    VEL_Y,
    VEL_Z,
    YAW_DESIRED,
)
from swarmctl.sim.supervisor import WARNING_LEVEL_OUT

if TYPE_CHECKING:
    from swarmctl.sim.state import FloatArray

__all__ = [
    "MODE_ATTITUDE",
    "MODE_HOVER",
    "MODE_NONE",
    "MODE_POSITION",
    "MODE_STOP",
    "MODE_VELOCITY",
    "RPYT_MAX_THRUST",
    "RPYT_MIN_THRUST",
    "attitude_control",
    "cflib_rpyt_to_wire",
    "clamp",
    "gains",
    "mix",
    "pid",
    "pid_rows",
    "position_control",
    "reset_controllers",
    "wire_rpyt_to_internal",
    "wrap180",
]

#: Setpoint modes (which commander packet produced the setpoint).
MODE_NONE = 0  # nothing since boot: motors off
MODE_STOP = 1  # generic type 0 "stop": motors off, controller reset (crtp.md §4.2)
MODE_ATTITUDE = 2  # RPYT / manual: roll, pitch angles, yaw rate, raw thrust
MODE_POSITION = 3  # world x, y, z and absolute yaw
MODE_VELOCITY = 4  # world vx, vy, vz and yaw rate
MODE_HOVER = 5  # heading-frame vx, vy, absolute z and yaw rate

#: RPYT thrust rules (crtp.md §4.1): below MIN becomes 0, above MAX is capped.
RPYT_MIN_THRUST = 1000.0
RPYT_MAX_THRUST = 60000.0
INT16_MAX = 32767.0
DEG2RAD = np.pi / 180.0


def cflib_rpyt_to_wire(
    roll: float, pitch: float, yawrate: float, thrust: int
) -> tuple[float, float, float, int]:
    """The four RPYT fields cflib's ``send_setpoint`` puts on the wire: pitch negated (§4.1)."""
    return roll, -pitch, yawrate, thrust


def wire_rpyt_to_internal(
    roll: float, pitch: float, yawrate: float, thrust: int
) -> tuple[float, float, float, float]:
    """What the firmware makes of RPYT wire fields, in this module's internal convention.

    The wire pitch already is the legacy pitch; the yaw rate is negated ("legacy rate input is
    inverted"); thrust below 1000 becomes 0 and is capped at 60000 (crtp.md §4.1, sim.md §2.1).
    The thrust lock needs state and stays with the caller.
    """
    clean = 0.0 if thrust < RPYT_MIN_THRUST else min(float(thrust), RPYT_MAX_THRUST)
    return roll, pitch, -yawrate, clean


@jitable
def reset_controllers(s: FloatArray, ix: Lanes, where: Lanes) -> None:
    """Reset every PID in the lanes ``where`` holds (firmware pidReset: integral 0, previous
    measurement = current; 0 for the rate PIDs, as attitude_pid_controller.c resets them),
    and the yaw setpoint to the current yaw (sim.md §2.1)."""
    cos_yaw, sin_yaw = np.cos(s[EST_YAW, ix] * DEG2RAD), np.sin(s[EST_YAW, ix] * DEG2RAD)
    ex, ey, evx, evy = s[EST_X, ix], s[EST_Y, ix], s[EST_VX, ix], s[EST_VY, ix]
    reset_pid(s, ix, ATT_ROLL, s[EST_ROLL, ix], where)
    reset_pid(s, ix, ATT_PITCH, s[EST_PITCH, ix], where)
    reset_pid(s, ix, ATT_YAW, s[EST_YAW, ix], where)
    # attitudeControllerResetAllPID: the rate PIDs restart with a previous measurement of 0,
    # so the first step after a reset sees the whole rate as a derivative kick (as the FW).
    reset_pid(s, ix, RATE_ROLL, 0.0, where)
    reset_pid(s, ix, RATE_PITCH, 0.0, where)
    reset_pid(s, ix, RATE_YAW, 0.0, where)
    reset_pid(s, ix, POS_X, ex * cos_yaw + ey * sin_yaw, where)
    reset_pid(s, ix, POS_Y, -ex * sin_yaw + ey * cos_yaw, where)
    reset_pid(s, ix, POS_Z, s[EST_Z, ix], where)
    reset_pid(s, ix, VEL_X, evx * cos_yaw + evy * sin_yaw, where)
    reset_pid(s, ix, VEL_Y, -evx * sin_yaw + evy * cos_yaw, where)
    reset_pid(s, ix, VEL_Z, s[EST_VZ, ix], where)
    s[YAW_DESIRED, ix] = select(where, s[EST_YAW, ix], s[YAW_DESIRED, ix])


@jitable
def position_control(p: FloatArray, s: FloatArray, ix: Lanes) -> None:
    """The 100 Hz position → velocity → attitude/thrust cascade (sim.md §2.6).

    Works in the heading frame (rotated by the estimated yaw). In WarningLevelOut the x/y
    loops are off and roll = pitch = 0, while z keeps being held (sim.md §3). In POSITION mode
    the velocity setpoint is the position PIDs' output alone: the setpoint's velocity field
    (what the HL commander fills) is not read, as in position_controller_pid.c (docs/sim.md).
    """
    mode = s[SP_MODE, ix]
    is_pos, is_vel, is_hover = mode == MODE_POSITION, mode == MODE_VELOCITY, mode == MODE_HOVER
    active = is_pos | is_vel | is_hover
    xy_on = active & (s[SUP_STATE, ix] != WARNING_LEVEL_OUT)
    cos_yaw, sin_yaw = np.cos(s[EST_YAW, ix] * DEG2RAD), np.sin(s[EST_YAW, ix] * DEG2RAD)
    dt = p[kp.POS_DT, ix]
    # Position P(I) loops give velocity setpoints, limited to 1.1 × vMax.
    ex, ey, sx, sy = s[EST_X, ix], s[EST_Y, ix], s[SP_X, ix], s[SP_Y, ix]
    pos_xy = (p[kp.POS_XY_KP, ix], p[kp.POS_XY_KI, ix], 0.0, p[kp.PID_IL, ix])
    run_xy, run_z = xy_on & is_pos, is_pos | is_hover
    vx_p = pid_rows(
        s,
        ix,
        POS_X,
        sx * cos_yaw + sy * sin_yaw,
        ex * cos_yaw + ey * sin_yaw,
        pos_xy,
        dt,
        run_xy,
        False,
    )
    vy_p = pid_rows(
        s,
        ix,
        POS_Y,
        -sx * sin_yaw + sy * cos_yaw,
        -ex * sin_yaw + ey * cos_yaw,
        pos_xy,
        dt,
        run_xy,
        False,
    )
    vz_p = pid_rows(
        s,
        ix,
        POS_Z,
        s[SP_Z, ix],
        s[EST_Z, ix],
        (p[kp.POS_Z_KP, ix], p[kp.POS_Z_KI, ix], 0.0, p[kp.PID_IL, ix]),
        dt,
        run_z,
        False,
    )
    vx_w, vy_w = s[SP_VX, ix], s[SP_VY, ix]
    limit = p[kp.POS_XY_VLIMIT, ix]
    vsx = select(
        is_pos, clamp(vx_p, -limit, limit), select(is_vel, vx_w * cos_yaw + vy_w * sin_yaw, vx_w)
    )
    vsy = select(
        is_pos, clamp(vy_p, -limit, limit), select(is_vel, -vx_w * sin_yaw + vy_w * cos_yaw, vy_w)
    )
    vsz = select(run_z, clamp(vz_p, -p[kp.POS_Z_VLIMIT, ix], p[kp.POS_Z_VLIMIT, ix]), s[SP_VZ, ix])
    s[TGT_X, ix] = select(run_xy, sx * cos_yaw + sy * sin_yaw, s[TGT_X, ix])
    s[TGT_Y, ix] = select(run_xy, -sx * sin_yaw + sy * cos_yaw, s[TGT_Y, ix])
    s[TGT_Z, ix] = select(run_z, s[SP_Z, ix], s[TGT_Z, ix])
    s[TGT_VX, ix], s[TGT_VY, ix], s[TGT_VZ, ix] = vsx, vsy, vsz
    # Velocity PID loops: pitch = −PID(vx), roll = −PID(vy), thrust = 1000·PID(vz) + base.
    evx, evy = s[EST_VX, ix], s[EST_VY, ix]
    s[BODY_X, ix], s[BODY_Y, ix] = ex * cos_yaw + ey * sin_yaw, -ex * sin_yaw + ey * cos_yaw
    s[BODY_VX, ix], s[BODY_VY, ix] = evx * cos_yaw + evy * sin_yaw, -evx * sin_yaw + evy * cos_yaw
    vel_xy = (p[kp.VEL_XY_KP, ix], p[kp.VEL_XY_KI, ix], p[kp.VEL_XY_KD, ix], p[kp.PID_IL, ix])
    pitch_raw = pid_rows(s, ix, VEL_X, vsx, evx * cos_yaw + evy * sin_yaw, vel_xy, dt, xy_on, False)
    roll_raw = pid_rows(s, ix, VEL_Y, vsy, -evx * sin_yaw + evy * cos_yaw, vel_xy, dt, xy_on, False)
    vel_z = (p[kp.VEL_Z_KP, ix], p[kp.VEL_Z_KI, ix], 0.0, p[kp.PID_IL, ix])
    thrust_raw = pid_rows(s, ix, VEL_Z, vsz, s[EST_VZ, ix], vel_z, dt, active, False)
    s[PC_PITCH, ix] = select(xy_on, -clamp(pitch_raw, -p[kp.RP_LIMIT, ix], p[kp.RP_LIMIT, ix]), 0.0)
    s[PC_ROLL, ix] = select(xy_on, -clamp(roll_raw, -p[kp.RP_LIMIT, ix], p[kp.RP_LIMIT, ix]), 0.0)
    thrust = (
        clamp(thrust_raw, -p[kp.VZ_OUT_LIMIT, ix], p[kp.VZ_OUT_LIMIT, ix]) * p[kp.THRUST_SCALE, ix]
        + p[kp.THRUST_BASE, ix]
    )
    s[PC_THRUST, ix] = select(active, clamp(thrust, p[kp.THRUST_MIN_CMD, ix], UINT16_MAX), 0.0)


@jitable
def attitude_control(p: FloatArray, s: FloatArray, ix: Lanes, motors_on: Lanes) -> None:
    """The 500 Hz attitude PID → rate PID step (sim.md §2.1, §2.3).

    Roll/pitch are angle setpoints; yaw is a rate integrated into YAW_DESIRED except in
    POSITION mode (absolute yaw). Thrust passes straight through; thrust 0 (or motors not
    allowed) zeroes the outputs and resets every PID.
    """
    mode = s[SP_MODE, ix]
    level = s[SUP_STATE, ix] == WARNING_LEVEL_OUT
    manual = mode == MODE_ATTITUDE
    onboard = (mode == MODE_POSITION) | (mode == MODE_VELOCITY) | (mode == MODE_HOVER)
    roll_d = select(
        level, 0.0, select(manual, s[SP_ROLL, ix], select(onboard, s[PC_ROLL, ix], 0.0))
    )
    pitch_d = select(
        level, 0.0, select(manual, s[SP_PITCH, ix], select(onboard, s[PC_PITCH, ix], 0.0))
    )
    thrust = select(manual, s[SP_THRUST, ix], select(onboard, s[PC_THRUST, ix], 0.0))
    thrust = select(motors_on, thrust, 0.0)
    absolute_yaw = (mode == MODE_POSITION) & np.logical_not(level)
    yawrate = select(level | (mode == MODE_POSITION), 0.0, s[SP_YAWRATE, ix])
    yaw_d = select(
        absolute_yaw, s[SP_YAW, ix], wrap180(s[YAW_DESIRED, ix] + yawrate * p[kp.ATT_DT, ix])
    )
    dt = p[kp.ATT_DT, ix]
    s[ATT_SP_ROLL, ix], s[ATT_SP_PITCH, ix] = roll_d, pitch_d
    # Attitude loop: angle errors → rate setpoints (deg/s), not clamped.
    att, att_yaw = gains(p, ix, kp.ATT_RP_KP), gains(p, ix, kp.ATT_YAW_KP)
    rate_roll = pid_rows(s, ix, ATT_ROLL, roll_d, s[EST_ROLL, ix], att, dt, True, False)
    rate_pitch = pid_rows(s, ix, ATT_PITCH, pitch_d, s[EST_PITCH, ix], att, dt, True, False)
    rate_yaw = pid_rows(s, ix, ATT_YAW, yaw_d, s[EST_YAW, ix], att_yaw, dt, True, True)
    # Rate loop: measures gyro (x, −y, z) in deg/s (legacy pitch), saturates to int16.
    rate, rate_y = gains(p, ix, kp.RATE_RP_KP), gains(p, ix, kp.RATE_YAW_KP)
    out_roll = pid_rows(s, ix, RATE_ROLL, rate_roll, s[GX, ix], rate, dt, True, False)
    out_pitch = pid_rows(s, ix, RATE_PITCH, rate_pitch, -s[GY, ix], rate, dt, True, False)
    out_yaw = pid_rows(s, ix, RATE_YAW, rate_yaw, s[GZ, ix], rate_y, dt, True, False)
    s[RATE_SP_ROLL, ix], s[RATE_SP_PITCH, ix], s[RATE_SP_YAW, ix] = rate_roll, rate_pitch, rate_yaw
    s[YAW_DESIRED, ix] = yaw_d
    idle = thrust == 0.0
    s[OUT_ROLL, ix] = select(idle, 0.0, np.trunc(clamp(out_roll, -INT16_MAX, INT16_MAX)))
    s[OUT_PITCH, ix] = select(idle, 0.0, np.trunc(clamp(out_pitch, -INT16_MAX, INT16_MAX)))
    s[OUT_YAW, ix] = select(idle, 0.0, np.trunc(clamp(out_yaw, -INT16_MAX, INT16_MAX)))
    s[THRUST, ix] = thrust
    if any_lane(idle):
        reset_controllers(s, ix, idle)


@jitable
def mix(p: FloatArray, s: FloatArray, ix: Lanes, motors_on: Lanes) -> None:
    """Legacy quad-X power distribution with the 65535 cap (sim.md §2.5).

    r = roll/2, p = pitch/2, y = −yaw; M1 front-right = T − r + p + y, M2 back-right =
    T − r − p − y, M3 back-left = T + r − p + y, M4 front-left = T + r + p − y. The excess of
    the largest motor over 65535 comes off all four; then each is raised to idleThrust.
    """
    thrust = s[THRUST, ix]
    r = np.trunc(s[OUT_ROLL, ix] / 2.0)
    q = np.trunc(s[OUT_PITCH, ix] / 2.0)
    y = -s[OUT_YAW, ix]
    m1 = np.trunc(thrust - r + q + y)
    m2 = np.trunc(thrust - r - q - y)
    m3 = np.trunc(thrust + r - q + y)
    m4 = np.trunc(thrust + r + q - y)
    s[REQ1, ix], s[REQ2, ix], s[REQ3, ix], s[REQ4, ix] = m1, m2, m3, m4
    excess = np.maximum(np.maximum(np.maximum(m1, m2), np.maximum(m3, m4)) - UINT16_MAX, 0.0)
    idle = p[kp.IDLE_THRUST, ix]
    s[M1, ix] = select(motors_on, np.maximum(m1 - excess, idle), 0.0)
    s[M2, ix] = select(motors_on, np.maximum(m2 - excess, idle), 0.0)
    s[M3, ix] = select(motors_on, np.maximum(m3 - excess, idle), 0.0)
    s[M4, ix] = select(motors_on, np.maximum(m4 - excess, idle), 0.0)
