"""The simulated Crazyflie's firmware: CRTP services over the real bytes, one module each.

Names are imported lazily, so importing one service module does not load the others (or numba).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.lazy import lazy_exports

if TYPE_CHECKING:
    from swarmctl.sim.firmware.commander import (
        PRIORITY_CRTP,
        PRIORITY_DISABLE,
        PRIORITY_HIGH_LEVEL,
        Commander,
        heading_deg,
    )
    from swarmctl.sim.firmware.crazyflie import RADIO_ACTIVITY_TIMEOUT_S, SimCrazyflie
    from swarmctl.sim.firmware.effects import ParamEffects, apply_param_effects
    from swarmctl.sim.firmware.hl import HL_RATE_HZ, HighLevelCommander, PlannerState
    from swarmctl.sim.firmware.localization import Localization
    from swarmctl.sim.firmware.log import LogService, LogVariable, convert_log_value, log_variables
    from swarmctl.sim.firmware.nrf import (
        NRF_QUEUE_CAPACITY,
        NrfAction,
        NrfRadio,
        NrfReception,
        SideChannel,
    )
    from swarmctl.sim.firmware.param_table import (
        EXTENDED_PERSISTENT,
        FirmwareBuild,
        ParamSpec,
        param_specs,
    )
    from swarmctl.sim.firmware.params import ParamOutcome, ParamService, ParamStore
    from swarmctl.sim.firmware.platform import PlatformServices, boot_banner, console_packets
    from swarmctl.sim.firmware.stats import (
        FirmwareCounters,
        FirmwareStatistics,
        IgnoreReason,
        Outcome,
        reply_packet,
    )
    from swarmctl.sim.firmware.supervisor import Supervisor
    from swarmctl.sim.firmware.timeline import FirmwareTimeline, TimedService

__all__ = [
    "EXTENDED_PERSISTENT",
    "HL_RATE_HZ",
    "NRF_QUEUE_CAPACITY",
    "PRIORITY_CRTP",
    "PRIORITY_DISABLE",
    "PRIORITY_HIGH_LEVEL",
    "RADIO_ACTIVITY_TIMEOUT_S",
    "Commander",
    "FirmwareBuild",
    "FirmwareCounters",
    "FirmwareStatistics",
    "FirmwareTimeline",
    "HighLevelCommander",
    "IgnoreReason",
    "Localization",
    "LogService",
    "LogVariable",
    "NrfAction",
    "NrfRadio",
    "NrfReception",
    "Outcome",
    "ParamEffects",
    "ParamOutcome",
    "ParamService",
    "ParamSpec",
    "ParamStore",
    "PlannerState",
    "PlatformServices",
    "SideChannel",
    "SimCrazyflie",
    "Supervisor",
    "TimedService",
    "apply_param_effects",
    "boot_banner",
    "console_packets",
    "convert_log_value",
    "heading_deg",
    "log_variables",
    "param_specs",
    "reply_packet",
]

#: Exported name → the submodule that defines it.
_HOMES = {
    "Commander": "swarmctl.sim.firmware.commander",
    "EXTENDED_PERSISTENT": "swarmctl.sim.firmware.param_table",
    "FirmwareBuild": "swarmctl.sim.firmware.param_table",
    "FirmwareCounters": "swarmctl.sim.firmware.stats",
    "FirmwareStatistics": "swarmctl.sim.firmware.stats",
    "FirmwareTimeline": "swarmctl.sim.firmware.timeline",
    "HL_RATE_HZ": "swarmctl.sim.firmware.hl",
    "HighLevelCommander": "swarmctl.sim.firmware.hl",
    "IgnoreReason": "swarmctl.sim.firmware.stats",
    "Localization": "swarmctl.sim.firmware.localization",
    "LogService": "swarmctl.sim.firmware.log",
    "LogVariable": "swarmctl.sim.firmware.log",
    "NRF_QUEUE_CAPACITY": "swarmctl.sim.firmware.nrf",
    "NrfAction": "swarmctl.sim.firmware.nrf",
    "NrfRadio": "swarmctl.sim.firmware.nrf",
    "NrfReception": "swarmctl.sim.firmware.nrf",
    "Outcome": "swarmctl.sim.firmware.stats",
    "PRIORITY_CRTP": "swarmctl.sim.firmware.commander",
    "PRIORITY_DISABLE": "swarmctl.sim.firmware.commander",
    "PRIORITY_HIGH_LEVEL": "swarmctl.sim.firmware.commander",
    "ParamEffects": "swarmctl.sim.firmware.effects",
    "ParamOutcome": "swarmctl.sim.firmware.params",
    "ParamService": "swarmctl.sim.firmware.params",
    "ParamSpec": "swarmctl.sim.firmware.param_table",
    "ParamStore": "swarmctl.sim.firmware.params",
    "PlannerState": "swarmctl.sim.firmware.hl",
    "PlatformServices": "swarmctl.sim.firmware.platform",
    "RADIO_ACTIVITY_TIMEOUT_S": "swarmctl.sim.firmware.crazyflie",
    "SideChannel": "swarmctl.sim.firmware.nrf",
    "SimCrazyflie": "swarmctl.sim.firmware.crazyflie",
    "Supervisor": "swarmctl.sim.firmware.supervisor",
    "TimedService": "swarmctl.sim.firmware.timeline",
    "apply_param_effects": "swarmctl.sim.firmware.effects",
    "boot_banner": "swarmctl.sim.firmware.platform",
    "console_packets": "swarmctl.sim.firmware.platform",
    "convert_log_value": "swarmctl.sim.firmware.log",
    "heading_deg": "swarmctl.sim.firmware.commander",
    "log_variables": "swarmctl.sim.firmware.log",
    "param_specs": "swarmctl.sim.firmware.param_table",
    "reply_packet": "swarmctl.sim.firmware.stats",
}


__getattr__ = lazy_exports(__name__, _HOMES)
