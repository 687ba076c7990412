"""What ``swarmctl doctor`` measured: frozen records the probe fills and the checks judge.

The probe (``doctor.probe``) is the only part that touches USB, sockets or the radio; it
writes down what it saw here and nothing else. The checks (``doctor.checks``) read only these
records and the configuration, so every verdict is a pure function tested with numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Mapping

    from swarmctl.model import RadioUri, Vec3

__all__ = [
    "BodySample",
    "DongleSeen",
    "Measurements",
    "MocapMeasurement",
    "UsbMeasurement",
    "VehicleMeasurement",
]


@dataclass(frozen=True, slots=True)
class DongleSeen:
    """One Crazyradio on the bus, as enumeration described it."""

    index: int
    serial: str | None
    """None when its descriptors could not be read (almost always a permission problem)."""
    model: str
    """``PA`` or ``CR2``."""
    firmware: str


@dataclass(frozen=True, slots=True)
class UsbMeasurement:
    """The USB side: whether libusb loaded, and every Crazyradio found."""

    backend: str
    """What stands behind pyusb: ``libusb-1.0`` or ``simulated``."""
    backend_error: str | None = None
    """Why the backend could not be loaded, or enumeration failed (None: it worked)."""
    dongles: tuple[DongleSeen, ...] = ()
    linux: bool = True
    """Whether the udev rule is the fix for a permission problem."""


@dataclass(frozen=True, slots=True)
class BodySample:
    """One rigid body the mocap server streamed during the sampling window."""

    name: str
    frames: int
    rate_hz: float
    """Mean arrival rate over the window."""
    age_ms: float | None
    """Time since its newest sample when the window closed."""
    position: Vec3 | None
    quaternion: tuple[float, float, float, float] | None
    """World-frame orientation (x, y, z, w), after the configured axis mapping."""


@dataclass(frozen=True, slots=True)
class MocapMeasurement:
    """The mocap side: reachable or not, and what it streamed."""

    server: str
    error: str | None = None
    """Why the server could not be reached (None: it was)."""
    window_s: float = 0.0
    bodies: tuple[BodySample, ...] = ()


@dataclass(frozen=True, slots=True)
class VehicleMeasurement:
    """One configured vehicle, as the radio found it."""

    name: str
    uri: RadioUri
    skipped: str | None = None
    """Why it was not probed (its dongle is missing), or None."""
    answered: bool = False
    """The safelink handshake completed on its URI."""
    error: str | None = None
    """What went wrong after it answered (the connect sequence, telemetry)."""
    pings: int = 0
    echoes: int = 0
    """Echo replies received to ``pings`` echo requests."""
    transactions: int = 0
    acks: int = 0
    """Radio transactions during the ping burst, and how many were acked."""
    latency_ms: float | None = None
    """Median echo round trip."""
    protocol_version: int | None = None
    vbat_v: float | None = None
    supervisor_info: int | None = None
    """The ``supervisor.info`` bitfield (crtp.md §4.4), None when not read."""
    toc_warm: bool | None = None
    """Both TOCs came from the cache (None: the connect did not get that far)."""
    toc_items_fetched: int = 0
    rebooted: bool = False
    """``--fix`` rebooted it over the radio; the other fields are from after the reboot."""


@dataclass(frozen=True, slots=True)
class Measurements:
    """Everything one doctor run measured, in check order."""

    usb: UsbMeasurement
    mocap: MocapMeasurement
    vehicles: tuple[VehicleMeasurement, ...] = ()
    strays: tuple[RadioUri, ...] = ()
    """URIs that acked a probe on a configured channel but belong to no configured vehicle."""
    stray_scan_error: str | None = None
    models: Mapping[int, str] = field(default_factory=lambda: MappingProxyType({}))
    """Radio index → detected dongle model, for the radio budget."""
