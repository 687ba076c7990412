"""Sensors the firmware reads besides the IMU: the barometer, and the decks' sensors.

The barometer (a BMP388 on the Crazyflie 2.1) reports the pressure altitude of the true
height above the floor plus the lab's altitude, white noise of σ ``baro_noise_m`` and a slow
random-walk drift of ``baro_drift_mps`` per √s (weather and the sensor's warming), as real
ones do; ``baro.pressure`` is that altitude through the standard atmosphere (hPa) and
``baro.temp`` the sensor's temperature. Noise is drawn from a generator seeded per vehicle, so
a run repeats exactly. Pure: ``now`` is an argument.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from swarmctl.sim.swarm import SimSwarm

__all__ = ["Barometer", "pressure_hpa"]

#: Standard-atmosphere constants (ISA, as the firmware's pressure → altitude conversion).
SEA_LEVEL_HPA = 1013.25
_EXPONENT = 0.190295
#: Sensor temperature on a powered Crazyflie indoors (°C) [inference].
BARO_TEMPERATURE_C = 28.0


def pressure_hpa(asl_m: float) -> float:
    """Pressure (hPa) at altitude ``asl_m`` in the standard atmosphere."""
    return float(SEA_LEVEL_HPA * (1.0 - asl_m / 44330.0) ** (1.0 / _EXPONENT))


class Barometer:
    """One vehicle's barometer (module docstring); samples at most once per 10 ms."""

    def __init__(self, swarm: SimSwarm, index: int, seed: tuple[int, int]) -> None:
        self._swarm = swarm
        self._index = index
        self._rng = np.random.default_rng(seed)
        self._drift = 0.0
        self._time = -math.inf
        self._asl = 0.0

    def asl(self, now: float) -> float:
        """The altitude the barometer reports at ``now`` (m)."""
        if now - self._time < 0.01:
            return self._asl
        params = self._swarm.vehicle_params(self._index)
        if math.isfinite(self._time):
            elapsed = now - self._time
            self._drift += params.baro_drift_mps * math.sqrt(elapsed) * self._rng.standard_normal()
        self._time = now
        height = float(self._swarm.position[self._index, 2])
        noise = params.baro_noise_m * self._rng.standard_normal()
        self._asl = params.baro_ground_asl_m + height + self._drift + noise
        return self._asl

    def read(self, item: str, now: float) -> float:
        """``baro.asl`` (m), ``baro.pressure`` (hPa) or ``baro.temp`` (°C) at ``now``."""
        asl = self.asl(now)
        if item == "asl":
            return asl
        if item == "pressure":
            return pressure_hpa(asl)
        return BARO_TEMPERATURE_C
