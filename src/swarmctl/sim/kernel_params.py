"""The kernel's view of :class:`VehicleParams`: a (ROWS, N) matrix, derived numbers precomputed.

The kernel reads ``p[kp.MOTOR_ALPHA, ix]`` instead of recomputing ``1 − exp(−dt/τ)`` a
thousand times a second. A matrix with a column per vehicle, rather than a tuple of floats,
because numba re-types a 92-field tuple on every call (≈6 µs) but an array almost for free,
and because a column can be changed for one vehicle (a gain written over the radio).
Everything here is derived arithmetic on :class:`VehicleParams`; see that class for sources.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from swarmctl.sim.params import UINT16_MAX, VehicleParams
from swarmctl.sim.state import Schedule, Tables

if TYPE_CHECKING:
    from swarmctl.sim.state import FloatArray

__all__ = ["ROWS", "biquad_coefficients", "pack", "pack_column", "schedule", "tables"]


# Rows of the (ROWS, N) parameter matrix; one column per vehicle, so gains can differ.
(DT, MASS, GRAVITY, ARM_D, IXX, IYY, IZZ) = range(0, 7)  # ARM_D: moment arm arm/√2 (§5)
(THRUST_MAX, THRUST_MIN, T2T, MOTOR_ALPHA, IDLE_THRUST) = range(7, 12)  # α = 1 − exp(−dt/τ)
(VM_C0, VM_C1, VM_C2, VM_C3) = range(12, 16)  # Vmotor → thrust cubic
(DRAG_XY, DRAG_Z, FRICTION) = range(16, 19)
# Floor levelling: stiffness m·g·arm per unit sin(tilt), damping per axis (N·m·s).
(FLOOR_K, FLOOR_CX, FLOOR_CY, FLOOR_CZ, IMPACT_SPEED, IMPACT_COS_TILT) = range(19, 25)
(CAPACITY_AS, R_INT, IDLE_CURRENT, MOTOR_CURRENT, F_HOVER) = range(25, 30)  # A·s, Ω, A, A, N
(VBAT_ALPHA, V_LOW, V_CRITICAL, LOW_TIMEOUT, V_CUTOFF) = range(30, 35)
(GYRO_B0, GYRO_B1, GYRO_B2, GYRO_A1, GYRO_A2) = range(35, 40)  # biquad coefficients
(ACC_B0, ACC_B1, ACC_B2, ACC_A1, ACC_A2) = range(40, 45)
(ATT_DT, POS_DT) = range(45, 47)  # loop periods (s)
(RATE_RP_KP, RATE_RP_KI, RATE_RP_KD, RATE_RP_IL) = range(47, 51)
(RATE_YAW_KP, RATE_YAW_KI, RATE_YAW_KD, RATE_YAW_IL) = range(51, 55)
(ATT_RP_KP, ATT_RP_KI, ATT_RP_KD, ATT_RP_IL) = range(55, 59)
(ATT_YAW_KP, ATT_YAW_KI, ATT_YAW_KD, ATT_YAW_IL) = range(59, 63)
# Position loops; the velocity limits are already 1.1 × vMax and 1.1 × max(vMaxZ, 0.5) (§2.6).
(POS_XY_KP, POS_XY_KI, POS_Z_KP, POS_Z_KI, POS_XY_VLIMIT, POS_Z_VLIMIT) = range(63, 69)
(VEL_XY_KP, VEL_XY_KI, VEL_XY_KD, VEL_Z_KP, VEL_Z_KI, RP_LIMIT) = range(69, 75)
# VZ_OUT_LIMIT: the vz PID's output limit, UINT16_MAX / 2 / thrust_scale.
(THRUST_BASE, THRUST_MIN_CMD, THRUST_SCALE, VZ_OUT_LIMIT, PID_IL) = range(75, 80)
(EXT_ALPHA, EXT_BETA) = range(80, 82)
(LEVELOUT_S, SHUTDOWN_S, FLYING_TIMEOUT_S, LANDED_TIMEOUT_S) = range(82, 86)
(TILT_G, TILT_S, DOWN_G, DOWN_S, FREEFALL_G, ESTOP_TIMEOUT_S) = range(86, 92)
# Barometer (σ per 100 Hz sample, drift step σ per sample, floor altitude) and the altitude
# estimator's posEstAlt parameters; EST_DT is the attitude estimator's period.
(BARO_NOISE, BARO_DRIFT_STEP, BARO_GROUND) = range(92, 95)
(ALT_ALPHA, ALT_VEL_FACTOR, ALT_DEADBAND, ALT_VZ_ALPHA, EST_DT) = range(95, 100)
# The Mellinger controller's ctrlMel gains (position, mass, attitude), VehicleParams.mel_*.
(MEL_KP_XY, MEL_KD_XY, MEL_KI_XY, MEL_I_RANGE_XY) = range(100, 104)
(MEL_KP_Z, MEL_KD_Z, MEL_KI_Z, MEL_I_RANGE_Z, MEL_MASS, MEL_MASS_THRUST) = range(104, 110)
(MEL_KR_XY, MEL_KW_XY, MEL_KI_M_XY, MEL_I_RANGE_M_XY) = range(110, 114)
(MEL_KR_Z, MEL_KW_Z, MEL_KI_M_Z, MEL_I_RANGE_M_Z, MEL_KD_OMEGA_RP) = range(114, 119)

#: Number of rows.
ROWS = 119


def biquad_coefficients(
    sample_hz: float, cutoff_hz: float
) -> tuple[float, float, float, float, float]:
    """Second-order Butterworth low-pass (bilinear transform) as ``(b0, b1, b2, a1, a2)``.

    The same design the firmware uses for its gyro and accelerometer filters (sim.md §2.2).
    """
    ohm = math.tan(math.pi * cutoff_hz / sample_hz)
    root2 = 2.0 * math.cos(math.pi / 4.0)
    c = 1.0 + root2 * ohm + ohm * ohm
    b0 = ohm * ohm / c
    return b0, 2.0 * b0, b0, 2.0 * (ohm * ohm - 1.0) / c, (1.0 - root2 * ohm + ohm * ohm) / c


def pack_column(params: VehicleParams) -> FloatArray:
    """One vehicle's column: ``params`` flattened, with what the kernel needs precomputed."""
    dt = 1.0 / params.physics_rate_hz
    floor_k = params.mass_kg * params.gravity * params.arm_m
    zeta2 = 2.0 * params.floor_damping_ratio
    gyro = biquad_coefficients(params.physics_rate_hz, params.gyro_lpf_hz)
    acc = biquad_coefficients(params.physics_rate_hz, params.acc_lpf_hz)
    sched = schedule(params)
    values = {
        DT: dt,
        MASS: params.mass_kg,
        GRAVITY: params.gravity,
        ARM_D: params.arm_m / math.sqrt(2.0),
        IXX: params.inertia_xx,
        IYY: params.inertia_yy,
        IZZ: params.inertia_zz,
        THRUST_MAX: params.thrust_max_n,
        THRUST_MIN: params.thrust_min_n,
        T2T: params.thrust_to_torque_m,
        MOTOR_ALPHA: 1.0 - math.exp(-dt / params.motor_tau_s),
        IDLE_THRUST: params.idle_thrust,
        VM_C0: params.vmotor_c0,
        VM_C1: params.vmotor_c1,
        VM_C2: params.vmotor_c2,
        VM_C3: params.vmotor_c3,
        DRAG_XY: params.drag_xy,
        DRAG_Z: params.drag_z,
        FRICTION: params.floor_friction,
        FLOOR_K: floor_k,
        FLOOR_CX: zeta2 * math.sqrt(floor_k * params.inertia_xx),
        FLOOR_CY: zeta2 * math.sqrt(floor_k * params.inertia_yy),
        FLOOR_CZ: zeta2 * math.sqrt(floor_k * params.inertia_zz),
        IMPACT_SPEED: params.impact_speed_mps,
        IMPACT_COS_TILT: math.cos(math.radians(params.impact_tilt_deg)),
        CAPACITY_AS: params.battery_capacity_mah * 3.6,
        R_INT: params.battery_resistance_ohm,
        IDLE_CURRENT: params.idle_current_a,
        MOTOR_CURRENT: max(params.hover_current_a - params.idle_current_a, 0.0) / 4.0,
        F_HOVER: params.mass_kg * params.gravity / 4.0,
        VBAT_ALPHA: params.vbat_filter_alpha,
        V_LOW: params.battery_low_v,
        V_CRITICAL: params.battery_critical_v,
        LOW_TIMEOUT: params.battery_low_timeout_s,
        V_CUTOFF: params.battery_cutoff_v,
        GYRO_B0: gyro[0],
        GYRO_B1: gyro[1],
        GYRO_B2: gyro[2],
        GYRO_A1: gyro[3],
        GYRO_A2: gyro[4],
        ACC_B0: acc[0],
        ACC_B1: acc[1],
        ACC_B2: acc[2],
        ACC_A1: acc[3],
        ACC_A2: acc[4],
        ATT_DT: dt * sched.attitude_every,
        POS_DT: dt * sched.position_every,
        RATE_RP_KP: params.rate_rp_kp,
        RATE_RP_KI: params.rate_rp_ki,
        RATE_RP_KD: params.rate_rp_kd,
        RATE_RP_IL: params.rate_rp_ilimit,
        RATE_YAW_KP: params.rate_yaw_kp,
        RATE_YAW_KI: params.rate_yaw_ki,
        RATE_YAW_KD: params.rate_yaw_kd,
        RATE_YAW_IL: params.rate_yaw_ilimit,
        ATT_RP_KP: params.att_rp_kp,
        ATT_RP_KI: params.att_rp_ki,
        ATT_RP_KD: params.att_rp_kd,
        ATT_RP_IL: params.att_rp_ilimit,
        ATT_YAW_KP: params.att_yaw_kp,
        ATT_YAW_KI: params.att_yaw_ki,
        ATT_YAW_KD: params.att_yaw_kd,
        ATT_YAW_IL: params.att_yaw_ilimit,
        POS_XY_KP: params.pos_xy_kp,
        POS_XY_KI: params.pos_xy_ki,
        POS_Z_KP: params.pos_z_kp,
        POS_Z_KI: params.pos_z_ki,
        POS_XY_VLIMIT: 1.1 * params.pos_vel_max_mps,
        POS_Z_VLIMIT: 1.1 * max(params.pos_vel_z_max_mps, 0.5),
        VEL_XY_KP: params.vel_xy_kp,
        VEL_XY_KI: params.vel_xy_ki,
        VEL_XY_KD: params.vel_xy_kd,
        VEL_Z_KP: params.vel_z_kp,
        VEL_Z_KI: params.vel_z_ki,
        RP_LIMIT: params.vel_rp_limit_deg,
        THRUST_BASE: params.thrust_base,
        THRUST_MIN_CMD: params.thrust_min_cmd,
        THRUST_SCALE: params.thrust_scale,
        VZ_OUT_LIMIT: UINT16_MAX / 2.0 / params.thrust_scale,
        PID_IL: params.pid_ilimit,
        EXT_ALPHA: params.extpos_alpha,
        EXT_BETA: params.extpos_beta,
        LEVELOUT_S: params.setpoint_levelout_s,
        SHUTDOWN_S: params.setpoint_shutdown_s,
        FLYING_TIMEOUT_S: params.is_flying_timeout_s,
        LANDED_TIMEOUT_S: params.landed_timeout_s,
        TILT_G: params.tumble_tilt_g,
        TILT_S: params.tumble_tilt_s,
        DOWN_G: params.tumble_down_g,
        DOWN_S: params.tumble_down_s,
        FREEFALL_G: params.freefall_g,
        ESTOP_TIMEOUT_S: params.estop_watchdog_s,
        BARO_NOISE: params.baro_noise_m,
        BARO_DRIFT_STEP: params.baro_drift_mps * math.sqrt(dt * sched.position_every),
        BARO_GROUND: params.baro_ground_asl_m,
        ALT_ALPHA: params.alt_alpha_asl,
        ALT_VEL_FACTOR: params.alt_vel_factor,
        ALT_DEADBAND: params.alt_vacc_deadband_g,
        ALT_VZ_ALPHA: params.alt_velz_alpha,
        EST_DT: dt * sched.estimator_every,
        MEL_KP_XY: params.mel_kp_xy,
        MEL_KD_XY: params.mel_kd_xy,
        MEL_KI_XY: params.mel_ki_xy,
        MEL_I_RANGE_XY: params.mel_i_range_xy,
        MEL_KP_Z: params.mel_kp_z,
        MEL_KD_Z: params.mel_kd_z,
        MEL_KI_Z: params.mel_ki_z,
        MEL_I_RANGE_Z: params.mel_i_range_z,
        MEL_MASS: params.mel_mass_kg,
        MEL_MASS_THRUST: params.mel_mass_thrust,
        MEL_KR_XY: params.mel_kr_xy,
        MEL_KW_XY: params.mel_kw_xy,
        MEL_KI_M_XY: params.mel_ki_m_xy,
        MEL_I_RANGE_M_XY: params.mel_i_range_m_xy,
        MEL_KR_Z: params.mel_kr_z,
        MEL_KW_Z: params.mel_kw_z,
        MEL_KI_M_Z: params.mel_ki_m_z,
        MEL_I_RANGE_M_Z: params.mel_i_range_m_z,
        MEL_KD_OMEGA_RP: params.mel_kd_omega_rp,
    }
    column = np.full(ROWS, np.nan)
    for row, value in values.items():
        column[row] = value
    return column


def pack(params: VehicleParams, n: int) -> FloatArray:
    """The (ROWS, n) parameter matrix of ``n`` vehicles sharing ``params``."""
    return np.repeat(pack_column(params)[:, np.newaxis], n, axis=1)


def schedule(params: VehicleParams) -> Schedule:
    """Physics ticks per loop period of each firmware task."""
    return Schedule(
        attitude_every=params.ticks_per(params.attitude_rate_hz),
        estimator_every=params.ticks_per(params.estimator_rate_hz),
        position_every=params.ticks_per(params.position_rate_hz),
        supervisor_every=params.ticks_per(params.supervisor_rate_hz),
    )


def tables(params: VehicleParams) -> Tables:
    """The Voc(SoC) curve as two increasing arrays for ``np.interp``."""
    return Tables(
        voc_soc=np.array([soc for soc, _ in params.voc_curve], dtype=np.float64),
        voc_volts=np.array([volts for _, volts in params.voc_curve], dtype=np.float64),
    )
