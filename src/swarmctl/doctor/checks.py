"""The go / no-go rules of ``swarmctl doctor``: measurements and a configuration in, checks out.

``run_checks`` gives every ``Check`` in the order the user reads them — USB, motion capture,
vehicles, radio plan. The USB and radio-plan rules are here; the mocap and vehicle rules live
in ``doctor.mocap_checks`` and ``doctor.vehicle_checks``. Pure: nothing here does IO or reads
a clock, so each rule is tested with plain measurements.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.doctor.mocap_checks import mocap_checks
from swarmctl.doctor.results import Check, Section
from swarmctl.doctor.vehicle_checks import vehicle_checks
from swarmctl.model import DEFAULT_ADDRESS

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.config.schema import RadioConfig, StationConfig
    from swarmctl.doctor.measurements import DongleSeen, Measurements, UsbMeasurement
    from swarmctl.model import RadioUri
    from swarmctl.radio.budget import DongleBudget

__all__ = [
    "UDEV_FILE",
    "dongle_for",
    "permission_fix",
    "radio_plan_checks",
    "run_checks",
    "stray_addresses",
    "usb_checks",
]

#: The udev rule file a permission problem is fixed with (docs/user-guide.md "Install").
UDEV_FILE = "/etc/udev/rules.d/99-crazyradio.rules"


# -- USB -------------------------------------------------------------------------------------


def permission_fix(linux: bool, rule: str) -> str:
    """How to get access to the dongle: on Linux, the exact udev line to install."""
    if linux:
        return (
            f"install the udev rule with: echo '{rule}' | sudo tee {UDEV_FILE} && sudo udevadm "
            "control --reload-rules && sudo udevadm trigger, then replug the dongle (and be in "
            "the plugdev group)"
        )
    return "give your user access to USB device 1915:7777 (on Windows, install the libusb driver)"


def dongle_for(radio: RadioConfig, dongles: Sequence[DongleSeen]) -> DongleSeen | None:
    """The dongle a radio entry names: by serial when it gives one, else by index."""
    if radio.serial is not None:
        return next((d for d in dongles if d.serial == radio.serial), None)
    return next((d for d in dongles if d.index == radio.index), None)


def usb_checks(config: StationConfig, usb: UsbMeasurement, rule: str) -> list[Check]:
    """libusb loads; each configured dongle is present, readable, with model and firmware."""
    section = Section.USB
    if usb.backend_error is not None:
        return [
            Check.fail(
                section,
                f"no USB backend: {usb.backend_error}",
                "install libusb-1.0 (Debian/Ubuntu: sudo apt install libusb-1.0-0)",
            )
        ]
    checks = [Check.ok(section, f"{usb.backend} loaded, {_count(usb.dongles, 'Crazyradio')} found")]
    for radio in config.radios:
        dongle = dongle_for(radio, usb.dongles)
        which = f"radio {radio.index}" + (f" (serial {radio.serial})" if radio.serial else "")
        if dongle is None:
            seen = ", ".join(f"{d.index}: {d.serial}" for d in usb.dongles) or "none"
            checks.append(
                Check.fail(
                    section,
                    f"{which} is not plugged in (found: {seen})",
                    f"plug in the Crazyradio for radio {radio.index}, or correct radios[] in "
                    f"{config.source}",
                )
            )
        elif dongle.serial is None:
            checks.append(
                Check.fail(
                    section,
                    f"{which}: permission denied reading the Crazyradio's descriptors",
                    permission_fix(usb.linux, rule),
                )
            )
        else:
            checks.append(
                Check.ok(
                    section,
                    f"{which}: Crazyradio {dongle.model}, serial {dongle.serial}, "
                    f"firmware {dongle.firmware}",
                )
            )
    return checks


# -- radio plan ------------------------------------------------------------------------------


def _same_pipe(config: StationConfig) -> list[tuple[str, str, RadioUri]]:
    """Pairs of vehicles on one channel, rate and address (both would answer every packet)."""
    seen: dict[tuple[int, int, int], str] = {}
    pairs = []
    for vehicle in config.vehicles:
        uri = vehicle.uri
        key = (uri.channel, int(uri.datarate), uri.address)
        if key in seen:
            pairs.append((seen[key], vehicle.name, uri))
        else:
            seen[key] = vehicle.name
    return pairs


def stray_addresses(config: StationConfig) -> dict[tuple[int, int], tuple[int, ...]]:
    """What the stray probe asks: for each configured (channel, rate), the addresses to ping.

    The configured addresses on it plus the factory ``E7E7E7E7E7``: a Crazyflie fresh from
    the box (or someone else's) answers there, and hears every broadcast on the channel.
    """
    plan: dict[tuple[int, int], list[int]] = {}
    for vehicle in config.vehicles:
        uri = vehicle.uri
        addresses = plan.setdefault((uri.channel, int(uri.datarate)), [])
        if uri.address not in addresses:
            addresses.append(uri.address)
    for addresses in plan.values():
        if DEFAULT_ADDRESS not in addresses:
            addresses.append(DEFAULT_ADDRESS)
    return {key: tuple(addresses) for key, addresses in plan.items()}


def radio_plan_checks(
    config: StationConfig, budgets: Sequence[DongleBudget], measured: Measurements
) -> list[Check]:
    """The radio budget per dongle, shared pipes, and URIs that answer but are not configured."""
    section = Section.RADIO
    checks = []
    mode = config.control.mode.value
    for budget in budgets:
        names = ", ".join(budget.vehicles) or "no vehicles"
        detail = (
            f"radio {budget.radio_index} ({budget.model}, {mode}): {names}: "
            f"{budget.packets_per_s:.0f} packets/s, {budget.utilisation:.0%} of its time"
        )
        if budget.warning is not None:
            checks.append(Check.fail(section, detail, budget.warning))
        else:
            checks.append(Check.ok(section, detail))
    pairs = _same_pipe(config)
    for first, second, uri in pairs:
        checks.append(
            Check.fail(
                section,
                f"{first} and {second} share channel {uri.channel}, {uri.datarate.label}, "
                f"address {uri.address:010X}",
                f"give {second} its own address (cfclient: Connect > Configure 2.x) and URI",
            )
        )
    if not pairs:
        checks.append(Check.ok(section, "every vehicle has its own channel, rate and address"))
    if measured.stray_scan_error is not None:
        checks.append(
            Check.warn(section, f"could not probe for other vehicles: {measured.stray_scan_error}")
        )
    checks.extend(
        Check.warn(
            section,
            f"{uri} answers but is not in the config (it hears this channel's broadcasts)",
            "switch it off, or move it to another channel or address",
        )
        for uri in measured.strays
    )
    if not measured.strays and measured.stray_scan_error is None:
        checks.append(Check.ok(section, "nothing else answers on the configured channels"))
    return checks


def run_checks(
    config: StationConfig,
    measured: Measurements,
    budgets: Sequence[DongleBudget],
    *,
    rule: str,
) -> list[Check]:
    """Every check, in report order: USB, motion capture, vehicles, radio plan.

    ``budgets`` is ``radio.budget.estimate_budget`` of the configuration (with the detected
    dongle models); ``rule`` is the udev line a permission problem asks for.
    """
    return [
        *usb_checks(config, measured.usb, rule),
        *mocap_checks(config, measured.mocap),
        *vehicle_checks(config, measured.vehicles),
        *radio_plan_checks(config, budgets, measured),
    ]


def _count(items: Sequence[object], noun: str) -> str:
    return f"{len(items)} {noun}" + ("" if len(items) == 1 else "s")
