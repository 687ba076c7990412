"""Firmware log variables of the simulated Crazyflies, by their firmware names.

``LOG_VARIABLES`` is what the state matrix can answer; :func:`read_log_variable` reads one of
them. Names, units and conventions follow the firmware (crtp.md §7): degrees with legacy pitch
in ``stabilizer``/``controller``, volts, g, deg/s; ``controller.r_*`` in rad/s; the compressed
``stateEstimateZ``/``ctrltargetZ`` in mm, mm/s, mm/s² and milliradians/s; ``motor.mN`` the PWM
after battery compensation and ``motor.mNreq`` the mixer's request before the cap. Controller
internals (PID terms, targets) are the rows the kernel stores for logging (``state.TERMS`` …).
Pure: no time, no IO.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np

from swarmctl.errors import SwarmctlError
from swarmctl.sim import kernel_params as kp
from swarmctl.sim import state as st
from swarmctl.sim.supervisor import supervisor_bits_one

if TYPE_CHECKING:
    from swarmctl.sim.state import FloatArray, Tables

__all__ = [
    "LOG_VARIABLES",
    "battery_percent",
    "compensated_pwm",
    "compress_quaternion",
    "read_log_variable",
]

Reader = Callable[["FloatArray", "FloatArray", "Tables", int], float]

_ROWS: dict[str, int] = {
    "stateEstimate.x": st.EST_X,
    "stateEstimate.y": st.EST_Y,
    "stateEstimate.z": st.EST_Z,
    "stateEstimate.vx": st.EST_VX,
    "stateEstimate.vy": st.EST_VY,
    "stateEstimate.vz": st.EST_VZ,
    "stateEstimate.roll": st.EST_ROLL,
    "stateEstimate.pitch": st.EST_PITCH,
    "stateEstimate.yaw": st.EST_YAW,
    "stabilizer.roll": st.EST_ROLL,
    "stabilizer.pitch": st.EST_PITCH,
    "stabilizer.yaw": st.EST_YAW,
    "stabilizer.thrust": st.THRUST,
    "pm.vbat": st.VBAT_FILT,
    "pm.state": st.PM_STATE,
    "gyro.x": st.GX,
    "gyro.y": st.GY,
    "gyro.z": st.GZ,
    "acc.x": st.AX,
    "acc.y": st.AY,
    "acc.z": st.AZ,
    # controller_pid.c: outputs, desired attitude and rates, the thrust it hands on
    "controller.cmd_thrust": st.THRUST,
    "controller.actuatorThrust": st.THRUST,
    "controller.cmd_roll": st.OUT_ROLL,
    "controller.cmd_pitch": st.OUT_PITCH,
    "controller.cmd_yaw": st.OUT_YAW,
    "controller.ctr_yaw": st.OUT_YAW,
    "controller.accelz": st.AZ,
    "controller.roll": st.ATT_SP_ROLL,
    "controller.pitch": st.ATT_SP_PITCH,
    "controller.yaw": st.YAW_DESIRED,
    "controller.rollRate": st.RATE_SP_ROLL,
    "controller.pitchRate": st.RATE_SP_PITCH,
    "controller.yawRate": st.RATE_SP_YAW,
    # the setpoint the controller follows (stabilizer.c ctrltarget)
    "ctrltarget.x": st.SP_X,
    "ctrltarget.y": st.SP_Y,
    "ctrltarget.z": st.SP_Z,
    "ctrltarget.vx": st.SP_VX,
    "ctrltarget.vy": st.SP_VY,
    "ctrltarget.vz": st.SP_VZ,
    "ctrltarget.roll": st.SP_ROLL,
    "ctrltarget.pitch": st.SP_PITCH,
    "ctrltarget.yaw": st.SP_YAWRATE,
    "ctrltarget.ax": st.SP_AX,
    "ctrltarget.ay": st.SP_AY,
    "ctrltarget.az": st.SP_AZ,
    # controller_mellinger.c's log group (frozen while the PID controller flies)
    "ctrlMel.cmd_thrust": st.MEL_CMD_THRUST,
    "ctrlMel.cmd_roll": st.MEL_CMD_ROLL,
    "ctrlMel.cmd_pitch": st.MEL_CMD_PITCH,
    "ctrlMel.cmd_yaw": st.MEL_CMD_YAW,
    "ctrlMel.r_roll": st.MEL_R_ROLL,
    "ctrlMel.r_pitch": st.MEL_R_PITCH,
    "ctrlMel.r_yaw": st.MEL_R_YAW,
    "ctrlMel.accelz": st.MEL_ACCELZ,
    "ctrlMel.zdx": st.MEL_ZDX,
    "ctrlMel.zdy": st.MEL_ZDY,
    "ctrlMel.zdz": st.MEL_ZDZ,
    "ctrlMel.i_err_x": st.MEL_IX,
    "ctrlMel.i_err_y": st.MEL_IY,
    "ctrlMel.i_err_z": st.MEL_IZ,
    # position_controller_pid.c: desired values and the estimate in the heading frame
    "posCtl.targetX": st.TGT_X,
    "posCtl.targetY": st.TGT_Y,
    "posCtl.targetZ": st.TGT_Z,
    "posCtl.targetVX": st.TGT_VX,
    "posCtl.targetVY": st.TGT_VY,
    "posCtl.targetVZ": st.TGT_VZ,
    "posCtl.bodyX": st.BODY_X,
    "posCtl.bodyY": st.BODY_Y,
    "posCtl.bodyVX": st.BODY_VX,
    "posCtl.bodyVY": st.BODY_VY,
}
for _n, _row in enumerate((st.REQ1, st.REQ2, st.REQ3, st.REQ4), start=1):
    _ROWS[f"motor.m{_n}req"] = _row


def _add_terms(names: dict[str, int]) -> None:
    """PID terms: pid_attitude/pid_rate ``<axis>_out{P,I,D}``, posCtl ``X{p,i,d}``/``VX{p,i,d}``."""
    loops = {
        "pid_attitude.{}_out": (st.ATT_ROLL, st.ATT_PITCH, st.ATT_YAW),
        "pid_rate.{}_out": (st.RATE_ROLL, st.RATE_PITCH, st.RATE_YAW),
    }
    for pattern, rows in loops.items():
        for axis, row in zip(("roll", "pitch", "yaw"), rows, strict=True):
            base = st.TERMS + 3 * ((row - st.ATT_ROLL) // 2)
            for k, term in enumerate("PID"):
                names[pattern.format(axis) + term] = base + k
    posctl = {
        "X": st.POS_X,
        "Y": st.POS_Y,
        "Z": st.POS_Z,
        "VX": st.VEL_X,
        "VY": st.VEL_Y,
        "VZ": st.VEL_Z,
    }
    for axis, row in posctl.items():
        base = st.TERMS + 3 * ((row - st.ATT_ROLL) // 2)
        for k, term in enumerate("pid"):
            names[f"posCtl.{axis}{term}"] = base + k


_add_terms(_ROWS)
#: The PID feed-forward terms (every kff gain is 0) and the charge current: exactly 0 (docs/sim.md).
_ZERO = frozenset(
    [f"pid_attitude.{a}_outFF" for a in ("roll", "pitch", "yaw")]
    + [f"pid_rate.{a}_outFF" for a in ("roll", "pitch", "yaw")]
    + [f"posCtl.{a}ff" for a in ("X", "Y", "Z", "VX", "VY", "VZ")]
    + ["pm.chargeCurrent"]
)


def battery_percent(volts: FloatArray, tables: Tables) -> FloatArray:
    """pm.batteryLevel: whole percent read off the Voc curve at the reported voltage.

    The firmware estimates charge from the loaded, filtered voltage (sim.md §1.6), so the level
    dips while the motors pull current.
    """
    percent: FloatArray = np.floor(100.0 * np.interp(volts, tables.voc_volts, tables.voc_soc))
    return percent


def compensated_pwm(p: FloatArray, i: int, command: float, vbat: float) -> float:
    """The PWM duty (uint16) that gives ``command``'s force at ``vbat`` (motors.c, HEAD).

    The firmware turns the requested thrust into a motor voltage with the propeller's Vmotor
    cubic and divides by the battery voltage; below the 2 V cutoff the motors get nothing.
    """
    if vbat < p[kp.V_CUTOFF, i] or command <= 0.0:
        return 0.0
    force = command / 65535.0 * p[kp.THRUST_MAX, i]
    c0, c1, c2, c3 = (float(p[row, i]) for row in (kp.VM_C0, kp.VM_C1, kp.VM_C2, kp.VM_C3))
    volts = 2.0
    for _ in range(30):  # Newton on c0 + c1·V + c2·V² + c3·V³ = force; monotonic on 0..5 V
        value = c0 + volts * (c1 + volts * (c2 + volts * c3)) - force
        slope = c1 + volts * (2.0 * c2 + 3.0 * volts * c3)
        step = value / slope
        volts = min(max(volts - step, 0.0), 5.0)
        if abs(step) < 1e-9:
            break
    return float(min(max(volts / vbat, 0.0), 1.0) * 65535.0)


def _estimate_quaternion(s: FloatArray, i: int) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the attitude estimate (roll, −legacy pitch, yaw; ZYX)."""
    roll = math.radians(s[st.EST_ROLL, i]) / 2.0
    pitch = -math.radians(s[st.EST_PITCH, i]) / 2.0
    yaw = math.radians(s[st.EST_YAW, i]) / 2.0
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def compress_quaternion(q: tuple[float, float, float, float]) -> int:
    """The firmware's 32-bit quaternion (quatcompress.h): the index of the largest component
    in the top two bits, then the other three as sign + 9-bit magnitude over 1/√2."""
    largest = max(range(4), key=lambda k: abs(q[k]))
    negate = q[largest] < 0.0
    packed = largest
    for k in range(4):
        if k != largest:
            sign = int((q[k] < 0.0) != negate)
            magnitude = int(511 * (abs(q[k]) / math.sqrt(0.5)) + 0.5)
            packed = (packed << 10) | (sign << 9) | magnitude
    return packed


def _world_acc(s: FloatArray, i: int) -> tuple[float, float, float]:
    """Acceleration without gravity, world frame, in g (stateEstimate.ax …)."""
    qx, qy, qz, qw = (float(s[row, i]) for row in (st.QX, st.QY, st.QZ, st.QW))
    ax, ay, az = float(s[st.AX, i]), float(s[st.AY, i]), float(s[st.AZ, i])
    rotation = np.array(
        [
            [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
            [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
            [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
        ]
    )
    world = rotation @ np.array([ax, ay, az])
    return float(world[0]), float(world[1]), float(world[2]) - 1.0


def _derived(s: FloatArray, p: FloatArray, tables: Tables, i: int, name: str) -> float | None:
    group, _, item = name.partition(".")
    if name == "pm.vbatMV":
        return float(round(s[st.VBAT_FILT, i] * 1000.0))
    if name == "pm.batteryLevel":
        return float(battery_percent(s[st.VBAT_FILT, i : i + 1], tables)[0])
    if name == "supervisor.info":
        return float(supervisor_bits_one(float(s[st.SUP_STATE, i]), float(s[st.TUMBLED, i])))
    if group == "controller" and item in ("r_roll", "r_pitch", "r_yaw"):
        gyro = {"r_roll": s[st.GX, i], "r_pitch": -s[st.GY, i], "r_yaw": s[st.GZ, i]}
        return math.radians(float(gyro[item]))
    if name == "stabilizer.rtStab":
        return 1.0 / float(p[kp.DT, i])
    if group == "motor" and item in ("m1", "m2", "m3", "m4"):
        command = float(s[st.M1 + int(item[1]) - 1, i])
        return compensated_pwm(p, i, command, float(s[st.VBAT_FILT, i]))
    if group == "stateEstimate" and item in ("ax", "ay", "az"):
        return _world_acc(s, i)["xyz".index(item[1])]
    if group == "stateEstimate" and item in ("qx", "qy", "qz", "qw"):
        return _estimate_quaternion(s, i)["xyzw".index(item[1])]
    if group in ("stateEstimateZ", "ctrltargetZ"):
        return _compressed(s, i, group, item)
    return None


def _compressed(s: FloatArray, i: int, group: str, item: str) -> float:
    """stateEstimateZ/ctrltargetZ: mm, mm/s, mm/s², mrad/s and the packed quaternion."""
    if item == "quat":
        return float(compress_quaternion(_estimate_quaternion(s, i)))
    if item.startswith("rate"):
        gyro = {"rateRoll": s[st.GX, i], "ratePitch": -s[st.GY, i], "rateYaw": s[st.GZ, i]}
        return float(round(math.radians(float(gyro[item])) * 1000.0))
    axis = "xyz".index(item[-1])
    if item.startswith("a"):
        if group == "ctrltargetZ":
            return float(round(float(s[st.SP_AX + axis, i]) * 1000.0))  # mm/s²
        return float(round(_world_acc(s, i)[axis] * 9.81 * 1000.0))
    if group == "stateEstimateZ":
        row = (st.EST_VX if item.startswith("v") else st.EST_X) + axis
    else:
        row = (st.SP_VX if item.startswith("v") else st.SP_X) + axis
    return float(round(float(s[row, i]) * 1000.0))


_DERIVED = (
    "pm.vbatMV",
    "pm.batteryLevel",
    "supervisor.info",
    "stabilizer.rtStab",
    "controller.r_roll",
    "controller.r_pitch",
    "controller.r_yaw",
    *(f"motor.m{n}" for n in range(1, 5)),
    *(f"stateEstimate.{a}" for a in ("ax", "ay", "az", "qx", "qy", "qz", "qw")),
    *(f"stateEstimateZ.{n}" for n in ("x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az")),
    *(f"stateEstimateZ.{n}" for n in ("quat", "rateRoll", "ratePitch", "rateYaw")),
    *(f"ctrltargetZ.{n}" for n in ("x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az")),
)

#: Every name :meth:`SimSwarm.log_value` knows.
LOG_VARIABLES: frozenset[str] = frozenset((*_ROWS, *_ZERO, *_DERIVED))
_ROW_OF = MappingProxyType(dict(_ROWS))


def read_log_variable(s: FloatArray, p: FloatArray, tables: Tables, i: int, name: str) -> float:
    """The value of log variable ``name`` for vehicle column ``i`` of the state ``s``.

    Raises:
        SwarmctlError: ``name`` is not one of ``LOG_VARIABLES``.
    """
    row = _ROW_OF.get(name)
    if row is not None:
        return float(s[row, i])
    if name in _ZERO:
        return 0.0
    value = _derived(s, p, tables, i, name)
    if value is None:
        raise SwarmctlError(f"sim: unknown log variable {name!r}")
    return value
