"""The supervisor: setpoint watchdog stages, e-stop, e-stop watchdog, tumble, crash, reboot."""

from __future__ import annotations

import numpy as np
import pytest

from swarmctl.errors import SwarmctlError
from swarmctl.sim import supervisor as sv
from swarmctl.sim.swarm import SimSwarm
from swarmctl.sim.telemetry import LOG_VARIABLES

from ._swarm_helpers import (
    HOVER,
    PARAMS,
    attitude,
    fly,
    hovering,
    quaternion_from_rpy_deg,
    true_euler_deg,
)


def _state(swarm: SimSwarm, i: int = 0) -> str:
    return sv.STATE_NAMES[swarm.supervisor_state[i]]


def test_a_ground_vehicle_auto_arms_and_reports_ready() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]])
    swarm.advance(0.05)
    assert _state(swarm) == "ReadyToFly"
    bits = swarm.supervisor_bits[0]
    wanted = sv.BIT_CAN_BE_ARMED | sv.BIT_IS_ARMED | sv.BIT_AUTO_ARMED | sv.BIT_CAN_FLY
    assert bits == wanted
    assert swarm.log_value(0, "supervisor.info") == float(wanted)


def test_a_stale_setpoint_levels_out_after_half_a_second_and_a_fresh_one_returns() -> None:
    swarm = hovering(z=3.0)
    swarm.set_attitude_setpoint(0, 5.0, 0.0, 0.0, HOVER, 0.0)
    swarm.advance(0.48)
    assert _state(swarm) == "Flying"
    assert true_euler_deg(swarm.quaternion)[0, 0] == pytest.approx(5.0, abs=1.0)
    swarm.advance(0.521)  # just past the first 25 Hz check with an age above 500 ms
    assert _state(swarm) == "WarningLevelOut"
    assert swarm.supervisor_bits[0] & sv.BIT_IS_FLYING
    swarm.advance(1.3)
    assert true_euler_deg(swarm.quaternion)[0, 0] == pytest.approx(0.0, abs=0.5)
    assert swarm.thrust_cmd[0] == HOVER  # thrust is kept while levelling out
    swarm.set_attitude_setpoint(0, 5.0, 0.0, 0.0, HOVER, 1.3)
    swarm.advance(1.321)
    assert _state(swarm) == "Flying"


def test_a_setpoint_older_than_two_seconds_locks_until_reboot() -> None:
    swarm = hovering(z=3.0)
    swarm.set_attitude_setpoint(0, 0.0, 0.0, 0.0, HOVER, 0.0)
    swarm.advance(2.0)
    assert _state(swarm) == "WarningLevelOut"
    swarm.advance(2.041)
    assert _state(swarm) == "Locked"
    assert swarm.locked[0]
    assert swarm.supervisor_bits[0] & sv.BIT_LOCKED
    # A fresh setpoint does not help: the motors stay off and it falls.
    fly(swarm, 3.0, attitude())
    assert np.all(swarm.motor_pwm[0] == 0.0)
    assert swarm.position[0, 2] < 3.0
    assert _state(swarm) == "Locked"
    swarm.reboot(0)
    fly(swarm, 3.2, attitude())
    assert _state(swarm) == "Flying"
    assert np.all(swarm.motor_pwm[0] > 0.0)


def test_the_watchdog_does_not_run_on_the_ground() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]])
    swarm.set_stop(0, 0.0)
    swarm.advance(5.0)
    assert _state(swarm) == "ReadyToFly"


def test_emergency_stop_locks_at_once() -> None:
    swarm = hovering(z=2.0)
    fly(swarm, 0.5, attitude())
    swarm.emergency_stop(0)
    fly(swarm, 0.52, attitude())
    assert _state(swarm) == "Locked"
    assert np.all(swarm.motor_pwm[0] == 0.0)
    fly(swarm, 2.0, attitude())
    assert _state(swarm) == "Locked"


def test_the_estop_watchdog_arms_with_the_first_keepalive_and_locks_after_a_second() -> None:
    swarm = hovering(z=2.0, n=2)
    fly(swarm, 3.0, attitude())  # never armed: nothing happens
    assert list(swarm.supervisor_state) == [sv.FLYING, sv.FLYING]
    swarm.estop_keepalive(0, 3.0)
    swarm.estop_keepalive(1, 3.0)

    def keep_one_alive(s: SimSwarm, now: float) -> None:
        attitude()(s, now)
        if round(now * 100) % 50 == 0:
            s.estop_keepalive(1, now)

    states = fly(swarm, 4.5, keep_one_alive, lambda s: int(s.supervisor_state[0]))
    # Samples are taken at 3.00, 3.01, …; the check at time t is visible from t + 0.01 on.
    locked_at = 3.0 + 0.01 * states.index(sv.LOCKED) - 0.01
    assert locked_at == pytest.approx(4.04, abs=1e-6)  # the first 25 Hz check past 1000 ms
    assert _state(swarm, 1) == "Flying"


def test_low_thrust_in_flight_tumbles_and_crashes_after_a_second() -> None:
    # acc.z = T/(m·g) ≈ 0.39 g < 0.5 g while flying (sim.md §3). Without drag, so that the
    # growing airspeed of the fall does not push the reading back above 0.5 g.
    swarm = hovering(z=40.0, params=PARAMS.with_overrides({"drag_xy": 0.0, "drag_z": 0.0}))
    samples = fly(
        swarm, 1.5, attitude(thrust=15000), lambda s: (s.acc_g[0, 2], int(s.supervisor_state[0]))
    )
    # Sample k is taken at k·10 ms and shows the firmware up to the tick before it.
    below = 0.01 * next(k for k, (acc, _) in enumerate(samples) if acc < 0.5)
    crashed = 0.01 * next(k for k, (_, state) in enumerate(samples) if state == sv.CRASHED)
    assert below + 1.0 < crashed <= below + 1.0 + 0.09  # > 1 s, then the next 25 Hz check
    assert swarm.crashed[0]
    assert swarm.supervisor_bits[0] & sv.BIT_CRASHED
    assert np.all(swarm.motor_pwm[0] == 0.0)


def test_upside_down_on_the_floor_is_tumbled_and_cannot_fly() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]])
    swarm.set_pose(0, (0.0, 0.0, 0.0), quaternion_from_rpy_deg(180.0, 0.0, 0.0))
    fly(swarm, 0.5)
    fly(swarm, 1.0, attitude(thrust=30000))
    assert swarm.tumbled[0]
    assert _state(swarm) == "PreFlChecksNotPassed"
    assert np.all(swarm.motor_pwm[0] == 0.0)
    bits = swarm.supervisor_bits[0]
    assert bits & sv.BIT_TUMBLED
    assert not bits & sv.BIT_CAN_FLY
    assert swarm.acc_g[0, 2] == pytest.approx(-1.0, abs=0.01)


def test_recover_works_only_when_crashed_and_upright() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    assert not swarm.recover(0)  # not crashed
    for i, roll in ((0, 70.0), (1, 120.0)):  # one settles upright, one upside down
        swarm.set_pose(i, (float(i), 0.0, 0.02), quaternion_from_rpy_deg(roll, 0.0, 0.0))
    fly(swarm, 2.0)
    assert list(swarm.crashed) == [True, True]
    assert swarm.recover(0)
    assert not swarm.recover(1)
    fly(swarm, 2.5, attitude(thrust=50000))
    assert _state(swarm, 0) == "Flying"
    assert swarm.position[0, 2] > 0.1
    assert _state(swarm, 1) == "Crashed"


def test_flying_becomes_landed_then_ready_again() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0]])
    fly(swarm, 1.0, attitude(thrust=25000))  # motors spin on the ground: "flying"
    assert _state(swarm) == "Flying"
    states = fly(swarm, 7.0, attitude(thrust=0), lambda s: int(s.supervisor_state[0]))
    landed_at = 1.0 + 0.01 * states.index(sv.LANDED) - 0.01
    assert landed_at == pytest.approx(3.0, abs=0.05)  # 2 s without motors
    assert _state(swarm) == "ReadyToFly"  # 3 s later: reset, checks, auto-arm


def test_reboot_clears_the_firmware_but_keeps_body_and_battery() -> None:
    swarm = hovering(z=3.0, yaws_deg=[0.0])
    fly(swarm, 2.0, attitude(yawrate=30.0))
    heading = true_euler_deg(swarm.quaternion)[0, 2]
    soc = swarm.state_of_charge[0]
    swarm.emergency_stop(0)
    swarm.reboot(0)
    assert _state(swarm) == "PreFlChecksNotPassed"
    assert swarm.euler_deg()[0, 2] == pytest.approx(0.0)  # yaw origin = heading at reboot
    assert true_euler_deg(swarm.quaternion)[0, 2] == pytest.approx(heading)
    assert swarm.state_of_charge[0] == soc
    assert swarm.thrust_cmd[0] == 0.0


def test_log_values_cover_the_firmware_names() -> None:
    swarm = hovering(z=1.0)
    fly(swarm, 0.3, attitude())
    values = {name: swarm.log_value(0, name) for name in LOG_VARIABLES}
    assert values["pm.vbatMV"] == round(values["pm.vbat"] * 1000)
    assert 0 < values["pm.batteryLevel"] <= 100
    assert values["acc.z"] == pytest.approx(1.0, abs=0.01)
    assert values["motor.m1req"] == HOVER  # the mixer's request …
    # … and the PWM after battery compensation: ≈37,900 at 4.15 V, more as the voltage sags
    assert 36_000 < values["motor.m1"] < 44_000
    assert values["stabilizer.thrust"] == HOVER
    assert values["pm.state"] == 0.0
    with pytest.raises(SwarmctlError, match="unknown log variable"):
        swarm.log_value(0, "nope.nothing")
    with pytest.raises(SwarmctlError, match="vehicle index"):
        swarm.log_value(3, "pm.vbat")


@pytest.mark.parametrize("tumbled", [0.0, 1.0])
def test_the_one_vehicle_bitfield_table_agrees_with_the_array_version(tumbled: float) -> None:
    for state in range(len(sv.STATE_NAMES)):
        expected = int(sv.supervisor_bits(np.array([float(state)]), np.array([tumbled]))[0])
        assert sv.supervisor_bits_one(float(state), tumbled) == expected
    # A value no state has still gets an answer (computed, not looked up).
    assert sv.supervisor_bits_one(42.0, tumbled) == int(
        sv.supervisor_bits(np.array([42.0]), np.array([tumbled]))[0]
    )


def test_a_swarm_reads_one_vehicles_bitfield_as_the_array_has_it() -> None:
    swarm = SimSwarm(PARAMS, [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    swarm.advance(0.05)
    swarm.emergency_stop(1)
    swarm.advance(0.1)
    assert [swarm.supervisor_bits_of(i) for i in range(2)] == swarm.supervisor_bits.tolist()
    assert swarm.supervisor_bits_of(1) & sv.BIT_LOCKED
