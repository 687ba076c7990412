"""Physics of the simulated Crazyflie: thrust, hover, floor, impacts, wind, motors, battery."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from swarmctl.errors import ConfigError, SwarmctlError
from swarmctl.sim.params import UINT16_MAX, VehicleParams
from swarmctl.sim.supervisor import CRASHED
from swarmctl.sim.swarm import SimSwarm

from ._swarm_helpers import (
    HOVER,
    PARAMS,
    attitude,
    fly,
    hovering,
    quaternion_from_rpy_deg,
    true_euler_deg,
)


def test_hover_command_holds_altitude_within_a_centimetre_for_ten_seconds() -> None:
    swarm = hovering(z=1.0)
    heights = fly(swarm, 10.0, attitude(), lambda s: s.position[0, 2])
    assert max(abs(np.array(heights) - 1.0)) < 0.01
    assert np.allclose(swarm.velocity[0], 0.0, atol=2e-3)


@pytest.mark.parametrize("delta", [2000, -2000])
def test_thrust_above_or_below_hover_accelerates_as_f_equals_m_a(delta: int) -> None:
    params = PARAMS.with_overrides({"drag_xy": 0.0, "drag_z": 0.0})
    swarm = hovering(z=5.0, params=params)
    thrust = HOVER + delta
    velocities = fly(swarm, 1.5, attitude(thrust=thrust), lambda s: s.velocity[0, 2])
    # Four motors at c/65535·THRUST_MAX each, minus the weight (sim.md §1.7); after the motor
    # lag has settled (t ≥ 0.5 s = 10 τ) the vertical acceleration is constant.
    expected = 4 * thrust / UINT16_MAX * params.thrust_max_n / params.mass_kg - params.gravity
    measured = (velocities[150] - velocities[50]) / 1.0
    assert measured == pytest.approx(expected, rel=0.01)
    assert abs(expected) == pytest.approx(0.505, abs=0.01)
    assert np.sign(measured) == np.sign(delta)


def test_resting_on_the_floor_never_sinks_and_the_accelerometer_reads_one_g() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]])
    heights = fly(swarm, 3.0, attitude(thrust=20000), lambda s: s.position[0, 2])
    assert min(heights) == 0.0
    assert swarm.acc_g[0] == pytest.approx([0.0, 0.0, 1.0], abs=0.01)
    assert np.all(swarm.motor_pwm[0] == 20000)  # motors spin, but below the weight


def test_a_soft_drop_settles_on_the_floor_without_a_crash() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.05]])  # touchdown at about 1 m/s
    heights = fly(swarm, 1.0, record=lambda s: s.position[0, 2])
    assert min(heights) >= 0.0
    assert swarm.position[0, 2] == 0.0
    assert swarm.velocity[0] == pytest.approx([0.0, 0.0, 0.0], abs=1e-9)
    assert not swarm.crashed[0]
    assert swarm.acc_g[0, 2] == pytest.approx(1.0, abs=0.01)


def test_a_hard_impact_marks_the_vehicle_crashed() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 3.0], [1.0, 0.0, 0.02]])
    # The second one touches down slowly but tilted 70°: also a crash (sim.md §3 suggestion).
    swarm.set_pose(1, (1.0, 0.0, 0.02), quaternion_from_rpy_deg(70.0, 0.0, 0.0))
    heights = fly(swarm, 1.5, record=lambda s: s.position[:, 2].copy())
    assert np.min(heights) >= 0.0
    assert list(swarm.crashed) == [True, True]
    assert swarm.supervisor_state[0] == CRASHED


def test_constant_wind_drifts_the_vehicle_as_predicted() -> None:
    params = PARAMS.with_overrides({"drag_xy": 0.0, "drag_z": 0.0})
    swarm = hovering(z=5.0, params=params)
    swarm.set_wind(0, (0.01, 0.0, 0.0))
    fly(swarm, 1.0, attitude())
    expected = 0.5 * 0.01 / params.mass_kg * swarm.t**2
    assert swarm.position[0, 0] == pytest.approx(expected, rel=0.02)
    assert abs(swarm.position[0, 1]) < 1e-6


def test_wind_against_linear_drag_reaches_terminal_velocity() -> None:
    swarm = hovering(z=5.0)
    swarm.set_wind(0, (0.0, -0.01, 0.0))
    fly(swarm, 12.0, attitude())
    assert swarm.velocity[0, 1] == pytest.approx(-0.01 / PARAMS.drag_xy, rel=0.01)


def test_a_failed_front_right_motor_tips_the_vehicle_over_its_front_right_corner() -> None:
    swarm = hovering(z=10.0)
    fly(swarm, 0.3, attitude())
    swarm.fail_motor(0, 1)  # M1 is front-right (sim.md §2.5)
    fly(swarm, 0.4, attitude())
    forces = swarm.motor_forces[0]
    assert forces[0] == 0.0
    assert forces[1:].min() > 0.0
    # Right side down is a positive right-handed roll; nose down a positive pitch.
    roll, pitch, _ = true_euler_deg(swarm.quaternion)[0]
    assert roll > 10.0
    assert pitch > 10.0
    fly(swarm, 1.0, attitude())
    assert swarm.position[0, 2] < 9.0  # three motors cannot hold it


def test_fail_motor_rejects_a_bad_motor_number() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]])
    with pytest.raises(SwarmctlError, match=r"motor must be 1\.\.4"):
        swarm.fail_motor(0, 5)


def test_commands_below_the_thrust_min_give_no_force() -> None:
    cutoff = PARAMS.motor_cutoff_command
    assert cutoff == pytest.approx(6990, abs=1)  # "c < ≈7000" (sim.md §1.7)
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])

    def command(s: SimSwarm, now: float) -> None:
        s.set_attitude_setpoint(0, 0, 0, 0, 6900, now)
        s.set_attitude_setpoint(1, 0, 0, 0, 7100, now)

    fly(swarm, 0.6, command)
    assert np.all(swarm.motor_forces[0] == 0.0)
    assert swarm.motor_forces[1] == pytest.approx([7100 / UINT16_MAX * 0.12] * 4, rel=1e-3)


def test_battery_sags_under_hover_load_and_drains() -> None:
    resting = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]])
    flying = hovering(z=3.0)
    fly(resting, 10.0)
    fly(flying, 10.0, attitude())
    current = flying.battery_current[0]
    assert current == pytest.approx(PARAMS.hover_current_a, rel=0.01)
    assert resting.battery_current[0] == pytest.approx(PARAMS.idle_current_a)
    drained = PARAMS.battery_start_soc - flying.state_of_charge[0]
    assert drained == pytest.approx(current * 10.0 / (250 * 3.6), rel=0.02)
    # V = Voc(SoC) − R·I (sim.md §1.6, §5): about 0.3 V of sag at hover.
    soc, volts = zip(*PARAMS.voc_curve, strict=True)
    for swarm in (resting, flying):
        voc = np.interp(swarm.state_of_charge[0], soc, volts)
        expected = voc - 0.16 * swarm.battery_current[0]
        assert swarm.battery_terminal_v[0] == pytest.approx(expected, abs=1e-6)
    sag = resting.battery_terminal_v[0] - flying.battery_terminal_v[0]
    assert 0.30 < sag < 0.34
    assert flying.vbat[0] == pytest.approx(flying.battery_terminal_v[0], abs=0.005)


def test_the_firmware_low_passes_vbat_over_about_a_tenth_of_a_second() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]])
    start = swarm.vbat[0]
    swarm.spawn_hovering(0)  # the load jumps from idle to hover current
    swarm.set_attitude_setpoint(0, 0, 0, 0, HOVER, 0.0)
    swarm.advance(0.1)
    terminal = swarm.battery_terminal_v[0]
    # α = 0.01 per 1 kHz tick → 1 − 0.99^100 = 63 % of the step after 0.1 s.
    assert (start - swarm.vbat[0]) / (start - terminal) == pytest.approx(0.634, abs=0.02)


def test_a_weak_battery_reports_low_power_after_five_seconds_but_still_hovers() -> None:
    swarm = hovering(z=2.0)
    swarm.set_battery(0, 3.4)  # loaded ≈ 3.08 V < 3.2 V
    states = fly(swarm, 6.0, attitude(), lambda s: int(s.pm_state[0]))
    assert states[400] == 0
    assert states[-1] == 3
    assert swarm.log_value(0, "pm.state") == 3.0
    # Battery compensation: the same command still holds the weight (sim.md §5).
    assert swarm.position[0, 2] == pytest.approx(2.0, abs=0.02)


def test_a_battery_below_the_cutoff_stops_the_motors() -> None:
    # The default curve ends at 3.0 V; a pack whose curve reaches lower can cross HEAD's 2 V
    # cut-off, below which battery compensation returns 0 (sim.md §1.6).
    params = VehicleParams(voc_curve=((0.0, 1.0), (0.1, 3.0), (1.0, 4.2)))
    swarm = hovering(z=2.0, params=params)
    swarm.set_battery(0, 1.9)
    fly(swarm, 1.0, attitude())  # 20 motor time constants
    assert np.all(swarm.motor_forces[0] < 1e-6)


def test_start_positions_must_be_n_by_three_and_above_the_floor() -> None:
    with pytest.raises(ConfigError, match=r"\(N, 3\)"):
        SimSwarm(PARAMS, [0.0, 0.0, 0.0])
    with pytest.raises(ConfigError, match="z >= 0"):
        SimSwarm(PARAMS, [[0.0, 0.0, -0.1]])
    with pytest.raises(ConfigError, match="start yaws"):
        SimSwarm(PARAMS, [[0.0, 0.0, 0.0]], yaws_deg=[0.0, 1.0])


def test_vehicle_params_overrides_and_validation() -> None:
    assert PARAMS.hover_command == pytest.approx(38840, abs=5)  # sim.md §1.8, 29 g
    heavy = PARAMS.with_overrides({"mass_kg": 0.034})
    assert heavy.hover_command == pytest.approx(45540, abs=5)
    with pytest.raises(ConfigError, match=r"sim\.vehicle\.bogus: unknown"):
        PARAMS.with_overrides({"bogus": 1.0})
    with pytest.raises(ConfigError, match=r"sim\.vehicle\.mass_kg: expected > 0"):
        PARAMS.with_overrides({"mass_kg": -1.0})
    with pytest.raises(ConfigError, match=r"sim\.vehicle\.drag_xy: expected a number"):
        PARAMS.with_overrides({"drag_xy": True})
    with pytest.raises(ConfigError, match=r"sim\.vehicle\.attitude_rate_hz: expected a whole"):
        PARAMS.with_overrides({"attitude_rate_hz": 300.0})
    with pytest.raises(ConfigError, match=r"sim\.vehicle\.voc_curve"):
        VehicleParams(voc_curve=((0.0, 3.0), (0.5, 2.9)))
    assert "voc_curve" not in VehicleParams.names()


def test_one_vehicle_can_get_its_own_parameters_at_run_time() -> None:
    swarm = hovering(z=3.0, n=2)
    heavier = swarm.set_vehicle_params(1, {"mass_kg": 0.031})
    assert heavier.mass_kg == 0.031
    assert swarm.vehicle_params(0).mass_kg == PARAMS.mass_kg
    fly(swarm, 1.0, attitude())
    # Same command, 2 g more: a = −g·Δm/m ≈ −0.63 m/s², minus a little drag.
    assert swarm.position[0, 2] == pytest.approx(3.0, abs=0.005)
    assert swarm.position[1, 2] == pytest.approx(3.0 - 0.5 * 0.633 * 1.0**2, abs=0.05)
    with pytest.raises(ConfigError, match=r"sim\.vehicle\.attitude_rate_hz: loop rates"):
        swarm.set_vehicle_params(0, {"attitude_rate_hz": 250.0})


def test_every_parameter_is_documented_in_docs_sim_md() -> None:
    docs = (Path(__file__).resolve().parents[2] / "docs" / "sim.md").read_text(encoding="utf-8")
    missing = [name for name in (*VehicleParams.names(), "voc_curve") if f"`{name}`" not in docs]
    assert not missing
