"""Simulated hardware that speaks the real protocols: Crazyradio dongles, Crazyflies, VRPN.

The vehicle model (physics, onboard control, supervisor) is exported here lazily: importing
``swarmctl.sim.usb`` or any other submodule does not pull in numba until a name below is used.
See docs/sim.md for the model and its API.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.lazy import lazy_exports

if TYPE_CHECKING:
    from swarmctl.sim.firmware.crazyflie import SimCrazyflie
    from swarmctl.sim.firmware.param_table import FirmwareBuild
    from swarmctl.sim.firmware.stats import FirmwareStatistics, IgnoreReason
    from swarmctl.sim.firmware.timeline import FirmwareTimeline
    from swarmctl.sim.fleet import SimFleet
    from swarmctl.sim.onboard import cflib_rpyt_to_wire, wire_rpyt_to_internal
    from swarmctl.sim.params import VehicleParams
    from swarmctl.sim.swarm import SimSwarm
    from swarmctl.sim.telemetry import LOG_VARIABLES

__all__ = [
    "LOG_VARIABLES",
    "FirmwareBuild",
    "FirmwareStatistics",
    "FirmwareTimeline",
    "IgnoreReason",
    "SimCrazyflie",
    "SimFleet",
    "SimSwarm",
    "VehicleParams",
    "cflib_rpyt_to_wire",
    "wire_rpyt_to_internal",
]

#: Exported name → the submodule that defines it.
_HOMES = {
    "LOG_VARIABLES": "swarmctl.sim.telemetry",
    "FirmwareBuild": "swarmctl.sim.firmware.param_table",
    "FirmwareStatistics": "swarmctl.sim.firmware.stats",
    "FirmwareTimeline": "swarmctl.sim.firmware.timeline",
    "IgnoreReason": "swarmctl.sim.firmware.stats",
    "SimCrazyflie": "swarmctl.sim.firmware.crazyflie",
    "SimFleet": "swarmctl.sim.fleet",
    "SimSwarm": "swarmctl.sim.swarm",
    "VehicleParams": "swarmctl.sim.params",
    "cflib_rpyt_to_wire": "swarmctl.sim.onboard",
    "wire_rpyt_to_internal": "swarmctl.sim.onboard",
}


__getattr__ = lazy_exports(__name__, _HOMES)
