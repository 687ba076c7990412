"""The vehicle rules of ``swarmctl doctor``: does each Crazyflie answer, and may it fly.

Per vehicle, in this order: it answers on its URI (the safelink handshake), with the share of
a short burst of echo pings that came back, the radio's ack rate over it, the median echo
round trip and the CRTP protocol version; its battery against ``min_battery_v``; its
supervisor (Locked after an emergency stop heard earlier: only a reboot clears it); and whether
its TOCs came from the cache (warm) or were downloaded (cold, cached from now on). A vehicle
that does not answer gets the first line only. Pure.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.doctor.results import Check, Section
from swarmctl.protocol import SupervisorFlag

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.config.schema import StationConfig
    from swarmctl.doctor.measurements import VehicleMeasurement

__all__ = [
    "ACK_FAIL_RATE",
    "ACK_WARN_RATE",
    "BATTERY_MARGIN_V",
    "BATTERY_WARN_V",
    "min_battery_v",
    "vehicle_checks",
]

#: Below this share of echoes (or acks) the link is too poor to fly on.
ACK_FAIL_RATE = 0.5
#: Below this share the link works but loses packets: worth a warning.
ACK_WARN_RATE = 0.9
#: A resting battery sags by about this much under hover load (sim.md §1.6: 4.01 V → 3.30 V
#: from idle to full thrust on a BC15), so it must rest this far above ``flight.low_battery_v``
#: or the flight would end at take-off.
BATTERY_MARGIN_V = 0.4
#: Below this resting voltage a flight will be short.
BATTERY_WARN_V = 3.8


def min_battery_v(config: StationConfig) -> float:
    """The lowest resting voltage a vehicle may take off with."""
    return config.flight.low_battery_v + BATTERY_MARGIN_V


def _link_check(vehicle: VehicleMeasurement) -> Check:
    section = Section.VEHICLES
    label = f"{vehicle.name} on {vehicle.uri}"
    if vehicle.skipped is not None:
        return Check.warn(section, f"{label}: not checked ({vehicle.skipped})")
    if not vehicle.answered:
        return Check.fail(
            section,
            f"{label} does not answer",
            f"switch {vehicle.name} on (a fresh battery), and check its channel and address "
            "match the URI ('swarmctl scan CONFIG' lists what answers)",
        )
    if vehicle.error is not None and vehicle.pings == 0:
        return Check.fail(
            section,
            f"{label} answers, then fails: {vehicle.error}",
            f"power-cycle {vehicle.name} and run doctor again; update its firmware if it is old",
        )
    echoes = vehicle.echoes / vehicle.pings if vehicle.pings else 0.0
    acks = vehicle.acks / vehicle.transactions if vehicle.transactions else 0.0
    latency = "-" if vehicle.latency_ms is None else f"{vehicle.latency_ms:.1f} ms"
    detail = (
        f"{label}: {vehicle.echoes}/{vehicle.pings} pings answered, acks {acks:.0%}, "
        f"latency {latency}, protocol {vehicle.protocol_version}"
    )
    if min(echoes, acks) < ACK_FAIL_RATE:
        return Check.fail(
            section,
            f"{detail}: link too poor",
            f"bring {vehicle.name} closer to the Crazyradio, or move to a quieter channel",
        )
    if min(echoes, acks) < ACK_WARN_RATE:
        return Check.warn(
            section, f"{detail}: losing packets", "a quieter channel or a closer dongle helps"
        )
    return Check.ok(section, detail)


def _battery_check(config: StationConfig, vehicle: VehicleMeasurement) -> Check:
    section = Section.VEHICLES
    floor = min_battery_v(config)
    if vehicle.vbat_v is None:
        return Check.warn(section, f"{vehicle.name} battery: not read ({vehicle.error})")
    detail = f"{vehicle.name} battery {vehicle.vbat_v:.2f} V (minimum {floor:.2f} V)"
    if vehicle.vbat_v < floor:
        return Check.fail(section, f"{detail}: too low", f"charge or swap {vehicle.name}'s battery")
    if vehicle.vbat_v < BATTERY_WARN_V:
        return Check.warn(section, f"{detail}: the flight will be short")
    return Check.ok(section, detail)


def _supervisor_check(vehicle: VehicleMeasurement) -> Check:
    section = Section.VEHICLES
    info = vehicle.supervisor_info
    name = vehicle.name
    if info is None:
        return Check.warn(section, f"{name} supervisor: not read ({vehicle.error})")
    flags = SupervisorFlag(info)
    rebooted = " after a reboot over the radio (--fix)" if vehicle.rebooted else ""
    if flags & SupervisorFlag.IS_LOCKED:
        return Check.fail(
            section,
            f"{name} supervisor locked{rebooted}: it heard an emergency stop earlier",
            f"power-cycle {name} (or run 'swarmctl doctor CONFIG --fix' to reboot it over the "
            "radio)",
        )
    if flags & SupervisorFlag.IS_CRASHED:
        return Check.fail(
            section,
            f"{name} supervisor: crashed{rebooted}",
            f"set {name} upright and power-cycle it",
        )
    if flags & SupervisorFlag.IS_TUMBLED:
        return Check.fail(
            section, f"{name} supervisor: tumbled{rebooted}", f"set {name} upright on the floor"
        )
    if not flags & SupervisorFlag.CAN_FLY:
        return Check.warn(
            section,
            f"{name} supervisor does not let the motors run yet{rebooted} (charging, or still "
            "in its pre-flight checks)",
        )
    if vehicle.rebooted:
        return Check.ok(
            section, f"{name} supervisor ready to fly: was locked, rebooted over the radio"
        )
    return Check.ok(section, f"{name} supervisor ready to fly")


def _toc_check(vehicle: VehicleMeasurement) -> Check:
    section = Section.VEHICLES
    if vehicle.toc_warm is None:
        return Check.warn(section, f"{vehicle.name} TOC: not read ({vehicle.error})")
    if vehicle.toc_warm:
        return Check.ok(section, f"{vehicle.name} TOC cache warm")
    return Check.warn(
        section,
        f"{vehicle.name} TOC cache cold: {vehicle.toc_items_fetched} items downloaded (cached "
        "now, the next connect is quick)",
    )


def vehicle_checks(config: StationConfig, vehicles: Sequence[VehicleMeasurement]) -> list[Check]:
    """Each vehicle: link, battery, supervisor, TOC cache (only the link when it is silent)."""
    checks = []
    for vehicle in vehicles:
        link = _link_check(vehicle)
        checks.append(link)
        if vehicle.skipped is not None or not vehicle.answered:
            continue
        if vehicle.error is not None and vehicle.pings == 0:
            continue
        checks.append(_battery_check(config, vehicle))
        checks.append(_supervisor_check(vehicle))
        checks.append(_toc_check(vehicle))
    return checks
