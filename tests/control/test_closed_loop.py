"""The controller against the point-mass + attitude-lag plant: rise times and Z stability.

Reproduces sim.md §4: the seed's X/Y gains (kp 20, kd 22, ki 10) rise in about 1 s with ≈28 %
overshoot; Z with kp 10000, kd 6000, ki 3000 on a 29 g vehicle (HEAD thrust map, hover 38800)
is stable; the seed's Z gains (kp 10000, kd 2000, ki 15000) break the Routh bound ki < 5050 and
grow into a ground-bouncing oscillation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from swarmctl.config.schema import GainProfile, PidGains
from swarmctl.control import CascadeController

from .plant import Plant

SEED_XY = PidGains(kp=20.0, ki=10.0, kd=22.0, i_limit=1.0)
DEFAULT_Z = PidGains(kp=10000.0, ki=3000.0, kd=6000.0, i_limit=1.0)
SEED_Z = PidGains(kp=10000.0, ki=15000.0, kd=2000.0, i_limit=100.0)
YAW = PidGains(kp=3.0, ki=0.0, kd=0.0)
TICK = 0.01


def profile(z: PidGains = DEFAULT_Z, xy: PidGains = SEED_XY) -> GainProfile:
    return GainProfile(name="test", xy=xy, z=z, yaw=YAW, hover_thrust=38800)


def fly(
    profiles: list[GainProfile],
    start: np.ndarray,
    setpoint: np.ndarray,
    seconds: float,
    yaw_deg: np.ndarray | None = None,
    setpoint_yaw_deg: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Fly N vehicles from hover at ``start``; return positions (T, N, 3) and yaws (T, N)."""
    n = len(profiles)
    plant = Plant(n)
    plant.hover_at(start)
    if yaw_deg is not None:
        plant.yaw_rad[:] = np.radians(yaw_deg)
    target_yaw = np.degrees(plant.yaw_rad) if setpoint_yaw_deg is None else setpoint_yaw_deg
    controller = CascadeController(profiles)
    positions, yaws = [], []
    for _ in range(round(seconds / TICK)):
        out = controller.step(
            plant.position, plant.yaw_rad, setpoint, target_yaw, np.ones(n, bool), TICK
        )
        plant.step(out.roll, out.pitch, out.yawrate, out.thrust)
        positions.append(plant.position.copy())
        yaws.append(plant.yaw_rad.copy())
    return np.array(positions), np.array(yaws)


def rise_time_s(trace: np.ndarray, start: float, end: float) -> float:
    fraction = (trace - start) / (end - start)
    return (np.argmax(fraction >= 0.9) - np.argmax(fraction >= 0.1)) * TICK


def test_x_step_with_seed_gains_rises_in_one_to_two_seconds() -> None:
    trace, _ = fly([profile()], np.array([[0, 0, 1.0]]), np.array([[0.2, 0, 1.0]]), 12.0)
    x = trace[:, 0, 0]
    assert 0.9 <= rise_time_s(x, 0.0, 0.2) <= 2.0  # sim.md §4: 1.0 s; the thesis: 1–2 s
    overshoot = x.max() - 0.2
    assert 0.03 < overshoot < 0.08  # sim.md §4: 5.7 cm on a 0.2 m step
    assert x[-1] == pytest.approx(0.2, abs=0.01)
    assert np.abs(trace[:, 0, 1]).max() < 1e-9  # no cross-coupling into y


def test_steps_are_right_when_the_vehicles_are_yawed() -> None:
    """Four vehicles headed 0°, 90°, 180°, −90° fly the same world step the same way."""
    headings = np.array([0.0, 90.0, 180.0, -90.0])
    start = np.array([[0.0, 0.0, 1.0]] * 4)
    setpoint = start + np.array([0.15, -0.1, 0.0])
    trace, _ = fly([profile()] * 4, start, setpoint, 10.0, yaw_deg=headings)
    final = trace[-1]
    assert np.allclose(final, setpoint, atol=0.01)
    # the same world path to 0.1 mm (the plant's roll-then-pitch tilt is not exactly symmetric)
    assert np.allclose(trace[:, 1:, :], trace[:, :1, :], atol=1e-4)


def test_position_holds_while_the_vehicle_turns() -> None:
    start = np.array([[0.5, -0.5, 1.0]])
    trace, yaws = fly(
        [profile()],
        start,
        start.copy(),
        6.0,
        yaw_deg=np.array([0.0]),
        setpoint_yaw_deg=np.array([120.0]),
    )
    assert math.degrees(yaws[-1, 0]) == pytest.approx(120.0, abs=1.0)
    assert np.abs(np.diff(yaws[:, 0])).max() < 0.1  # it turned, CCW, without a flip
    assert np.all(np.diff(yaws[:100, 0]) >= 0)
    assert np.linalg.norm(trace[:, 0, :2] - start[0, :2], axis=1).max() < 1e-6
    assert np.abs(trace[:, 0, 2] - 1.0).max() < 0.01


def test_z_with_default_gains_is_stable() -> None:
    trace, _ = fly([profile()], np.array([[0, 0, 1.0]]), np.array([[0, 0, 1.2]]), 15.0)
    z = trace[:, 0, 2]
    assert 0.5 <= rise_time_s(z, 1.0, 1.2) <= 1.5  # sim.md §4: 0.88 s
    assert z.max() - 1.2 < 0.1
    late = z[-500:]
    assert np.abs(late - 1.2).max() < 0.005


def test_z_with_the_seed_integral_gain_grows() -> None:
    """ki 15000 > kp·kd·S/m ≈ 5050 (sim.md §4): a 5 cm step turns into a metre-sized bounce."""
    trace, _ = fly([profile(z=SEED_Z)], np.array([[0, 0, 1.0]]), np.array([[0, 0, 1.05]]), 15.0)
    error = np.abs(trace[:, 0, 2] - 1.05)
    early = error[:200].max()
    late = error[500:].max()
    assert late > 5 * early
    assert late > 0.5


def test_one_vector_flies_vehicles_with_different_gains_independently() -> None:
    """The seed's shared-struct bug: one vehicle's gains or state must not leak into another."""
    start = np.array([[0, 0, 1.0], [1, 1, 1.0]])
    setpoint = start + np.array([[0.2, 0, 0], [0, 0, 0.2]])
    both, _ = fly([profile(), profile(z=SEED_Z)], start, setpoint, 6.0)
    first, _ = fly([profile()], start[:1], setpoint[:1], 6.0)
    second, _ = fly([profile(z=SEED_Z)], start[1:], setpoint[1:], 6.0)
    assert np.allclose(both[:, 0], first[:, 0], atol=1e-9)
    assert np.allclose(both[:, 1], second[:, 0], atol=1e-9)
