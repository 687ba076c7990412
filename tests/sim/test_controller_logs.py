"""What the controller logs: PID terms, the rate PIDs' derivative kick, compensated motor PWM."""

from __future__ import annotations

import numpy as np
import pytest

from swarmctl.sim import kernel_params as kp
from swarmctl.sim import state as st
from swarmctl.sim.params import VehicleParams
from swarmctl.sim.swarm import SimSwarm
from swarmctl.sim.telemetry import compensated_pwm

PARAMS = VehicleParams().quiet()
HOVER = round(PARAMS.hover_command)


def test_the_first_rate_step_after_a_reset_kicks_with_the_whole_rate() -> None:
    swarm = SimSwarm(PARAMS, np.array([[0.0, 0.0, 1.0]]), compiled=False)
    swarm.spawn_hovering(0)
    swarm.set_pose(0, (0.0, 0.0, 1.0))
    swarm.spawn_hovering(0)
    swarm._s[st.WX, 0] = np.radians(20.0)
    swarm.set_attitude_setpoint(0, 0.0, 0.0, 0.0, HOVER, now=0.0)  # a mode change: reset
    swarm.advance(0.001)  # one tick: the first attitude/rate step after the reset
    gyro = float(swarm._s[st.RATE_ROLL + 1, 0])
    dt = 1.0 / PARAMS.attitude_rate_hz
    assert gyro > 0.1
    assert swarm.log_value(0, "pid_rate.roll_outD") == pytest.approx(
        -PARAMS.rate_rp_kd * gyro / dt, rel=1e-9
    )  # the previous measurement was 0, not the rate the gyro read
    out = sum(swarm.log_value(0, f"pid_rate.roll_out{t}") for t in "PID")
    assert swarm.log_value(0, "controller.cmd_roll") == pytest.approx(np.trunc(out), abs=1.0)


@pytest.mark.parametrize(("volts", "expected"), [(4.15, 37_900), (3.7, 42_500)])
def test_motor_logs_the_pwm_after_battery_compensation(volts: float, expected: int) -> None:
    p = kp.pack(PARAMS, 1)
    assert compensated_pwm(p, 0, PARAMS.hover_command, volts) == pytest.approx(expected, rel=0.01)
    assert compensated_pwm(p, 0, PARAMS.hover_command, 1.9) == 0.0  # below the 2 V cutoff
