"""The simulated PID position controller flies high-level setpoints as the firmware's does.

The firmware's HL commander hands the controller position, velocity, acceleration and yaw with
x, y, z in absolute mode (crtp_commander_high_level.c). The PID controller's position loop
(position_controller_pid.c, all kff gains 0 in platform_defaults_cf2.h) turns only the
position error into a velocity setpoint, so the velocity and acceleration are logged
(``ctrltarget``) but not flown: the vehicle trails a moving setpoint by about 1/kp = 0.5 s,
and after a take-off ramp the z integral (ki 0.5) carries it high for seconds. These tests fly
one simulated Crazyflie through real port 8 packets in virtual time and pin both effects to the
firmware's arithmetic (docs/sim.md, "Onboard position control").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from swarmctl import protocol as p
from swarmctl.flight.hl_planner import Estimate, HlPlanner
from swarmctl.flight.trajectory import parse_trajectory_csv
from swarmctl.flight.trajectory_memory import plan_upload
from swarmctl.sim.firmware.crazyflie import SimCrazyflie
from swarmctl.sim.swarm import SimSwarm
from tests.sim._firmware_host import PARAMS, PIPE, HostLink, packet

FIGURE8 = Path(__file__).resolve().parents[2] / "configs" / "trajectories" / "figure8.csv"
TAKEOFF_HEIGHT, TAKEOFF_S, HOVER_S = 1.0, 2.0, 10.0


@dataclass
class Flight:
    """What one take-off and figure-8 recorded, one row per radio packet (2.5 ms)."""

    t: list[float] = field(default_factory=list)  # since the take-off command
    position: list[tuple[float, float, float]] = field(default_factory=list)
    setpoint: list[tuple[float, float, float] | None] = field(default_factory=list)
    velocity: list[tuple[float, float, float] | None] = field(default_factory=list)
    logged_velocity: list[tuple[float, float, float]] = field(default_factory=list)
    figure8_from: int = 0  # first row of the figure-8
    hover: tuple[float, float, float] = (0.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def flight() -> Flight:
    """One flight for the module's tests (it takes a while)."""
    return fly_takeoff_and_figure8()


def fly_takeoff_and_figure8(controller: int = 1) -> Flight:
    """Take off to 1 m in 2 s, hover, then fly the shipped figure-8 relative to the hover point,
    with ``stabilizer.controller`` written to ``controller`` first unless it is the default 1."""
    figure8 = parse_trajectory_csv(FIGURE8.read_text(encoding="utf-8"), str(FIGURE8))
    swarm = SimSwarm(PARAMS, np.zeros((1, 3)))
    link = HostLink(SimCrazyflie(swarm, 0, PIPE), step=0.0025)
    if controller != 1:
        write_param(link, "stabilizer.controller", p.ParamType.U8, controller)
    upload = plan_upload(figure8, 1)
    for write in upload.writes:  # no decks: the trajectory memory is id 1
        reply = link.request(
            packet(p.Port.MEMORY, 2, write.encode(1)), port=p.Port.MEMORY, channel=2
        )
        assert write.reply_ok(1, bytes(reply.data))
    link.request(upload.define, port=p.Port.HIGH_LEVEL, channel=0)
    ground, record = HlPlanner(), Flight()
    link.send(p.HlTakeoff(TAKEOFF_HEIGHT, TAKEOFF_S))
    start = link.t
    ground.takeoff(TAKEOFF_HEIGHT, TAKEOFF_S, start, Estimate((0.0, 0.0, 0.0), 0.0), 0.0)

    def fly(seconds: float) -> None:
        end = link.t + seconds
        while link.t < end:
            link.send(p.ExternalPosition(*(float(v) for v in swarm.position[0])))
            point = ground.setpoint(link.t)
            record.t.append(link.t - start)
            record.position.append(tuple(float(v) for v in swarm.position[0]))  # type: ignore[arg-type]
            record.setpoint.append(None if point is None else point.position)
            record.velocity.append(None if point is None else point.velocity)
            logged = (swarm.log_value(0, f"ctrltarget.v{axis}") for axis in "xyz")
            record.logged_velocity.append(tuple(logged))  # type: ignore[arg-type]

    fly(HOVER_S)
    record.hover = record.position[-1]
    record.figure8_from = len(record.t)
    link.send(p.HlStartTrajectory(1, relative_position=True))
    ground.start_trajectory(
        upload.flown,  # type: ignore[arg-type]
        link.t,
        Estimate(record.hover, 0.0),
        relative_position=True,
    )
    fly(figure8.duration_s + 1.0)
    assert ground.finished(link.t)
    return record


def write_param(link: HostLink, name: str, kind: p.ParamType, value: p.ParamValue) -> None:
    """Write one parameter over the param port, as cflib does, and wait for the reply."""
    # TOC info v2 first: it switches the param port to 16-bit ids, as cflib's connect does.
    link.request(packet(p.Port.PARAM, 0, b"\x03"), port=p.Port.PARAM, channel=0)
    ident = next(i.ident for i in link.vehicle.params.toc_items if i.complete_name == name)
    link.request(p.ParamWrite.of(ident, kind, value), port=p.Port.PARAM, channel=2)


def firmware_z_climb(setpoint_z: list[float], dt: float) -> list[float]:
    """Height of a rigid point mass under position_controller_pid.c's z chain, at ``dt`` steps.

    The firmware's defaults (platform_defaults_cf2.h): position PID kp 2, ki 0.5, output
    ±1.1 m/s; velocity PID kp 25, ki 15, output ±32.767; thrust = 1000·out + 36000, at least
    20000, at most 65535; integrals clamped at ±5000 (pid.c). The controller runs at 100 Hz on a
    perfect estimate; the four motors give c/65535·THRUST_MAX each through a first-order lag,
    with linear drag, and the floor holds the vehicle until the thrust lifts it.
    """
    mass, gravity, tau = PARAMS.mass_kg, PARAMS.gravity, PARAMS.motor_tau_s
    every = round(0.01 / dt)
    z = vz = force = pos_integral = vel_integral = thrust = 0.0
    heights = []
    for k, target in enumerate(setpoint_z):
        if k % every == 0:
            error = target - z
            pos_integral = min(max(pos_integral + error * 0.01, -5000.0), 5000.0)
            v_target = min(max(2.0 * error + 0.5 * pos_integral, -1.1), 1.1)
            v_error = v_target - vz
            vel_integral = min(max(vel_integral + v_error * 0.01, -5000.0), 5000.0)
            out = min(max(25.0 * v_error + 15.0 * vel_integral, -32.767), 32.767)
            thrust = min(max(out * 1000.0 + 36000.0, 20000.0), 65535.0)
        commanded = 4.0 * thrust / 65535.0 * PARAMS.thrust_max_n
        force += (commanded - force) * (1.0 - math.exp(-dt / tau))
        vz += ((force - PARAMS.drag_z * vz) / mass - gravity) * dt
        z += vz * dt
        if z <= 0.0 and vz < 0.0:
            z = vz = 0.0
        heights.append(z)
    return heights


def test_a_hl_takeoff_climbs_and_overshoots_as_the_firmware_z_loop_does(flight: Flight) -> None:
    """Given the same setpoints, the firmware's z chain and the simulated vehicle agree within
    2 cm while climbing at up to 0.9 m/s and for 0.75 s after (the replica has a perfect
    estimate; the simulated one is 5 mm off as the ramp ends), 5 mm later; both overshoot 1 m
    by 6-11 cm about
    1 s after the ramp ends and are still 2-3 cm high 6 s later: the z integral, wound up by
    the climb's lag, unwinds with a 3.4 s time constant (s² + 2s + 0.5 has a root at −0.29)."""
    hover = [(t, xyz[2]) for t, xyz in zip(flight.t, flight.position, strict=True)]
    hover = hover[: flight.figure8_from]
    setpoints = [sp[2] for sp in flight.setpoint[: flight.figure8_from] if sp is not None]
    fine = np.interp(np.arange(0.0, HOVER_S, 0.001), flight.t[: len(setpoints)], setpoints)
    replica = firmware_z_climb([float(v) for v in fine], 0.001)
    for t, z in hover[::200]:
        expected = replica[min(round(t / 0.001), len(replica) - 1)]
        assert z == pytest.approx(expected, abs=0.02 if t < TAKEOFF_S + 0.75 else 0.005), t
    peak_t, peak = max(hover, key=lambda row: row[1])
    assert 0.06 < peak - TAKEOFF_HEIGHT < 0.11
    assert TAKEOFF_S < peak_t < TAKEOFF_S + 2.0
    late = [z for t, z in hover if t > 8.0]
    assert all(0.0 < z - TAKEOFF_HEIGHT < 0.04 for z in late)


def test_the_figure8_is_flown_with_the_lag_of_a_loop_without_velocity_feed_forward(
    flight: Flight,
) -> None:
    """The path has the figure's size and ends where it began; it is the planned path about
    0.5 s late (1/kp of the position loop), to 5 cm, so the tracking error's p95 is the lag's,
    0.35-0.55 m at the figure's 1.11 m/s peak, not that of a loop with feed-forward."""
    rows = range(flight.figure8_from, len(flight.t))
    path = np.array([flight.position[k] for k in rows])
    planned = np.array([flight.setpoint[k] for k in rows])
    assert np.ptp(path[:, 0]) == pytest.approx(1.0, abs=0.06)
    assert np.ptp(path[:, 1]) == pytest.approx(0.5, abs=0.04)
    assert tuple(path[-1, :2]) == pytest.approx(flight.hover[:2], abs=0.02)
    error = np.linalg.norm(path - planned, axis=1)
    assert 0.35 < float(np.percentile(error, 95)) < 0.55
    # The best-fitting delay of the path behind the planned path is the loop's lag.
    delays = np.arange(0, 320)  # rows of 2.5 ms: 0-0.8 s
    residual = [
        float(np.percentile(np.linalg.norm(path[d:] - planned[: len(planned) - d], axis=1), 95))
        for d in delays
    ]
    best = int(np.argmin(residual))
    assert 0.45 < best * 0.0025 < 0.60
    assert residual[best] < 0.05


def test_the_hl_setpoint_velocity_is_logged_as_ctrltarget(flight: Flight) -> None:
    """ctrltarget.vx/vy/vz read the planner's velocity (the firmware's setpoint carries it)."""
    compared = 0
    for planned, logged in zip(flight.velocity, flight.logged_velocity, strict=True):
        if planned is not None and any(abs(v) > 0.05 for v in planned):
            assert logged == pytest.approx(planned, abs=0.03)  # at most one 10 ms tick old
            compared += 1
    assert compared > 3000


def test_the_position_controller_does_not_fly_the_setpoint_velocity() -> None:
    """Two vehicles given the same position setpoints, one with a velocity field, fly exactly
    alike: in absolute mode the firmware's PID position loop never reads it."""
    plain, carrying = SimSwarm(PARAMS, np.zeros((1, 3))), SimSwarm(PARAMS, np.zeros((1, 3)))
    t = 0.0
    for k in range(300):
        t = round(t + 0.01, 9)
        z = min(0.5, 0.005 * k)
        for swarm in (plain, carrying):
            swarm.external_position(0, *(float(v) for v in swarm.position[0]), t)
        plain.set_position_setpoint(0, 0.1, 0.0, z, 0.0, t)
        carrying.set_position_setpoint(0, 0.1, 0.0, z, 0.0, t, velocity=(0.8, -0.4, 0.5))
        plain.advance(t)
        carrying.advance(t)
    assert float(plain.position[0][2]) > 0.3
    assert np.array_equal(plain.position, carrying.position)
    assert np.array_equal(plain.motor_pwm, carrying.motor_pwm)
    assert carrying.log_value(0, "ctrltarget.vx") == 0.8
    assert plain.log_value(0, "ctrltarget.vx") == 0.0


def test_a_full_state_setpoint_logs_its_velocity() -> None:
    """Generic type 6 fills the setpoint's velocity too (crtp_commander_generic.c); a plain
    position setpoint leaves it 0."""
    swarm = SimSwarm(PARAMS, np.zeros((1, 3)))
    link = HostLink(SimCrazyflie(swarm, 0, PIPE), step=0.0025)
    full = p.FullStateSetpoint.from_host(
        (0.0, 0.0, 0.3), (0.25, -0.5, 0.125), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), (0, 0, 0)
    )
    link.send(full)
    logged = tuple(swarm.log_value(0, f"ctrltarget.v{axis}") for axis in "xyz")
    assert logged == (0.25, -0.5, 0.125)
    link.send(p.PositionSetpoint(0.0, 0.0, 0.3, 0.0))
    assert swarm.log_value(0, "ctrltarget.vx") == 0.0
