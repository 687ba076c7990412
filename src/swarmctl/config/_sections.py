"""Readers for the self-contained sections of a configuration: radios, mocap, flight, logging.

Each reader takes the top-level ``Table`` and returns frozen schema objects; checks that need
several sections at once (vehicles against radios, bodies against each other) live in
``_vehicles`` and ``_faults``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Literal

from swarmctl.config._node import Table, Where, as_list, as_str, describe
from swarmctl.config.schema import (
    Box,
    FlightConfig,
    GestureConfig,
    LoggingConfig,
    MocapConfig,
    RadioConfig,
)

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = [
    "AXES_FOR_UP",
    "DEFAULT_VRPN_PORT",
    "RADIO_KINDS",
    "ReadRadio",
    "read_flight",
    "read_logging",
    "read_mocap",
    "read_radios",
]

#: Radio backends a configuration may name (design.md lesson 6; ``--sim`` swaps the USB below).
RADIO_KINDS: tuple[str, ...] = ("crazyradio",)
#: VRPN's default port, used when the server address gives none (vrpn.md §1).
DEFAULT_VRPN_PORT = 3883

_RADIO_DEFAULTS = RadioConfig(index=0)
_RADIO_KEYS = ("index", "serial", "kind", "power", "arc", "ard_us")
_MOCAP_KEYS = ("server", "kind", "up_axis", "axes", "rate_hz", "stale_after_s", "body_mode")
_FLIGHT_KEYS = (
    "takeoff_height_m",
    "takeoff_duration_s",
    "landing_speed_mps",
    "cutoff_height_m",
    "goto_max_speed_mps",
    "mocap_hold_after_s",
    "mocap_land_after_s",
    "low_battery_v",
    "max_tracking_error_m",
    "geofence",
    "link_lost_after",
    "gesture",
    "quit_timeout_s",
    "reboot_after_onboard",
)
_GESTURE_KEYS = ("body", "takeoff_above_m", "land_below_m", "tilt_threshold_deg")

#: Axis mapping world ← mocap for each up axis; y-up is Motive's default (x, −z, y).
_AXES_FOR_UP: dict[str, tuple[str, str, str]] = {
    "z": ("x", "y", "z"),
    "y": ("x", "-z", "y"),
    "x": ("y", "z", "x"),
}
#: The same table, read-only, for the simulated server's ``mocap_up_axis`` fault.
AXES_FOR_UP: Mapping[str, tuple[str, str, str]] = MappingProxyType(_AXES_FOR_UP)
_UP_AXIS: dict[str, Literal["x", "y", "z"]] = {"x": "x", "y": "y", "z": "z"}
_BODY_MODES: dict[str, Literal["trackers", "sensors"]] = {
    "trackers": "trackers",
    "sensors": "sensors",
}
_HOST_LABEL = re.compile(r"^[A-Za-z0-9]([A-Za-z0-9-]{0,61}[A-Za-z0-9])?$")
#: A serial that cflib would read as a serial in a URI: letters/digits, and either ≥10 long or
#: not all digits (crtp.md §1.8).
_SERIAL = re.compile(r"^[A-Za-z0-9]+$")


@dataclass(frozen=True, slots=True)
class ReadRadio:
    """A radio as read, with where it came from and whether its index was written or assigned."""

    config: RadioConfig
    where: Where
    explicit_index: bool


def _read_serial(table: Table) -> str | None:
    if "serial" not in table:
        return None
    serial = table.string("serial")
    if not _SERIAL.match(serial) or (serial.isdigit() and len(serial) < 10):
        raise table.at("serial").error(
            f"{serial!r} is not a dongle serial (letters and digits, and not a short number, "
            "which a radio URI would read as an index)"
        )
    return serial


def _read_ard(table: Table) -> int | None:
    if table.optional("ard_us") is None:
        return None
    ard = table.integer("ard_us", None, 250, 4000)
    if ard % 250:
        raise table.at("ard_us").error(f"{ard} is not a multiple of 250 µs (crtp.md §1.4)")
    return ard


def read_radios(top: Table) -> tuple[ReadRadio, ...]:
    """The ``radios`` list; a radio given only by serial gets the lowest unused index."""
    read: list[tuple[Where, Table, int | None, str | None]] = []
    indices: dict[int, Where] = {}
    serials: dict[str, Where] = {}
    for where, entry in top.items("radios", required=True):
        table = Table(entry, where, _RADIO_KEYS)
        index = table.integer("index", None, 0, 255) if "index" in table else None
        serial = _read_serial(table)
        if index is None and serial is None:
            raise where.error("give the dongle an index (0, 1, …) or a serial")
        if index is not None:
            if index in indices:
                raise table.at("index").error(
                    f"radio index {index} is already used by {indices[index].path}"
                )
            indices[index] = where
        if serial is not None:
            if serial in serials:
                raise table.at("serial").error(
                    f"serial {serial} is already used by {serials[serial].path}"
                )
            serials[serial] = where
        read.append((where, table, index, serial))
    radios = []
    for where, table, index, serial in read:
        explicit = index is not None
        if index is None:
            index = min(set(range(len(read) + 1)) - set(indices))
            indices[index] = where
        config = RadioConfig(
            index=index,
            serial=serial,
            kind=table.choice("kind", RADIO_KINDS, _RADIO_DEFAULTS.kind),
            power=table.integer("power", _RADIO_DEFAULTS.power, 0, 3),
            arc=table.integer("arc", _RADIO_DEFAULTS.arc, 0, 15),
            ard_us=_read_ard(table),
        )
        radios.append(ReadRadio(config=config, where=where, explicit_index=explicit))
    return tuple(radios)


def _check_host(host: str, where: Where) -> None:
    labels = host.split(".")
    if all(label.isdigit() for label in labels):
        if len(labels) != 4 or any(int(label) > 255 for label in labels):
            raise where.error(f"host {host!r} is not a valid IPv4 address")
        return
    if not all(_HOST_LABEL.match(label) for label in labels):
        raise where.error(
            f"host {host!r} is not an IPv4 address or a host name (VRPN is IPv4 only, vrpn.md §1)"
        )


def _parse_server(text: str, where: Where) -> tuple[str, int, bool, str | None]:
    """Split a VRPN server address into host, port, TCP-only flag and tracker (vrpn.md §1)."""
    tracker: str | None = None
    location = text.strip()
    if "@" in location:
        tracker, location = location.rsplit("@", 1)
        if not tracker or any(ch.isspace() for ch in tracker):
            raise where.error(f"tracker name {tracker!r} before '@' is empty or has spaces")
    tcp_only = False
    for prefix, tcp in (("tcp://", True), ("tcp:", True), ("x-vrpn://", False), ("x-vrpn:", False)):
        if location.lower().startswith(prefix):
            location, tcp_only = location[len(prefix) :], tcp
            break
    else:
        if "://" in location:
            scheme = location.split("://", 1)[0]
            raise where.error(
                f"scheme {scheme}:// is not supported; write tcp://host:port (TCP only) "
                "or host:port (UDP lob, then TCP)"
            )
    if "/" in location:
        raise where.error(f"{text!r} has a path; write host or host:port")
    if location.startswith("[") or location.count(":") > 1:
        raise where.error(f"{text!r} looks like an IPv6 address; VRPN is IPv4 only (vrpn.md §1)")
    host, colon, port_text = location.partition(":")
    if not host:
        raise where.error(f"{text!r} has no host")
    _check_host(host, where)
    port = DEFAULT_VRPN_PORT
    if colon:
        if not port_text.isdigit():
            raise where.error(f"port {port_text!r} is not a number")
        port = int(port_text)
        if not 1 <= port <= 65535:
            raise where.error(f"port {port} is out of range 1-65535")
    return host, port, tcp_only, tracker


def _handedness(axes: tuple[str, str, str]) -> int:
    """+1 when the signed permutation ``axes`` is a rotation, −1 when it mirrors the world."""
    order = ["xyz".index(axis[-1]) for axis in axes]
    inversions = sum(1 for i in range(3) for j in range(i + 1, 3) if order[i] > order[j])
    sign = -1 if inversions % 2 else 1
    for axis in axes:
        sign *= -1 if axis.startswith("-") else 1
    return sign


def _read_axes(table: Table, up_axis: str | None) -> tuple[str, str, str]:
    where = table.at("axes")
    items = as_list(table.required("axes"), where)
    if len(items) != 3:
        raise where.error(f"expected 3 signed axes like [x, -z, y], got {len(items)} items")
    axes: list[str] = []
    for i, item in enumerate(items):
        text = as_str(item, where.item(i)).lower().removeprefix("+")
        if text not in ("x", "y", "z", "-x", "-y", "-z"):
            raise where.item(i).error(f"{text!r} is not one of x, y, z, -x, -y, -z")
        axes.append(text)
    x, y, z = axes
    if len({axis[-1] for axis in axes}) != 3:
        raise where.error(f"[{x}, {y}, {z}] must use each of x, y and z once")
    if _handedness((x, y, z)) < 0:
        raise where.error(
            f"[{x}, {y}, {z}] mirrors the world (left-handed); negate one axis, e.g. "
            f"[{x}, {y}, {z.removeprefix('-') if z.startswith('-') else '-' + z}]"
        )
    if up_axis is not None and z[-1] != up_axis:
        raise where.error(f"world z comes from mocap {z[-1]}, but up_axis says {up_axis}")
    return (x, y, z)


def read_mocap(top: Table) -> MocapConfig:
    """The ``mocap`` section: VRPN server address, axes, rate and staleness."""
    table = Table(top.required("mocap"), top.at("mocap"), _MOCAP_KEYS)
    server = table.string("server")
    host, port, tcp_only, tracker = _parse_server(server, table.at("server"))
    body_mode = _BODY_MODES[table.choice("body_mode", tuple(_BODY_MODES), "trackers")]
    if tracker is not None and body_mode == "trackers":
        raise table.at("server").error(
            f"the {tracker}@ prefix names one tracker, which only body_mode: sensors uses; "
            "with body_mode: trackers every body is its own tracker"
        )
    written_up = table.choice("up_axis", ("z", "y", "x"), "z") if "up_axis" in table else None
    if "axes" in table:
        axes = _read_axes(table, written_up)
        up_axis = _UP_AXIS[axes[2][-1]]
    else:
        up_axis = _UP_AXIS[written_up or "z"]
        axes = _AXES_FOR_UP[up_axis]
    rate_hz = table.positive("rate_hz", 100.0)
    stale_after_s = table.positive("stale_after_s", 0.1)
    if stale_after_s < 1.0 / rate_hz:
        raise table.at("stale_after_s").error(
            f"{stale_after_s:g} s is shorter than one frame at rate_hz {rate_hz:g} "
            f"({1.0 / rate_hz:g} s), so every pose would count as stale"
        )
    return MocapConfig(
        server=server,
        host=host,
        port=port,
        tcp_only=tcp_only,
        kind=table.choice("kind", ("vrpn",), "vrpn"),
        tracker=tracker,
        body_mode=body_mode,
        up_axis=up_axis,
        axes=axes,
        rate_hz=rate_hz,
        stale_after_s=stale_after_s,
    )


def _read_geofence(flight: Table, default: Box) -> Box:
    if "geofence" not in flight:
        return default
    table = flight.table("geofence", ("min", "max"))
    low, high = table.vec3("min"), table.vec3("max")
    for axis, lo, hi in zip("xyz", low, high, strict=True):
        if lo >= hi:
            raise table.where.error(f"min {axis} {lo:g} must be below max {axis} {hi:g}")
    return Box(min=low, max=high)


def _read_gesture(flight: Table) -> GestureConfig | None:
    if flight.optional("gesture") is None:
        return None
    table = flight.table("gesture", _GESTURE_KEYS)
    defaults = GestureConfig(body="")
    gesture = GestureConfig(
        body=table.string("body"),
        takeoff_above_m=table.positive("takeoff_above_m", defaults.takeoff_above_m),
        land_below_m=table.positive("land_below_m", defaults.land_below_m),
        tilt_threshold_deg=table.positive("tilt_threshold_deg", defaults.tilt_threshold_deg),
    )
    if gesture.land_below_m >= gesture.takeoff_above_m:
        raise table.at("land_below_m").error(
            f"{gesture.land_below_m:g} m must be below takeoff_above_m "
            f"{gesture.takeoff_above_m:g} m"
        )
    if gesture.tilt_threshold_deg > 90:
        raise table.at("tilt_threshold_deg").error(
            f"{gesture.tilt_threshold_deg:g}° is more than 90°"
        )
    return gesture


def read_flight(top: Table) -> FlightConfig:
    """The ``flight`` section; every key is optional and defaults to ``FlightConfig``'s value."""
    table = top.table("flight", _FLIGHT_KEYS)
    d = FlightConfig()
    flight = FlightConfig(
        takeoff_height_m=table.positive("takeoff_height_m", d.takeoff_height_m),
        takeoff_duration_s=table.positive("takeoff_duration_s", d.takeoff_duration_s),
        landing_speed_mps=table.positive("landing_speed_mps", d.landing_speed_mps),
        cutoff_height_m=table.positive("cutoff_height_m", d.cutoff_height_m),
        goto_max_speed_mps=table.positive("goto_max_speed_mps", d.goto_max_speed_mps),
        mocap_hold_after_s=table.positive("mocap_hold_after_s", d.mocap_hold_after_s),
        mocap_land_after_s=table.positive("mocap_land_after_s", d.mocap_land_after_s),
        low_battery_v=table.number("low_battery_v", d.low_battery_v),
        max_tracking_error_m=table.positive("max_tracking_error_m", d.max_tracking_error_m),
        geofence=_read_geofence(table, d.geofence),
        link_lost_after=table.integer("link_lost_after", d.link_lost_after, 1, 10_000),
        gesture=_read_gesture(table),
        quit_timeout_s=table.positive("quit_timeout_s", d.quit_timeout_s),
        reboot_after_onboard=table.boolean("reboot_after_onboard", d.reboot_after_onboard),
    )
    if flight.cutoff_height_m >= flight.takeoff_height_m:
        raise table.at("cutoff_height_m").error(
            f"{flight.cutoff_height_m:g} m must be below takeoff_height_m "
            f"{flight.takeoff_height_m:g} m"
        )
    if flight.mocap_hold_after_s >= flight.mocap_land_after_s:
        raise table.at("mocap_hold_after_s").error(
            f"{flight.mocap_hold_after_s:g} s must be below mocap_land_after_s "
            f"{flight.mocap_land_after_s:g} s"
        )
    landing_s = flight.takeoff_height_m / flight.landing_speed_mps
    if flight.quit_timeout_s < landing_s:
        raise table.at("quit_timeout_s").error(
            f"{flight.quit_timeout_s:g} s is too short to land from takeoff_height_m "
            f"{flight.takeoff_height_m:g} m at landing_speed_mps {flight.landing_speed_mps:g} "
            f"({landing_s:.1f} s)"
        )
    # One LiPo cell: 3.0 V is empty and 4.2 V full (sim.md §1.6).
    if not 3.0 <= flight.low_battery_v <= 4.2:
        raise table.at("low_battery_v").error(
            f"{flight.low_battery_v:g} V is out of range 3.0-4.2 (one LiPo cell)"
        )
    return flight


def read_logging(top: Table) -> LoggingConfig:
    """The ``logging`` section: where flight logs go."""
    table = top.table("logging", ("directory", "longest_flight_s", "record_mocap"))
    defaults = LoggingConfig()
    record_mocap = table.optional("record_mocap")
    if record_mocap is not None and not isinstance(record_mocap, bool):
        raise table.at("record_mocap").error(
            f"expected true or false, got {describe(record_mocap)}"
        )
    return LoggingConfig(
        directory=table.string("directory", defaults.directory),
        longest_flight_s=table.positive("longest_flight_s", defaults.longest_flight_s),
        record_mocap=bool(record_mocap),
    )
