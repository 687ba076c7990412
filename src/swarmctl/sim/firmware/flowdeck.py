"""The Flow deck v2: a VL53L1x range sensor looking down and a PMW3901 optical-flow sensor.

Every 10 ms (the deck driver's rate) the deck measures, from the true motion of the body:

- the range to the floor along the body's z axis, h / cos(tilt), with the firmware's own noise
  model of the VL53L1x (zranger2.c: σ = 2.5 mm · (1 + e^(k·(r − 2.5 m))), k so that σ is
  0.2 m at 4 m); beyond 4 m there is no measurement (``range.zrange`` reads the limit);
- the flow, the body-frame velocity over the height in pixels per frame (35 pixels over a
  0.717 rad field of view, the Kalman filter's flow model in kalman_core's flow update) with
  the body rates' part. The sensor counts ten per such pixel (the filter scales
  ``motion.deltaX/Y`` by its FLOW_RESOLUTION of 0.1), and its noise grows as the surface gets
  poorer: ``flow_surface_quality`` (0..1) scales the ``motion.squal`` the sensor reports, and
  below 8 cm, above 3 m or on a surface of quality 0 the sensor gives no flow.

The estimate the Kalman filter makes from these is what this deck feeds the vehicle: x and y
dead-reckoned from the measured velocity (so they drift and start at ``kalman.initialX/Y``,
not at the true position) and z from the range, as position samples for the onboard tracker;
the covariance model gets the matching velocity and height updates. Pure: ``now`` comes from
the caller.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.sim.firmware.kalman import KalmanCovariance
    from swarmctl.sim.swarm import SimSwarm

__all__ = ["FLOW_PERIOD_S", "FlowDeck", "range_sigma"]

FLOW_PERIOD_S = 0.01
RANGE_LIMIT_M = 4.0
FLOW_MIN_M, FLOW_MAX_M = 0.08, 3.0
PIXELS, FIELD_OF_VIEW = 35.0, 0.71674
#: Sensor counts per model pixel: the filter multiplies ``motion.deltaX/Y`` by 0.1.
COUNTS_PER_PIXEL = 10.0
#: σ of one flow sample on a perfect surface, in sensor counts [inference: a quarter of the 2 counts
#: (0.2 model pixels) the firmware's Kalman filter assumes, about the rounding to whole counts].
FLOW_SIGMA_COUNTS = 0.5
_K = math.log(0.2 / 0.0025) / (4.0 - 2.5)


def range_sigma(distance_m: float) -> float:
    """The VL53L1x noise at ``distance_m`` (zranger2.c's model)."""
    return 0.0025 * (1.0 + math.exp(_K * (distance_m - 2.5)))


class FlowDeck:
    """One vehicle's Flow deck v2 (module docstring)."""

    def __init__(
        self,
        swarm: SimSwarm,
        index: int,
        kalman: KalmanCovariance,
        param: Callable[[str], float],
        seed: int,
        now: float,
    ) -> None:
        self._swarm = swarm
        self._index = index
        self._kalman = kalman
        self._param = param
        self._rng = np.random.default_rng(seed)
        self.zrange_mm = 0.0
        self.delta = (0.0, 0.0)
        self.squal = 0.0
        self._next = now
        self._xy = (0.0, 0.0)
        self.reset(now)

    def reset(self, now: float) -> None:
        """Boot or kalman.resetEstimation: dead reckoning restarts at kalman.initialX/Y."""
        self._xy = (self._param("kalman.initialX"), self._param("kalman.initialY"))
        self._next = max(self._next, now)

    def next_deadline(self) -> float:
        """When the deck next measures."""
        return self._next

    def measure(self, now: float) -> None:
        """One 100 Hz measurement at ``now`` (the swarm stands at ``now``)."""
        self._next = now + FLOW_PERIOD_S
        i, swarm = self._index, self._swarm
        qx, qy, qz, qw = (float(v) for v in swarm.quaternion[i])
        rotation = np.array(
            [
                [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
            ]
        )
        height = max(float(swarm.position[i, 2]), 0.0)
        cos_tilt = float(rotation[2, 2])
        distance = height / cos_tilt if cos_tilt > 0.1 else math.inf
        params = swarm.vehicle_params(i)
        quality = params.flow_surface_quality
        ranged = distance < RANGE_LIMIT_M
        if ranged:
            distance += range_sigma(distance) * self._rng.standard_normal()
        self.zrange_mm = float(min(round(max(distance, 0.0) * 1000.0), 65535))
        body = rotation.T @ swarm.velocity[i]
        rates = swarm.body_rates[i]
        flowing = FLOW_MIN_M < height < FLOW_MAX_M and quality > 0.0 and cos_tilt > 0.5
        self.squal = float(round(255.0 * quality * min(1.0, FLOW_MAX_M / max(height, 1e-3) / 3.0)))
        if not flowing:
            self.delta, self.squal = (0.0, 0.0), 0.0 if quality == 0.0 else self.squal
        else:
            scale = FLOW_PERIOD_S * PIXELS / FIELD_OF_VIEW
            sigma = FLOW_SIGMA_COUNTS / COUNTS_PER_PIXEL / quality
            dx = (
                scale * (body[0] * cos_tilt / height - rates[1])
                + sigma * self._rng.standard_normal()
            )
            dy = (
                scale * (body[1] * cos_tilt / height + rates[0])
                + sigma * self._rng.standard_normal()
            )
            counts = (float(round(dx * COUNTS_PER_PIXEL)), float(round(dy * COUNTS_PER_PIXEL)))
            self.delta = counts
            # The filter's view of the velocity: the counts with the rotation taken out, in the
            # heading frame (yaw from the estimate), integrated into x and y.
            vx = (counts[0] / COUNTS_PER_PIXEL / scale + rates[1]) * height / cos_tilt
            vy = (counts[1] / COUNTS_PER_PIXEL / scale - rates[0]) * height / cos_tilt
            yaw = math.radians(float(swarm.euler_deg()[i][2]))
            c, s = math.cos(yaw), math.sin(yaw)
            x, y = self._xy
            self._xy = (
                x + (c * vx - s * vy) * FLOW_PERIOD_S,
                y + (s * vx + c * vy) * FLOW_PERIOD_S,
            )
            self._kalman.velocity_update(sigma * height / (scale * cos_tilt), now)
        if ranged:
            z = max(distance, 0.0) * cos_tilt
            self._kalman.height_update(range_sigma(distance), now)
            swarm.external_position(i, self._xy[0], self._xy[1], z, now)
