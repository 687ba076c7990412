"""Readers for the sections that refer to each other: gain profiles, vehicles and rigid bodies.

A vehicle names a radio (which must be declared), a profile (built-in or under
``control.profiles``) and a mocap body (which no other vehicle or simulated body may use). Each
check reports at the key the user has to change.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

from swarmctl.config._node import Table, Where, as_mapping, as_number, describe, suggest
from swarmctl.config.profiles import (
    BUILTIN_PROFILES,
    DEFAULT_PROFILE_NAME,
    LOOP_NAMES,
    PID_FIELDS,
    derive_profile,
)
from swarmctl.config.schema import (
    BroadcastPayload,
    ControlMode,
    ControlModeConfig,
    FlightConfig,
    GainProfile,
    MocapConfig,
    SimConfig,
    VehicleConfig,
)
from swarmctl.model import DataRate, RadioUri, Vec3, parse_radio_uri

if TYPE_CHECKING:
    from collections.abc import Collection, Mapping, Sequence

    from swarmctl.config._sections import ReadRadio
    from swarmctl.errors import ConfigError

__all__ = ["Profiles", "check_bodies", "read_control_mode", "read_profiles", "read_vehicles"]

_CONTROL_KEYS = ("profile", "profiles", "mode", "broadcast", "firmware_params")
_PARAM_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\.[A-Za-z_][A-Za-z0-9_]*")
_PROFILE_KEYS = ("base", *LOOP_NAMES, "hover_thrust")
_GAINS_KEYS = ("profile", *LOOP_NAMES, "hover_thrust")
_VEHICLE_KEYS = ("name", "uri", "body", "start", "yaw_deg", "gains")
#: Vehicle names end up in log file names and CSV columns.
_VEHICLE_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")
_SENSOR_BODY = re.compile(r"^(?P<tracker>[^\s:]+):(?P<sensor>\d+)$")
#: The RPYT commander zeroes thrust below 1000 and caps it at 60000 (sim.md §0 item 8).
_HOVER_THRUST_RANGE = (1_000, 60_000)
#: Shortest ARD that fits a 32-byte ack, by data rate (crtp.md §1.4, both tables agree).
_MIN_ARD_US = {DataRate.RATE_250K: 1500, DataRate.RATE_1M: 500, DataRate.RATE_2M: 500}
#: The Crazyradio 2.0 tops out at channel 100 and has no 250 kbit/s (crtp.md §1.5, §1.9).
_CR2_MAX_CHANNEL = 100


@dataclass(frozen=True, slots=True)
class Profiles:
    """Every profile a vehicle may name, and the one it gets when it names none."""

    by_name: Mapping[str, GainProfile]
    default_name: str


def read_control_mode(top: Table) -> ControlModeConfig:
    """``control.mode`` (offboard or onboard) and ``control.broadcast`` (positions or poses)."""
    control = top.table("control", _CONTROL_KEYS)
    mode = control.choice("mode", [m.value for m in ControlMode], ControlMode.OFFBOARD.value)
    payloads = [p.value for p in BroadcastPayload]
    broadcast = control.choice("broadcast", payloads, BroadcastPayload.POSITIONS.value)
    where = control.at("firmware_params")
    params: dict[str, float] = {}
    for name, value in as_mapping(control.optional("firmware_params") or {}, where).items():
        if not _PARAM_NAME.fullmatch(name):
            raise where.key(name).error(
                f"{name!r} is not a parameter name; write group.name, e.g. stabilizer.controller"
            )
        if isinstance(value, bool):
            raise where.key(name).error(f"expected a number, got {describe(value)}")
        params[name] = as_number(value, where.key(name))
    return ControlModeConfig(
        mode=ControlMode(mode),
        broadcast=BroadcastPayload(broadcast),
        firmware_params=MappingProxyType(params),
    )


def _unknown_profile(name: str, known: Collection[str], where: Where) -> ConfigError:
    hint = suggest(name, known) or f"; known profiles: {', '.join(known)}"
    return where.error(f"unknown profile {name!r}{hint}")


def _read_overrides(table: Table) -> tuple[dict[str, dict[str, float]], int | None]:
    """The per-loop PID changes and the hover thrust a profile or a vehicle's ``gains`` sets."""
    loops: dict[str, dict[str, float]] = {}
    for loop in LOOP_NAMES:
        if loop in table:
            loop_table = table.table(loop, PID_FIELDS)
            loops[loop] = {key: loop_table.non_negative(key) for key in loop_table}
    hover: int | None = None
    if "hover_thrust" in table:
        hover = table.integer("hover_thrust", None, *_HOVER_THRUST_RANGE)
    return loops, hover


def _check_d_filter(profile: GainProfile, mocap: MocapConfig, where: Where) -> None:
    """A derivative low-pass is only meaningful below the Nyquist frequency of the mocap rate."""
    nyquist = mocap.rate_hz / 2
    for loop in LOOP_NAMES:
        cutoff = getattr(profile, loop).d_filter_hz
        if cutoff >= nyquist:
            raise where.error(
                f"{loop}.d_filter_hz {cutoff:g} Hz must be below {nyquist:g} Hz, half of "
                f"mocap.rate_hz {mocap.rate_hz:g} (Nyquist)"
            )


def read_profiles(top: Table, mocap: MocapConfig) -> Profiles:
    """The ``control`` section: custom profiles derived from a base, and the default choice."""
    control = top.table("control", _CONTROL_KEYS)
    where = control.at("profiles")
    specs = {
        name: Table(spec, where.key(name), _PROFILE_KEYS)
        for name, spec in as_mapping(control.optional("profiles") or {}, where).items()
    }
    for name in specs:
        if name in BUILTIN_PROFILES:
            raise where.key(name).error(
                f"{name!r} is a built-in profile; give yours another name and base: {name}"
            )
    known = [*BUILTIN_PROFILES, *specs]
    resolved: dict[str, GainProfile] = dict(BUILTIN_PROFILES)

    def resolve(name: str, chain: Sequence[str]) -> GainProfile:
        if name in resolved:
            return resolved[name]
        spec = specs[name]
        base_name = spec.string("base")
        if base_name in chain or base_name == name:
            loop = " -> ".join([*chain, name, base_name])
            raise spec.at("base").error(f"profiles derive from each other in a loop: {loop}")
        if base_name not in known:
            raise _unknown_profile(base_name, known, spec.at("base"))
        base = resolve(base_name, [*chain, name])
        loops, hover = _read_overrides(spec)
        resolved[name] = derive_profile(base, name, loops, hover)
        _check_d_filter(resolved[name], mocap, spec.where)
        return resolved[name]

    for name in specs:
        resolve(name, [])
    default_name = control.string("profile", DEFAULT_PROFILE_NAME)
    if default_name not in resolved:
        raise _unknown_profile(default_name, known, control.at("profile"))
    return Profiles(by_name=MappingProxyType(resolved), default_name=default_name)


def _find_radio(uri: RadioUri, radios: Sequence[ReadRadio], where: Where) -> ReadRadio:
    """The declared radio a URI names: by written index, or by serial."""
    for radio in radios:
        if isinstance(uri.dongle, str):
            if radio.config.serial == uri.dongle:
                return radio
        elif radio.explicit_index and radio.config.index == uri.dongle:
            return radio
    if isinstance(uri.dongle, int):
        declared = [str(r.config.index) for r in radios if r.explicit_index]
        listing = f"declared indices: {', '.join(declared)}" if declared else "none has an index"
    else:
        serials = [r.config.serial for r in radios if r.config.serial is not None]
        listing = f"declared serials: {', '.join(serials)}" if serials else "none has a serial"
    raise where.error(f"radio {uri.dongle} is not declared under radios ({listing})")


def _check_model_limits(uri: RadioUri, model: str, where: Where) -> None:
    if model != "CR2":
        return
    if uri.channel > _CR2_MAX_CHANNEL:
        raise where.error(
            f"channel {uri.channel} is above {_CR2_MAX_CHANNEL}, the highest a Crazyradio 2.0 "
            "can use (sim dongle model CR2, crtp.md §1.5)"
        )
    if uri.datarate == DataRate.RATE_250K:
        raise where.error("a Crazyradio 2.0 has no 250K data rate (sim dongle model CR2)")


def _fmt(point: Vec3) -> str:
    return "[" + ", ".join(f"{c:g}" for c in point) + "]"


def _check_start(start: Vec3, flight: FlightConfig, where: Where) -> None:
    fence = flight.geofence
    if not fence.contains(start):
        raise where.error(
            f"{_fmt(start)} is outside flight.geofence (min {_fmt(fence.min)}, "
            f"max {_fmt(fence.max)})"
        )
    top = start[2] + flight.takeoff_height_m
    if top > fence.max[2]:
        raise where.error(
            f"the takeoff point at z {top:g} m (start z + flight.takeoff_height_m) is above "
            f"the geofence top {fence.max[2]:g} m"
        )


def _read_gains(table: Table, vehicle: str, profiles: Profiles, mocap: MocapConfig) -> GainProfile:
    gains = table.table("gains", _GAINS_KEYS)
    name = gains.string("profile", profiles.default_name)
    if name not in profiles.by_name:
        raise _unknown_profile(name, list(profiles.by_name), gains.at("profile"))
    loops, hover = _read_overrides(gains)
    if not loops and hover is None:
        profile = profiles.by_name[name]
    else:
        profile = derive_profile(profiles.by_name[name], f"{name}+{vehicle}", loops, hover)
    _check_d_filter(profile, mocap, gains.where)
    return profile


def read_vehicles(
    top: Table,
    radios: Sequence[ReadRadio],
    profiles: Profiles,
    mocap: MocapConfig,
    flight: FlightConfig,
    sim: SimConfig,
) -> tuple[VehicleConfig, ...]:
    """The ``vehicles`` list, checked against the radios, the profiles and the geofence."""
    vehicles: list[VehicleConfig] = []
    names: dict[str, str] = {}
    links: dict[tuple[int, DataRate, int], str] = {}
    for where, entry in top.items("vehicles", required=True):
        table = Table(entry, where, _VEHICLE_KEYS)
        name = table.string("name")
        if not _VEHICLE_NAME.match(name):
            raise table.at("name").error(
                f"{name!r} may use only letters, digits, '_', '.' and '-' (it names log files)"
            )
        if name in names:
            raise table.at("name").error(f"duplicate vehicle name {name!r} (also {names[name]})")
        names[name] = where.path
        uri_text = table.string("uri")
        try:
            uri = parse_radio_uri(uri_text)
        except ValueError as exc:
            raise table.at("uri").error(str(exc)) from exc
        radio = _find_radio(uri, radios, table.at("uri"))
        _check_model_limits(uri, sim.model_of(radio.config.index), table.at("uri"))
        link = (uri.channel, uri.datarate, uri.address)
        if link in links:
            raise table.at("uri").error(
                f"channel {uri.channel}, {uri.datarate.label}, address {uri.address:010X} is "
                f"already used by {links[link]}; two Crazyflies on one channel, rate and "
                "address both answer every packet"
            )
        links[link] = f"{where.path} ({name})"
        start = table.vec3("start")
        _check_start(start, flight, table.at("start"))
        vehicles.append(
            VehicleConfig(
                name=name,
                uri=uri,
                body=table.string("body", name),
                start=start,
                start_yaw_deg=table.number("yaw_deg", 0.0),
                gains=_read_gains(table, name, profiles, mocap),
            )
        )
    _check_ard(radios, vehicles)
    return tuple(vehicles)


def _check_ard(radios: Sequence[ReadRadio], vehicles: Sequence[VehicleConfig]) -> None:
    """A fixed ARD shorter than a full ack at a vehicle's data rate loses every long ack."""
    for radio in radios:
        ard = radio.config.ard_us
        if ard is None:
            continue
        for vehicle in vehicles:
            if vehicle.uri.dongle not in (radio.config.index, radio.config.serial):
                continue
            needed = _MIN_ARD_US[vehicle.uri.datarate]
            if ard < needed:
                raise radio.where.key("ard_us").error(
                    f"{ard} µs is too short for a 32-byte ack at {vehicle.uri.datarate.label} "
                    f"({vehicle.name}); use at least {needed} or leave ard_us out (crtp.md §1.4)"
                )


def _check_sensor_bodies(bodies: Sequence[tuple[str, Where]], mocap: MocapConfig) -> MocapConfig:
    """In sensors mode every body is ``<tracker>:<sensor>`` of the one tracker mocap reads."""
    tracker = mocap.tracker
    first = "mocap.server"
    for body, where in bodies:
        match = _SENSOR_BODY.match(body)
        if match is None:
            raise where.error(
                f"{body!r} is not <tracker>:<sensor>; body_mode: sensors names bodies like "
                "Tracker0:2"
            )
        if tracker is None:
            tracker, first = match["tracker"], where.path
        elif match["tracker"] != tracker:
            raise where.error(
                f"{body!r} is on tracker {match['tracker']}, but {first} reads tracker "
                f"{tracker}; body_mode: sensors reads one tracker"
            )
    return dataclasses.replace(mocap, tracker=tracker)


def check_bodies(
    root: Where,
    vehicles: Sequence[VehicleConfig],
    sim: SimConfig,
    flight: FlightConfig,
    mocap: MocapConfig,
) -> MocapConfig:
    """Every rigid body has one owner; the gesture leader is a simulated non-vehicle body.

    Returns ``mocap`` with ``tracker`` filled in from the body names in sensors mode.
    """
    owners: dict[str, str] = {}
    bodies: list[tuple[str, Where]] = []
    for i, vehicle in enumerate(vehicles):
        where = root.key("vehicles").item(i).key("body")
        if vehicle.body in owners:
            raise where.error(
                f"body {vehicle.body!r} is already the body of vehicle {owners[vehicle.body]}"
            )
        owners[vehicle.body] = vehicle.name
        bodies.append((vehicle.body, where))
    sim_names: dict[str, str] = {}
    for j, body in enumerate(sim.bodies):
        where = root.key("sim").key("bodies").item(j).key("name")
        if body.name in owners:
            raise where.error(
                f"{body.name!r} is the body of vehicle {owners[body.name]}; a sim body is a "
                "separate rigid body (e.g. a hand)"
            )
        if body.name in sim_names:
            raise where.error(f"{body.name!r} is listed twice (also {sim_names[body.name]})")
        sim_names[body.name] = where.path
        bodies.append((body.name, where))
    if flight.gesture is not None:
        where = root.key("flight").key("gesture").key("body")
        leader = flight.gesture.body
        if leader in owners:
            raise where.error(
                f"{leader!r} is the body of vehicle {owners[leader]}; the gesture leader must "
                "be a separate rigid body, such as a hand"
            )
        if leader not in sim_names:
            raise where.error(
                f"{leader!r} is not listed in sim.bodies; add {{name: {leader}, position: "
                "[x, y, z]} there so --sim can stream it (real flights ignore sim.bodies)"
            )
    if mocap.body_mode == "sensors":
        return _check_sensor_bodies(bodies, mocap)
    return mocap
