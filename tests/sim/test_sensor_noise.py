"""Sensor noise is on by default, seeded, and ``quiet`` gives the exact-zero world."""

from __future__ import annotations

import numpy as np
import pytest

from swarmctl.sim.firmware.crazyflie import SimCrazyflie
from swarmctl.sim.firmware.param_table import FirmwareBuild
from swarmctl.sim.params import VehicleParams
from swarmctl.sim.swarm import SimSwarm
from tests.sim._firmware_host import PIPE

NAMES = (
    "gyro.x",
    "gyro.y",
    "gyro.z",
    "acc.x",
    "acc.y",
    "acc.z",
    "stateEstimate.roll",
    "stateEstimate.pitch",
    "baro.asl",
)


def _grounded_log(params: VehicleParams, seed: int = 3) -> dict[str, list[float]]:
    swarm = SimSwarm(params, np.zeros((1, 3)), seed=seed)
    vehicle = SimCrazyflie(swarm, 0, PIPE, build=FirmwareBuild())
    samples: dict[str, list[float]] = {name: [] for name in NAMES}
    for step in range(1, 41):
        now = step * 0.025
        vehicle.timeline.advance(now)
        for name in NAMES:
            samples[name].append(vehicle._read(name))
    return samples


def test_a_grounded_vehicle_logs_small_non_zero_values() -> None:
    samples = _grounded_log(VehicleParams())
    for name in ("gyro.x", "gyro.y", "gyro.z"):
        values = np.array(samples[name])
        assert np.all(values != 0.0)
        assert 0.02 < float(np.std(values)) < 0.5, name  # deg/s, after the 80 Hz filter
    for name in ("acc.x", "acc.y"):
        assert 0.0 < float(np.std(samples[name])) < 0.01, name  # g
    assert float(np.mean(samples["acc.z"])) == pytest.approx(1.0, abs=0.01)
    for name in ("stateEstimate.roll", "stateEstimate.pitch"):
        assert 0.0 < float(np.std(samples[name])) < 0.2, name  # degrees
    baro = np.array(samples["baro.asl"])
    assert 0.01 < float(np.std(baro)) < 0.2
    assert abs(float(np.mean(baro))) < 0.3


def test_noise_is_seeded_and_quiet_is_exact() -> None:
    first, again = _grounded_log(VehicleParams()), _grounded_log(VehicleParams())
    assert first == again
    assert _grounded_log(VehicleParams(), seed=4) != first
    quiet = _grounded_log(VehicleParams().quiet())
    for name in NAMES:
        expected = 1.0 if name == "acc.z" else 0.0
        assert all(value == pytest.approx(expected, abs=1e-12) for value in quiet[name]), name
