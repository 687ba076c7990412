"""The onboard control chain: sign conventions, attitude steps, mixer, yaw, estimate frames."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pytest

from swarmctl.sim import state as st
from swarmctl.sim.kernel_params import pack
from swarmctl.sim.onboard import cflib_rpyt_to_wire, mix, wire_rpyt_to_internal
from swarmctl.sim.state import allocate
from swarmctl.sim.swarm import SimSwarm

from ._swarm_helpers import (
    HOVER,
    PARAMS,
    attitude,
    extpos,
    fly,
    hovering,
    quaternion_from_rpy_deg,
    true_euler_deg,
)

if TYPE_CHECKING:
    from collections.abc import Callable


def _cflib(
    roll: float, pitch: float, yawrate: float, thrust: int = HOVER
) -> Callable[[SimSwarm, float], None]:
    """A command that sends what cflib's ``send_setpoint(roll, pitch, yawrate, thrust)`` sends,
    decoded as the firmware does."""
    internal = wire_rpyt_to_internal(*cflib_rpyt_to_wire(roll, pitch, yawrate, thrust))
    return attitude(*internal)


def test_cflib_positive_pitch_accelerates_forward_along_x() -> None:
    swarm = hovering(z=5.0)
    fly(swarm, 1.0, _cflib(0.0, 10.0, 0.0))
    vx, vy, _ = swarm.velocity[0]
    assert vx > 0.5
    assert abs(vy) < 1e-6
    # The firmware reports pitch in the legacy frame: nose down reads negative.
    assert true_euler_deg(swarm.quaternion)[0, 1] == pytest.approx(10.0, abs=1.0)
    assert swarm.euler_deg()[0, 1] == pytest.approx(-10.0, abs=1.0)


def test_cflib_positive_roll_accelerates_toward_negative_y() -> None:
    swarm = hovering(z=5.0)
    fly(swarm, 1.0, _cflib(10.0, 0.0, 0.0))
    vx, vy, _ = swarm.velocity[0]
    assert vy < -0.5
    assert abs(vx) < 1e-6
    assert swarm.euler_deg()[0, 0] == pytest.approx(10.0, abs=1.0)


def test_cflib_positive_yawrate_turns_clockwise_seen_from_above() -> None:
    swarm = hovering(z=5.0)
    headings = fly(swarm, 3.0, _cflib(0.0, 0.0, 45.0), lambda s: true_euler_deg(s.quaternion)[0, 2])
    assert headings[-1] < -60.0  # clockwise = decreasing right-handed yaw
    rate = (headings[-1] - headings[-101]) / 1.0
    assert rate == pytest.approx(-45.0, rel=0.05)
    assert swarm.euler_deg()[0, 2] == pytest.approx(headings[-1], abs=0.5)


def test_wire_helpers_apply_the_firmware_rpyt_rules() -> None:
    assert cflib_rpyt_to_wire(1.0, 2.0, 3.0, 40000) == (1.0, -2.0, 3.0, 40000)
    assert wire_rpyt_to_internal(1.0, 2.0, 3.0, 40000) == (1.0, 2.0, -3.0, 40000.0)
    assert wire_rpyt_to_internal(0.0, 0.0, 0.0, 999)[3] == 0.0
    assert wire_rpyt_to_internal(0.0, 0.0, 0.0, 1000)[3] == 1000.0
    assert wire_rpyt_to_internal(0.0, 0.0, 0.0, 65535)[3] == 60000.0


def test_a_ten_degree_roll_step_rises_in_a_quarter_second_without_oscillation() -> None:
    swarm = hovering(z=10.0)
    rolls = np.array(
        fly(swarm, 3.0, attitude(roll=10.0), lambda s: true_euler_deg(s.quaternion)[0, 0])
    )
    t = np.arange(len(rolls)) * 0.01
    rise = t[np.argmax(rolls >= 9.0)] - t[np.argmax(rolls >= 1.0)]
    assert rise == pytest.approx(0.25, abs=0.05)  # sim.md §5 validation target
    assert rolls.max() < 11.0  # the slow ≈5 % attitude-I overshoot, no more
    assert rolls[-1] == pytest.approx(10.0, abs=0.5)
    # No oscillation: after the peak the response only creeps back (one extremum at most).
    slope = np.sign(np.diff(rolls[rolls.argmax() :]).round(4))
    assert np.count_nonzero(np.diff(slope[slope != 0])) <= 1


def test_a_pitch_step_settles_in_the_legacy_frame() -> None:
    swarm = hovering(z=10.0)
    fly(swarm, 1.5, attitude(pitch=10.0))  # internal legacy pitch: nose up
    assert true_euler_deg(swarm.quaternion)[0, 1] == pytest.approx(-10.0, abs=1.0)
    assert swarm.euler_deg()[0, 1] == pytest.approx(10.0, abs=1.0)
    assert swarm.velocity[0, 0] < -0.5  # nose up flies backwards


def test_zero_thrust_stops_the_motors_and_resets_the_controller() -> None:
    swarm = hovering(z=10.0)
    fly(swarm, 0.5, attitude(roll=10.0))
    fly(swarm, 0.6, attitude(thrust=0))
    assert np.all(swarm.motor_pwm == 0.0)
    assert swarm.thrust_cmd[0] == 0.0
    assert swarm.log_value(0, "stabilizer.thrust") == 0.0


def _mixed(thrust: float, roll: float, pitch: float, yaw: float) -> np.ndarray:
    s = allocate(1)
    s[st.THRUST], s[st.OUT_ROLL], s[st.OUT_PITCH], s[st.OUT_YAW] = thrust, roll, pitch, yaw
    mix(pack(PARAMS, 1), s, slice(None), np.array([True]))
    return s[st.M1 : st.M4 + 1, 0]


def test_the_mixer_follows_the_quad_x_layout() -> None:
    # M1 front-right, M2 back-right, M3 back-left, M4 front-left (sim.md §2.5).
    assert list(_mixed(30000, 2000, 0, 0)) == [29000, 29000, 31000, 31000]  # roll: left up
    assert list(_mixed(30000, 0, 2000, 0)) == [31000, 29000, 29000, 31000]  # pitch: front up
    assert list(_mixed(30000, 0, 0, 1000)) == [29000, 31000, 29000, 31000]  # y = −yaw output


def test_the_mixer_cap_takes_the_excess_off_all_four_motors() -> None:
    motors = _mixed(65000, 4000, 0, 0)  # M3/M4 want 67000
    assert list(motors) == [61535, 61535, 65535, 65535]
    assert motors[2] - motors[0] == 4000  # attitude authority kept, thrust given up


def test_a_motor_command_keeps_the_roll_torque_sign() -> None:
    swarm = hovering(z=10.0)
    fly(swarm, 0.02, attitude(roll=10.0))  # the first few rate-loop steps
    m1, m2, m3, m4 = swarm.motor_pwm[0]
    assert m3 + m4 > m1 + m2  # rolling right: left motors push harder


def test_position_setpoint_with_an_extpos_stream_flies_there_and_hovers() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]])
    target = (0.5, -0.3, 1.0)

    def command(s: SimSwarm, now: float) -> None:
        extpos(s, 0, now)
        s.set_position_setpoint(0, *target, 0.0, now)

    fly(swarm, 12.0, command)
    assert swarm.position[0] == pytest.approx(target, abs=0.03)
    assert np.linalg.norm(swarm.velocity[0]) < 0.02
    assert swarm.position_estimate[0] == pytest.approx(swarm.position[0], abs=0.01)


def test_position_hold_rejects_wind_with_its_integrators() -> None:
    swarm = hovering(z=1.0)
    swarm.set_wind(0, (0.005, 0.005, 0.0))

    def command(s: SimSwarm, now: float) -> None:
        extpos(s, 0, now)
        s.set_position_setpoint(0, 0.0, 0.0, 1.0, 0.0, now)

    fly(swarm, 15.0, command)
    assert swarm.position[0] == pytest.approx((0.0, 0.0, 1.0), abs=0.03)


def test_position_mode_turns_to_an_absolute_yaw() -> None:
    swarm = hovering(z=1.0)

    def command(s: SimSwarm, now: float) -> None:
        extpos(s, 0, now)
        s.set_position_setpoint(0, 0.0, 0.0, 1.0, 30.0, now)

    fly(swarm, 5.0, command)
    assert true_euler_deg(swarm.quaternion)[0, 2] == pytest.approx(30.0, abs=1.0)
    assert swarm.position[0] == pytest.approx((0.0, 0.0, 1.0), abs=0.05)


def test_velocity_mode_follows_a_world_velocity_once_yaw_is_aligned() -> None:
    swarm = hovering(z=1.0, yaws_deg=[90.0])  # the heading frame is not the world frame
    q = swarm.quaternion[0]

    def command(s: SimSwarm, now: float) -> None:
        # extpose aligns the estimator's yaw with the world (the seed's yaw sync, onboard).
        s.external_pose(0, s.position[0], q, now)
        s.set_velocity_setpoint(0, 0.3, 0.0, 0.0, 0.0, now)

    fly(swarm, 4.0, command)
    assert swarm.velocity[0] == pytest.approx((0.3, 0.0, 0.0), abs=0.03)
    assert true_euler_deg(swarm.quaternion)[0, 2] == pytest.approx(90.0, abs=1.0)


def test_hover_mode_holds_height_and_moves_in_the_heading_frame() -> None:
    swarm = hovering(z=0.5)

    def command(s: SimSwarm, now: float) -> None:
        extpos(s, 0, now)
        s.set_hover_setpoint(0, 0.2, 0.0, 0.0, 0.8, now)

    fly(swarm, 6.0, command)
    assert swarm.velocity[0, 0] == pytest.approx(0.2, abs=0.03)
    assert swarm.position[0, 2] == pytest.approx(0.8, abs=0.05)


def test_the_yaw_estimate_starts_at_zero_at_the_power_on_heading() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]], yaws_deg=[40.0])
    swarm.advance(0.1)
    assert true_euler_deg(swarm.quaternion)[0, 2] == pytest.approx(40.0)
    assert swarm.euler_deg()[0, 2] == pytest.approx(0.0, abs=1e-9)
    # An external pose aligns it with the world (mocap) heading.
    swarm.external_pose(0, swarm.position[0], quaternion_from_rpy_deg(0, 0, 40.0), swarm.t)
    swarm.advance(0.2)
    assert swarm.euler_deg()[0, 2] == pytest.approx(40.0, abs=1e-6)


def test_attitude_noise_shows_in_the_reported_attitude_only() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]], seed=3)
    swarm.set_noise(0, 0.2, 0.0)
    rolls = fly(swarm, 3.0, record=lambda s: s.euler_deg()[0, 0])
    assert np.std(rolls) == pytest.approx(0.2, rel=0.25)
    assert true_euler_deg(swarm.quaternion)[0, 0] == pytest.approx(0.0, abs=1e-6)


def test_the_stop_setpoint_cuts_the_motors_and_resets_the_controller() -> None:
    swarm = hovering(z=3.0)
    fly(swarm, 0.5, attitude(roll=5.0))
    swarm.set_stop(0, swarm.t)
    swarm.advance(swarm.t + 0.005)
    assert np.all(swarm.motor_pwm[0] == 0.0)
    assert swarm.thrust_cmd[0] == 0.0
    fly(swarm, 1.5, lambda s, now: s.set_stop(0, now))
    assert swarm.position[0, 2] < 3.0 - 0.5 * 9.81 * 0.5**2  # falling freely


def test_an_estimator_reset_forgets_the_position_and_restarts_yaw_here() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]], yaws_deg=[0.0])
    swarm.external_position(0, 1.0, 2.0, 0.0, 0.0)
    swarm.advance(0.1)
    swarm.set_pose(0, (0.0, 0.0, 0.0), quaternion_from_rpy_deg(0.0, 0.0, 50.0))
    swarm.advance(0.2)
    assert swarm.euler_deg()[0, 2] == pytest.approx(50.0, abs=1e-6)
    swarm.reset_estimator(0)
    swarm.advance(0.3)
    assert swarm.euler_deg()[0, 2] == pytest.approx(0.0, abs=1e-6)
    assert swarm.position_estimate[0] == pytest.approx((0.0, 0.0, 0.0))
    swarm.external_position(0, 3.0, -1.0, 0.0, 0.3)  # the next sample snaps the estimate
    swarm.advance(0.31)
    assert swarm.position_estimate[0] == pytest.approx((3.0, -1.0, 0.0))
