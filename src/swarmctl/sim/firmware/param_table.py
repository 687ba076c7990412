"""The simulated firmware's parameter TOC: the firmware's names, types, flags and defaults.

The rows themselves are data (``toc_params.PARAM_ROWS``, the firmware's own TOC). This module
turns them into :class:`ParamSpec` entries for one vehicle and build:

- controller gains and limits (the PID cascade's and ``ctrlMel``), ``pm`` thresholds and
  ``powerDist.idleThrust`` take their defaults from the vehicle's
  :class:`~swarmctl.sim.params.VehicleParams` (``VEHICLE_FIELDS``), so a config override
  shows up in the TOC, and a write retunes the model (``effects``);
- build options (:class:`FirmwareBuild`) change the TOC the way Kconfig does: no HL commander,
  the fitted decks (``deck.bcFlow2`` reads 1 with the Flow deck v2), and the ``sim`` group of
  one parameter per wire type, which no firmware has and which is only there when asked for;
- ``cpu.id2`` differs between vehicles, as chip ids do.

Pure data.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

from swarmctl.protocol import ParamType, ParamTypeByte, ParamValue
from swarmctl.sim.firmware.toc_params import PARAM_ROWS

if TYPE_CHECKING:
    from swarmctl.sim.params import VehicleParams

__all__ = [
    "DECKS",
    "EXTENDED_PERSISTENT",
    "VEHICLE_FIELDS",
    "FirmwareBuild",
    "ParamSpec",
    "param_specs",
]

#: Extended-type bit 0: the param can be stored persistently (crtp.md §8, misc 0x07).
EXTENDED_PERSISTENT = 0x01

#: Deck names a simulated vehicle can be fitted with, as the ``deck`` group spells them.
DECKS = ("bcFlow2", "bcLedRing")

_TYPES = MappingProxyType(
    {
        "u8": ParamType.U8,
        "i8": ParamType.I8,
        "u16": ParamType.U16,
        "i16": ParamType.I16,
        "u32": ParamType.U32,
        "i32": ParamType.I32,
        "f": ParamType.FLOAT,
    }
)


def _vehicle_fields() -> dict[str, str]:
    fields: dict[str, str] = {}
    for group, prefix in (("pid_rate", "rate"), ("pid_attitude", "att")):
        for term in ("kp", "ki", "kd"):
            fields[f"{group}.roll_{term}"] = f"{prefix}_rp_{term}"
            fields[f"{group}.pitch_{term}"] = f"{prefix}_rp_{term}"
            fields[f"{group}.yaw_{term}"] = f"{prefix}_yaw_{term}"
    for axis in "xy":
        fields[f"posCtlPid.{axis}Kp"], fields[f"posCtlPid.{axis}Ki"] = "pos_xy_kp", "pos_xy_ki"
        fields[f"posCtlPid.{axis}VelMax"] = "pos_vel_max_mps"
        for term in ("Kp", "Ki", "Kd"):
            fields[f"velCtlPid.v{axis}{term}"] = f"vel_xy_{term.lower()}"
    fields |= {
        "posCtlPid.zKp": "pos_z_kp",
        "posCtlPid.zKi": "pos_z_ki",
        "posCtlPid.zVelMax": "pos_vel_z_max_mps",
        "posCtlPid.rLimit": "vel_rp_limit_deg",
        "posCtlPid.pLimit": "vel_rp_limit_deg",
        "posCtlPid.thrustBase": "thrust_base",
        "posCtlPid.thrustMin": "thrust_min_cmd",
        "velCtlPid.vzKp": "vel_z_kp",
        "velCtlPid.vzKi": "vel_z_ki",
        "pm.lowVoltage": "battery_low_v",
        "pm.criticalLowVoltage": "battery_critical_v",
        "powerDist.idleThrust": "idle_thrust",
        "posEstAlt.estAlphaAsl": "alt_alpha_asl",
        "posEstAlt.velFactor": "alt_vel_factor",
        "posEstAlt.vAccDeadband": "alt_vacc_deadband_g",
        "posEstAlt.velZAlpha": "alt_velz_alpha",
        "ctrlMel.mass": "mel_mass_kg",
        "ctrlMel.massThrust": "mel_mass_thrust",
    }
    for gain in ("kp_xy", "kd_xy", "ki_xy", "i_range_xy", "kp_z", "kd_z", "ki_z", "i_range_z"):
        fields[f"ctrlMel.{gain}"] = f"mel_{gain}"
    for gain in ("kR_xy", "kw_xy", "ki_m_xy", "i_range_m_xy", "kR_z", "kw_z", "ki_m_z"):
        fields[f"ctrlMel.{gain}"] = f"mel_{gain.lower()}"
    fields |= {"ctrlMel.i_range_m_z": "mel_i_range_m_z", "ctrlMel.kd_omega_rp": "mel_kd_omega_rp"}
    return fields


#: Parameter → the :class:`VehicleParams` field that gives its default and that a write sets.
VEHICLE_FIELDS = MappingProxyType(_vehicle_fields())


@dataclass(frozen=True, slots=True)
class FirmwareBuild:
    """Build-time choices that change what the simulated firmware offers (its Kconfig).

    ``version`` is the git tag the platform service reports; ``high_level_commander`` compiles
    in the HL commander (port 8 and the ``hlCommander``/``commander`` params);
    ``deprecated_sys_log`` keeps the ``sys.*`` log variables that builds before 2024-06 had;
    ``tx_queue_size`` is the STM32's CRTP TX FIFO (crtp.md §3: 200 entries); ``decks`` are the
    fitted decks (names of ``DECKS``); ``every_type_group`` adds the ``sim`` group of one
    parameter per wire type, for clients that must cope with types no firmware uses.
    """

    version: str = "2025.12 +sim"
    device_type: str = "CF21"
    high_level_commander: bool = True
    deprecated_sys_log: bool = True
    tx_queue_size: int = 200
    decks: tuple[str, ...] = ()
    every_type_group: bool = False


@dataclass(frozen=True, slots=True)
class ParamSpec:
    """One TOC entry: name, type, flags, default, and the sim parameter a write retunes."""

    group: str
    name: str
    param_type: ParamType
    default: ParamValue = 0
    read_only: bool = False
    core: bool = False
    persistent: bool = False
    vehicle_field: str | None = None
    """A :class:`VehicleParams` field: its value is the default and a write changes it."""

    @property
    def complete_name(self) -> str:
        """``group.name``."""
        return f"{self.group}.{self.name}"

    @property
    def type_byte(self) -> int:
        """The TOC type byte: type code plus extended (= persistent), core, read-only bits."""
        flags = ParamTypeByte(self.param_type, self.persistent, self.core, self.read_only)
        return flags.to_byte()


def _parse(line: str) -> ParamSpec:
    name, kind, access, *rest = line.split()
    flags, default = set(rest[:-1]), rest[-1]
    group, _, item = name.partition(".")
    param_type = _TYPES[kind]
    value: ParamValue = float(default) if param_type is ParamType.FLOAT else int(default)
    return ParamSpec(
        group,
        item,
        param_type,
        value,
        read_only=access == "RO",
        core="C" in flags,
        persistent="P" in flags,
        vehicle_field=VEHICLE_FIELDS.get(name),
    )


#: Every row of the firmware's TOC, parsed once.
FIRMWARE_PARAMS = tuple(_parse(line) for line in PARAM_ROWS.splitlines() if line.strip())

_HL_GROUPS = frozenset({"commander", "hlCommander"})


def _every_type_group() -> list[ParamSpec]:
    """``sim.*``: one param per wire type, so clients can exercise every decoder."""
    return [
        ParamSpec("sim", "i8", ParamType.I8, -8),
        ParamSpec("sim", "u8", ParamType.U8, 8),
        ParamSpec("sim", "i16", ParamType.I16, -1600),
        ParamSpec("sim", "u16", ParamType.U16, 1600),
        ParamSpec("sim", "i32", ParamType.I32, -320000),
        ParamSpec("sim", "u32", ParamType.U32, 320000),
        ParamSpec("sim", "i64", ParamType.I64, -(2**40)),
        ParamSpec("sim", "u64", ParamType.U64, 2**40),
        ParamSpec("sim", "half", ParamType.FP16, 0.5),
        ParamSpec("sim", "float", ParamType.FLOAT, 1.25),
        ParamSpec("sim", "double", ParamType.DOUBLE, 2.5),
    ]


def _for_vehicle(
    spec: ParamSpec, vehicle: VehicleParams, build: FirmwareBuild, cpu_id: int
) -> ParamSpec:
    name = spec.complete_name
    if spec.vehicle_field is not None:
        value = float(getattr(vehicle, spec.vehicle_field))
        default: ParamValue = value if spec.param_type is ParamType.FLOAT else round(value)
        return _replace_default(spec, default)
    if name == "cpu.id2":
        return _replace_default(spec, cpu_id & 0xFFFF_FFFF)
    if spec.group == "deck":
        return _replace_default(spec, int(spec.name in build.decks))
    if name == "stabilizer.estimator":  # reads back the active one: Kalman with a flow deck
        return _replace_default(spec, 2 if "bcFlow2" in build.decks else 1)
    return spec


def _replace_default(spec: ParamSpec, default: ParamValue) -> ParamSpec:
    return ParamSpec(
        spec.group,
        spec.name,
        spec.param_type,
        default,
        spec.read_only,
        spec.core,
        spec.persistent,
        spec.vehicle_field,
    )


def param_specs(vehicle: VehicleParams, build: FirmwareBuild, cpu_id: int) -> tuple[ParamSpec, ...]:
    """The whole TOC in id order for one vehicle model and build (crtp.md §8).

    ``cpu_id`` makes ``cpu.id2`` differ between vehicles, as the chip ids of real ones do; it
    is part of no name, so the TOC CRC stays the same across vehicles.
    """
    specs = [
        _for_vehicle(spec, vehicle, build, cpu_id)
        for spec in FIRMWARE_PARAMS
        if build.high_level_commander or spec.group not in _HL_GROUPS
    ]
    if build.every_type_group:
        specs += _every_type_group()
    return tuple(specs)
