"""What the simulated VRPN server says each tick: poses → tracker reports, with faults (pure).

The server (``sim.vrpn_server``) owns the sockets and the clock; this module decides the
content. Each tick it takes world-frame poses from a **pose source**, hides the bodies that
are occluded (dropouts), adds position noise and timestamp jitter, converts to the mocap
frame the configuration describes (so a y-up setup really streams y-up, docs/mocap.md), and
names the VRPN device and sensor of each body: one tracker per rigid body with sensor 0, as
Motive does, or ``<tracker>:<sensor>`` names split into tracker and sensor (vrpn.md §9).
Times are arguments: ``t`` is seconds since the server started.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypeAlias

from swarmctl.mocap.frames import AxisMap, yaw_quaternion

if TYPE_CHECKING:
    from collections.abc import Callable, Iterable

    from swarmctl.config.schema import FaultConfig, SimConfig, StationConfig
    from swarmctl.mocap.codec import Quat
    from swarmctl.model import Vec3

__all__ = [
    "Dropout",
    "PoseSource",
    "ReportMaker",
    "ServerStop",
    "TrackerSample",
    "VrpnFaults",
    "faults_from_config",
    "split_body_name",
    "static_pose_source",
    "streamed_axes",
]

#: Called with the event loop's time at each tick; yields (body name, position, quaternion)
#: in the world frame (z up, metres, quaternion x, y, z, w).
PoseSource: TypeAlias = "Callable[[float], Iterable[tuple[str, Vec3, Quat]]]"


@dataclass(frozen=True, slots=True)
class Dropout:
    """Body ``body`` is occluded: nothing is sent for it from ``start_s`` for ``duration_s``."""

    body: str
    start_s: float
    duration_s: float

    def hides(self, body: str, t: float) -> bool:
        """True when this dropout silences ``body`` at server time ``t``."""
        return body == self.body and self.start_s <= t < self.start_s + self.duration_s


@dataclass(frozen=True, slots=True)
class ServerStop:
    """The whole server stops at ``start_s``: connections drop, new ones are refused."""

    start_s: float
    duration_s: float


@dataclass(frozen=True, slots=True)
class VrpnFaults:
    """Imperfections of the simulated mocap (defaults: a perfect one).

    Attributes:
        jitter_s: header timestamps are off by up to ± this (uniform).
        latency_s: reports leave this long after the poses were sampled.
        noise_m: standard deviation of Gaussian noise on each position axis.
        dropouts: occlusions of single bodies.
        stops: whole-server outages.
    """

    jitter_s: float = 0.0
    latency_s: float = 0.0
    noise_m: float = 0.0
    dropouts: tuple[Dropout, ...] = ()
    stops: tuple[ServerStop, ...] = ()


def _duration(fault: FaultConfig) -> float:
    """The ``duration_s`` of a validated mocap fault (the loader guarantees a number)."""
    value = fault.params.get("duration_s", 0.0)
    return float(value) if isinstance(value, int | float) else 0.0


def faults_from_config(sim: SimConfig) -> VrpnFaults:
    """The mocap faults a ``sim`` section asks for (``mocap_*`` settings and fault kinds)."""
    dropouts = tuple(
        Dropout(str(f.body), f.at_s, _duration(f)) for f in sim.faults if f.kind == "mocap_dropout"
    )
    stops = tuple(
        ServerStop(f.at_s, _duration(f)) for f in sim.faults if f.kind == "mocap_server_stop"
    )
    return VrpnFaults(
        jitter_s=sim.mocap_jitter_s,
        latency_s=sim.mocap_latency_s,
        noise_m=sim.mocap_noise_m,
        dropouts=dropouts,
        stops=stops,
    )


def streamed_axes(config: StationConfig) -> tuple[str, str, str]:
    """The mocap frame the simulated server streams: the configuration's, unless a
    ``mocap_up_axis`` fault makes it stream another up axis (Motive's y-up, say) whatever
    ``mocap.up_axis`` claims, the mistake ``swarmctl doctor`` exists to catch."""
    from swarmctl.config._sections import AXES_FOR_UP

    for fault in config.sim.faults:
        if fault.kind == "mocap_up_axis":
            return AXES_FOR_UP[str(fault.params["axis"])]
    return config.mocap.axes


def static_pose_source(config: StationConfig) -> PoseSource:
    """A pose source that serves every vehicle at its start spot and every ``sim.bodies`` body.

    Used by ``swarmctl sim vrpn`` and ``swarmctl mocap --sim``, where nothing moves.
    """
    poses: list[tuple[str, Vec3, Quat]] = [
        (v.body, v.start, yaw_quaternion(math.radians(v.start_yaw_deg))) for v in config.vehicles
    ]
    poses += [
        (b.name, b.position, yaw_quaternion(math.radians(b.yaw_deg))) for b in config.sim.bodies
    ]
    frozen = tuple(poses)

    def source(_now: float) -> Iterable[tuple[str, Vec3, Quat]]:
        return frozen

    return source


def split_body_name(name: str, body_mode: str) -> tuple[str, int]:
    """(device, sensor) of a body: the name and 0, or ``Tracker0:2`` → (Tracker0, 2)."""
    if body_mode == "sensors":
        device, colon, sensor = name.rpartition(":")
        if colon and device and sensor.isdigit():
            return device, int(sensor)
    return name, 0


@dataclass(frozen=True, slots=True)
class TrackerSample:
    """One report to send: where it goes on the wire and what it says, in the mocap frame."""

    device: str
    sensor: int
    position: Vec3
    quaternion: Quat
    velocity: Vec3
    """Finite difference of positions since the body's previous sample (0 for the first)."""


class ReportMaker:
    """Turns one tick's world poses into mocap-frame samples, applying the faults.

    Args:
        axes: the configuration's mocap → world axis map (we apply its inverse).
        faults: noise, jitter and dropouts (latency and stops are the server's business).
        body_mode: ``"trackers"`` or ``"sensors"``, as in ``MocapConfig.body_mode``.
        seed: seeds the noise and jitter, so runs repeat exactly.
    """

    def __init__(
        self,
        *,
        axes: AxisMap | None = None,
        faults: VrpnFaults | None = None,
        body_mode: str = "trackers",
        seed: int = 0,
    ) -> None:
        self._to_mocap = (axes or AxisMap.identity()).inverse()
        self._faults = faults or VrpnFaults()
        self._dropouts = list(self._faults.dropouts)
        self._body_mode = body_mode
        self._random = random.Random(seed)
        self._previous: dict[str, tuple[float, Vec3]] = {}

    def add_dropout(self, dropout: Dropout) -> None:
        """Occlude one more body for a while."""
        self._dropouts.append(dropout)

    def hidden(self, body: str, t: float) -> bool:
        """True when a dropout silences ``body`` at server time ``t``."""
        return any(d.hides(body, t) for d in self._dropouts)

    def timestamp_error(self) -> float:
        """This tick's header-time error (uniform in ± ``jitter_s``)."""
        jitter = self._faults.jitter_s
        return self._random.uniform(-jitter, jitter) if jitter > 0 else 0.0

    def make(self, poses: Iterable[tuple[str, Vec3, Quat]], t: float) -> list[TrackerSample]:
        """The samples of one tick at server time ``t`` (occluded bodies left out)."""
        samples = []
        noise = self._faults.noise_m
        gauss = self._random.gauss
        for name, position, quaternion in poses:
            if self._dropouts and self.hidden(name, t):
                continue
            if noise > 0:
                position = (
                    position[0] + gauss(0.0, noise),
                    position[1] + gauss(0.0, noise),
                    position[2] + gauss(0.0, noise),
                )
            velocity: Vec3 = (0.0, 0.0, 0.0)
            previous = self._previous.get(name)
            if previous is not None and t > previous[0]:
                dt = t - previous[0]
                p0 = previous[1]
                velocity = (
                    (position[0] - p0[0]) / dt,
                    (position[1] - p0[1]) / dt,
                    (position[2] - p0[2]) / dt,
                )
            self._previous[name] = (t, position)
            device, sensor = split_body_name(name, self._body_mode)
            samples.append(
                TrackerSample(
                    device,
                    sensor,
                    self._to_mocap.vector(position),
                    self._to_mocap.quaternion(quaternion),
                    self._to_mocap.vector(velocity),
                )
            )
        return samples
