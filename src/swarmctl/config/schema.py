"""Frozen, typed configuration objects: what ``swarmctl.config.load`` returns.

Every value here has already been validated; the rest of the program never looks at YAML.
Units are in the field names (``_m``, ``_s``, ``_hz``, ``_deg``, ``_v``) wherever a value has one.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:
    from collections.abc import Mapping

    from swarmctl.model import RadioUri, Vec3

__all__ = [
    "FAULT_KINDS",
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
]


@dataclass(frozen=True, slots=True)
class PidGains:
    """One PID loop in the seed's Appendix A form.

    ``i_limit`` clamps the integral of the error (error·s) symmetrically (anti-windup);
    ``out_limit`` clamps the output magnitude (0 = no clamp); ``d_filter_hz`` is the cut-off of
    the first-order low-pass on the derivative term (0 = raw difference, as the seed did).
    """

    kp: float
    ki: float
    kd: float
    i_limit: float = 1.0
    out_limit: float = 0.0
    d_filter_hz: float = 0.0


@dataclass(frozen=True, slots=True)
class GainProfile:
    """The ground-side cascaded-PID gains of one vehicle.

    ``xy``: metres → degrees of tilt (X and Y share gains, seed §4.4). ``z``: metres → thrust
    counts added to ``hover_thrust``. ``yaw``: degrees of yaw error → deg/s yaw-rate command.
    """

    name: str
    xy: PidGains
    z: PidGains
    yaw: PidGains
    hover_thrust: int


@dataclass(frozen=True, slots=True)
class RadioConfig:
    """One Crazyradio dongle, found by ``index`` (as used in vehicle URIs) or by ``serial``."""

    index: int
    serial: str | None = None
    kind: str = "crazyradio"
    power: int = 3
    """SET_RADIO_POWER code 0..3 (−18/−12/−6/0 dBm)."""
    arc: int = 3
    """Auto-retransmit count 0..15."""
    ard_us: int | None = None
    """Auto-retransmit delay in µs (250..4000, multiple of 250); None = by ack size (0x80|32)."""


@dataclass(frozen=True, slots=True)
class VehicleConfig:
    """One Crazyflie: its radio link, its mocap body, its start spot and its resolved gains."""

    name: str
    uri: RadioUri
    body: str
    start: Vec3
    start_yaw_deg: float
    gains: GainProfile


@dataclass(frozen=True, slots=True)
class MocapConfig:
    """Where poses come from.

    ``server`` is the string as written (``host[:port]``, ``tcp://host[:port]``, optionally with
    a ``Tracker@`` prefix). ``tcp_only`` is True for the ``tcp://`` form, False for the classic
    UDP-lob form. ``body_mode`` "trackers": one rigid body per tracker name (Motive style);
    "sensors": bodies are sensors of one tracker and are named ``<tracker>:<sensor>``.
    ``axes`` maps world x, y, z to signed mocap axes, e.g. ``("x", "-z", "y")`` for y-up.
    """

    server: str
    host: str
    port: int
    tcp_only: bool
    kind: str = "vrpn"
    tracker: str | None = None
    body_mode: Literal["trackers", "sensors"] = "trackers"
    up_axis: Literal["z", "y", "x"] = "z"
    """The mocap axis that points up (world z); derived from ``axes`` when those are given."""
    axes: tuple[str, str, str] = ("x", "y", "z")
    rate_hz: float = 100.0
    stale_after_s: float = 0.1


@dataclass(frozen=True, slots=True)
class Box:
    """An axis-aligned box in world coordinates (metres), e.g. the geofence."""

    min: Vec3
    max: Vec3

    def contains(self, point: Vec3) -> bool:
        """True when ``point`` lies inside the box or on its faces."""
        return all(lo <= p <= hi for lo, p, hi in zip(self.min, point, self.max, strict=True))


@dataclass(frozen=True, slots=True)
class GestureConfig:
    """The seed's gesture mode (§5.1), driven by a leader rigid body such as a hand."""

    body: str
    takeoff_above_m: float = 1.6
    land_below_m: float = 0.4
    tilt_threshold_deg: float = 60.0
    """Tilt that counts as "tilted 90°" (the hand is never held exactly at 90°)."""


@dataclass(frozen=True, slots=True)
class FlightConfig:
    """Flight parameters and failsafe thresholds shared by every vehicle."""

    takeoff_height_m: float = 0.5
    takeoff_duration_s: float = 2.0
    landing_speed_mps: float = 0.3
    cutoff_height_m: float = 0.06
    goto_max_speed_mps: float = 0.5
    mocap_hold_after_s: float = 0.1
    """Mocap older than this: hold level attitude and descend gently."""
    mocap_land_after_s: float = 1.0
    """Mocap older than this: stop the motors."""
    low_battery_v: float = 3.1
    max_tracking_error_m: float = 0.5
    geofence: Box = Box(min=(-3.0, -3.0, -0.1), max=(3.0, 3.0, 2.5))
    link_lost_after: int = 20
    """Consecutive unacknowledged packets after which a link counts as lost."""
    gesture: GestureConfig | None = None
    quit_timeout_s: float = 5.0
    """A graceful quit (``q``, end of ``--duration``, a first signal) lands every vehicle; the
    motors of any still airborne after this long are stopped."""
    reboot_after_onboard: bool = True
    """After an onboard flight, reboot over the radio each vehicle the safety stop confirmed
    landed with its motors stopped: its e-stop watchdog would lock it otherwise."""


@dataclass(frozen=True, slots=True)
class LoggingConfig:
    """Where flight CSV logs go (relative paths are relative to the working directory)."""

    directory: str = "logs"
    longest_flight_s: float = 900.0
    """The longest flight to reserve log space for when ``--duration`` does not say (15 min,
    twice a Crazyflie 2.x battery); see recording/preflight.py."""
    record_mocap: bool = False
    """Also record the raw VRPN stream beside the CSV (``flight-….vrpn``, docs/mocap.md)."""


FAULT_KINDS: Mapping[str, str] = MappingProxyType(
    {
        "uplink_loss": "percent of uplink packets lost (link: vehicle)",
        "ack_loss": "percent of acks lost (link: vehicle)",
        "burst_loss": "all packets lost for duration_s starting at at_s (link: vehicle)",
        "latency": "extra ack latency in ms (link: vehicle)",
        "late_ack": "percent of acks that arrive after the ack window (link: vehicle)",
        "unplug": "dongle unplugged at at_s (radio: index)",
        "same_address": "two vehicles answer on one address (vehicle + other)",
        "silent": "vehicle never answers (vehicle)",
        "reboot": "vehicle reboots at at_s (vehicle)",
        "weak_battery": "battery starts at voltage_v (vehicle)",
        "wind": "constant force force_n [x, y, z] (vehicle, or all when omitted)",
        "gust": "force force_n [x, y, z] for duration_s on top of any wind (vehicle, or all)",
        "motor_failure": "motor (1-4) stops at at_s (vehicle)",
        "mocap_dropout": "body disappears for duration_s at at_s (body)",
        "mocap_server_stop": "VRPN server stops for duration_s at at_s",
        "supervisor_locked": "supervisor locked at at_s, as by an earlier emergency stop (vehicle)",
        "mocap_up_axis": "the VRPN server streams with axis up, whatever mocap.up_axis says",
    }
)


@dataclass(frozen=True, slots=True)
class FaultConfig:
    """One fault to inject into the simulator; which targets and params apply depends on kind.

    ``params`` holds the kind's numeric parameters (``percent``, ``duration_s``, ``ms``,
    ``voltage_v``, ``motor``, ``force_n`` …) as validated by the loader.
    """

    kind: str
    at_s: float = 0.0
    vehicle: str | None = None
    radio: int | None = None
    body: str | None = None
    params: Mapping[str, float | tuple[float, ...] | str] = field(
        default_factory=lambda: MappingProxyType({})
    )


@dataclass(frozen=True, slots=True)
class SimBodyConfig:
    """A mocap rigid body that is not a vehicle (e.g. the hand of the gesture demo)."""

    name: str
    position: Vec3
    yaw_deg: float = 0.0
    replay: str | None = None
    """A VRPN recording the body follows instead of standing still (relative paths are
    relative to the configuration file; see docs/mocap.md)."""


@dataclass(frozen=True, slots=True)
class SimConfig:
    """How ``--sim`` builds the simulated dongles, vehicles and VRPN server."""

    seed: int = 0
    dongle_model: Literal["PA", "CR2"] = "PA"
    dongle_models: Mapping[int, Literal["PA", "CR2"]] = field(
        default_factory=lambda: MappingProxyType({})
    )
    """Per-radio-index override of ``dongle_model``."""
    vrpn_port: int = 0
    """Port of the simulated VRPN server; 0 = pick a free one."""
    mocap_rate_hz: float = 100.0
    mocap_noise_m: float = 0.0002
    mocap_latency_s: float = 0.002
    mocap_jitter_s: float = 0.0005
    vehicle: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    """Overrides of the simulated vehicle's physical parameters, by name (see docs/sim.md)."""
    bodies: tuple[SimBodyConfig, ...] = ()
    faults: tuple[FaultConfig, ...] = ()
    quiet: bool = False
    """Sensor noise off (gyro, accelerometer, barometer, attitude): an exact-zero world."""
    test_params: bool = False
    """Add the ``sim`` parameter group (one parameter of every wire type) to every vehicle."""
    decks: Mapping[str, tuple[str, ...]] = field(default_factory=lambda: MappingProxyType({}))
    """Decks fitted per vehicle name (``flow2``, ``ledring``)."""

    def model_of(self, radio_index: int) -> Literal["PA", "CR2"]:
        """The simulated dongle model for a radio index."""
        return self.dongle_models.get(radio_index, self.dongle_model)


class ControlMode(enum.StrEnum):
    """Where the position controller runs (``control.mode``)."""

    OFFBOARD = "offboard"
    """On the ground: the station sends each vehicle its attitude setpoint every mocap frame."""
    ONBOARD = "onboard"
    """On the vehicle: the station broadcasts mocap poses and sends high-level commands."""


class BroadcastPayload(enum.StrEnum):
    """What an onboard-mode mocap broadcast carries per vehicle (``control.broadcast``)."""

    POSITIONS = "positions"
    """Position only, four vehicles per packet (crtp.md §5, packed external position)."""
    POSES = "poses"
    """Position and compressed quaternion, two vehicles per packet (packed external pose)."""


@dataclass(frozen=True, slots=True)
class ControlModeConfig:
    """The ``control.mode`` and ``control.broadcast`` keys."""

    mode: ControlMode = ControlMode.OFFBOARD
    broadcast: BroadcastPayload = BroadcastPayload.POSITIONS
    firmware_params: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    """``control.firmware_params``: parameters written to every vehicle once it has connected,
    before it may take off (``stabilizer.controller: 2`` selects the Mellinger controller)."""


@dataclass(frozen=True, slots=True)
class StationConfig:
    """A whole validated configuration file."""

    source: str
    """The path the configuration was loaded from (used in messages)."""
    radios: tuple[RadioConfig, ...]
    vehicles: tuple[VehicleConfig, ...]
    mocap: MocapConfig
    profiles: Mapping[str, GainProfile]
    flight: FlightConfig = FlightConfig()
    logging: LoggingConfig = LoggingConfig()
    sim: SimConfig = SimConfig()
    control: ControlModeConfig = ControlModeConfig()

    @property
    def onboard(self) -> bool:
        """True when the vehicles fly their own position controller (``control.mode: onboard``)."""
        return self.control.mode is ControlMode.ONBOARD

    def radio(self, index: int) -> RadioConfig:
        """The radio with this index.

        Raises:
            KeyError: when no radio has that index.
        """
        for radio in self.radios:
            if radio.index == index:
                return radio
        raise KeyError(index)

    def vehicle(self, name: str) -> VehicleConfig:
        """The vehicle with this name.

        Raises:
            KeyError: when no vehicle has that name.
        """
        for vehicle in self.vehicles:
            if vehicle.name == name:
                return vehicle
        raise KeyError(name)

    def vehicles_on(self, radio_index: int) -> tuple[VehicleConfig, ...]:
        """The vehicles whose URI names this radio (by index or by its serial)."""
        radio = self.radio(radio_index)
        return tuple(v for v in self.vehicles if v.uri.dongle in (radio.index, radio.serial))
