"""The IO shell of ``swarmctl doctor``: look at the USB bus, the mocap and every vehicle.

``probe(config, setup)`` measures and returns a ``Measurements``; it decides nothing (the
checks do). The backends are injected (``ProbeSetup``): ``backend=None`` is libusb and the
config's mocap server; the simulated lab passes its pyusb backend and its VRPN server's
address, exactly as ``fly --sim`` does. In order:

1. USB: enumerate the Crazyradios (this is where a missing libusb or a permission problem
   shows);
2. side by side, bounded in time:
   - mocap: connect, keep every body the server announces for ``MOCAP_WINDOW_S``, snapshot;
   - radio: on each configured (channel, rate), ping the configured addresses and the factory
     one for URIs nobody configured; then one scheduler per present dongle and, for every
     vehicle at once: the handshake, the connect sequence (TOCs through the cache), a burst of
     ``PINGS`` echo requests, and one telemetry sample for the battery and supervisor;
3. with ``fix``: every vehicle whose supervisor is Locked is rebooted over the radio
   (``vehicle.reboot``: cflib's ``F3 FE FF`` then ``F3 FE F0 01``, crtp.md §2.3), and once
   the schedulers are closed and
   ``REBOOT_SETTLE_S`` has passed, measured again.
"""

from __future__ import annotations

import asyncio
import dataclasses
import statistics
from contextlib import AsyncExitStack
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.doctor.checks import dongle_for, stray_addresses
from swarmctl.doctor.measurements import (
    BodySample,
    DongleSeen,
    Measurements,
    MocapMeasurement,
    UsbMeasurement,
    VehicleMeasurement,
)
from swarmctl.errors import MocapError, RadioError, SwarmctlError
from swarmctl.model import DataRate, RadioUri
from swarmctl.protocol import CrtpPacket, LinkChannel, LogType, Port, SupervisorFlag
from swarmctl.vehicle.reboot import reboot_to_firmware

if TYPE_CHECKING:
    from collections.abc import Sequence
    from pathlib import Path

    from swarmctl.config.schema import MocapConfig, RadioConfig, StationConfig, VehicleConfig
    from swarmctl.radio.executors import InlineExecutor
    from swarmctl.radio.link import VehicleLink

__all__ = ["MOCAP_WINDOW_S", "PINGS", "REBOOT_SETTLE_S", "ProbeSetup", "probe"]

#: How long the mocap stream is watched (enough for a rate at 100 Hz, short for the 5 s goal).
MOCAP_WINDOW_S = 1.0
MOCAP_CONNECT_TIMEOUT_S = 3.0
#: How long a vehicle has to complete the safelink handshake before it counts as silent.
ANSWER_TIMEOUT_S = 1.5
#: The connect sequence, cold TOC included (a few hundred items at several a millisecond).
CONNECT_TIMEOUT_S = 8.0
#: Echo requests in the ping burst, and how long each may take: the reply rides on a later
#: ack, so a busy host makes it late, not lost; a late one still counts as answered.
PINGS = 20
PING_TIMEOUT_S = 0.5
#: The burst stops sending after this long, so a vehicle that loses most pings costs at most
#: this much (the pings not sent count as not answered).
PING_BURST_S = 2.0
TELEMETRY_TIMEOUT_S = 1.5
#: A Crazyflie takes about a second to boot; wait this long before measuring it again.
REBOOT_SETTLE_S = 1.5
#: Log variables read once: battery and supervisor state (crtp.md §4.4).
_TELEMETRY: tuple[tuple[str, LogType | None], ...] = (
    ("pm.vbat", LogType.FP16),
    ("supervisor.info", None),
)


@dataclass(frozen=True, slots=True)
class ProbeSetup:
    """Where the doctor looks: the injected backends and what it may do."""

    mocap: MocapConfig
    backend: object | None = None
    """A pyusb backend (None: libusb from ``libusb_package``)."""
    executor: InlineExecutor | None = None
    backend_label: str = "libusb-1.0"
    toc_directory: Path | None = None
    linux: bool = True
    fix: bool = False


def _probe_usb(setup: ProbeSetup) -> UsbMeasurement:
    from swarmctl.radio.crazyradio import find_crazyradios

    try:
        infos = find_crazyradios(setup.backend)
    except RadioError as exc:
        return UsbMeasurement(setup.backend_label, str(exc), linux=setup.linux)
    dongles = tuple(
        DongleSeen(info.index, info.serial, info.model.value, str(info.version)) for info in infos
    )
    return UsbMeasurement(setup.backend_label, None, dongles, setup.linux)


def _present_radios(config: StationConfig, usb: UsbMeasurement) -> tuple[RadioConfig, ...]:
    """The configured radios whose dongle is plugged in and readable."""
    return tuple(
        radio
        for radio in config.radios
        if (dongle := dongle_for(radio, usb.dongles)) is not None and dongle.serial is not None
    )


async def _probe_mocap(mocap: MocapConfig) -> MocapMeasurement:
    from swarmctl.mocap.client import open_vrpn

    try:
        async with open_vrpn(mocap, connect_timeout_s=MOCAP_CONNECT_TIMEOUT_S) as client:
            await asyncio.sleep(MOCAP_WINDOW_S)
            snapshot = client.snapshot()
    except MocapError as exc:
        return MocapMeasurement(mocap.server, str(exc))
    bodies = tuple(
        BodySample(
            body.name,
            body.frames,
            body.mean_rate_hz,
            body.age_ms,
            None if body.pose is None else body.pose.position,
            None if body.pose is None else body.pose.quaternion,
        )
        for body in snapshot
    )
    return MocapMeasurement(mocap.server, None, MOCAP_WINDOW_S, bodies)


async def _scan_strays(
    config: StationConfig, setup: ProbeSetup
) -> tuple[tuple[RadioUri, ...], str | None]:
    """URIs that ack on a configured channel and rate but belong to no configured vehicle."""
    from swarmctl.radio.base import open_radio

    configured = {(v.uri.channel, int(v.uri.datarate), v.uri.address) for v in config.vehicles}
    owner = {(v.uri.channel, int(v.uri.datarate)): _radio_of(config, v) for v in config.vehicles}
    strays: list[RadioUri] = []
    try:
        for radio in config.radios:
            pairs = [(k, a) for k, a in stray_addresses(config).items() if owner[k] == radio.index]
            if not pairs:
                continue
            async with open_radio(radio, backend=setup.backend, executor=setup.executor) as link:
                for (channel, rate), addresses in pairs:
                    for address in addresses:
                        hits = await link.scan(channel, channel, (DataRate(rate),), address)
                        if hits and (channel, rate, address) not in configured:
                            strays.append(RadioUri(radio.index, channel, DataRate(rate), address))
    except RadioError as exc:
        return tuple(strays), str(exc)
    return tuple(strays), None


def _radio_of(config: StationConfig, vehicle: VehicleConfig) -> int:
    return next(r.index for r in config.radios if vehicle.uri.dongle in (r.index, r.serial))


async def _pings(link: VehicleLink) -> tuple[int, int, int, float | None]:
    """A burst of echo requests: (echoes, transactions, acks, median round trip in ms)."""
    from swarmctl.errors import RadioTimeout
    from swarmctl.radio.streams import reply_to

    loop = asyncio.get_running_loop()
    before = link.statistics()
    trips = []
    stop = loop.time() + PING_BURST_S
    for number in range(PINGS):
        if loop.time() >= stop:
            break
        payload = bytes((0xD0, number))
        sent = loop.time()
        try:
            await link.request(
                CrtpPacket(Port.LINK, LinkChannel.ECHO, payload),
                reply_to(Port.LINK, LinkChannel.ECHO, payload),
                timeout=PING_TIMEOUT_S,
                retries=0,
            )
        except RadioTimeout:
            continue
        trips.append(loop.time() - sent)
    after = link.statistics()
    median = statistics.median(trips) * 1000.0 if trips else None
    return len(trips), after.transactions - before.transactions, after.acks - before.acks, median


async def _probe_vehicle(
    vehicle: VehicleConfig, link: VehicleLink, setup: ProbeSetup, reboot: bool
) -> VehicleMeasurement:
    """Everything about one vehicle (see the module docstring); never raises a SwarmctlError."""
    from swarmctl.vehicle import TocCache, VehicleConnection, open_telemetry

    found = VehicleMeasurement(vehicle.name, vehicle.uri)
    try:
        async with asyncio.timeout(ANSWER_TIMEOUT_S):
            await link.wait_ready()
    except (TimeoutError, SwarmctlError):
        return found
    found = dataclasses.replace(found, answered=True)
    cache = TocCache(setup.toc_directory)
    connection = VehicleConnection(link, cache)
    try:
        async with asyncio.timeout(CONNECT_TIMEOUT_S):
            connected = await connection.connect()
        found = dataclasses.replace(
            found,
            protocol_version=connected.protocol_version,
            toc_warm=cache.misses == 0,
            toc_items_fetched=connection.toc_total or 0,
        )
        echoes, transactions, acks, latency = await _pings(link)
        found = dataclasses.replace(
            found,
            pings=PINGS,
            echoes=echoes,
            transactions=transactions,
            acks=acks,
            latency_ms=latency,
        )
        variables = [(n, t) for n, t in _TELEMETRY if n in connected.log_toc]
        async with open_telemetry(connected, variables, period_ms=50, block_id=7) as telemetry:
            async with asyncio.timeout(TELEMETRY_TIMEOUT_S):
                sample = await telemetry.wait_first_sample()
        found = dataclasses.replace(
            found, vbat_v=sample.vbat_v, supervisor_info=sample.supervisor_info
        )
        info = sample.supervisor_info
        if reboot and info is not None and info & SupervisorFlag.IS_LOCKED:
            await reboot_to_firmware(link)
            found = dataclasses.replace(found, rebooted=True)
    except TimeoutError:
        return dataclasses.replace(found, error=f"no answer in time ({connection.progress})")
    except SwarmctlError as exc:
        return dataclasses.replace(found, error=str(exc).splitlines()[0])
    return found


async def _probe_vehicles(
    config: StationConfig, setup: ProbeSetup, reboot: bool
) -> list[VehicleMeasurement]:
    """Open the schedulers of ``config`` and probe all its vehicles concurrently."""
    from swarmctl.radio.setup import open_schedulers

    if not config.vehicles:
        return []
    async with AsyncExitStack() as stack:
        try:
            schedulers = await stack.enter_async_context(
                open_schedulers(config, backend=setup.backend, executor=setup.executor)
            )
        except RadioError as exc:
            return [
                VehicleMeasurement(v.name, v.uri, skipped=f"its Crazyradio failed: {exc}")
                for v in config.vehicles
            ]
        async with asyncio.TaskGroup() as group:
            tasks = [
                group.create_task(
                    _probe_vehicle(v, schedulers[_radio_of(config, v)].link(v.name), setup, reboot)
                )
                for v in config.vehicles
            ]
    return [task.result() for task in tasks]


async def _probe_radio(
    config: StationConfig, setup: ProbeSetup
) -> tuple[list[VehicleMeasurement], tuple[RadioUri, ...], str | None]:
    strays, scan_error = await _scan_strays(config, setup)
    vehicles = await _probe_vehicles(config, setup, setup.fix)
    rebooted = [v.name for v in vehicles if v.rebooted]
    if rebooted:
        await asyncio.sleep(REBOOT_SETTLE_S)
        again = dataclasses.replace(
            config, vehicles=tuple(v for v in config.vehicles if v.name in rebooted)
        )
        after = {v.name: v for v in await _probe_vehicles(again, setup, reboot=False)}
        vehicles = [
            dataclasses.replace(after[v.name], rebooted=True) if v.name in after else v
            for v in vehicles
        ]
    return vehicles, strays, scan_error


def _skipped(config: StationConfig, present: Sequence[RadioConfig]) -> list[VehicleMeasurement]:
    indices = {radio.index for radio in present}
    return [
        VehicleMeasurement(v.name, v.uri, skipped="its Crazyradio is missing")
        for v in config.vehicles
        if _radio_of(config, v) not in indices
    ]


async def probe(config: StationConfig, setup: ProbeSetup) -> Measurements:
    """Measure everything ``swarmctl doctor`` judges (see the module docstring)."""
    usb = _probe_usb(setup)
    present = _present_radios(config, usb) if usb.backend_error is None else ()
    indices = {radio.index for radio in present}
    reachable = dataclasses.replace(
        config,
        radios=present,
        vehicles=tuple(v for v in config.vehicles if _radio_of(config, v) in indices),
    )
    async with asyncio.TaskGroup() as group:
        mocap_task = group.create_task(_probe_mocap(setup.mocap))
        radio_task = group.create_task(_probe_radio(reachable, setup))
    vehicles, strays, scan_error = radio_task.result()
    measured = {v.name: v for v in [*vehicles, *_skipped(config, present)]}
    models = {
        radio.index: dongle.model
        for radio in present
        if (dongle := dongle_for(radio, usb.dongles)) is not None
    }
    return Measurements(
        usb=usb,
        mocap=mocap_task.result(),
        vehicles=tuple(measured[v.name] for v in config.vehicles),
        strays=strays,
        stray_scan_error=scan_error,
        models=models,
    )
