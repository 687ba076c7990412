"""Every number of the simulated Crazyflie 2.1, with its source, in one frozen dataclass.

Defaults follow the current firmware (sim.md "HEAD": 2.1+ propellers, battery compensation on,
auto-arm) and the identification data sim.md §1 cites. The station's ``sim.vehicle`` config
mapping feeds :meth:`VehicleParams.with_overrides`, so every scalar here can be changed by name
without touching code; docs/sim.md has the same table for humans.

Pure: no IO, no time.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from swarmctl.errors import ConfigError

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = ["NOISE_FIELDS", "UINT16_MAX", "VehicleParams"]

#: Largest motor command (uint16), the unit of the thrust setpoint (sim.md §1.7).
UINT16_MAX = 65535.0

#: The sensor-noise fields :meth:`VehicleParams.quiet` turns off.
NOISE_FIELDS = (
    "gyro_noise_dps",
    "acc_noise_g",
    "attitude_noise_deg",
    "baro_noise_m",
    "baro_drift_mps",
)
#: Fields that must be > 0.
_POSITIVE = frozenset(
    {
        "mass_kg",
        "arm_m",
        "inertia_xx",
        "inertia_yy",
        "inertia_zz",
        "gravity",
        "thrust_max_n",
        "motor_tau_s",
        "battery_capacity_mah",
        "hover_current_a",
        "physics_rate_hz",
        "attitude_rate_hz",
        "estimator_rate_hz",
        "position_rate_hz",
        "supervisor_rate_hz",
        "gyro_lpf_hz",
        "acc_lpf_hz",
        "impact_speed_mps",
        "setpoint_levelout_s",
        "setpoint_shutdown_s",
        "estop_watchdog_s",
        "pos_vel_max_mps",
        "pos_vel_z_max_mps",
        "vel_rp_limit_deg",
        "thrust_scale",
    }
)
#: Fields that must lie in [0, 1].
_FRACTION = frozenset(
    {
        "battery_start_soc",
        "vbat_filter_alpha",
        "extpos_alpha",
        "extpos_beta",
        "alt_alpha_asl",
        "alt_velz_alpha",
        "flow_surface_quality",
    }
)
#: Loop rates that must divide the physics rate into whole ticks (sim.md §5 "integer tick k").
_LOOP_RATES = (
    "attitude_rate_hz",
    "estimator_rate_hz",
    "position_rate_hz",
    "supervisor_rate_hz",
)


@dataclass(frozen=True, slots=True)
class VehicleParams:
    """Physical, electrical and firmware parameters of one simulated Crazyflie 2.1.

    Units are SI unless the name says otherwise; thrust commands are uint16 counts (0–65535);
    gains are the firmware's own (degrees, deg/s, counts). Each field's comment gives its source
    section in sim.md (tags as there: FW firmware, FÖ Förster 2015, DM drone-models, BC15
    Bitcraze 2015) or says ``[inference]`` where we chose a value ourselves.
    """

    # --- rigid body (sim.md §1.1, §1.2) ---
    mass_kg: float = 0.029  # FW CF_MASS, platform_defaults_cf2.h (§1.1)
    arm_m: float = 0.046  # centre to motor, FW platform_defaults_cf2.h (§1.1)
    inertia_xx: float = 16.571710e-6  # FÖ tensor diagonal, kg·m² (§1.2)
    inertia_yy: float = 16.655602e-6  # FÖ (§1.2)
    inertia_zz: float = 29.261652e-6  # FÖ (§1.2)
    gravity: float = 9.81  # m/s², as CS2 (§6)

    # --- motors and thrust (sim.md §1.3, §1.4, §1.7, §2.5) ---
    thrust_max_n: float = 0.12  # HEAD THRUST_MAX per motor, linear compensated map (§1.7)
    thrust_min_n: float = 0.0128  # HEAD THRUST_MIN: commands below ≈7000 give 0 N (§1.7)
    thrust_to_torque_m: float = 0.005964552  # FÖ / FW generic THRUST2TORQUE (§1.3)
    motor_tau_s: float = 0.05  # first-order thrust lag, sim.md recommendation (§1.4)
    idle_thrust: float = 0.0  # CF2 idleThrust (auto-arm, no arming) (§2.5)
    # Vmotor → thrust cubic of the 2.1+ propellers; bounds the force a sagging battery can give.
    vmotor_c0: float = -0.02477  # FW platform_defaults_cf2.h (§1.3)
    vmotor_c1: float = 0.06524  # ″
    vmotor_c2: float = -0.02679  # ″
    vmotor_c3: float = 0.006777  # ″

    # --- aerodynamics and floor (sim.md §1.5, §5) ---
    drag_xy: float = 0.0135  # DM P250 flight-fitted linear drag, N/(m/s), body x/y (§1.5)
    drag_z: float = 0.0168  # DM P250, body z (§1.5)
    floor_friction: float = 0.5  # Coulomb coefficient on the floor [inference] (§5)
    floor_damping_ratio: float = 1.0  # of the floor's levelling torque [inference] (§5)
    impact_speed_mps: float = 1.5  # touchdown |vz| above this marks a crash [inference] (§3)
    impact_tilt_deg: float = 60.0  # touchdown tilt above this marks a crash [inference] (§3)

    # --- battery (sim.md §1.6, §5) ---
    battery_capacity_mah: float = 250.0  # 2.x LiPo (§1.6)
    battery_resistance_ohm: float = 0.16  # BC15 sag 4.01 V→3.30 V over 0.24→4.44 A (§1.6)
    battery_start_soc: float = 0.95  # a freshly charged pack, Voc ≈ 4.15 V [inference]
    hover_current_a: float = 2.0  # BC15 ≈1.8–2.1 A at hover (§1.6)
    idle_current_a: float = 0.1  # electronics with motors off [inference]
    vbat_filter_alpha: float = 0.01  # FW batteryCompensation low-pass per 1 kHz tick (§1.6)
    battery_low_v: float = 3.2  # FW low-battery warning, 2.x (§1.6)
    battery_critical_v: float = 3.0  # FW critical level (§1.6)
    battery_low_timeout_s: float = 5.0  # FW: below the level for 5 s (§1.6)
    battery_cutoff_v: float = 2.0  # HEAD compensation returns 0 below this (§1.6)
    # Open-circuit voltage vs state of charge, piecewise linear (FW pm_stm32f4.c, motors.c §1.6).
    voc_curve: tuple[tuple[float, float], ...] = (
        (0.0, 3.00),
        (0.1, 3.78),
        (0.5, 3.92),
        (0.9, 4.10),
        (1.0, 4.20),
    )

    # --- firmware loop rates (sim.md §2.2, §5) ---
    physics_rate_hz: float = 1000.0  # = FW stabilizer tick, 1 kHz (§2.2)
    attitude_rate_hz: float = 500.0  # FW ATTITUDE_RATE, attitude and rate PID (§2.2)
    estimator_rate_hz: float = 250.0  # complementary filter attitude update (§2.2)
    position_rate_hz: float = 100.0  # FW POSITION_RATE (§2.2)
    supervisor_rate_hz: float = 25.0  # FW RATE_SUPERVISOR (§2.2, §3)
    gyro_lpf_hz: float = 80.0  # 2nd-order gyro low-pass (§2.2)
    acc_lpf_hz: float = 30.0  # 2nd-order accelerometer low-pass (§2.2)

    # --- sensor noise (sim.md §5), on as on a real Crazyflie; ``quiet()`` turns it off ---
    # σ per 1 kHz sample before the low-pass filters: white noise density × √(1000 Hz / 2).
    gyro_noise_dps: float = 0.31  # BMI088 datasheet: gyro noise density 0.014 °/s/√Hz
    acc_noise_g: float = 0.0039  # BMI088 datasheet: acc noise density 175 µg/√Hz (±3 g)
    attitude_noise_deg: float = 0.05  # σ on the 250 Hz attitude estimate [inference]
    baro_noise_m: float = 0.05  # σ on baro.asl; BMP388 at the CF's oversampling [inference]
    baro_drift_mps: float = 0.005  # random-walk drift of baro.asl, m per √s [inference]
    baro_ground_asl_m: float = 0.0  # pressure altitude of the lab floor
    flow_surface_quality: float = 0.7  # floor texture for a Flow deck, 0 (none) … 1 [inference]

    # --- rate PID, roll/pitch and yaw (sim.md §2.3, §2.4; FW platform_defaults_cf2.h) ---
    rate_rp_kp: float = 250.0
    rate_rp_ki: float = 500.0
    rate_rp_kd: float = 2.5
    rate_rp_ilimit: float = 33.3
    rate_yaw_kp: float = 120.0
    rate_yaw_ki: float = 16.7
    rate_yaw_kd: float = 0.0
    rate_yaw_ilimit: float = 166.7
    # --- attitude PID (sim.md §2.4) ---
    att_rp_kp: float = 6.0
    att_rp_ki: float = 3.0
    att_rp_kd: float = 0.0
    att_rp_ilimit: float = 20.0
    att_yaw_kp: float = 6.0
    att_yaw_ki: float = 1.0
    att_yaw_kd: float = 0.35
    att_yaw_ilimit: float = 360.0

    # --- onboard position controller (sim.md §2.6; FW position_controller_pid.c) ---
    pos_xy_kp: float = 2.0
    pos_xy_ki: float = 0.0
    pos_z_kp: float = 2.0
    pos_z_ki: float = 0.5
    pos_vel_max_mps: float = 1.0  # PID_POS_VEL_X/Y_MAX; output limit is 1.1× this (§2.6)
    pos_vel_z_max_mps: float = 1.0  # PID_POS_VEL_Z_MAX; limit 1.1 × max(this, 0.5) (§2.6)
    vel_xy_kp: float = 25.0
    vel_xy_ki: float = 1.0
    vel_xy_kd: float = 0.0
    vel_z_kp: float = 25.0
    vel_z_ki: float = 15.0
    vel_rp_limit_deg: float = 20.0  # roll/pitch clamp of the velocity loop (§2.6)
    thrust_base: float = 36000.0  # PID_VEL_THRUST_BASE on 2.x (§1.8, §2.6)
    thrust_min_cmd: float = 20000.0  # floor of the velocity loop's thrust (§2.6)
    thrust_scale: float = 1000.0  # velocity-PID output → thrust counts (§2.6)
    pid_ilimit: float = 5000.0  # FW default integration limit of the position PIDs (§2.3)
    # α-β tracker on extpos samples, standing in for the Kalman filter [inference] (§2.6)
    extpos_alpha: float = 0.5
    extpos_beta: float = 0.167  # Benedict–Bordner β = α²/(2 − α)
    # Altitude estimator without extpos or decks (FW position_estimator_altitude.c, posEstAlt)
    alt_alpha_asl: float = 0.9  # estAlphaAsl: weight of the old estimate against baro.asl
    alt_vel_factor: float = 1.0  # velFactor: weight of the integrated vertical speed
    alt_vacc_deadband_g: float = 0.04  # vAccDeadband: vertical acceleration deadband (g)
    alt_velz_alpha: float = 0.995  # velZAlpha: decay of the integrated vertical speed

    # --- Mellinger controller, ctrlMel.* (FW controller_mellinger.c defaults, 2025) ---
    mel_kp_xy: float = 0.4  # position P (N/m), x and y
    mel_kd_xy: float = 0.2  # velocity D (N/(m/s))
    mel_ki_xy: float = 0.05  # position I (N/(m·s))
    mel_i_range_xy: float = 2.0  # clamp of the x, y position integral (m·s)
    mel_kp_z: float = 1.25
    mel_kd_z: float = 0.4
    mel_ki_z: float = 0.05
    mel_i_range_z: float = 0.4
    mel_mass_kg: float = 0.029  # ctrlMel.mass: FW CF_MASS, like mass_kg (the firmware's belief)
    mel_mass_thrust: float = 132000.0  # ctrlMel.massThrust: thrust counts per newton
    mel_kr_xy: float = 70000.0  # attitude P, roll and pitch (counts per unit eR)
    mel_kw_xy: float = 20000.0  # body-rate D, roll and pitch (counts per rad/s)
    mel_ki_m_xy: float = 0.0
    mel_i_range_m_xy: float = 1.0
    mel_kr_z: float = 60000.0  # yaw
    mel_kw_z: float = 12000.0
    mel_ki_m_z: float = 500.0
    mel_i_range_m_z: float = 1500.0
    mel_kd_omega_rp: float = 200.0  # D on the roll/pitch rate's change (counts per rad/s²)

    # --- supervisor (sim.md §3; FW supervisor.c, platform_defaults.h) ---
    setpoint_levelout_s: float = 0.5  # COMMANDER_WDT_TIMEOUT_STABILIZE
    setpoint_shutdown_s: float = 2.0  # COMMANDER_WDT_TIMEOUT_SHUTDOWN → Locked
    is_flying_timeout_s: float = 2.0  # motors idle this long → no longer flying
    landed_timeout_s: float = 3.0  # landedTimeout, Landed → Reset → auto-arm again
    tumble_tilt_g: float = 0.5  # acc.z below this …
    tumble_tilt_s: float = 1.0  # … for longer than this → tumbled
    tumble_down_g: float = -0.2  # acc.z below this (upside down) …
    tumble_down_s: float = 0.1  # … for longer than this → tumbled
    freefall_g: float = 0.1  # all axes below this: free fall resets the tumble timers
    estop_watchdog_s: float = 1.0  # DEFAULT_EMERGENCY_STOP_WATCHDOG_TIMEOUT (crtp.md §4.4)

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name == "voc_curve":
                _check_voc_curve(value)
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"sim.vehicle.{f.name}: expected a number, got {value!r}")
            if not math.isfinite(value):
                raise ConfigError(f"sim.vehicle.{f.name}: expected a finite number, got {value}")
            if f.name in _POSITIVE and value <= 0:
                raise ConfigError(f"sim.vehicle.{f.name}: expected > 0, got {value}")
            if f.name in _FRACTION and not 0.0 <= value <= 1.0:
                raise ConfigError(f"sim.vehicle.{f.name}: expected 0..1, got {value}")
            if f.name not in _POSITIVE and f.name not in _FRACTION and value < 0:
                if f.name.startswith(("vmotor_c", "tumble_down")):
                    continue  # polynomial coefficients and the upside-down threshold are signed
                raise ConfigError(f"sim.vehicle.{f.name}: expected >= 0, got {value}")
        for name in _LOOP_RATES:
            ratio = self.physics_rate_hz / getattr(self, name)
            if ratio < 1.0 or abs(ratio - round(ratio)) > 1e-9:
                raise ConfigError(
                    f"sim.vehicle.{name}: expected a whole fraction of physics_rate_hz "
                    f"({self.physics_rate_hz}), got {getattr(self, name)}"
                )

    def quiet(self) -> VehicleParams:
        """This vehicle without sensor noise: the exact-zero world some tests want."""
        silent: dict[str, Any] = dict.fromkeys(NOISE_FIELDS, 0.0)
        return dataclasses.replace(self, **silent)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """All parameter names that :meth:`with_overrides` accepts (the scalar fields)."""
        return tuple(f.name for f in dataclasses.fields(cls) if f.name != "voc_curve")

    def with_overrides(self, overrides: Mapping[str, float]) -> VehicleParams:
        """A copy with some parameters replaced by name (the config's ``sim.vehicle`` mapping).

        Raises:
            ConfigError: an unknown name or a bad value, as ``sim.vehicle.<name>: …``.
        """
        known = self.names()
        for name, value in overrides.items():
            if name not in known:
                raise ConfigError(
                    f"sim.vehicle.{name}: unknown parameter (known: {', '.join(known)})"
                )
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"sim.vehicle.{name}: expected a number, got {value!r}")
        changes: dict[str, Any] = {k: float(v) for k, v in overrides.items()}
        return dataclasses.replace(self, **changes)

    @property
    def hover_command(self) -> float:
        """The uint16 thrust that holds the weight on four equal motors (sim.md §1.8)."""
        return self.mass_kg * self.gravity / (4.0 * self.thrust_max_n) * UINT16_MAX

    @property
    def motor_cutoff_command(self) -> float:
        """Motor commands below this give no thrust (THRUST_MIN/THRUST_MAX, sim.md §1.7)."""
        return self.thrust_min_n / self.thrust_max_n * UINT16_MAX

    @property
    def newtons_per_count(self) -> float:
        """Force of one motor per uint16 count under the linear compensated map (§1.7)."""
        return self.thrust_max_n / UINT16_MAX

    def ticks_per(self, rate_hz: float) -> int:
        """Physics ticks per period of a loop running at ``rate_hz`` (validated whole)."""
        return round(self.physics_rate_hz / rate_hz)


def _check_voc_curve(curve: object) -> None:
    if not isinstance(curve, tuple) or len(curve) < 2:
        raise ConfigError(f"sim.vehicle.voc_curve: expected >= 2 (soc, volts) pairs, got {curve}")
    previous = (-math.inf, 0.0)
    for point in curve:
        if not (isinstance(point, tuple) and len(point) == 2):
            raise ConfigError(f"sim.vehicle.voc_curve: expected (soc, volts) pairs, got {point}")
        if not (point[0] > previous[0] and point[1] > previous[1]):
            raise ConfigError(
                "sim.vehicle.voc_curve: expected soc and volts both increasing from 0 V, "
                f"got {point} after {previous}"
            )
        previous = point
