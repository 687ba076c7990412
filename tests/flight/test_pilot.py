"""SwarmPilot: machines + controller per tick, real dt, FAILSAFE override, a closed-loop flight."""

from __future__ import annotations

import numpy as np
import pytest

from swarmctl.config.schema import GainProfile, PidGains
from swarmctl.errors import IllegalTransition
from swarmctl.flight import (
    FAILSAFE_THRUST_FACTOR,
    NOMINAL_DT_S,
    FlightState,
    FollowOn,
    LandRequested,
    PoseSample,
    SendStop,
    SwarmPilot,
    TakeoffRequested,
)

from ..control.plant import Plant
from .helpers import FLIGHT

PROFILE = GainProfile(
    name="default",
    xy=PidGains(kp=20.0, ki=10.0, kd=22.0, i_limit=1.0, out_limit=20.0, d_filter_hz=10.0),
    z=PidGains(kp=10000.0, ki=3000.0, kd=6000.0, i_limit=1.0, d_filter_hz=10.0),
    yaw=PidGains(kp=3.0, ki=0.0, kd=0.0, out_limit=90.0),
    hover_thrust=38800,
)
S = FlightState


def poses_of(plant: Plant, now: float) -> list[PoseSample]:
    return [
        PoseSample(tuple(plant.position[i]), float(plant.yaw_rad[i]), now) for i in range(plant.n)
    ]


def test_four_vehicles_take_off_hover_and_land_in_closed_loop() -> None:
    names = ["cf1", "cf2", "cf3", "cf4"]
    pilot = SwarmPilot(names, [PROFILE] * 4, FLIGHT)
    plant = Plant(4)
    plant.position[:] = [[0, 0, 0], [0.5, 0, 0], [0, 0.5, 0], [0.5, 0.5, 0]]
    plant.yaw_rad[:] = np.radians([0.0, 90.0, 180.0, -45.0])
    start = plant.position.copy()
    now = 0.0
    pilot.tick(now, poses_of(plant, now))
    assert set(pilot.broadcast(TakeoffRequested(), now)) == {0, 1, 2, 3}
    states_seen = []
    for k in range(1, 1001):
        now = k * 0.01
        tick = pilot.tick(now, poses_of(plant, now))
        plant.step(tick.roll, tick.pitch, tick.yawrate, tick.thrust)
        states_seen.append(tick.states)
    assert all(state is S.HOVER for state in states_seen[-1])
    hover = start + np.array([0, 0, FLIGHT.takeoff_height_m])
    assert np.allclose(plant.position, hover, atol=0.02)
    assert pilot.broadcast(LandRequested(), now).keys() == {0, 1, 2, 3}
    stops = 0
    for k in range(1001, 1501):
        now = k * 0.01
        tick = pilot.tick(now, poses_of(plant, now))
        plant.step(tick.roll, tick.pitch, tick.yawrate, tick.thrust)
        stops += sum(isinstance(a, SendStop) for acts in tick.actions for a in acts)
    assert all(state is S.GROUNDED for state in tick.states)
    assert stops == 4
    assert tick.thrust.tolist() == [0, 0, 0, 0]
    assert np.allclose(plant.position[:, :2], start[:, :2], atol=0.03)


def test_dt_is_the_time_between_the_samples_actually_used() -> None:
    pilot = SwarmPilot(["a", "b"], [PROFILE] * 2, FLIGHT)
    ground = PoseSample((0.0, 0.0, 0.02), 0.0, 0.0)
    pilot.tick(0.0, [ground, ground])
    pilot.broadcast(TakeoffRequested(), 0.0)
    tick = pilot.tick(0.01, [PoseSample((0, 0, 0.02), 0.0, 0.008)] * 2)
    assert tick.dt.tolist() == [NOMINAL_DT_S, NOMINAL_DT_S]
    tick = pilot.tick(0.02, [PoseSample((0, 0, 0.02), 0.0, 0.021), None])
    assert tick.dt.tolist() == pytest.approx([0.013, 0.0])
    held = tick.command(1)
    tick = pilot.tick(0.03, [PoseSample((0, 0, 0.02), 0.0, 0.031), None])
    assert tick.command(1) == held  # no new sample for b: its last command is repeated


def test_failsafe_vehicles_get_level_descent_thrust() -> None:
    pilot = SwarmPilot(["a", "b"], [PROFILE] * 2, FLIGHT)
    ground = PoseSample((0.0, 0.0, 0.02), 0.0, 0.0)
    pilot.tick(0.0, [ground, ground])
    pilot.broadcast(TakeoffRequested(), 0.0)
    pilot.tick(0.05, [PoseSample((0, 0, 0.02), 0.3, 0.05), PoseSample((0, 0, 0.02), 0.0, 0.05)])
    tick = pilot.tick(0.2, [None, PoseSample((0, 0, 0.02), 0.0, 0.2)])
    assert tick.states == (S.FAILSAFE, S.TAKEOFF)
    roll, pitch, yawrate, thrust = tick.command(0)
    assert (roll, pitch, yawrate) == (0.0, 0.0, 0.0)
    assert thrust == round(38800 * FAILSAFE_THRUST_FACTOR)
    assert tick.command(1)[3] > 0


def test_handle_and_broadcast() -> None:
    pilot = SwarmPilot(["a", "b"], [PROFILE] * 2, FLIGHT)
    pilot.tick(0.0, [PoseSample((0, 0, 0.02), 0.0, 0.0), None])
    with pytest.raises(IllegalTransition, match="fresh mocap pose"):
        pilot.handle(1, TakeoffRequested(), 0.0)
    assert list(pilot.broadcast(TakeoffRequested(), 0.0)) == [0]  # b has no pose: skipped
    assert pilot.broadcast(FollowOn((0, 0, 1)), 0.0) == {}
    assert pilot.machines[0].state is S.TAKEOFF


def test_input_lengths_are_checked() -> None:
    with pytest.raises(ValueError, match="2 names but 1"):
        SwarmPilot(["a", "b"], [PROFILE], FLIGHT)
    pilot = SwarmPilot(["a"], [PROFILE], FLIGHT)
    with pytest.raises(ValueError, match="expected 1 poses"):
        pilot.tick(0.0, [])
