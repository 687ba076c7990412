"""Crazyflie physics as lane code: IMU, motors, rigid body with floor contact, battery.

Each function advances one physics tick for the vehicles selected by ``ix`` (one index when
compiled, all of them under NumPy; see ``sim.jit``). The recipe is sim.md §5:

- motors: command c → force c/65535·THRUST_MAX, 0 below THRUST_MIN, at most what the battery
  can give (the Vmotor cubic at the terminal voltage), 0 when the filtered Vbat is below 2 V,
  then a first-order lag τ (sim.md §1.3, §1.4, §1.7);
- rigid body: thrust along body z, linear body-frame drag, wind, gravity; torques
  τx = d(f3+f4−f1−f2), τy = d(f2+f3−f1−f4), τz = t2t(−f1+f2−f3+f4); semi-implicit Euler with
  the body-rate exponential map for the quaternion, renormalised every step;
- floor z = 0: an inelastic normal impulse (never below the floor), Coulomb friction, and a
  levelling torque that settles the body upright or upside down [inference, §5]; the contact
  force is part of the specific force the accelerometer feels (sim.md §3);
- battery: V = Voc(SoC) − R·I with the current from the motor load, SoC drain, the firmware's
  low-pass on Vbat and the pm.state low/critical timers (sim.md §1.6).

Pure: time is the ``t`` argument.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from swarmctl.sim import kernel_params as kp
from swarmctl.sim.jit import Lanes, jitable, select
from swarmctl.sim.params import UINT16_MAX
from swarmctl.sim.state import (
    ACC_SIGMA,
    AX,
    AX1,
    AX2,
    AY,
    AY1,
    AY2,
    AZ,
    AZ1,
    AZ2,
    CRITICAL_SINCE,
    CURRENT,
    F1,
    F2,
    F3,
    F4,
    GX,
    GX1,
    GX2,
    GY,
    GY1,
    GY2,
    GYRO_SIGMA,
    GZ,
    GZ1,
    GZ2,
    IN_CONTACT,
    LOW_SINCE,
    M1,
    M2,
    M3,
    M4,
    OK1,
    OK2,
    OK3,
    OK4,
    PM_STATE,
    PX,
    PY,
    PZ,
    QW,
    QX,
    QY,
    QZ,
    SFX,
    SFY,
    SFZ,
    SOC,
    VBAT,
    VBAT_FILT,
    VX,
    VY,
    VZ,
    WIND_X,
    WIND_Y,
    WIND_Z,
    WX,
    WY,
    WZ,
)

if TYPE_CHECKING:
    from swarmctl.sim.state import FloatArray, Tables

__all__ = [
    "PM_BATTERY",
    "PM_CHARGED",
    "PM_CHARGING",
    "PM_LOW_POWER",
    "PM_SHUTDOWN",
    "RAD2DEG",
    "biquad",
    "flush",
    "integrate_body",
    "motor_force_target",
    "sense",
    "update_battery",
    "update_motors",
]

#: pm.state codes as the firmware reports them (sim.md §1.6).
PM_BATTERY = 0
PM_CHARGING = 1
PM_CHARGED = 2
PM_LOW_POWER = 3
PM_SHUTDOWN = 4

RAD2DEG = 180.0 / np.pi
#: Magnitudes below this are flushed to 0: decaying states (a motor spinning down, a body
#: settling on the floor, a filter fed zeros) would otherwise sink into subnormal floats, on
#: which the CPU is about 100× slower; no physical quantity here is meaningful at 1e-30.
TINY = 1e-30


@jitable
def flush(x: Lanes) -> Lanes:
    """``x`` with magnitudes below TINY replaced by exactly 0."""
    return select(np.abs(x) < TINY, 0.0, x)


@jitable
def biquad(
    x: Lanes, d1: Lanes, d2: Lanes, b0: float, b1: float, b2: float, a1: float, a2: float
) -> tuple[Lanes, Lanes, Lanes]:
    """One step of a direct-form-II biquad: returns (output, new d1, new d2)."""
    d0 = x - d1 * a1 - d2 * a2
    return b0 * d0 + b1 * d1 + b2 * d2, d0, d1


@jitable
def _filter_into(
    s: FloatArray, ix: Lanes, x: Lanes, out: int, d1: int, d2: int, coeffs: tuple[float, ...]
) -> None:
    y, n1, n2 = biquad(
        x, s[d1, ix], s[d2, ix], coeffs[0], coeffs[1], coeffs[2], coeffs[3], coeffs[4]
    )
    # Under NumPy ``n2`` is a view of row d1, so d2 must be written before d1 is.
    s[d2, ix] = flush(n2)
    s[d1, ix] = flush(n1)
    s[out, ix] = flush(y)


@jitable
def sense(p: FloatArray, s: FloatArray, noise: FloatArray, j: int, ix: Lanes) -> None:
    """Read gyro (deg/s) and accelerometer (g) from the body and low-pass them (sim.md §2.2).

    ``noise[j % len(noise), ix, 3:6]`` are standard-normal gyro draws scaled by the per-vehicle
    σ (row GYRO_SIGMA), ``noise[…, 6:9]`` accelerometer draws scaled by ACC_SIGMA.
    """
    row = j % noise.shape[0]
    sigma = s[GYRO_SIGMA, ix]
    gyro = (
        p[kp.GYRO_B0, ix],
        p[kp.GYRO_B1, ix],
        p[kp.GYRO_B2, ix],
        p[kp.GYRO_A1, ix],
        p[kp.GYRO_A2, ix],
    )
    acc = (p[kp.ACC_B0, ix], p[kp.ACC_B1, ix], p[kp.ACC_B2, ix], p[kp.ACC_A1, ix], p[kp.ACC_A2, ix])
    _filter_into(s, ix, s[WX, ix] * RAD2DEG + sigma * noise[row, ix, 3], GX, GX1, GX2, gyro)
    _filter_into(s, ix, s[WY, ix] * RAD2DEG + sigma * noise[row, ix, 4], GY, GY1, GY2, gyro)
    _filter_into(s, ix, s[WZ, ix] * RAD2DEG + sigma * noise[row, ix, 5], GZ, GZ1, GZ2, gyro)
    acc_sigma = s[ACC_SIGMA, ix]
    g = p[kp.GRAVITY, ix]
    _filter_into(s, ix, s[SFX, ix] / g + acc_sigma * noise[row, ix, 6], AX, AX1, AX2, acc)
    _filter_into(s, ix, s[SFY, ix] / g + acc_sigma * noise[row, ix, 7], AY, AY1, AY2, acc)
    _filter_into(s, ix, s[SFZ, ix] / g + acc_sigma * noise[row, ix, 8], AZ, AZ1, AZ2, acc)


@jitable
def motor_force_target(
    p: FloatArray, ix: Lanes, command: Lanes, vbat: Lanes, vbat_filt: Lanes
) -> Lanes:
    """Steady force (N) of one motor for a uint16 command under HEAD's compensated map."""
    force = command / UINT16_MAX * p[kp.THRUST_MAX, ix]
    force = select(force < p[kp.THRUST_MIN, ix], 0.0, force)
    available = p[kp.VM_C0, ix] + vbat * (
        p[kp.VM_C1, ix] + vbat * (p[kp.VM_C2, ix] + vbat * p[kp.VM_C3, ix])
    )
    force = np.minimum(force, np.maximum(available, 0.0))
    return select(vbat_filt < p[kp.V_CUTOFF, ix], 0.0, force)


@jitable
def _lag_motor(p: FloatArray, s: FloatArray, ix: Lanes, force: int, command: int, ok: int) -> None:
    target = motor_force_target(p, ix, s[command, ix], s[VBAT, ix], s[VBAT_FILT, ix])
    # A failed motor stops at once: the fault is a broken prop or motor, not a slow spin-down.
    s[force, ix] = flush(
        (s[force, ix] + p[kp.MOTOR_ALPHA, ix] * (target - s[force, ix])) * s[ok, ix]
    )


@jitable
def update_motors(p: FloatArray, s: FloatArray, ix: Lanes) -> None:
    """Move each motor force toward its command's target with the first-order lag (§1.4)."""
    _lag_motor(p, s, ix, F1, M1, OK1)
    _lag_motor(p, s, ix, F2, M2, OK2)
    _lag_motor(p, s, ix, F3, M3, OK3)
    _lag_motor(p, s, ix, F4, M4, OK4)


@jitable
def integrate_body(p: FloatArray, s: FloatArray, ix: Lanes) -> Lanes:
    """Advance pose and twist by one tick; returns the lanes that hit the floor hard.

    A hard impact is a touchdown faster than ``impact_speed`` or more tilted than
    ``impact_tilt_deg`` (sim.md §3 suggestion); the caller marks those vehicles crashed.
    """
    dt, g = p[kp.DT, ix], p[kp.GRAVITY, ix]
    qx, qy, qz, qw = s[QX, ix], s[QY, ix], s[QZ, ix], s[QW, ix]
    # Rotation matrix body → world.
    r00 = 1.0 - 2.0 * (qy * qy + qz * qz)
    r01 = 2.0 * (qx * qy - qz * qw)
    r02 = 2.0 * (qx * qz + qy * qw)
    r10 = 2.0 * (qx * qy + qz * qw)
    r11 = 1.0 - 2.0 * (qx * qx + qz * qz)
    r12 = 2.0 * (qy * qz - qx * qw)
    r20 = 2.0 * (qx * qz - qy * qw)
    r21 = 2.0 * (qy * qz + qx * qw)
    r22 = 1.0 - 2.0 * (qx * qx + qy * qy)
    f1, f2, f3, f4 = s[F1, ix], s[F2, ix], s[F3, ix], s[F4, ix]
    vx, vy, vz = s[VX, ix], s[VY, ix], s[VZ, ix]
    # Thrust and linear drag in the body frame (sim.md §1.5), then to the world frame.
    bvx = r00 * vx + r10 * vy + r20 * vz
    bvy = r01 * vx + r11 * vy + r21 * vz
    bvz = r02 * vx + r12 * vy + r22 * vz
    fbx = -p[kp.DRAG_XY, ix] * bvx
    fby = -p[kp.DRAG_XY, ix] * bvy
    fbz = (f1 + f2 + f3 + f4) - p[kp.DRAG_Z, ix] * bvz
    ax = (r00 * fbx + r01 * fby + r02 * fbz + s[WIND_X, ix]) / p[kp.MASS, ix]
    ay = (r10 * fbx + r11 * fby + r12 * fbz + s[WIND_Y, ix]) / p[kp.MASS, ix]
    az = (r20 * fbx + r21 * fby + r22 * fbz + s[WIND_Z, ix]) / p[kp.MASS, ix]
    vx1 = vx + ax * dt
    vy1 = vy + ay * dt
    vz1 = vz + (az - g) * dt
    z1 = s[PZ, ix] + vz1 * dt
    # Floor: an inelastic impulse cancels the downward speed; its acceleration is felt.
    contact = z1 <= 0.0
    normal = select(contact, np.maximum(-vz1 / dt, 0.0), 0.0)
    touchdown = contact & (s[IN_CONTACT, ix] == 0.0)
    impact = touchdown & ((-vz1 > p[kp.IMPACT_SPEED, ix]) | (r22 < p[kp.IMPACT_COS_TILT, ix]))
    vz1 = select(contact, np.maximum(vz1, 0.0), vz1)
    z1 = select(contact, 0.0, z1)
    # Coulomb friction removes at most μ·N·dt/m of horizontal speed (static when it can).
    speed = np.sqrt(vx1 * vx1 + vy1 * vy1)
    slow = p[kp.FRICTION, ix] * normal * dt
    keep = select(contact, np.maximum(1.0 - slow / np.maximum(speed, 1e-12), 0.0), 1.0)
    fric_x = vx1 * (keep - 1.0) / dt
    fric_y = vy1 * (keep - 1.0) / dt
    vx1 = vx1 * keep
    vy1 = vy1 * keep
    s[PX, ix] = s[PX, ix] + vx1 * dt
    s[PY, ix] = s[PY, ix] + vy1 * dt
    s[PZ, ix] = z1
    s[VX, ix], s[VY, ix], s[VZ, ix] = flush(vx1), flush(vy1), flush(vz1)
    s[IN_CONTACT, ix] = select(contact, 1.0, 0.0)
    # Specific force (everything but gravity), rotated into the body frame for the IMU.
    sx, sy, sz = ax + fric_x, ay + fric_y, az + normal
    s[SFX, ix] = r00 * sx + r10 * sy + r20 * sz
    s[SFY, ix] = r01 * sx + r11 * sy + r21 * sz
    s[SFZ, ix] = r02 * sx + r12 * sy + r22 * sz
    # Torques (sim.md §5) plus the floor's levelling torque toward upright or upside down.
    wx, wy, wz = s[WX, ix], s[WY, ix], s[WZ, ix]
    tx = p[kp.ARM_D, ix] * (f3 + f4 - f1 - f2)
    ty = p[kp.ARM_D, ix] * (f2 + f3 - f1 - f4)
    tz = p[kp.T2T, ix] * (-f1 + f2 - f3 + f4)
    support = np.minimum(normal / g, 1.0)
    side = select(r22 >= 0.0, 1.0, -1.0)
    tx = tx + support * (-p[kp.FLOOR_K, ix] * side * r21 - p[kp.FLOOR_CX, ix] * wx)
    ty = ty + support * (p[kp.FLOOR_K, ix] * side * r20 - p[kp.FLOOR_CY, ix] * wy)
    tz = tz - support * p[kp.FLOOR_CZ, ix] * wz
    # Euler's equations with the diagonal inertia; semi-implicit: new rates turn the body.
    wx = wx + (tx - (p[kp.IZZ, ix] - p[kp.IYY, ix]) * wy * wz) / p[kp.IXX, ix] * dt
    wy = wy + (ty - (p[kp.IXX, ix] - p[kp.IZZ, ix]) * wz * wx) / p[kp.IYY, ix] * dt
    wz = wz + (tz - (p[kp.IYY, ix] - p[kp.IXX, ix]) * wx * wy) / p[kp.IZZ, ix] * dt
    s[WX, ix], s[WY, ix], s[WZ, ix] = flush(wx), flush(wy), flush(wz)
    rate = np.sqrt(wx * wx + wy * wy + wz * wz)
    half = 0.5 * rate * dt
    k = select(rate > 1e-9, np.sin(half) / np.maximum(rate, 1e-9), 0.5 * dt)
    dx, dy, dz, dw = k * wx, k * wy, k * wz, np.cos(half)
    nw = qw * dw - qx * dx - qy * dy - qz * dz
    nx = qw * dx + qx * dw + qy * dz - qz * dy
    ny = qw * dy - qx * dz + qy * dw + qz * dx
    nz = qw * dz + qx * dy - qy * dx + qz * dw
    nx, ny, nz = flush(nx), flush(ny), flush(nz)
    inv = 1.0 / np.sqrt(nx * nx + ny * ny + nz * nz + nw * nw)
    s[QX, ix], s[QY, ix], s[QZ, ix], s[QW, ix] = nx * inv, ny * inv, nz * inv, nw * inv
    return impact


@jitable
def update_battery(p: FloatArray, tables: Tables, s: FloatArray, t: float, ix: Lanes) -> None:
    """Drain the cell by the motor load and update the sagging and filtered voltages (§1.6).

    Current grows with force^1.5 (momentum theory: induced power ∝ T^1.5), calibrated so four
    motors at hover draw ``hover_current_a``.
    """
    f1, f2, f3, f4 = s[F1, ix], s[F2, ix], s[F3, ix], s[F4, ix]
    load = (f1 * np.sqrt(f1) + f2 * np.sqrt(f2) + f3 * np.sqrt(f3) + f4 * np.sqrt(f4)) / (
        p[kp.F_HOVER, ix] * np.sqrt(p[kp.F_HOVER, ix])
    )
    current = p[kp.IDLE_CURRENT, ix] + p[kp.MOTOR_CURRENT, ix] * load
    soc = np.maximum(s[SOC, ix] - current * p[kp.DT, ix] / p[kp.CAPACITY_AS, ix], 0.0)
    vbat = np.interp(soc, tables.voc_soc, tables.voc_volts) - p[kp.R_INT, ix] * current
    vfilt = s[VBAT_FILT, ix] + p[kp.VBAT_ALPHA, ix] * (vbat - s[VBAT_FILT, ix])
    low_since = select(
        vfilt < p[kp.V_LOW, ix], select(s[LOW_SINCE, ix] < 0.0, t, s[LOW_SINCE, ix]), -1.0
    )
    crit_since = select(
        vfilt < p[kp.V_CRITICAL, ix],
        select(s[CRITICAL_SINCE, ix] < 0.0, t, s[CRITICAL_SINCE, ix]),
        -1.0,
    )
    low = (low_since >= 0.0) & (t - low_since > p[kp.LOW_TIMEOUT, ix])
    critical = (crit_since >= 0.0) & (t - crit_since > p[kp.LOW_TIMEOUT, ix])
    s[SOC, ix], s[VBAT, ix], s[VBAT_FILT, ix], s[CURRENT, ix] = soc, vbat, vfilt, current
    s[LOW_SINCE, ix], s[CRITICAL_SINCE, ix] = low_since, crit_since
    s[PM_STATE, ix] = select(critical, PM_SHUTDOWN, select(low, PM_LOW_POWER, PM_BATTERY))
