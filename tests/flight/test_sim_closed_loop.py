"""The ground loop against the simulator (physics + firmware chain), not a test plant.

Two vehicles headed 30° and −60° (so the heading rotation is exercised) take off, one flies a
goto, both land. The commands go through the same wire conversions a real flight's bytes do:
cflib's −pitch, then the firmware's RPYT rules (sim.md §2.1).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarmctl.config.schema import FlightConfig, GainProfile, PidGains
from swarmctl.flight import (
    FlightState,
    GoToRequested,
    LandRequested,
    PoseSample,
    SwarmPilot,
    TakeoffRequested,
)
from swarmctl.sim.onboard import cflib_rpyt_to_wire, wire_rpyt_to_internal
from swarmctl.sim.params import VehicleParams
from swarmctl.sim.swarm import SimSwarm

PROFILE = GainProfile(
    name="default",
    xy=PidGains(kp=20.0, ki=10.0, kd=22.0, i_limit=1.0, out_limit=20.0, d_filter_hz=10.0),
    z=PidGains(kp=10000.0, ki=3000.0, kd=6000.0, i_limit=1.0, d_filter_hz=10.0),
    yaw=PidGains(kp=3.0, ki=0.0, kd=0.0, out_limit=90.0),
    hover_thrust=38800,
)
S = FlightState


def heading_rad(q: np.ndarray) -> float:
    x, y, z, w = (float(v) for v in q)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def test_takeoff_goto_land_against_the_simulator() -> None:
    starts = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    sim = SimSwarm(VehicleParams(), starts, [30.0, -60.0], compiled=False)
    pilot = SwarmPilot(["a", "b"], [PROFILE] * 2, FlightConfig())
    goal = (0.3, 0.4, 0.6)
    for i in range(2):
        sim.set_attitude_setpoint(i, 0.0, 0.0, 0.0, 0.0, 0.0)  # clears the thrust lock
    checkpoints = {}
    for k in range(1150):
        now = k * 0.01
        sim.advance(now)
        if k == 10:
            assert set(pilot.broadcast(TakeoffRequested(), now)) == {0, 1}
        if k == 350:
            pilot.handle(0, GoToRequested(goal), now)
        if k == 800:
            assert set(pilot.broadcast(LandRequested(), now)) == {0, 1}
        position, quaternion = sim.position, sim.quaternion
        poses = [PoseSample(tuple(position[i]), heading_rad(quaternion[i]), now) for i in range(2)]
        tick = pilot.tick(now, poses)
        for i in range(2):
            wire = cflib_rpyt_to_wire(*tick.command(i))
            sim.set_attitude_setpoint(i, *wire_rpyt_to_internal(*wire), now)
        if k in (340, 790, 1149):
            checkpoints[k] = (tick.states, position.copy())
    states, position = checkpoints[340]
    assert states == (S.HOVER, S.HOVER)
    # x, y held tightly; z still settling from the take-off overshoot (≈11 cm on a 0.5 m,
    # 2 s ramp with these Z gains — our test plant shows the same, sim.md §4)
    assert position[:, :2] == pytest.approx(starts[:, :2], abs=0.02)
    assert position[:, 2] == pytest.approx([0.5, 0.5], abs=0.12)
    states, position = checkpoints[790]
    assert states == (S.HOVER, S.HOVER)
    assert position[0] == pytest.approx(goal, abs=0.03)
    assert position[1] == pytest.approx(starts[1] + [0.0, 0.0, 0.5], abs=0.03)
    states, position = checkpoints[1149]
    assert states == (S.GROUNDED, S.GROUNDED)
    assert position[:, 2] == pytest.approx([0.0, 0.0], abs=0.01)
