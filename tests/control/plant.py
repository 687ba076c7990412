"""A small point-mass + attitude-lag plant of N Crazyflies, for closed-loop controller tests.

Not the simulator: just enough physics to check the loop's signs, rise time and stability —
thrust along the tilted body z axis, roll and pitch following their commands with a
first-order lag (the firmware's attitude loop, τ ≈ 0.1 s, sim.md §2.4/§5), a first-order motor
lag (τ 50 ms, sim.md §1.4), the HEAD thrust map (0.12 N per motor at 65535, sim.md §1.3), a
command latency of a few ground ticks, and a floor. Sign convention of the commands: +pitch
accelerates +x (body), +roll accelerates −y, +yawrate turns clockwise (sim.md §2.1).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

G = 9.81
THRUST_MAX_PER_MOTOR_N = 0.12


@dataclass
class Plant:
    """N vehicles; ``step(roll, pitch, yawrate, thrust)`` advances one ground tick."""

    n: int
    mass_kg: float = 0.029
    attitude_tau_s: float = 0.1
    motor_tau_s: float = 0.05
    latency_ticks: int = 2
    tick_s: float = 0.01
    substeps: int = 10
    drag_n_per_mps: float = 0.01
    position: np.ndarray = field(init=False)
    velocity: np.ndarray = field(init=False)
    yaw_rad: np.ndarray = field(init=False)
    roll_deg: np.ndarray = field(init=False)
    pitch_deg: np.ndarray = field(init=False)
    force_n: np.ndarray = field(init=False)
    _queue: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = field(init=False)

    def __post_init__(self) -> None:
        self.position = np.zeros((self.n, 3))
        self.velocity = np.zeros((self.n, 3))
        self.yaw_rad = np.zeros(self.n)
        self.roll_deg = np.zeros(self.n)
        self.pitch_deg = np.zeros(self.n)
        self.force_n = np.zeros(self.n)
        zero = np.zeros(self.n)
        self._queue = [(zero, zero, zero, zero)] * self.latency_ticks

    def hover_at(self, position: np.ndarray) -> None:
        """Put every vehicle in the air at rest, motors already at hover force."""
        self.position = np.array(position, dtype=float).reshape(self.n, 3)
        self.force_n[:] = self.mass_kg * G
        counts = np.full(self.n, self.mass_kg * G * 65535 / (4 * THRUST_MAX_PER_MOTOR_N))
        zero = np.zeros(self.n)
        self._queue = [(zero, zero, zero, counts)] * self.latency_ticks

    def step(self, roll: np.ndarray, pitch: np.ndarray, yawrate: np.ndarray, thrust: np.ndarray):
        self._queue.append(
            (
                np.asarray(roll, float),
                np.asarray(pitch, float),
                np.asarray(yawrate, float),
                np.asarray(thrust, float),
            )
        )
        roll_cmd, pitch_cmd, yawrate_cmd, thrust_cmd = self._queue.pop(0)
        target_force = 4 * THRUST_MAX_PER_MOTOR_N * np.clip(thrust_cmd, 0, 60000) / 65535
        h = self.tick_s / self.substeps
        for _ in range(self.substeps):
            self.roll_deg += (roll_cmd - self.roll_deg) * h / self.attitude_tau_s
            self.pitch_deg += (pitch_cmd - self.pitch_deg) * h / self.attitude_tau_s
            self.force_n += (target_force - self.force_n) * h / self.motor_tau_s
            self.yaw_rad += -np.radians(yawrate_cmd) * h
            phi, theta = np.radians(self.roll_deg), np.radians(self.pitch_deg)
            forward = np.sin(theta) * np.cos(phi)
            left = -np.sin(phi)
            up = np.cos(theta) * np.cos(phi)
            c, s = np.cos(self.yaw_rad), np.sin(self.yaw_rad)
            direction = np.stack([c * forward - s * left, s * forward + c * left, up], axis=1)
            acc = self.force_n[:, None] * direction / self.mass_kg
            acc[:, 2] -= G
            acc -= self.drag_n_per_mps * self.velocity / self.mass_kg
            self.velocity += acc * h
            self.position += self.velocity * h
            on_floor = self.position[:, 2] <= 0.0
            self.position[on_floor, 2] = 0.0
            self.velocity[on_floor, 2] = np.maximum(self.velocity[on_floor, 2], 0.0)
            self.velocity[on_floor, :2] *= 0.9  # floor friction
