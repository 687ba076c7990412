"""The simulated firmware's parameter TOC: groups, names, types and defaults of the real firmware.

Names, types and flags follow the Crazyflie firmware (crtp.md §8: ``pid_rate``/``pid_attitude``
in attitude_pid_controller.c, ``posCtlPid``/``velCtlPid`` in position_controller_pid.c,
``stabilizer``, ``flightmode``, ``supervisor``, ``locSrv``, ``crtpsrv``, ``kalman``, ``pm``,
``hlCommander`` and the read-only ``system``/``firmware``/``cpu`` entries). Controller gains are
persistent (extended type 1) as on a CF2.1, and take their defaults from the simulated vehicle's
:class:`~swarmctl.sim.params.VehicleParams`, so a config override shows up in the TOC too.

Two deliberate additions, documented in docs/sim.md: the group ``sim`` holds one parameter of
every wire type (the real firmware has no FP16, 64-bit or double params, but clients must cope
with them), and build options (:class:`FirmwareBuild`) change the TOC the way Kconfig does.
Pure data.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.protocol import ParamType, ParamTypeByte, ParamValue

if TYPE_CHECKING:
    from swarmctl.sim.params import VehicleParams

__all__ = ["EXTENDED_PERSISTENT", "FirmwareBuild", "ParamSpec", "param_specs"]

#: Extended-type bit 0: the param can be stored persistently (crtp.md §8, misc 0x07).
EXTENDED_PERSISTENT = 0x01

F, U8, U16 = ParamType.FLOAT, ParamType.U8, ParamType.U16


@dataclass(frozen=True, slots=True)
class FirmwareBuild:
    """Build-time choices that change what the simulated firmware offers (its Kconfig).

    ``version`` is the git tag the platform service reports; ``high_level_commander`` compiles
    in the HL commander (port 8 and the ``hlCommander``/``commander`` params);
    ``deprecated_sys_log`` keeps the ``sys.*`` log variables that builds before 2024-06 had;
    ``tx_queue_size`` is the STM32's CRTP TX FIFO (crtp.md §3: 200 entries).
    """

    version: str = "2025.12 +sim"
    device_type: str = "CF21"
    high_level_commander: bool = True
    deprecated_sys_log: bool = True
    tx_queue_size: int = 200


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


def _gains(
    group: str, names: tuple[str, ...], fields: dict[str, str], vehicle: VehicleParams
) -> list[ParamSpec]:
    specs = []
    for name in names:
        field = fields.get(name)
        default = float(getattr(vehicle, field)) if field else 0.0
        specs.append(ParamSpec(group, name, F, default, persistent=True, vehicle_field=field))
    return specs


def _attitude_groups(vehicle: VehicleParams) -> list[ParamSpec]:
    """pid_rate and pid_attitude (FW attitude_pid_controller.c, crtp.md §8 table)."""
    terms = ("kp", "ki", "kd", "kff")
    names = tuple(f"{axis}_{term}" for axis in ("roll", "pitch", "yaw") for term in terms)
    rate = {f"{a}_{t}": f"rate_rp_{t}" for a in ("roll", "pitch") for t in terms[:3]}
    rate |= {f"yaw_{t}": f"rate_yaw_{t}" for t in terms[:3]}
    attitude = {f"{a}_{t}": f"att_rp_{t}" for a in ("roll", "pitch") for t in terms[:3]}
    attitude |= {f"yaw_{t}": f"att_yaw_{t}" for t in terms[:3]}
    specs = _gains("pid_rate", names, rate, vehicle)
    specs += [
        ParamSpec("pid_rate", "rateFiltEn", U8, 0, persistent=True),
        ParamSpec("pid_rate", "omxFiltCut", F, 20.0, persistent=True),
        ParamSpec("pid_rate", "omyFiltCut", F, 20.0, persistent=True),
        ParamSpec("pid_rate", "omzFiltCut", F, 5.0, persistent=True),
    ]
    specs += _gains("pid_attitude", names, attitude, vehicle)
    specs += [
        ParamSpec("pid_attitude", "yawMaxDelta", F, 0.0, persistent=True),
        ParamSpec("pid_attitude", "attFiltEn", U8, 0, persistent=True),
        ParamSpec("pid_attitude", "attFiltCut", F, 15.0, persistent=True),
    ]
    return specs


def _u16(name: str, default: int, field: str) -> ParamSpec:
    return ParamSpec("posCtlPid", name, U16, default, persistent=True, vehicle_field=field)


def _position_groups(vehicle: VehicleParams) -> list[ParamSpec]:
    """posCtlPid and velCtlPid (FW position_controller_pid.c, crtp.md §8)."""
    axes = ("x", "y", "z")
    pos_names = tuple(f"{a}{t}" for a in axes for t in ("Kp", "Ki", "Kd", "Kff"))
    pos_fields = {"xKp": "pos_xy_kp", "yKp": "pos_xy_kp", "xKi": "pos_xy_ki", "yKi": "pos_xy_ki"}
    pos_fields |= {"zKp": "pos_z_kp", "zKi": "pos_z_ki"}
    specs = _gains("posCtlPid", pos_names, pos_fields, vehicle)
    base, floor = round(vehicle.thrust_base), round(vehicle.thrust_min_cmd)
    specs += [
        _u16("thrustBase", base, "thrust_base"),
        _u16("thrustMin", floor, "thrust_min_cmd"),
    ]
    for name, field in (
        ("rLimit", "vel_rp_limit_deg"),
        ("pLimit", "vel_rp_limit_deg"),
        ("xVelMax", "pos_vel_max_mps"),
        ("yVelMax", "pos_vel_max_mps"),
        ("zVelMax", "pos_vel_z_max_mps"),
    ):
        default = float(getattr(vehicle, field))
        specs.append(ParamSpec("posCtlPid", name, F, default, persistent=True, vehicle_field=field))
    vel_names = tuple(f"v{a}{t}" for a in axes for t in ("Kp", "Ki", "Kd", "KFF"))
    vel_fields = {f"v{a}{t}": f"vel_xy_{t.lower()}" for a in "xy" for t in ("Kp", "Ki", "Kd")}
    vel_fields |= {"vzKp": "vel_z_kp", "vzKi": "vel_z_ki"}
    return specs + _gains("velCtlPid", vel_names, vel_fields, vehicle)


def _system_groups(vehicle: VehicleParams, build: FirmwareBuild) -> list[ParamSpec]:
    specs = [
        ParamSpec("stabilizer", "estimator", U8, 0, core=True),
        ParamSpec("stabilizer", "controller", U8, 0, core=True),
        ParamSpec("stabilizer", "stop", U8, 0, core=True),
    ]
    if build.high_level_commander:
        specs.append(ParamSpec("commander", "enHighLevel", U8, 1))
    specs += [
        ParamSpec("flightmode", name, U8, default)
        for name, default in (
            ("althold", 0),
            ("poshold", 0),
            ("posSet", 0),
            ("yawMode", 2),
            ("yawRst", 0),
            ("stabModeRoll", 1),
            ("stabModePitch", 1),
            ("stabModeYaw", 0),
        )
    ]
    specs += [
        ParamSpec("supervisor", "tmblChckEn", U8, 1, persistent=True),
        ParamSpec("supervisor", "prefltTimeout", U16, 30000, persistent=True),
        ParamSpec("supervisor", "landedTimeout", U16, 3000, persistent=True),
        ParamSpec("supervisor", "infdmp", U8, 0),
        ParamSpec("locSrv", "extPosStdDev", F, 0.01),
        ParamSpec("locSrv", "extQuatStdDev", F, 4.5e-3),
        ParamSpec("crtpsrv", "echoDelay", U16, 0),
        ParamSpec("kalman", "resetEstimation", U8, 0),
        ParamSpec("kalman", "initialX", F, 0.0),
        ParamSpec("kalman", "initialY", F, 0.0),
        ParamSpec("kalman", "initialZ", F, 0.0),
        ParamSpec("kalman", "initialYaw", F, 0.0),
        ParamSpec(
            "pm",
            "lowVoltage",
            F,
            vehicle.battery_low_v,
            persistent=True,
            vehicle_field="battery_low_v",
        ),
        ParamSpec(
            "pm",
            "criticalLowVoltage",
            F,
            vehicle.battery_critical_v,
            persistent=True,
            vehicle_field="battery_critical_v",
        ),
    ]
    if build.high_level_commander:
        specs += [
            ParamSpec("hlCommander", "vtoff", F, 0.5),
            ParamSpec("hlCommander", "vland", F, 0.5),
            ParamSpec("hlCommander", "groupmask", U8, 0),
        ]
    return specs


def _identity_groups(cpu_id: int) -> list[ParamSpec]:
    """Read-only build and chip identity (FW system.c, version.c, platform: ``cpu.*``)."""
    return [
        ParamSpec("system", "selftestPassed", U8, 1, read_only=True, core=True),
        ParamSpec("firmware", "revision0", ParamType.U32, 0x5A1D_F00D, read_only=True),
        ParamSpec("firmware", "revision1", U16, 0, read_only=True),
        ParamSpec("firmware", "modified", U8, 0, read_only=True),
        ParamSpec("cpu", "flash", U16, 1024, read_only=True),
        ParamSpec("cpu", "id0", ParamType.U32, 0x0042_0043, read_only=True),
        ParamSpec("cpu", "id1", ParamType.U32, 0x4D53_1234, read_only=True),
        ParamSpec("cpu", "id2", ParamType.U32, cpu_id & 0xFFFF_FFFF, read_only=True),
    ]


def _every_type_group() -> list[ParamSpec]:
    """``sim.*``: one param per wire type, so clients can exercise every decoder."""
    return [
        ParamSpec("sim", "i8", ParamType.I8, -8),
        ParamSpec("sim", "u8", U8, 8),
        ParamSpec("sim", "i16", ParamType.I16, -1600),
        ParamSpec("sim", "u16", U16, 1600),
        ParamSpec("sim", "i32", ParamType.I32, -320000),
        ParamSpec("sim", "u32", ParamType.U32, 320000),
        ParamSpec("sim", "i64", ParamType.I64, -(2**40)),
        ParamSpec("sim", "u64", ParamType.U64, 2**40),
        ParamSpec("sim", "half", ParamType.FP16, 0.5),
        ParamSpec("sim", "float", F, 1.25),
        ParamSpec("sim", "double", ParamType.DOUBLE, 2.5),
    ]


def param_specs(vehicle: VehicleParams, build: FirmwareBuild, cpu_id: int) -> tuple[ParamSpec, ...]:
    """The whole TOC in id order for one vehicle model and build (crtp.md §8).

    ``cpu_id`` makes ``cpu.id2`` differ between vehicles, as the chip ids of real ones do; it
    is part of no name, so the TOC CRC stays the same across vehicles.
    """
    specs = _attitude_groups(vehicle) + _position_groups(vehicle)
    specs += _system_groups(vehicle, build) + _identity_groups(cpu_id) + _every_type_group()
    return tuple(specs)
