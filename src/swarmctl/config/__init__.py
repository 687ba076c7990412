"""Station configuration: YAML in, frozen and validated ``StationConfig`` out.

``load(path)`` is the one way the program reads a configuration (design.md lesson 12); the
schema dataclasses are re-exported here so callers need a single import. The loader (and with
it ``yaml``) is imported on first use of ``load``/``loads``, so the pure packages that only
need the schema types never pull in a YAML parser.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.config.profiles import BUILTIN_PROFILES, DEFAULT, DEFAULT_PROFILE_NAME, SEED
from swarmctl.config.schema import (
    FAULT_KINDS,
    Box,
    BroadcastPayload,
    ControlMode,
    ControlModeConfig,
    FaultConfig,
    FlightConfig,
    GainProfile,
    GestureConfig,
    LoggingConfig,
    MocapConfig,
    PidGains,
    RadioConfig,
    SimBodyConfig,
    SimConfig,
    StationConfig,
    VehicleConfig,
)

if TYPE_CHECKING:
    from swarmctl.config.loader import TOP_LEVEL_KEYS, load, loads

_LAZY = ("TOP_LEVEL_KEYS", "load", "loads")


def __getattr__(name: str) -> object:
    """Import the loader the first time one of its names is used."""
    if name in _LAZY:
        from swarmctl.config import loader

        return getattr(loader, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "BUILTIN_PROFILES",
    "DEFAULT",
    "DEFAULT_PROFILE_NAME",
    "FAULT_KINDS",
    "SEED",
    "TOP_LEVEL_KEYS",
    "Box",
    "BroadcastPayload",
    "ControlMode",
    "ControlModeConfig",
    "FaultConfig",
    "FlightConfig",
    "GainProfile",
    "GestureConfig",
    "LoggingConfig",
    "MocapConfig",
    "PidGains",
    "RadioConfig",
    "SimBodyConfig",
    "SimConfig",
    "StationConfig",
    "VehicleConfig",
    "load",
    "loads",
]
