"""Shared value types that every layer may use: radio URIs, data rates, vectors.

Pure and dependency-free (the bottom layer, beside ``errors`` and ``config``).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

__all__ = [
    "BROADCAST_ADDRESS",
    "DEFAULT_ADDRESS",
    "Alert",
    "DataRate",
    "LoopTiming",
    "RadioUri",
    "SwarmSnapshot",
    "Vec3",
    "VehicleSnapshot",
    "parse_radio_uri",
]

Vec3 = tuple[float, float, float]

_HEX_DIGITS = frozenset("0123456789abcdefABCDEF")

#: Factory unicast address of a Crazyflie (crtp.md §1.5).
DEFAULT_ADDRESS = 0xE7E7E7E7E7
#: Second pipe every Crazyflie listens on, never acked (crtp.md §1.7).
BROADCAST_ADDRESS = 0xFFE7E7E7E7


class DataRate(enum.IntEnum):
    """Radio data rate; the value is the Crazyradio SET_DATA_RATE wValue (crtp.md §1.2)."""

    RATE_250K = 0
    RATE_1M = 1
    RATE_2M = 2

    @property
    def label(self) -> str:
        """The spelling used in radio URIs: ``250K``, ``1M`` or ``2M``."""
        return {0: "250K", 1: "1M", 2: "2M"}[self.value]

    @property
    def bits_per_second(self) -> int:
        """Air bit rate."""
        return {0: 250_000, 1: 1_000_000, 2: 2_000_000}[self.value]

    @classmethod
    def from_label(cls, text: str) -> DataRate:
        """Parse ``250K``/``1M``/``2M`` (case-insensitive).

        Raises:
            ValueError: for any other spelling.
        """
        table = {"250K": cls.RATE_250K, "1M": cls.RATE_1M, "2M": cls.RATE_2M}
        try:
            return table[text.upper()]
        except KeyError:
            raise ValueError(f"data rate {text!r} is not one of 250K, 1M, 2M") from None


@dataclass(frozen=True, slots=True)
class RadioUri:
    """A cflib-style radio URI: ``radio://<dongle>/<channel>/<rate>/<address hex>``.

    ``dongle`` is a dongle index (int) or a dongle serial number (str), as cflib reads it: a
    netloc of 10 or more characters, or one that is not all digits, is a serial (crtp.md §1.8).
    """

    dongle: int | str
    channel: int
    datarate: DataRate
    address: int

    def __str__(self) -> str:
        return f"radio://{self.dongle}/{self.channel}/{self.datarate.label}/{self.address:010X}"

    @property
    def address_bytes(self) -> bytes:
        """The 5 address bytes, most significant first, as SET_RADIO_ADDRESS sends them."""
        return self.address.to_bytes(5, "big")


def parse_radio_uri(text: str) -> RadioUri:
    """Parse a radio URI; channel range 0-125, address up to 10 hex digits.

    Raises:
        ValueError: with a message that names the offending part.
    """
    prefix = "radio://"
    if not text.startswith(prefix):
        raise ValueError(f"{text!r} does not start with {prefix}")
    body = text[len(prefix) :].split("?", 1)[0]
    parts = body.split("/")
    if len(parts) != 4 or not all(parts):
        raise ValueError(f"{text!r} is not radio://<dongle>/<channel>/<250K|1M|2M>/<address hex>")
    netloc, channel_text, rate_text, address_text = parts
    dongle: int | str
    dongle = int(netloc) if netloc.isdigit() and len(netloc) < 10 else netloc
    if not channel_text.isdigit():
        raise ValueError(f"channel {channel_text!r} is not a number")
    channel = int(channel_text)
    if not 0 <= channel <= 125:
        raise ValueError(f"channel {channel} is out of range 0-125")
    datarate = DataRate.from_label(rate_text)
    if len(address_text) > 10:
        raise ValueError(f"address {address_text!r} has more than 10 hex digits")
    # Digits only: int(…, 16) alone would also take a sign, "0x", "_" and spaces.
    if not all(ch in _HEX_DIGITS for ch in address_text):
        raise ValueError(f"address {address_text!r} is not hexadecimal")
    address = int(address_text, 16)
    return RadioUri(dongle=dongle, channel=channel, datarate=datarate, address=address)


@dataclass(frozen=True, slots=True)
class Alert:
    """Something the operator should see: a failsafe, a lost link, a rejected key."""

    t_s: float
    level: str
    """``info``, ``warning`` or ``error``."""
    text: str
    vehicle: str | None = None


@dataclass(frozen=True, slots=True)
class LoopTiming:
    """Control-loop timing over a recent window (the seed's Fig 4.13, measured live)."""

    ticks: int = 0
    period_mean_ms: float = 0.0
    period_p99_ms: float = 0.0
    compute_mean_us: float = 0.0
    compute_p99_us: float = 0.0
    late_ticks: int = 0
    """Ticks that started more than half a period after their deadline."""


@dataclass(frozen=True, slots=True)
class VehicleSnapshot:
    """One vehicle as the operator sees it at one instant; None means "not known yet"."""

    name: str
    state: str
    """Flight state name (``GROUNDED``, ``TAKEOFF``, ``HOVER`` …)."""
    link: str
    """``connecting``, ``ready`` or ``lost``."""
    progress: str = ""
    """What the vehicle waits for while it cannot take off (``TOC 40/112``, ``yaw sync``)."""
    ready: bool = False
    """On the ground and a take-off would be accepted now: connected, telemetry flowing, yaw
    synced, a fresh mocap pose, and the flight checks (battery, geofence) pass."""
    position: Vec3 | None = None
    yaw_deg: float | None = None
    setpoint: Vec3 | None = None
    sp_yaw_deg: float | None = None
    error_m: float | None = None
    roll_cmd_deg: float = 0.0
    pitch_cmd_deg: float = 0.0
    yawrate_cmd_dps: float = 0.0
    thrust_cmd: int = 0
    vbat_v: float | None = None
    ack_rate: float | None = None
    latency_p95_ms: float | None = None
    mocap_age_ms: float | None = None
    mocap_rate_hz: float | None = None
    yaw_offset_deg: float | None = None
    """Mocap yaw minus the vehicle's reported yaw, found by the seed's yaw sync."""


@dataclass(frozen=True, slots=True)
class SwarmSnapshot:
    """The whole station at one instant: what the UI renders, about 10 times a second."""

    t_s: float
    vehicles: tuple[VehicleSnapshot, ...]
    alerts: tuple[Alert, ...] = ()
    timing: LoopTiming = LoopTiming()
    selected: str | None = None
    """Name of the vehicle the keys act on, or None for all."""
    follow: bool = False
    quitting: bool = False
