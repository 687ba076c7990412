"""``SimFleet``: a whole simulated swarm built from a configuration — physics, firmwares, air.

:meth:`SimFleet.from_config` makes one :class:`SimSwarm` (the vehicle model from
``VehicleParams`` defaults with the ``sim.vehicle`` overrides, every vehicle at its start spot
and heading), one :class:`SimCrazyflie` per configured vehicle on its URI's channel, data rate
and address, all sharing one :class:`FirmwareTimeline`, and an :class:`Air` with all of them on
it — the simulated dongles (``sim.usb``) transmit into that air.

The vehicle-level faults of ``sim.faults`` are scheduled on the timeline and happen at their
``at_s`` (crtp.md has no word on faults; FAULT_KINDS in config/schema.py names them):

- ``silent``: the vehicle stops answering anything;
- ``reboot``: the firmware restarts (log blocks, safelink, thrust lock all start over);
- ``weak_battery``: a battery with open-circuit voltage ``voltage_v`` is swapped in;
- ``wind``: a constant force ``force_n`` on one vehicle, or on all when none is named;
- ``gust``: ``force_n`` added to that wind for ``duration_s``, then taken off again (gusts
  that overlap add up);
- ``motor_failure``: motor ``motor`` (1-4) gives no thrust from then on;
- ``same_address``: the vehicle's radio is reconfigured onto ``other``'s pipe, so two
  Crazyflies answer there (their acks collide in the simulated radio) and its own goes quiet;
- ``supervisor_locked``: the supervisor is Locked, as after an emergency stop it heard
  earlier: the motors stay off until the vehicle reboots (a power cycle, or over the radio).

Link faults (loss, latency, late acks, unplugging) belong to the simulated dongle, and mocap
faults to the simulated VRPN server; both are skipped here. :meth:`SimFleet.body_poses` is the
VRPN server's pose source: the true pose of every vehicle body, plus the static ``sim.bodies``.
Pure: time is an argument; callers serialise access (the simulated USB backend's lock).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from swarmctl.config._sim import SIM_DECKS
from swarmctl.errors import ConfigError
from swarmctl.sim.air import Air, RadioPipe
from swarmctl.sim.firmware.crazyflie import SimCrazyflie
from swarmctl.sim.firmware.param_table import FirmwareBuild
from swarmctl.sim.firmware.timeline import FirmwareTimeline
from swarmctl.sim.params import VehicleParams
from swarmctl.sim.swarm import SimSwarm

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.config.schema import FaultConfig, StationConfig
    from swarmctl.model import Vec3

__all__ = ["VEHICLE_FAULT_KINDS", "BodyPose", "SimFleet"]

#: The fault kinds this module carries out (the rest belong to the dongle or the VRPN server).
VEHICLE_FAULT_KINDS = frozenset(
    {
        "silent",
        "reboot",
        "weak_battery",
        "wind",
        "gust",
        "motor_failure",
        "same_address",
        "supervisor_locked",
    }
)

#: (body name, world position in m, quaternion x, y, z, w), as the VRPN server consumes them.
BodyPose = tuple[str, "Vec3", tuple[float, float, float, float]]


@dataclass(frozen=True, slots=True)
class _Scheduled:
    at_s: float
    fault: FaultConfig
    ends: bool = False
    """The end of a ``gust`` (its force is taken off again), not the start of a fault."""


class SimFleet:
    """Simulated vehicles with their firmware and the air they share (module docstring).

    Args:
        swarm: the physics of every vehicle.
        names: vehicle names, lane order.
        bodies: mocap body names, lane order.
        timeline: the clock of ``swarm``, shared by the firmwares.
        vehicles: one firmware per lane, on ``timeline``.
        static_bodies: non-vehicle bodies (name, position, yaw in degrees).
        faults: the configured faults; kinds this class does not handle are skipped.

    Raises:
        ConfigError: a fault names a vehicle that is not in ``names``.
    """

    def __init__(
        self,
        swarm: SimSwarm,
        names: Sequence[str],
        bodies: Sequence[str],
        timeline: FirmwareTimeline,
        vehicles: Sequence[SimCrazyflie],
        static_bodies: Sequence[tuple[str, Vec3, float]] = (),
        faults: Sequence[FaultConfig] = (),
    ) -> None:
        self.swarm = swarm
        self.timeline = timeline
        self.names = tuple(names)
        self.bodies = tuple(bodies)
        self.vehicles = tuple(vehicles)
        self.air = Air()
        for vehicle in self.vehicles:
            self.air.add(vehicle)
        self._static = tuple(
            (name, position, _yaw_quaternion(yaw)) for name, position, yaw in static_bodies
        )
        self._lanes = {name: lane for lane, name in enumerate(self.names)}
        for fault in faults:
            named = (fault.vehicle, fault.params.get("other"))
            unknown = [n for n in named if isinstance(n, str) and n not in self._lanes]
            if fault.kind in VEHICLE_FAULT_KINDS and unknown:
                raise ConfigError(f"sim.faults: {fault.kind} names unknown vehicle {unknown[0]!r}")
        pending = [_Scheduled(f.at_s, f) for f in faults if f.kind in VEHICLE_FAULT_KINDS]
        pending += [
            _Scheduled(f.at_s + _scalar(f.params["duration_s"]), f, ends=True)
            for f in faults
            if f.kind == "gust"
        ]
        self._pending = sorted(pending, key=lambda s: s.at_s)
        self._wind = np.zeros((len(self.names), 3))
        """The constant ``wind`` force on each lane (N); the gusts come on top."""
        self._gusts = np.zeros((len(self.names), 3))
        self.applied: list[FaultConfig] = []
        """Faults carried out so far, in order."""
        self.on_deadline(timeline.now)
        timeline.attach(self)

    @classmethod
    def from_config(
        cls,
        config: StationConfig,
        *,
        seed: int | None = None,
        compiled: bool = True,
        build: FirmwareBuild | None = None,
    ) -> SimFleet:
        """Build the simulated swarm a configuration describes (module docstring).

        Args:
            config: the validated station configuration.
            seed: noise seed; ``config.sim.seed`` when None.
            compiled: use the numba kernel (False: the NumPy baseline).
            build: firmware build options for every vehicle.

        Raises:
            ConfigError: a ``sim.vehicle`` override is unknown or invalid.
        """
        params = VehicleParams()
        if config.sim.quiet:
            params = params.quiet()
        params = params.with_overrides(config.sim.vehicle)
        starts = np.array([vehicle.start for vehicle in config.vehicles], dtype=np.float64)
        yaws = np.array([vehicle.start_yaw_deg for vehicle in config.vehicles])
        swarm = SimSwarm(
            params,
            starts,
            yaws,
            seed=config.sim.seed if seed is None else seed,
            compiled=compiled,
        )
        timeline = FirmwareTimeline(swarm)
        base = FirmwareBuild() if build is None else build
        if config.sim.test_params:
            base = dataclasses.replace(base, every_type_group=True)
        vehicles = []
        for lane, vehicle in enumerate(config.vehicles):
            fitted = tuple(SIM_DECKS[deck] for deck in config.sim.decks.get(vehicle.name, ()))
            pipe = RadioPipe(vehicle.uri.channel, vehicle.uri.datarate, vehicle.uri.address)
            own = dataclasses.replace(base, decks=(*base.decks, *fitted))
            vehicles.append(SimCrazyflie(swarm, lane, pipe, timeline=timeline, build=own))
        static = [(body.name, body.position, body.yaw_deg) for body in config.sim.bodies]
        return cls(
            swarm,
            [vehicle.name for vehicle in config.vehicles],
            [vehicle.body for vehicle in config.vehicles],
            timeline,
            vehicles,
            static,
            config.sim.faults,
        )

    def vehicle(self, name: str) -> SimCrazyflie:
        """The firmware of the vehicle called ``name``.

        Raises:
            KeyError: for an unknown name.
        """
        return self.vehicles[self._lanes[name]]

    def advance(self, now: float) -> None:
        """Apply the faults due by ``now`` and advance physics and firmware timers to it."""
        self.timeline.advance(now)

    def body_poses(self, now: float) -> list[BodyPose]:
        """True pose of every vehicle body at ``now``, then the static ``sim.bodies``."""
        self.advance(now)
        positions, quaternions = self.swarm.position, self.swarm.quaternion
        poses: list[BodyPose] = []
        # ``tolist`` turns every float64 into a Python float in one call (100 Hz × bodies).
        for body, (x, y, z), (qx, qy, qz, qw) in zip(
            self.bodies, positions.tolist(), quaternions.tolist(), strict=False
        ):
            poses.append((body, (x, y, z), (qx, qy, qz, qw)))
        poses.extend(self._static)
        return poses

    # ------------------------------------------------------------ TimedService

    def next_deadline(self) -> float | None:
        """When the next scheduled fault happens."""
        return self._pending[0].at_s if self._pending else None

    def on_deadline(self, t: float) -> None:
        """Carry out every fault due at ``t``."""
        while self._pending and self._pending[0].at_s <= t:
            due = self._pending.pop(0)
            if due.ends:
                self._blow(due.fault, -1.0)
                continue
            self._apply(due.fault, t)
            self.applied.append(due.fault)

    def _apply(self, fault: FaultConfig, t: float) -> None:
        swarm, params = self.swarm, fault.params
        if fault.kind in ("wind", "gust"):
            self._blow(fault, 1.0)
            return
        if fault.vehicle is None:
            return
        lane = self._lanes[fault.vehicle]
        vehicle = self.vehicles[lane]
        if fault.kind == "silent":
            vehicle.set_silent(True)
        elif fault.kind == "reboot":
            vehicle.reboot(t)
        elif fault.kind == "weak_battery":
            swarm.set_battery(lane, float(_scalar(params["voltage_v"])))
        elif fault.kind == "supervisor_locked":
            swarm.emergency_stop(lane)
        elif fault.kind == "motor_failure":
            swarm.fail_motor(lane, int(_scalar(params["motor"])))
        elif fault.kind == "same_address":
            other = self.vehicles[self._lanes[str(params["other"])]]
            vehicle.reconfigure_radio(other.pipe)

    def _blow(self, fault: FaultConfig, sign: float) -> None:
        """Set a ``wind``, or add (``sign`` 1) or take off (−1) a ``gust``, on its lanes."""
        force = np.array([float(v) for v in _vector(fault.params.get("force_n", (0.0,) * 3))])
        lanes = range(self.swarm.n) if fault.vehicle is None else [self._lanes[fault.vehicle]]
        for lane in lanes:
            if fault.kind == "wind":
                self._wind[lane] = force
            else:
                self._gusts[lane] += sign * force
            self.swarm.set_wind(lane, self._wind[lane] + self._gusts[lane])


def _scalar(value: float | tuple[float, ...] | str) -> float:
    if isinstance(value, (int, float)):
        return float(value)
    raise ConfigError(f"sim.faults: expected a number, got {value!r}")


def _vector(value: float | tuple[float, ...] | str) -> tuple[float, ...]:
    if isinstance(value, tuple):
        return value
    raise ConfigError(f"sim.faults: expected a vector, got {value!r}")


def _yaw_quaternion(yaw_deg: float) -> tuple[float, float, float, float]:
    half = math.radians(yaw_deg) / 2.0
    return (0.0, 0.0, math.sin(half), math.cos(half))
