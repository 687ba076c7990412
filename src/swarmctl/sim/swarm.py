"""``SimSwarm``: N simulated Crazyflie 2.1s, their physics and firmware, driven by ``now``.

This is the API the firmware services (``sim.firmware``), the simulated VRPN server and the
tests use. It owns the state and parameter matrices (a column per vehicle) and hands them to
the compiled kernel in one call per :meth:`SimSwarm.advance`; every other method is a cheap
write into them. Nothing here reads a clock: the caller says what time it is.

Timing: the simulation moves in whole physics ticks (1 kHz by default). An event such as a
setpoint or an extpos sample takes effect from the next tick; the ``now`` passed with it is the
arrival time the watchdogs measure ages against. Callers normally ``advance(now)`` first.

Indices are vehicle lanes 0..N−1; motors are numbered 1..4 as in the firmware (M1 front-right,
M2 back-right, M3 back-left, M4 front-left).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from swarmctl.errors import ConfigError, SwarmctlError
from swarmctl.sim import kernel_params as kp
from swarmctl.sim import state as st
from swarmctl.sim.boot import heading_deg, power_on, prime_sensors, settle_contact, wrap180_deg
from swarmctl.sim.jit_entry import entry_point
from swarmctl.sim.kernel_params import pack, pack_column, schedule, tables
from swarmctl.sim.kernels import Runner, compiled_runner, run_lanes
from swarmctl.sim.onboard import (
    MODE_ATTITUDE,
    MODE_HOVER,
    MODE_POSITION,
    MODE_STOP,
    MODE_VELOCITY,
)
from swarmctl.sim.params import UINT16_MAX, VehicleParams
from swarmctl.sim.state import FloatArray, allocate
from swarmctl.sim.supervisor import (
    CRASHED,
    LOCKED,
    PRE_FLIGHT_CHECKS_NOT_PASSED,
    supervisor_bits,
    supervisor_bits_one,
)
from swarmctl.sim.telemetry import battery_percent, read_log_variable

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = ["SimSwarm"]

#: Ticks per compiled call; bounds the noise buffer (ticks × N × 11 floats).
_CHUNK_TICKS = 2000
_REPEAT_WINDOW_S = 0.005  # copies of one broadcast arrive well within this
#: Standard-normal draws per vehicle and tick: attitude (3), gyro (3), accelerometer (3) …
NOISE_CHANNELS = 11  # … and the barometer's drift and noise (2)
_SIGMA_ROWS = (st.ATT_SIGMA, st.GYRO_SIGMA, st.ACC_SIGMA)


class SimSwarm:
    """N simulated Crazyflies built from one parameter set; time starts at 0.

    ``params`` (attribute) is that set; :meth:`set_vehicle_params` changes one vehicle later.

    Args:
        params: the vehicle model (``VehicleParams().with_overrides(config.sim.vehicle)``).
        starts: (N, 3) start positions in the world frame, z ≥ 0 (z = 0 is on the floor).
        yaws_deg: (N,) true start headings; the firmware's yaw reads 0 there (power-on).
        seed: seed of the noise generators (``params.quiet()`` turns the noise off).
        compiled: run the numba kernel (True) or the pure-NumPy baseline (False).

    Raises:
        ConfigError: ``starts`` or ``yaws_deg`` have the wrong shape, or a start is below 0.
    """

    def __init__(
        self,
        params: VehicleParams,
        starts: npt.ArrayLike,
        yaws_deg: npt.ArrayLike | None = None,
        *,
        seed: int = 0,
        compiled: bool = True,
    ) -> None:
        positions = np.asarray(starts, dtype=np.float64)
        if positions.ndim != 2 or positions.shape[1] != 3 or positions.shape[0] == 0:
            raise ConfigError(f"sim: expected (N, 3) start positions, got shape {positions.shape}")
        n = positions.shape[0]
        yaws = np.zeros(n) if yaws_deg is None else np.asarray(yaws_deg, dtype=np.float64)
        if yaws.shape != (n,):
            raise ConfigError(f"sim: expected {n} start yaws, got shape {yaws.shape}")
        if not np.all(np.isfinite(positions)) or np.any(positions[:, 2] < 0.0):
            raise ConfigError(f"sim: start positions must be finite with z >= 0, got {positions}")
        self.params = params
        self._vehicles = [params] * n
        self._p = pack(params, n)
        self._schedule = schedule(params)
        self._tables = tables(params)
        self._runner: Runner = compiled_runner() if compiled else run_lanes
        self._run: Runner | None = None
        """``_runner`` bound to our argument types on the first ``advance`` (``jit_entry``)."""
        self._rng = np.random.default_rng(seed)
        self._quiet = np.zeros((1, n, NOISE_CHANNELS))
        self._tick = 0
        self._s = allocate(n)
        s = self._s
        s[st.PX], s[st.PY], s[st.PZ] = positions.T
        half = np.radians(yaws) / 2.0
        s[st.QZ], s[st.QW] = np.sin(half), np.cos(half)
        s[st.OK1 : st.OK4 + 1] = 1.0
        s[st.ATT_SIGMA] = params.attitude_noise_deg
        s[st.GYRO_SIGMA] = params.gyro_noise_dps
        s[st.ACC_SIGMA] = params.acc_noise_g
        s[st.BARO_ASL] = params.baro_ground_asl_m + s[st.PZ]
        self._noisy = self._any_noise()
        s[st.SOC] = params.battery_start_soc
        s[st.CURRENT] = params.idle_current_a
        s[st.VBAT] = self._open_circuit(s[st.SOC]) - self._p[kp.R_INT] * s[st.CURRENT]
        everyone = np.arange(n)
        settle_contact(self._s, self._p, everyone)
        power_on(self._s, self._p, everyone)

    # ----------------------------------------------------------------- time

    @property
    def n(self) -> int:
        """Number of vehicles."""
        return int(self._s.shape[1])

    @property
    def t(self) -> float:
        """Simulated time now (s): whole ticks since the start."""
        return self._tick * float(self._p[kp.DT, 0])  # the kernel's own k·dt

    def load_kernel(self) -> None:
        """Load the physics kernel now, without moving time.

        With ``compiled`` the first kernel call makes numba load its CPU target and the cached
        machine code: 0.5-2 s. Left to the first :meth:`advance`, that stall lands inside the
        first radio packet that reaches a vehicle (a real-time program then sees its first
        reply 1-2 s late). Calling this while the hardware is being built moves it there.
        """
        if self._run is None:
            args = (self._p, self._schedule, self._tables, self._s, self._noise(0), self._tick, 0)
            self._runner(*args)
            self._run = entry_point(self._runner, *args)

    def advance(self, to_time: float) -> int:
        """Integrate whole ticks up to ``to_time``; returns how many (0 if already past)."""
        target = math.floor(to_time * self.params.physics_rate_hz + 1e-6)
        remaining = target - self._tick
        done = max(remaining, 0)
        while remaining > 0:
            ticks = min(remaining, _CHUNK_TICKS)
            noise = self._noise(ticks)
            args = (self._p, self._schedule, self._tables, self._s, noise, self._tick, ticks)
            if self._run is None:  # first call: the dispatcher loads the code, then bind it
                self._runner(*args)
                # The arrays are never replaced and noise is always (ticks, N, 11) float64.
                self._run = entry_point(self._runner, *args)
            else:
                self._run(*args)
            self._tick += ticks
            remaining -= ticks
        return done

    # ----------------------------------------------------------- setpoints

    def set_attitude_setpoint(
        self,
        i: int,
        roll_deg: float,
        pitch_deg: float,
        yawrate_dps: float,
        thrust: float,
        now: float,
    ) -> None:
        """RPYT/manual: roll, legacy pitch (deg), yaw rate (deg/s), thrust (counts, 0–65535).

        Values are in the firmware's internal convention (``onboard`` module docstring);
        :func:`~swarmctl.sim.onboard.wire_rpyt_to_internal` converts wire fields. Thrust is
        clamped into 0–65535.
        """
        self._setpoint(i, MODE_ATTITUDE, now)
        s = self._s
        s[st.SP_ROLL, i], s[st.SP_PITCH, i], s[st.SP_YAWRATE, i] = roll_deg, pitch_deg, yawrate_dps
        s[st.SP_THRUST, i] = min(max(float(thrust), 0.0), UINT16_MAX)

    def set_position_setpoint(
        self,
        i: int,
        x: float,
        y: float,
        z: float,
        yaw_deg: float,
        now: float,
        velocity: tuple[float, float, float] = (0.0, 0.0, 0.0),
        acceleration: tuple[float, float, float] = (0.0, 0.0, 0.0),
        yawrate_dps: float = 0.0,
    ) -> None:
        """Onboard position hold at world (x, y, z) with absolute yaw (estimator frame, deg).

        ``velocity`` (world, m/s), ``acceleration`` (m/s²) and the yaw rate are the fields
        the high-level commander and full-state setpoints fill and the others leave 0. The
        firmware's PID position controller reads none of them in absolute mode
        (position_controller_pid.c), and neither does the simulated one: ``ctrltarget`` logs
        them. The Mellinger controller (:meth:`set_controller`) flies them.
        """
        self._setpoint(i, MODE_POSITION, now)
        s = self._s
        s[st.SP_X, i], s[st.SP_Y, i], s[st.SP_Z, i], s[st.SP_YAW, i] = x, y, z, yaw_deg
        s[st.SP_VX, i], s[st.SP_VY, i], s[st.SP_VZ, i] = velocity
        s[st.SP_AX, i], s[st.SP_AY, i], s[st.SP_AZ, i] = acceleration
        s[st.SP_YAWRATE, i] = yawrate_dps

    def set_velocity_setpoint(
        self, i: int, vx: float, vy: float, vz: float, yawrate_dps: float, now: float
    ) -> None:
        """Onboard world-frame velocity (m/s) with a yaw rate (deg/s, counter-clockwise +)."""
        self._setpoint(i, MODE_VELOCITY, now)
        s = self._s
        s[st.SP_VX, i], s[st.SP_VY, i], s[st.SP_VZ, i] = vx, vy, vz
        s[st.SP_YAWRATE, i] = yawrate_dps

    def set_hover_setpoint(
        self, i: int, vx: float, vy: float, yawrate_dps: float, z: float, now: float
    ) -> None:
        """Onboard hover: heading-frame vx, vy (m/s), yaw rate (deg/s), absolute z (m)."""
        self._setpoint(i, MODE_HOVER, now)
        s = self._s
        s[st.SP_VX, i], s[st.SP_VY, i], s[st.SP_YAWRATE, i], s[st.SP_Z, i] = vx, vy, yawrate_dps, z

    def set_controller(self, i: int, mellinger: bool) -> None:
        """Fly vehicle i with the Mellinger controller (True) or the PID cascade (False).

        As ``stabilizer.controller`` in the firmware: a change initialises the controller
        taken over, so the Mellinger integrals restart at 0, or every PID is reset; choosing
        the active one again changes nothing.
        """
        self._check(i)
        s = self._s
        if bool(s[st.MEL_ON, i]) == mellinger:
            return
        s[st.MEL_ON, i] = float(mellinger)
        if mellinger:
            s[st.MEL_IX : st.MEL_IMZ + 1, i] = 0.0
        else:
            s[st.RESET, i] = 1.0

    def flies_mellinger(self, i: int) -> bool:
        """Whether vehicle i flies the Mellinger controller (else the PID cascade)."""
        self._check(i)
        return bool(self._s[st.MEL_ON, i])

    def set_stop(self, i: int, now: float) -> None:
        """The generic "stop" setpoint: motors off and the controller reset (crtp.md §4.2)."""
        self._setpoint(i, MODE_STOP, now)

    def external_position(self, i: int, x: float, y: float, z: float, now: float) -> None:
        """An extpos sample (world frame, m) for the onboard position estimate.

        A copy of the sample just taken (a broadcast is sent several times, as nothing acks it)
        carries no news about the motion and is dropped, so the tracker's velocity gain, which
        divides by the sample interval, never sees a sub-millisecond interval.
        """
        self._check(i)
        s = self._s
        known = s[st.HAS_POSITION, i] != 0.0 or s[st.EXT_PENDING, i] != 0.0
        same = (s[st.EXT_X, i], s[st.EXT_Y, i], s[st.EXT_Z, i]) == (x, y, z)
        if known and same and now - s[st.EXT_TIME, i] < _REPEAT_WINDOW_S:
            return
        s[st.EXT_X, i], s[st.EXT_Y, i], s[st.EXT_Z, i], s[st.EXT_TIME, i] = x, y, z, now
        s[st.EXT_PENDING, i] = 1.0

    def external_pose(
        self, i: int, position: npt.ArrayLike, quaternion_xyzw: npt.ArrayLike, now: float
    ) -> None:
        """An extpose sample: position as :meth:`external_position`, and the estimator's yaw
        aligned with the given attitude's heading (so yaw reads in the world frame)."""
        x, y, z = (float(v) for v in np.asarray(position, dtype=np.float64))
        self.external_position(i, x, y, z, now)
        given = heading_deg(np.asarray(quaternion_xyzw, dtype=np.float64))
        self._s[st.YAW_ORIGIN, i] = wrap180_deg(self._true_heading(i) - given)

    def reset_estimator(self, i: int) -> None:
        """Reset vehicle i's state estimate, as ``kalman.resetEstimation`` does.

        The position and velocity estimate are forgotten (the next extpos sample snaps them),
        and the yaw estimate restarts at 0 on the current heading, since the Kalman filter
        re-initialises its attitude at ``kalman.initialYaw`` = 0 [inference].
        """
        self._check(i)
        s = self._s
        s[st.EST_X : st.EST_VZ + 1, i] = 0.0
        s[st.HAS_POSITION, i] = s[st.EXT_PENDING, i] = 0.0
        s[st.YAW_ORIGIN, i] = self._true_heading(i)

    # -------------------------------------------------- supervisor commands

    def emergency_stop(self, i: int) -> None:
        """E-stop (supervisor 03, crtp.md §4.4): Locked until :meth:`reboot`."""
        self._check(i)
        self._s[st.SUP_STATE, i] = LOCKED

    def estop_keepalive(self, i: int, now: float) -> None:
        """E-stop watchdog keepalive (supervisor 04); the first one arms the 1 s watchdog."""
        self._check(i)
        self._s[st.ESTOP_ARMED, i] = 1.0
        self._s[st.ESTOP_LAST, i] = now

    def recover(self, i: int) -> bool:
        """Crash recovery (supervisor 02): leaves Crashed only if upright; returns success."""
        self._check(i)
        s = self._s
        upright = s[st.AZ, i] > self._p[kp.TILT_G, i] and s[st.TUMBLED, i] == 0.0
        if s[st.SUP_STATE, i] != CRASHED or not upright:
            return False
        s[st.SUP_STATE, i] = PRE_FLIGHT_CHECKS_NOT_PASSED
        return True

    def reboot(self, i: int) -> None:
        """Restart vehicle i's firmware: controller, estimator, supervisor, setpoint and
        watchdogs start over; the body, battery charge and faults stay."""
        self._check(i)
        power_on(self._s, self._p, np.array([i]))

    # --------------------------------------------------------------- faults

    def set_wind(self, i: int, force_xyz: npt.ArrayLike) -> None:
        """A constant external force on vehicle i (world frame, N)."""
        self._check(i)
        fx, fy, fz = (float(v) for v in np.asarray(force_xyz, dtype=np.float64))
        self._s[st.WIND_X, i], self._s[st.WIND_Y, i], self._s[st.WIND_Z, i] = fx, fy, fz

    def fail_motor(self, i: int, motor: int) -> None:
        """Motor ``motor`` (1–4) of vehicle i gives no thrust from now on.

        Raises:
            SwarmctlError: ``motor`` is not 1–4.
        """
        self._check(i)
        if motor not in (1, 2, 3, 4):
            raise SwarmctlError(f"sim: motor must be 1..4, got {motor}")
        self._s[st.OK1 + motor - 1, i] = 0.0

    def set_battery(self, i: int, volts: float) -> None:
        """Swap in a battery whose open-circuit voltage is ``volts`` (a weak or full pack)."""
        self._check(i)
        s = self._s
        s[st.SOC, i] = np.interp(volts, self._tables.voc_volts, self._tables.voc_soc)
        loaded = self._open_circuit(s[st.SOC, i : i + 1])[0]
        s[st.VBAT, i] = loaded - self._p[kp.R_INT, i] * s[st.CURRENT, i]
        s[st.VBAT_FILT, i] = s[st.VBAT, i]

    def set_noise(
        self, i: int, attitude_deg: float, gyro_dps: float, acc_g: float | None = None
    ) -> None:
        """Set the attitude-estimate, gyro and (when given) accelerometer noise σ of vehicle i
        (0 turns that noise off)."""
        self._check(i)
        self._s[st.ATT_SIGMA, i], self._s[st.GYRO_SIGMA, i] = attitude_deg, gyro_dps
        if acc_g is not None:
            self._s[st.ACC_SIGMA, i] = acc_g
        self._noisy = self._any_noise()

    def vehicle_params(self, i: int) -> VehicleParams:
        """The parameters vehicle i flies with now."""
        self._check(i)
        return self._vehicles[i]

    def set_vehicle_params(self, i: int, overrides: Mapping[str, float]) -> VehicleParams:
        """Change some of vehicle i's parameters by name from now on (a gain written over the
        radio, a heavier vehicle); returns the new set.

        Raises:
            ConfigError: an unknown name, a bad value, or a loop rate (rates are shared by the
                whole swarm, whose vehicles tick together).
        """
        self._check(i)
        changed = self._vehicles[i].with_overrides(overrides)
        if (
            schedule(changed) != self._schedule
            or changed.physics_rate_hz != self.params.physics_rate_hz
        ):
            rates = ", ".join(name for name in overrides if name.endswith("_rate_hz"))
            raise ConfigError(f"sim.vehicle.{rates}: loop rates are the same for every vehicle")
        self._vehicles[i] = changed
        self._p[:, i] = pack_column(changed)
        return changed

    def set_pose(
        self,
        i: int,
        position: npt.ArrayLike,
        quaternion_xyzw: npt.ArrayLike = (0.0, 0.0, 0.0, 1.0),
        velocity: npt.ArrayLike = (0.0, 0.0, 0.0),
    ) -> None:
        """Move vehicle i (a hand picks it up and puts it there); body rates become 0."""
        self._check(i)
        s = self._s
        q = np.asarray(quaternion_xyzw, dtype=np.float64)
        s[st.QX : st.QW + 1, i] = q / np.linalg.norm(q)
        s[st.PX : st.PZ + 1, i] = np.asarray(position, dtype=np.float64)
        s[st.VX : st.VZ + 1, i] = np.asarray(velocity, dtype=np.float64)
        s[st.WX : st.WZ + 1, i] = 0.0
        settle_contact(self._s, self._p, np.array([i]))

    def spawn_hovering(self, i: int) -> None:
        """Put vehicle i at rest where it is with all motors at hover force (a test helper:
        the next setpoint decides what happens)."""
        self._check(i)
        s = self._s
        s[st.VX : st.VZ + 1, i] = 0.0
        s[st.WX : st.WZ + 1, i] = 0.0
        s[st.F1 : st.F4 + 1, i] = self._p[kp.F_HOVER, i]
        s[st.SFX, i], s[st.SFY, i], s[st.SFZ, i] = 0.0, 0.0, self._p[kp.GRAVITY, i]
        s[st.IN_CONTACT, i] = 0.0
        prime_sensors(self._s, self._p, np.array([i]))

    # -------------------------------------------------------------- readers

    def _row(self, row: int) -> FloatArray:
        copied: FloatArray = self._s[row].copy()
        return copied

    def _rows(self, first: int, last: int) -> FloatArray:
        return self._s[first : last + 1].T.copy()

    @property
    def position(self) -> FloatArray:
        """(N, 3) true positions, world frame (m)."""
        return self._rows(st.PX, st.PZ)

    @property
    def velocity(self) -> FloatArray:
        """(N, 3) true velocities, world frame (m/s)."""
        return self._rows(st.VX, st.VZ)

    @property
    def quaternion(self) -> FloatArray:
        """(N, 4) true attitudes, body → world, (x, y, z, w)."""
        return self._rows(st.QX, st.QW)

    @property
    def body_rates(self) -> FloatArray:
        """(N, 3) true body rates (rad/s)."""
        return self._rows(st.WX, st.WZ)

    def euler_deg(self) -> FloatArray:
        """(N, 3) roll, pitch, yaw as the firmware reports them (stateEstimate, degrees).

        Pitch is legacy (positive = nose up); yaw is relative to the power-on heading, so a
        station must do the seed's yaw sync against mocap.
        """
        return self._rows(st.EST_ROLL, st.EST_YAW)

    @property
    def position_estimate(self) -> FloatArray:
        """(N, 3) the onboard position estimate (from extpos), world frame (m)."""
        return self._rows(st.EST_X, st.EST_Z)

    @property
    def motor_pwm(self) -> FloatArray:
        """(N, 4) motor commands M1..M4 after the cap (uint16 counts)."""
        return self._rows(st.M1, st.M4)

    @property
    def motor_forces(self) -> FloatArray:
        """(N, 4) actual motor forces M1..M4 (N)."""
        return self._rows(st.F1, st.F4)

    @property
    def gyro_dps(self) -> FloatArray:
        """(N, 3) filtered gyro, body frame (deg/s)."""
        return self._rows(st.GX, st.GZ)

    @property
    def acc_g(self) -> FloatArray:
        """(N, 3) filtered accelerometer, body frame (g; 1 on the z axis at rest)."""
        return self._rows(st.AX, st.AZ)

    @property
    def baro_asl(self) -> FloatArray:
        """(N,) the barometer's altitude (m): floor altitude + height + drift + noise."""
        return self._row(st.BARO_ASL)

    @property
    def thrust_cmd(self) -> FloatArray:
        """(N,) the thrust the controller hands to the mixer (stabilizer.thrust, counts)."""
        return self._row(st.THRUST)

    @property
    def vbat(self) -> FloatArray:
        """(N,) battery voltage as the firmware reports it (pm.vbat, low-passed, V)."""
        return self._row(st.VBAT_FILT)

    @property
    def battery_terminal_v(self) -> FloatArray:
        """(N,) instantaneous terminal voltage under load (V)."""
        return self._row(st.VBAT)

    @property
    def battery_current(self) -> FloatArray:
        """(N,) current drawn from the battery (A)."""
        return self._row(st.CURRENT)

    @property
    def state_of_charge(self) -> FloatArray:
        """(N,) battery state of charge, 0..1."""
        return self._row(st.SOC)

    @property
    def battery_level(self) -> FloatArray:
        """(N,) pm.batteryLevel: whole percent read off the Voc curve at the reported voltage
        (the firmware estimates charge from the loaded, filtered voltage, sim.md §1.6)."""
        return battery_percent(self._s[st.VBAT_FILT], self._tables)

    @property
    def pm_state(self) -> npt.NDArray[np.int64]:
        """(N,) pm.state: 0 battery, 1 charging, 2 charged, 3 low power, 4 shutdown."""
        return self._row(st.PM_STATE).astype(np.int64)

    @property
    def supervisor_state(self) -> npt.NDArray[np.int64]:
        """(N,) supervisor state codes (``supervisor.STATE_NAMES`` spells them)."""
        return self._row(st.SUP_STATE).astype(np.int64)

    @property
    def supervisor_bits(self) -> npt.NDArray[np.int64]:
        """(N,) the supervisor.info bitfield (crtp.md §4.4)."""
        return supervisor_bits(self._s[st.SUP_STATE], self._s[st.TUMBLED])

    def supervisor_bits_of(self, i: int) -> int:
        """Vehicle i's ``supervisor_bits`` entry, without building the whole array."""
        self._check(i)
        return supervisor_bits_one(float(self._s[st.SUP_STATE, i]), float(self._s[st.TUMBLED, i]))

    @property
    def crashed(self) -> npt.NDArray[np.bool_]:
        """(N,) in the Crashed state (tumbled in flight or a hard impact)."""
        crashed: npt.NDArray[np.bool_] = self._s[st.SUP_STATE] == CRASHED
        return crashed

    @property
    def locked(self) -> npt.NDArray[np.bool_]:
        """(N,) in the Locked state (watchdog, e-stop): only a reboot helps."""
        locked: npt.NDArray[np.bool_] = self._s[st.SUP_STATE] == LOCKED
        return locked

    @property
    def tumbled(self) -> npt.NDArray[np.bool_]:
        """(N,) the supervisor's tumble flag."""
        tumbled: npt.NDArray[np.bool_] = self._s[st.TUMBLED] != 0.0
        return tumbled

    def log_value(self, i: int, name: str) -> float:
        """The value of firmware log variable ``name`` for vehicle i (see ``LOG_VARIABLES``).

        Raises:
            SwarmctlError: an unknown variable name or vehicle index.
        """
        self._check(i)
        return read_log_variable(self._s, self._p, self._tables, i, name)

    # ------------------------------------------------------------ internals

    def _check(self, i: int) -> None:
        if not 0 <= i < self._s.shape[1]:
            raise SwarmctlError(f"sim: vehicle index {i} outside 0..{self.n - 1}")

    def _setpoint(self, i: int, mode: int, now: float) -> None:
        self._check(i)
        s = self._s
        if s[st.SP_MODE, i] != mode:
            s[st.RESET, i] = 1.0  # a mode change resets every PID (sim.md §2.1)
        s[st.SP_MODE, i] = mode
        s[st.SP_TIME, i] = now

    def _any_noise(self) -> bool:
        barometer = self._p[[kp.BARO_NOISE, kp.BARO_DRIFT_STEP]]
        return bool(np.any(self._s[list(_SIGMA_ROWS)] != 0.0) or np.any(barometer != 0.0))

    def _noise(self, ticks: int) -> FloatArray:
        if self._noisy:
            return self._rng.standard_normal((ticks, self.n, NOISE_CHANNELS))
        return self._quiet

    def _open_circuit(self, soc: FloatArray) -> FloatArray:
        return np.interp(soc, self._tables.voc_soc, self._tables.voc_volts)

    def _true_heading(self, i: int) -> float:
        return heading_deg(self._s[st.QX : st.QW + 1, i])
