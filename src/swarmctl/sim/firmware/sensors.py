"""Sensors the firmware reads besides the IMU: the barometer.

The barometer (a BMP388 on the Crazyflie 2.1) is sampled in the physics kernel
(``sim.estimator.estimate_altitude``: the floor's pressure altitude + the true height + a
random-walk drift + white noise, seeded with the rest of the noise). Here its altitude becomes
the ``baro`` log group: ``baro.asl`` (m), ``baro.pressure`` through the standard atmosphere
(hPa) and ``baro.temp``, the sensor's temperature. Pure.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from swarmctl.sim.swarm import SimSwarm

__all__ = ["BARO_TEMPERATURE_C", "Barometer", "pressure_hpa"]

#: Standard-atmosphere constants (ISA, as the firmware's pressure → altitude conversion).
SEA_LEVEL_HPA = 1013.25
_EXPONENT = 0.190295
#: Sensor temperature on a powered Crazyflie indoors (°C) [inference].
BARO_TEMPERATURE_C = 28.0


def pressure_hpa(asl_m: float) -> float:
    """Pressure (hPa) at altitude ``asl_m`` in the standard atmosphere."""
    return float(SEA_LEVEL_HPA * (1.0 - asl_m / 44330.0) ** (1.0 / _EXPONENT))


class Barometer:
    """One vehicle's barometer as the ``baro`` log group reads it."""

    def __init__(self, swarm: SimSwarm, index: int) -> None:
        self._swarm = swarm
        self._index = index

    def read(self, item: str) -> float:
        """``baro.asl`` (m), ``baro.pressure`` (hPa) or ``baro.temp`` (°C) now."""
        asl = float(self._swarm.baro_asl[self._index])
        if item == "asl":
            return asl
        if item == "pressure":
            return pressure_hpa(asl)
        return BARO_TEMPERATURE_C
