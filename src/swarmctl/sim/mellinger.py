"""The firmware's Mellinger controller (controller_mellinger.c, 2025 releases) as lane code.

``stabilizer.controller = 2`` selects it. Unlike the PID cascade it flies the whole setpoint:
position error, velocity error against the setpoint's velocity and the setpoint's acceleration
as feed-forward make a desired thrust vector; its direction and the yaw setpoint make a desired
attitude, and the attitude error on SO(3) with the body-rate error gives the moments. One step
at ATTITUDE_RATE (500 Hz) does all of it. What the firmware does, and so this module:

- x, y, z absolute (position setpoints: HL commander, generic position, full state):
  F = m·a_sp + kp·e_p + kd·e_v + ki·∫e_p per axis, plus m·g on z (GRAVITY_MAGNITUDE 9.81);
- any other setpoint (the check is on x only): F = (−sin pitch_sp, −sin roll_sp, f_z) turned
  by the current heading, with f_z = the z loop without feed-forward when z is absolute
  (hover, the supervisor's level-out of a position setpoint) and 1 otherwise. So a velocity
  setpoint (z in velocity mode) asks for thrust massThrust·1 N: full power, as on a real
  Crazyflie, which is why Crazyswarm flies velocity commands with the PID controller;
- the position integrals run in every mode on the setpoint's position (0 where the setpoint
  has none), clamped to ±i_range; the thrust along the current body z is scaled by
  ``massThrust`` to counts, or is the setpoint's own thrust when z is disabled (manual, stop);
- desired z axis F/|F|, x axis from the yaw (absolute, or the estimate plus rate·dt in yaw-rate
  modes); eR = vee(R_dᵀR − RᵀR_d) without the ½, with its y negated for the legacy pitch;
  ew = rate setpoint − gyro (x, −y, z) in rad/s; a D term on the change of the roll and pitch
  rate (kd_omega_rp); attitude integrals of −eR;
- M = −kR·eR + kw·ew + ki_m·∫ + kd_omega·ė_w, clamped to ±32000 into the legacy mixer's
  int16 roll, pitch and (negated) yaw; thrust ≤ 0 zeroes them and resets every integral.

The simulator's setpoints carry no roll or pitch rate (the HL planner's angular velocity
omega.x/y is not computed), so those rate setpoints are 0; the yaw rate is carried. Pure: no
time, no IO.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from swarmctl.sim import kernel_params as kp
from swarmctl.sim.jit import Lanes, any_lane, jitable, select
from swarmctl.sim.onboard import MODE_ATTITUDE, MODE_HOVER, MODE_POSITION, MODE_VELOCITY
from swarmctl.sim.pid import clamp
from swarmctl.sim.state import (
    AZ,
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
    MEL_ACCELZ,
    MEL_CMD_PITCH,
    MEL_CMD_ROLL,
    MEL_CMD_THRUST,
    MEL_CMD_YAW,
    MEL_IMX,
    MEL_IMY,
    MEL_IMZ,
    MEL_IX,
    MEL_IY,
    MEL_IZ,
    MEL_PREV_WP,
    MEL_PREV_WR,
    MEL_R_PITCH,
    MEL_R_ROLL,
    MEL_R_YAW,
    MEL_ZDX,
    MEL_ZDY,
    MEL_ZDZ,
    OUT_PITCH,
    OUT_ROLL,
    OUT_YAW,
    SP_AX,
    SP_AY,
    SP_AZ,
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
    THRUST,
)
from swarmctl.sim.supervisor import WARNING_LEVEL_OUT

if TYPE_CHECKING:
    from swarmctl.sim.state import FloatArray

__all__ = ["MOMENT_LIMIT", "mellinger_control", "reset_mellinger"]

#: The firmware's GRAVITY_MAGNITUDE (physicalConstants.h).
FW_GRAVITY = 9.81
#: Moments are clamped to ±32000 before they become the int16 roll, pitch and yaw commands.
MOMENT_LIMIT = 32000.0
DEG2RAD = np.pi / 180.0


@jitable
def reset_mellinger(s: FloatArray, ix: Lanes, where: Lanes) -> None:
    """controllerMellingerReset: every integral to 0 (the previous body rates stay)."""
    for row in (MEL_IX, MEL_IY, MEL_IZ, MEL_IMX, MEL_IMY, MEL_IMZ):
        s[row, ix] = select(where, 0.0, s[row, ix])


@jitable
def _integrate(s: FloatArray, ix: Lanes, row: int, error: Lanes, dt: Lanes, limit: Lanes) -> Lanes:
    value = clamp(s[row, ix] + error * dt, -limit, limit)
    s[row, ix] = value
    return value


@jitable
def _normalized(x: Lanes, y: Lanes, z: Lanes) -> tuple[Lanes, Lanes, Lanes]:
    norm = np.maximum(np.sqrt(x * x + y * y + z * z), 1e-12)
    return x / norm, y / norm, z / norm


@jitable
def mellinger_control(p: FloatArray, s: FloatArray, ix: Lanes, motors_on: Lanes) -> None:
    """One 500 Hz step of the Mellinger controller for the lanes ``ix`` (module docstring)."""
    dt = p[kp.ATT_DT, ix]
    mode = s[SP_MODE, ix]
    level = s[SUP_STATE, ix] == WARNING_LEVEL_OUT
    is_pos = mode == MODE_POSITION
    position_abs = is_pos & np.logical_not(level)  # the supervisor disables x, y to level out
    z_abs = is_pos | (mode == MODE_HOVER)
    z_on = z_abs | (mode == MODE_VELOCITY)
    manual = mode == MODE_ATTITUDE
    # Yaw is a rate in manual, velocity and hover setpoints and in the level-out (rate 0).
    yaw_rate_mode = manual | (mode == MODE_VELOCITY) | (mode == MODE_HOVER) | level
    # The setpoint as the firmware's struct holds it: fields a packet does not set are 0.
    rate_sp = select(level | np.logical_not(yaw_rate_mode | is_pos), 0.0, s[SP_YAWRATE, ix])
    tilt_sp = manual & np.logical_not(level)
    roll_sp = select(tilt_sp, s[SP_ROLL, ix], 0.0)
    pitch_sp = select(tilt_sp, s[SP_PITCH, ix], 0.0)
    yaw_est = s[EST_YAW, ix]
    yaw_d = select(yaw_rate_mode, yaw_est + rate_sp * dt, select(is_pos, s[SP_YAW, ix], 0.0))
    # Position and velocity errors; the integrals run whatever the mode.
    ex = select(is_pos, s[SP_X, ix], 0.0) - s[EST_X, ix]
    ey = select(is_pos, s[SP_Y, ix], 0.0) - s[EST_Y, ix]
    ez = select(z_abs, s[SP_Z, ix], 0.0) - s[EST_Z, ix]
    evx = select(is_pos, s[SP_VX, ix], 0.0) - s[EST_VX, ix]
    evy = select(is_pos, s[SP_VY, ix], 0.0) - s[EST_VY, ix]
    evz = select(is_pos | (mode == MODE_VELOCITY), s[SP_VZ, ix], 0.0) - s[EST_VZ, ix]
    iz = _integrate(s, ix, MEL_IZ, ez, dt, p[kp.MEL_I_RANGE_Z, ix])
    ixy = p[kp.MEL_I_RANGE_XY, ix]
    ix_ = _integrate(s, ix, MEL_IX, ex, dt, ixy)
    iy = _integrate(s, ix, MEL_IY, ey, dt, ixy)
    mass = p[kp.MEL_MASS, ix]
    kp_xy, kd_xy, ki_xy = p[kp.MEL_KP_XY, ix], p[kp.MEL_KD_XY, ix], p[kp.MEL_KI_XY, ix]
    z_loop = p[kp.MEL_KP_Z, ix] * ez + p[kp.MEL_KD_Z, ix] * evz + p[kp.MEL_KI_Z, ix] * iz
    # The attitude estimate as a rotation matrix (roll, right-handed pitch, yaw; ZYX).
    cr, sr = np.cos(s[EST_ROLL, ix] * DEG2RAD), np.sin(s[EST_ROLL, ix] * DEG2RAD)
    cp, sp = np.cos(-s[EST_PITCH, ix] * DEG2RAD), np.sin(-s[EST_PITCH, ix] * DEG2RAD)
    cy, sy = np.cos(yaw_est * DEG2RAD), np.sin(yaw_est * DEG2RAD)
    r00, r10, r20 = cy * cp, sy * cp, -sp
    r01, r11, r21 = cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr
    r02, r12, r22 = cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr
    # Desired thrust vector: full feed-forward with position control, else level plus z.
    fx_other = -np.sin(pitch_sp * DEG2RAD)
    fy_other = -np.sin(roll_sp * DEG2RAD)
    fz_other = select(z_abs, mass * FW_GRAVITY + z_loop, 1.0)
    hx, hy, _ = _normalized(r00, r10, 0.0)  # heading: body x projected on the floor
    fx = select(
        position_abs,
        mass * s[SP_AX, ix] + kp_xy * ex + kd_xy * evx + ki_xy * ix_,
        hx * fx_other - hy * fy_other,
    )
    fy = select(
        position_abs,
        mass * s[SP_AY, ix] + kp_xy * ey + kd_xy * evy + ki_xy * iy,
        hy * fx_other + hx * fy_other,
    )
    fz = select(position_abs, mass * (s[SP_AZ, ix] + FW_GRAVITY) + z_loop, fz_other)
    along_body_z = fx * r02 + fy * r12 + fz * r22
    # Desired attitude: z axis along the thrust, x axis toward the yaw.
    zx, zy, zz = _normalized(fx, fy, fz)
    cyd, syd = np.cos(yaw_d * DEG2RAD), np.sin(yaw_d * DEG2RAD)
    yx, yy, yz = _normalized(-zz * syd, zz * cyd, zx * syd - zy * cyd)  # z_d × (cos, sin, 0)
    xx, xy, xz = yy * zz - yz * zy, yz * zx - yx * zz, yx * zy - yy * zx
    # eR = vee(R_dᵀR − RᵀR_d); the y component negated for the legacy pitch.
    er_x = (zx * r01 + zy * r11 + zz * r21) - (yx * r02 + yy * r12 + yz * r22)
    er_y = -((xx * r02 + xy * r12 + xz * r22) - (zx * r00 + zy * r10 + zz * r20))
    er_z = (yx * r00 + yy * r10 + yz * r20) - (xx * r01 + xy * r11 + xz * r21)
    # Body rates (rad/s, legacy pitch) and their errors; D on the change of roll/pitch rate.
    w_roll, w_pitch, w_yaw = s[GX, ix] * DEG2RAD, -s[GY, ix] * DEG2RAD, s[GZ, ix] * DEG2RAD
    d_roll = -(w_roll - s[MEL_PREV_WR, ix]) / dt
    d_pitch = -(w_pitch - s[MEL_PREV_WP, ix]) / dt
    s[MEL_PREV_WR, ix], s[MEL_PREV_WP, ix] = w_roll, w_pitch
    im_xy = p[kp.MEL_I_RANGE_M_XY, ix]
    imx = _integrate(s, ix, MEL_IMX, -er_x, dt, im_xy)
    imy = _integrate(s, ix, MEL_IMY, -er_y, dt, im_xy)
    imz = _integrate(s, ix, MEL_IMZ, -er_z, dt, p[kp.MEL_I_RANGE_M_Z, ix])
    kr_xy, kw_xy, ki_m_xy = p[kp.MEL_KR_XY, ix], p[kp.MEL_KW_XY, ix], p[kp.MEL_KI_M_XY, ix]
    kd_omega = p[kp.MEL_KD_OMEGA_RP, ix]
    m_x = -kr_xy * er_x + kw_xy * -w_roll + ki_m_xy * imx + kd_omega * d_roll
    m_y = -kr_xy * er_y + kw_xy * -w_pitch + ki_m_xy * imy + kd_omega * d_pitch
    m_z = (
        -p[kp.MEL_KR_Z, ix] * er_z
        + p[kp.MEL_KW_Z, ix] * (rate_sp * DEG2RAD - w_yaw)
        + p[kp.MEL_KI_M_Z, ix] * imz
    )
    # Thrust: the force along the body z in counts, or the setpoint's when z is disabled.
    manual_thrust = select(manual, s[SP_THRUST, ix], 0.0)
    thrust = select(z_on, p[kp.MEL_MASS_THRUST, ix] * along_body_z, manual_thrust)
    thrust = select(motors_on, thrust, 0.0)
    idle = np.logical_not(thrust > 0.0)
    s[OUT_ROLL, ix] = select(idle, 0.0, np.trunc(clamp(m_x, -MOMENT_LIMIT, MOMENT_LIMIT)))
    s[OUT_PITCH, ix] = select(idle, 0.0, np.trunc(clamp(m_y, -MOMENT_LIMIT, MOMENT_LIMIT)))
    # The mixer takes −OUT_YAW as the yaw command; the firmware's command is trunc(−M.z).
    s[OUT_YAW, ix] = select(idle, 0.0, np.trunc(clamp(m_z, -MOMENT_LIMIT, MOMENT_LIMIT)))
    s[THRUST, ix] = thrust
    # ctrlMel log group.
    s[MEL_ZDX, ix], s[MEL_ZDY, ix], s[MEL_ZDZ, ix] = zx, zy, zz
    s[MEL_CMD_THRUST, ix] = thrust
    s[MEL_CMD_ROLL, ix], s[MEL_CMD_PITCH, ix] = s[OUT_ROLL, ix], s[OUT_PITCH, ix]
    s[MEL_CMD_YAW, ix] = -s[OUT_YAW, ix]
    s[MEL_R_ROLL, ix], s[MEL_R_PITCH, ix], s[MEL_R_YAW, ix] = w_roll, w_pitch, w_yaw
    s[MEL_ACCELZ, ix] = s[AZ, ix]
    if any_lane(idle):
        reset_mellinger(s, ix, idle)
